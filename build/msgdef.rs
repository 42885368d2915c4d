//! The `.msg` and `.srv` files as data, for `build.rs`: a parser for the part of the ROS 2
//! interface grammar the shipped definitions use (and the common rest), the registry of every
//! shipped definition (a service as rosidl sees it: its request, response and event messages and
//! the service type holding the three), the rosbag2/MCAP `ros2msg` schema text, the type
//! description of type_description_interfaces, and the RIHS01 type hash of REP-2016.
//!
//! `tests/msg_types.rs` includes this file too, to hash public ROS 2 types whose published
//! hashes are known; it needs nothing but `std` and `sha2`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// The element type of a field or constant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Base {
    /// A primitive, by its `.msg` spelling (`float64`, `byte`, ...); strings are [`Base::String`].
    Primitive(&'static str),
    /// `string` (`None`) or `string<=N`.
    String(Option<usize>),
    /// `wstring` (`None`) or `wstring<=N`.
    WString(Option<usize>),
    /// A nested message, `pkg/msg/Type`.
    Msg(String),
}

const PRIMITIVES: [&str; 13] = [
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "float32", "float64",
];

/// Whether (and how) a field is an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Array {
    /// A single value.
    Scalar,
    /// `T[]`
    Unbounded,
    /// `T[<=N]`
    Bounded(usize),
    /// `T[N]`
    Fixed(usize),
}

/// A resolved type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Type {
    pub base: Base,
    pub array: Array,
}

impl Type {
    /// Parses a type as written in a `.msg` file of `package` (a bare `Type` is in `package`).
    pub fn parse(text: &str, package: &str) -> Result<Type, String> {
        let (base_text, array) = match text.find('[') {
            None => (text, Array::Scalar),
            Some(open) => {
                let inner = text[open + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| format!("array type `{text}` lacks a closing `]`"))?;
                let array = if inner.is_empty() {
                    Array::Unbounded
                } else if let Some(n) = inner.strip_prefix("<=") {
                    Array::Bounded(bound(n, text)?)
                } else {
                    Array::Fixed(bound(inner, text)?)
                };
                (&text[..open], array)
            }
        };
        let base = if let Some(p) = PRIMITIVES.iter().find(|p| **p == base_text) {
            Base::Primitive(p)
        } else if base_text == "string" {
            Base::String(None)
        } else if base_text == "wstring" {
            Base::WString(None)
        } else if let Some(n) = base_text.strip_prefix("string<=") {
            Base::String(Some(bound(n, text)?))
        } else if let Some(n) = base_text.strip_prefix("wstring<=") {
            Base::WString(Some(bound(n, text)?))
        } else {
            let parts: Vec<&str> = base_text.split('/').collect();
            let (pkg, name) = match parts.as_slice() {
                [n] => (package, *n),
                [p, n] | [p, "msg", n] => (*p, *n),
                _ => return Err(format!("`{base_text}` is not of the form pkg/Type")),
            };
            if !is_package_name(pkg) || !is_type_name(name) {
                return Err(format!(
                    "`{base_text}` is not a primitive or a message type"
                ));
            }
            Base::Msg(format!("{pkg}/msg/{name}"))
        };
        Ok(Type { base, array })
    }
}

fn bound(n: &str, whole: &str) -> Result<usize, String> {
    match n.parse::<usize>() {
        Ok(v) if v > 0 => Ok(v),
        _ => Err(format!("bad size `{n}` in `{whole}`")),
    }
}

/// One field or constant, with the comment that documents it.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// The type as written.
    pub type_text: String,
    pub ty: Type,
    pub name: String,
    /// `Some(value text)` for a constant.
    pub constant: Option<String>,
    /// `Some(value text)` for a field with a default value (`float64 w 1`).
    pub default: Option<String>,
    /// The comment lines that document it: its own trailing comment, else the comment block
    /// above the run of lines it belongs to.
    pub doc: Vec<String>,
}

/// What a definition is, for the code and the type sources made from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A `.msg` file.
    Message,
    /// The request or response of a `.srv` file, `pkg/srv/Name_Request` / `_Response`.
    ServiceMessage,
    /// The event message rosidl derives for a service, `pkg/srv/Name_Event`: the
    /// `service_msgs/ServiceEventInfo info` and at most one request and one response.
    ServiceEvent,
    /// The service itself, `pkg/srv/Name`: as rosidl describes and hashes it, a type whose
    /// fields are its request, response and event messages.
    Service,
}

/// A parsed `.msg` file, or one of the types of a `.srv` file.
#[derive(Debug, Clone, PartialEq)]
pub struct MsgDef {
    /// `pkg/msg/Type`, or `pkg/srv/Name[_Request|_Response|_Event]`.
    pub full_name: String,
    pub package: String,
    pub name: String,
    /// The file's text, as it goes into schemas (a service's: the whole `.srv`; its request's
    /// and response's: their part of it; an event's: empty).
    pub text: String,
    pub kind: Kind,
    /// The comment that opens the file, when it describes the message rather than a field.
    pub doc: Vec<String>,
    /// Fields and constants in file order.
    pub items: Vec<Item>,
}

impl MsgDef {
    /// The fields, in wire order.
    pub fn fields(&self) -> impl Iterator<Item = &Item> {
        self.items.iter().filter(|i| i.constant.is_none())
    }

    /// The constants, in file order.
    pub fn constants(&self) -> impl Iterator<Item = &Item> {
        self.items.iter().filter(|i| i.constant.is_some())
    }

    /// Parses the `.msg` text of `package/msg/name`.
    ///
    /// Comments document what follows them: a block of `#` lines documents the lines after it
    /// up to the next blank line or comment; a trailing `# ...` documents its own line. The
    /// file's first block documents the message when a blank line ends it, or when the line
    /// after it carries its own trailing comment.
    pub fn parse(package: &str, name: &str, text: &str) -> Result<MsgDef, String> {
        let full_name = format!("{package}/msg/{name}");
        let label = format!("{full_name}.msg");
        Self::parse_as(full_name, package, name, text, Kind::Message, (&label, 0))
    }

    /// Parses `text` as the fields and constants of `full_name`; errors name `label` and the
    /// line, counted from `first_line` + 1.
    fn parse_as(
        full_name: String,
        package: &str,
        name: &str,
        text: &str,
        kind: Kind,
        (label, first_line): (&str, usize),
    ) -> Result<MsgDef, String> {
        let mut def = MsgDef {
            full_name,
            package: package.to_string(),
            name: name.to_string(),
            text: text.to_string(),
            kind,
            doc: Vec::new(),
            items: Vec::new(),
        };
        let mut block: Vec<String> = Vec::new();
        let mut run_doc: Vec<String> = Vec::new();
        let mut first_block = true;
        let mut names = BTreeSet::new();
        for (i, raw) in text.lines().enumerate() {
            let err =
                |reason: String| format!("{label} line {}: {reason}: `{raw}`", first_line + i + 1);
            let line = raw.trim();
            if line.is_empty() {
                if !block.is_empty() {
                    if first_block && def.items.is_empty() {
                        def.doc = std::mem::take(&mut block);
                    }
                    first_block = false;
                }
                block.clear();
                run_doc.clear();
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                if block.is_empty() {
                    run_doc.clear();
                }
                block.push(comment.trim_start_matches('#').trim().to_string());
                continue;
            }
            let (type_text, rest) =
                line.split_at(line.find(char::is_whitespace).unwrap_or(line.len()));
            let rest = rest.trim_start();
            let name_len = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            let item_name = &rest[..name_len];
            if item_name.is_empty() {
                return Err(err("expected a name after the type".into()));
            }
            let after = rest[name_len..].trim_start();
            let ty = Type::parse(type_text, package).map_err(err)?;
            if !names.insert(item_name.to_string()) {
                return Err(err(format!("`{item_name}` is defined twice")));
            }
            let (constant, default, trailing) = if let Some(value) = after.strip_prefix('=') {
                if !is_constant_name(item_name) {
                    return Err(err(format!("constant `{item_name}` must be upper case")));
                }
                if ty.array != Array::Scalar || matches!(ty.base, Base::Msg(_)) {
                    return Err(err("constants must have a primitive scalar type".into()));
                }
                // A string constant is the rest of the line, `#` included, as in ROS.
                let (value, trailing) = if matches!(ty.base, Base::String(_) | Base::WString(_)) {
                    (value.trim(), "")
                } else {
                    split_comment(value)
                };
                if value.trim().is_empty() {
                    return Err(err(format!("constant `{item_name}` has no value")));
                }
                (Some(value.trim().to_string()), None, trailing)
            } else {
                if !is_field_name(item_name) {
                    return Err(err(format!("field name `{item_name}` must be lower case")));
                }
                let (value, trailing) = split_comment(after);
                let default = Some(value.trim()).filter(|v| !v.is_empty());
                (None, default.map(str::to_string), trailing)
            };
            let trailing = trailing.trim_start_matches('#').trim();
            if !block.is_empty() {
                if first_block && def.items.is_empty() && !trailing.is_empty() {
                    def.doc = std::mem::take(&mut block);
                } else {
                    run_doc = std::mem::take(&mut block);
                }
            }
            first_block = false;
            let doc = if trailing.is_empty() {
                run_doc.clone()
            } else {
                vec![trailing.to_string()]
            };
            def.items.push(Item {
                type_text: type_text.to_string(),
                ty,
                name: item_name.to_string(),
                constant,
                default,
                doc,
            });
        }
        Ok(def)
    }
}

/// Splits `value # comment` at the first `#` outside quotes.
fn split_comment(s: &str) -> (&str, &str) {
    let mut quote: Option<char> = None;
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (None, '#') => return (&s[..i], &s[i..]),
            (None, '"') | (None, '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            _ => {}
        }
    }
    (s, "")
}

fn is_package_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

fn is_type_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_uppercase())
        && chars.all(|c| c.is_ascii_alphanumeric())
}

fn is_field_name(s: &str) -> bool {
    is_package_name(s) && !s.contains("__") && !s.ends_with('_')
}

fn is_constant_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_uppercase())
        && chars.all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

/// A set of definitions whose nested types all resolve within the set, by full name.
#[derive(Debug, Default)]
pub struct Registry {
    pub defs: BTreeMap<String, MsgDef>,
}

/// The type rosidl puts in every service's event message.
const SERVICE_EVENT_INFO: &str = "service_msgs/msg/ServiceEventInfo";

impl Registry {
    /// Parses `(package, type, text)` triples and checks that every nested type is present.
    #[allow(
        dead_code,
        reason = "tests/msg_types.rs builds registries of public types with it"
    )]
    pub fn from_sources<'a>(
        sources: impl IntoIterator<Item = (&'a str, &'a str, &'a str)>,
    ) -> Result<Registry, String> {
        Self::from_files(sources, [])
    }

    /// Parses `.msg` and `.srv` texts, `(package, type, text)` each, and checks that every
    /// nested type is present.
    pub fn from_files<'a>(
        messages: impl IntoIterator<Item = (&'a str, &'a str, &'a str)>,
        services: impl IntoIterator<Item = (&'a str, &'a str, &'a str)>,
    ) -> Result<Registry, String> {
        let mut reg = Registry::default();
        for (package, name, text) in messages {
            let def = MsgDef::parse(package, name, text)?;
            reg.defs.insert(def.full_name.clone(), def);
        }
        for (package, name, text) in services {
            for def in service_types(package, name, text)? {
                reg.defs.insert(def.full_name.clone(), def);
            }
        }
        for def in reg.defs.values() {
            for f in def.fields() {
                if let Base::Msg(t) = &f.ty.base {
                    if !reg.defs.contains_key(t) {
                        return Err(format!(
                            "{} field `{}` refers to `{t}`, which is not shipped",
                            def.full_name, f.name
                        ));
                    }
                }
            }
        }
        Ok(reg)
    }

    /// The definitions under `msg_dir`: `msg/*.msg` of the package named in `package.xml`, and
    /// `deps/<pkg>/msg/*.msg` and `deps/<pkg>/srv/*.srv`.
    pub fn load(msg_dir: &Path) -> Result<Registry, String> {
        let read =
            |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
        let package_xml = read(&msg_dir.join("package.xml"))?;
        let own = package_xml
            .split_once("<name>")
            .and_then(|(_, rest)| rest.split_once("</name>"))
            .map(|(name, _)| name.trim().to_string())
            .ok_or("msg/package.xml has no <name>")?;
        let mut dirs = vec![(own, msg_dir.to_path_buf())];
        let deps = msg_dir.join("deps");
        for entry in std::fs::read_dir(&deps).map_err(|e| format!("{}: {e}", deps.display()))? {
            let entry = entry.map_err(|e| e.to_string())?;
            let pkg = entry.file_name().to_string_lossy().into_owned();
            dirs.push((pkg, entry.path()));
        }
        let (mut msgs, mut srvs) = (Vec::new(), Vec::new());
        for (pkg, dir) in dirs {
            for (kind, out) in [("msg", &mut msgs), ("srv", &mut srvs)] {
                let sub = dir.join(kind);
                // Every package has messages; services are optional.
                if kind == "srv" && !sub.is_dir() {
                    continue;
                }
                let mut paths: Vec<_> = std::fs::read_dir(&sub)
                    .map_err(|e| format!("{}: {e}", sub.display()))?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == kind))
                    .collect();
                paths.sort();
                for path in paths {
                    let name = path
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    out.push((pkg.clone(), name, read(&path)?));
                }
            }
        }
        Registry::from_files(
            msgs.iter()
                .map(|(p, n, t)| (p.as_str(), n.as_str(), t.as_str())),
            srvs.iter()
                .map(|(p, n, t)| (p.as_str(), n.as_str(), t.as_str())),
        )
    }

    fn get(&self, full_name: &str) -> Result<&MsgDef, String> {
        self.defs
            .get(full_name)
            .ok_or_else(|| format!("unknown message type `{full_name}`"))
    }

    /// Nested types of `root`, depth-first in field order, each once, without `root`.
    pub fn dependencies(&self, root: &str) -> Result<Vec<String>, String> {
        let mut seen = BTreeSet::from([root.to_string()]);
        let mut out = Vec::new();
        self.collect(self.get(root)?, &mut seen, &mut out)?;
        Ok(out)
    }

    fn collect(
        &self,
        def: &MsgDef,
        seen: &mut BTreeSet<String>,
        out: &mut Vec<String>,
    ) -> Result<(), String> {
        for f in def.fields() {
            if let Base::Msg(t) = &f.ty.base {
                if seen.insert(t.clone()) {
                    out.push(t.clone());
                    self.collect(self.get(t)?, seen, out)?;
                }
            }
        }
        Ok(())
    }

    /// The rosbag2/MCAP `ros2msg` schema text of `root`: its `.msg` text, then for each
    /// dependency (depth-first, each once) a line of 80 `=`, a line `MSG: pkg/msg/Type` and
    /// that type's text; every text ends with a newline.
    pub fn full_definition(&self, root: &str) -> Result<String, String> {
        let mut out = String::new();
        push_text(&mut out, &self.get(root)?.text);
        for dep in self.dependencies(root)? {
            out.push_str(&"=".repeat(80));
            out.push_str("\nMSG: ");
            out.push_str(&dep);
            out.push('\n');
            push_text(&mut out, &self.get(&dep)?.text);
        }
        Ok(out)
    }

    /// The JSON text that rosidl hashes for `root` (`calculate_type_hash` of
    /// rosidl_generator_type_description): the type description of `root` and those of every
    /// type it refers to, sorted by name, without default values, in Python's `json.dumps`
    /// layout with `separators=(', ', ': ')` and ASCII escapes.
    pub fn hashable_description(&self, root: &str) -> Result<String, String> {
        let mut out = String::from("{\"type_description\": ");
        individual_description(self.get(root)?, &mut out)?;
        out.push_str(", \"referenced_type_descriptions\": [");
        for (i, name) in self.referenced(root)?.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            individual_description(self.get(name)?, &mut out)?;
        }
        out.push_str("]}");
        Ok(out)
    }

    /// Every type `root` refers to, directly or not, each once, sorted by name: rosidl's
    /// `referenced_type_descriptions` (and type sources after the root's own).
    pub fn referenced(&self, root: &str) -> Result<Vec<String>, String> {
        let mut referenced: BTreeSet<String> = self.dependencies(root)?.into_iter().collect();
        referenced.remove(root);
        Ok(referenced.into_iter().collect())
    }

    /// The RIHS01 type hash of `root` (REP-2016): `RIHS01_` and the lower-case hex SHA-256 of
    /// [`Registry::hashable_description`].
    pub fn type_hash(&self, root: &str) -> Result<String, String> {
        use sha2::Digest as _;
        let digest = sha2::Sha256::digest(self.hashable_description(root)?.as_bytes());
        let mut out = String::from("RIHS01_");
        for b in digest {
            let _ = write!(out, "{b:02x}");
        }
        Ok(out)
    }
}

/// `(type_id, capacity, string_capacity, nested_type_name)` of type_description_interfaces'
/// `FieldType` for a `.msg` type. A `.msg` `char` is an IDL `uint8` and `byte` an `octet`.
fn field_type(ty: &Type) -> (u32, usize, usize, &str) {
    let (id, string_capacity, nested) = match &ty.base {
        Base::Msg(t) => (1, 0, t.as_str()),
        Base::String(None) => (17, 0, ""),
        Base::WString(None) => (18, 0, ""),
        Base::String(Some(n)) => (21, *n, ""),
        Base::WString(Some(n)) => (22, *n, ""),
        Base::Primitive(p) => {
            let id = match *p {
                "int8" => 2,
                "uint8" | "char" => 3,
                "int16" => 4,
                "uint16" => 5,
                "int32" => 6,
                "uint32" => 7,
                "int64" => 8,
                "uint64" => 9,
                "float32" => 10,
                "float64" => 11,
                "bool" => 15,
                _ => 16, // byte
            };
            (id, 0, "")
        }
    };
    match ty.array {
        Array::Scalar => (id, 0, string_capacity, nested),
        Array::Fixed(n) => (id + 48, n, string_capacity, nested),
        Array::Bounded(n) => (id + 96, n, string_capacity, nested),
        Array::Unbounded => (id + 144, 0, string_capacity, nested),
    }
}

/// One field as type_description_interfaces' `Field` describes it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldDescription {
    pub name: String,
    pub type_id: u32,
    pub capacity: usize,
    pub string_capacity: usize,
    pub nested_type_name: String,
    /// The default value as rosidl writes it (Python's `str` of the value); empty without one.
    pub default_value: String,
}

/// The fields of `def` as rosidl describes them, in order. rosidl gives a type without fields
/// one `uint8 structure_needs_at_least_one_member`, which is described and hashed too.
pub fn field_descriptions(def: &MsgDef) -> Result<Vec<FieldDescription>, String> {
    described_fields(def, true)
}

/// [`field_descriptions`], with the default values (`defaults`) or without them (as hashed:
/// then any default is accepted).
fn described_fields(def: &MsgDef, defaults: bool) -> Result<Vec<FieldDescription>, String> {
    let mut out = Vec::new();
    for f in def.fields() {
        let (type_id, capacity, string_capacity, nested) = field_type(&f.ty);
        out.push(FieldDescription {
            name: f.name.clone(),
            type_id,
            capacity,
            string_capacity,
            nested_type_name: nested.to_string(),
            default_value: if defaults {
                python_default(f).map_err(|e| format!("{}: {e}", def.full_name))?
            } else {
                String::new()
            },
        });
    }
    if out.is_empty() {
        out.push(FieldDescription {
            name: "structure_needs_at_least_one_member".into(),
            type_id: 3,
            capacity: 0,
            string_capacity: 0,
            nested_type_name: String::new(),
            default_value: String::new(),
        });
    }
    Ok(out)
}

fn individual_description(def: &MsgDef, out: &mut String) -> Result<(), String> {
    out.push_str("{\"type_name\": ");
    json_string(&def.full_name, out);
    out.push_str(", \"fields\": [");
    for (i, f) in described_fields(def, false)?.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str("{\"name\": ");
        json_string(&f.name, out);
        let _ = write!(
            out,
            ", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \
             \"nested_type_name\": ",
            f.type_id, f.capacity, f.string_capacity
        );
        json_string(&f.nested_type_name, out);
        out.push_str("}}");
    }
    out.push_str("]}");
    Ok(())
}

/// A field's default as rosidl's type description writes it: Python's `str` of the value its
/// parser makes of the text (`1` of a `float64` is `1.0`, `true` of a `bool` is `True`).
/// Primitive scalars only, the only defaults the generated code supports.
fn python_default(item: &Item) -> Result<String, String> {
    let Some(text) = &item.default else {
        return Ok(String::new());
    };
    let refuse = || {
        format!(
            "default `{text}` of field `{}` ({}): only primitive scalar defaults are supported",
            item.name, item.type_text
        )
    };
    let (Base::Primitive(p), Array::Scalar) = (&item.ty.base, item.ty.array) else {
        return Err(refuse());
    };
    match *p {
        "float32" | "float64" => text.parse::<f64>().map(python_float).map_err(|_| refuse()),
        "bool" => match text.to_ascii_lowercase().as_str() {
            "true" | "1" => Ok("True".into()),
            "false" | "0" => Ok("False".into()),
            _ => Err(refuse()),
        },
        _ => text
            .parse::<i128>()
            .map(|v| v.to_string())
            .map_err(|_| refuse()),
    }
}

/// Python's `repr` of a float: the shortest digits that read back to it (as Rust's), positional
/// for decimal exponents -4 to 15 and always with a fraction (`1.0`), else `1e-05`, `1e+16`.
fn python_float(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    let sci = format!("{v:e}");
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    let digits = mantissa.replace('.', "");
    if (-4..16).contains(&exp) {
        if exp >= 0 {
            let int_len = exp as usize + 1;
            if digits.len() <= int_len {
                format!("{sign}{digits}{}.0", "0".repeat(int_len - digits.len()))
            } else {
                format!("{sign}{}.{}", &digits[..int_len], &digits[int_len..])
            }
        } else {
            format!("{sign}0.{}{digits}", "0".repeat((-exp - 1) as usize))
        }
    } else {
        let (first, rest) = digits.split_at(1);
        let frac = if rest.is_empty() {
            String::new()
        } else {
            format!(".{rest}")
        };
        let exp_sign = if exp < 0 { '-' } else { '+' };
        format!("{sign}{first}{frac}e{exp_sign}{:02}", exp.abs())
    }
}

/// The four types rosidl makes of the `.srv` text of `package/srv/name`: the request and the
/// response (the text before and after its `---` line), the event message and the service.
fn service_types(package: &str, name: &str, text: &str) -> Result<Vec<MsgDef>, String> {
    let full = format!("{package}/srv/{name}");
    let label = format!("{full}.srv");
    let lines: Vec<&str> = text.lines().collect();
    let separators: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].trim() == "---")
        .collect();
    let [sep] = separators[..] else {
        return Err(format!(
            "{label}: needs exactly one `---` line between request and response, has {}",
            separators.len()
        ));
    };
    let part = |range: &[&str]| -> String { range.iter().map(|l| format!("{l}\n")).collect() };
    let request = MsgDef::parse_as(
        format!("{full}_Request"),
        package,
        &format!("{name}_Request"),
        &part(&lines[..sep]),
        Kind::ServiceMessage,
        (&label, 0),
    )?;
    let response = MsgDef::parse_as(
        format!("{full}_Response"),
        package,
        &format!("{name}_Response"),
        &part(&lines[sep + 1..]),
        Kind::ServiceMessage,
        (&label, sep + 1),
    )?;
    let nested = |field: &str, ty: &str, array: Array| Item {
        type_text: ty.to_string(),
        ty: Type {
            base: Base::Msg(ty.to_string()),
            array,
        },
        name: field.to_string(),
        constant: None,
        default: None,
        doc: Vec::new(),
    };
    let derived = |suffix: &str, text: &str, kind: Kind, items: Vec<Item>| MsgDef {
        full_name: format!("{full}{suffix}"),
        package: package.to_string(),
        name: format!("{name}{suffix}"),
        text: text.to_string(),
        kind,
        doc: Vec::new(),
        items,
    };
    let event = derived(
        "_Event",
        "",
        Kind::ServiceEvent,
        vec![
            nested("info", SERVICE_EVENT_INFO, Array::Scalar),
            nested("request", &request.full_name, Array::Bounded(1)),
            nested("response", &response.full_name, Array::Bounded(1)),
        ],
    );
    let service = derived(
        "",
        text,
        Kind::Service,
        vec![
            nested("request_message", &request.full_name, Array::Scalar),
            nested("response_message", &response.full_name, Array::Scalar),
            nested("event_message", &event.full_name, Array::Scalar),
        ],
    );
    Ok(vec![request, response, event, service])
}

/// A JSON string as Python's `json.dumps(ensure_ascii=True)` writes it.
fn json_string(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            c if c.is_ascii() && !c.is_ascii_control() => out.push(c),
            c => {
                let mut units = [0u16; 2];
                for u in c.encode_utf16(&mut units) {
                    let _ = write!(out, "\\u{u:04x}");
                }
            }
        }
    }
    out.push('"');
}

fn push_text(out: &mut String, text: &str) {
    out.push_str(text);
    if !text.ends_with('\n') {
        out.push('\n');
    }
}
