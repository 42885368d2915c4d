//! ROS 2 `.msg` definitions as data: a parser for the `.msg` grammar, the registry of every
//! definition this crate ships, the rosbag2/MCAP `ros2msg` schema text, and a CDR codec driven by
//! a parsed definition.
//!
//! How it fits: the `.msg` files under `msg/` (our own `ride_msgs` package in `msg/msg/`, and
//! copies of the public ROS 2 definitions we use in `msg/deps/<pkg>/msg/`) are the single source
//! of truth for the wire format. They are compiled in with `include_str!`, so the node, the bag
//! writer and the tests all read the same text:
//! * [`crate::msg`] holds the hand-written serde structs that ros2-client serialises; the
//!   drift test (`tests/msg_drift.rs`) serialises each struct to CDR and decodes the bytes with
//!   [`decode_cdr`], which knows only the parsed `.msg` text, so a field added, removed, retyped or
//!   reordered on either side fails the test;
//! * the MCAP writer takes its schema text from [`full_definition`] and can decode/inspect any
//!   recorded payload with [`decode_cdr`] / re-encode it with [`encode_cdr`].
//!
//! Grammar handled (the subset of the ROS 2 interface definition we use, plus the common rest):
//! * comments: `#` to end of line; blank lines;
//! * fields: `type name` with an optional default value after the name (`int32 x 5`, kept as text);
//! * constants: `type NAME=value` (primitive types only; for `string` constants the value is the
//!   rest of the line, as in ROS, so it may contain `#`);
//! * types: `bool byte char int8 uint8 int16 uint16 int32 uint32 int64 uint64 float32 float64
//!   string wstring`, bounded strings `string<=N`, nested messages `pkg/Type`, `pkg/msg/Type` or a
//!   same-package `Type`;
//! * arrays: unbounded `T[]`, bounded `T[<=N]`, fixed `T[N]`.
//!
//! CDR layout (XCDR1 / plain CDR as ROS 2 rmw implementations and ros2-client write it): the
//! payload starts with a 4-byte encapsulation header (`00 01 00 00` little-endian, `00 00 00 00`
//! big-endian); every primitive is aligned to its own size counted from the end of that header;
//! `bool`, `byte`, `char`, `int8`, `uint8` take 1 byte; strings are a `uint32` byte count that
//! includes a terminating NUL, the bytes, then the NUL; sequences (`T[]`, `T[<=N]`) are a `uint32`
//! element count then the elements; fixed arrays (`T[N]`) have no count; nested messages are their
//! fields in order, with no padding of their own. `wstring` is parsed but not supported by the codec.

use std::collections::{BTreeMap, HashSet};
use std::fmt;
use std::sync::OnceLock;

/// Errors from parsing definitions, looking types up, or encoding/decoding CDR.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MsgDefError {
    /// A line of a `.msg` text does not follow the grammar.
    #[error("{type_name}.msg line {line}: {reason}: `{text}`")]
    Syntax {
        /// The message being parsed, `pkg/msg/Type`.
        type_name: String,
        /// 1-based line number.
        line: usize,
        /// The offending line.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A type name is not of the form `pkg/Type` or `pkg/msg/Type`.
    #[error("type name `{0}` is not of the form pkg/Type or pkg/msg/Type")]
    BadTypeName(String),
    /// The type is not among the definitions shipped with this crate.
    #[error("unknown message type `{0}` (not among the shipped .msg definitions)")]
    UnknownType(String),
    /// A field refers to a message type that is not shipped.
    #[error("`{owner}` field `{field}` refers to unknown message type `{target}`")]
    UnknownDependency {
        /// The message holding the field.
        owner: String,
        /// The field.
        field: String,
        /// The missing type.
        target: String,
    },
    /// Bytes could not be decoded against the definition.
    #[error("CDR decode of `{type_name}` failed at byte {offset} (field `{path}`): {reason}")]
    Decode {
        /// The root message type.
        type_name: String,
        /// Dotted path of the field being read.
        path: String,
        /// Byte offset into the payload (after the encapsulation header).
        offset: usize,
        /// What went wrong.
        reason: String,
    },
    /// A value does not match the definition it is encoded against.
    #[error("CDR encode of `{type_name}` failed at field `{path}`: {reason}")]
    Encode {
        /// The root message type.
        type_name: String,
        /// Dotted path of the field being written.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

/// A fully qualified message type name: package and type, e.g. `std_msgs` / `Header`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TypeName {
    /// ROS package, e.g. `ride_msgs`.
    pub package: String,
    /// Type within the package's `msg` namespace, e.g. `RideComfort`.
    pub name: String,
}

impl TypeName {
    /// Parses `pkg/Type` or `pkg/msg/Type`.
    pub fn parse(text: &str) -> Result<TypeName, MsgDefError> {
        let parts: Vec<&str> = text.split('/').collect();
        let (package, name) = match parts.as_slice() {
            [p, n] => (*p, *n),
            [p, "msg", n] => (*p, *n),
            _ => return Err(MsgDefError::BadTypeName(text.to_string())),
        };
        if !is_package_name(package) || !is_type_name(name) {
            return Err(MsgDefError::BadTypeName(text.to_string()));
        }
        Ok(TypeName {
            package: package.to_string(),
            name: name.to_string(),
        })
    }

    /// `pkg/msg/Type`, the form rosbag2, MCAP and ros2cli use.
    pub fn full(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }

    /// The DDS type name rmw uses on the wire: `pkg::msg::dds_::Type_`.
    pub fn dds(&self) -> String {
        format!("{}::msg::dds_::{}_", self.package, self.name)
    }
}

impl fmt::Display for TypeName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/msg/{}", self.package, self.name)
    }
}

/// The element type of a field or constant.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// `bool`
    Bool,
    /// `byte` (IDL octet)
    Byte,
    /// `char` (an unsigned 8-bit integer in ROS 2)
    Char,
    /// `int8`
    Int8,
    /// `uint8`
    UInt8,
    /// `int16`
    Int16,
    /// `uint16`
    UInt16,
    /// `int32`
    Int32,
    /// `uint32`
    UInt32,
    /// `int64`
    Int64,
    /// `uint64`
    UInt64,
    /// `float32`
    Float32,
    /// `float64`
    Float64,
    /// `string` or `string<=N`
    String(Option<usize>),
    /// `wstring` or `wstring<=N`
    WString(Option<usize>),
    /// A nested message.
    Msg(TypeName),
}

impl BaseType {
    fn primitive(word: &str) -> Option<BaseType> {
        Some(match word {
            "bool" => BaseType::Bool,
            "byte" => BaseType::Byte,
            "char" => BaseType::Char,
            "int8" => BaseType::Int8,
            "uint8" => BaseType::UInt8,
            "int16" => BaseType::Int16,
            "uint16" => BaseType::UInt16,
            "int32" => BaseType::Int32,
            "uint32" => BaseType::UInt32,
            "int64" => BaseType::Int64,
            "uint64" => BaseType::UInt64,
            "float32" => BaseType::Float32,
            "float64" => BaseType::Float64,
            "string" => BaseType::String(None),
            "wstring" => BaseType::WString(None),
            _ => return None,
        })
    }

    /// True for everything but nested messages.
    pub fn is_primitive(&self) -> bool {
        !matches!(self, BaseType::Msg(_))
    }
}

impl fmt::Display for BaseType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            BaseType::Bool => "bool",
            BaseType::Byte => "byte",
            BaseType::Char => "char",
            BaseType::Int8 => "int8",
            BaseType::UInt8 => "uint8",
            BaseType::Int16 => "int16",
            BaseType::UInt16 => "uint16",
            BaseType::Int32 => "int32",
            BaseType::UInt32 => "uint32",
            BaseType::Int64 => "int64",
            BaseType::UInt64 => "uint64",
            BaseType::Float32 => "float32",
            BaseType::Float64 => "float64",
            BaseType::String(None) => "string",
            BaseType::String(Some(n)) => return write!(f, "string<={n}"),
            BaseType::WString(None) => "wstring",
            BaseType::WString(Some(n)) => return write!(f, "wstring<={n}"),
            BaseType::Msg(t) => return write!(f, "{}/{}", t.package, t.name),
        };
        f.write_str(s)
    }
}

/// Whether (and how) a field is an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArrayKind {
    /// A single value.
    Scalar,
    /// `T[]`
    Unbounded,
    /// `T[<=N]`
    Bounded(usize),
    /// `T[N]`
    Fixed(usize),
}

/// A resolved field or constant type.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct FieldType {
    /// Element type.
    pub base: BaseType,
    /// Array shape.
    pub array: ArrayKind,
}

impl FieldType {
    /// Parses a type as written in a `.msg` file of `package` (same-package types resolve to it).
    pub fn parse(text: &str, package: &str) -> Result<FieldType, String> {
        let (base_text, array) = match text.find('[') {
            None => (text, ArrayKind::Scalar),
            Some(open) => {
                let inner = text[open + 1..]
                    .strip_suffix(']')
                    .ok_or_else(|| format!("array type `{text}` lacks a closing `]`"))?;
                let array = if inner.is_empty() {
                    ArrayKind::Unbounded
                } else if let Some(n) = inner.strip_prefix("<=") {
                    ArrayKind::Bounded(parse_bound(n, text)?)
                } else {
                    ArrayKind::Fixed(parse_bound(inner, text)?)
                };
                (&text[..open], array)
            }
        };
        let base = if let Some(b) = BaseType::primitive(base_text) {
            b
        } else if let Some(n) = base_text.strip_prefix("string<=") {
            BaseType::String(Some(parse_bound(n, text)?))
        } else if let Some(n) = base_text.strip_prefix("wstring<=") {
            BaseType::WString(Some(parse_bound(n, text)?))
        } else if base_text.contains('/') {
            BaseType::Msg(TypeName::parse(base_text).map_err(|e| e.to_string())?)
        } else if is_type_name(base_text) {
            BaseType::Msg(TypeName {
                package: package.to_string(),
                name: base_text.to_string(),
            })
        } else {
            return Err(format!(
                "`{base_text}` is not a primitive type or a message type name"
            ));
        };
        Ok(FieldType { base, array })
    }
}

impl fmt::Display for FieldType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.base)?;
        match self.array {
            ArrayKind::Scalar => Ok(()),
            ArrayKind::Unbounded => f.write_str("[]"),
            ArrayKind::Bounded(n) => write!(f, "[<={n}]"),
            ArrayKind::Fixed(n) => write!(f, "[{n}]"),
        }
    }
}

fn parse_bound(n: &str, whole: &str) -> Result<usize, String> {
    match n.parse::<usize>() {
        Ok(v) if v > 0 => Ok(v),
        _ => Err(format!("bad size `{n}` in `{whole}`")),
    }
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The type as written in the file (e.g. `AxisRms`, `std_msgs/Header`, `string[]`).
    pub type_text: String,
    /// The resolved type.
    pub ty: FieldType,
    /// Field name.
    pub name: String,
    /// Default value text, if the definition gives one.
    pub default: Option<String>,
}

/// One constant of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// The type as written (`uint8`, `byte`, ...).
    pub type_text: String,
    /// The resolved (primitive, scalar) type.
    pub ty: BaseType,
    /// Constant name.
    pub name: String,
    /// Value text as written.
    pub value: String,
}

/// A parsed `.msg` definition.
#[derive(Debug, Clone, PartialEq)]
pub struct MsgDef {
    /// Which message this is.
    pub type_name: TypeName,
    /// The `.msg` text it was parsed from (the text that goes into schemas).
    pub text: String,
    /// Fields, in wire order.
    pub fields: Vec<Field>,
    /// Constants, in file order.
    pub constants: Vec<Constant>,
}

impl MsgDef {
    /// Parses the `.msg` text of `package/msg/name`.
    pub fn parse(package: &str, name: &str, text: &str) -> Result<MsgDef, MsgDefError> {
        let type_name = TypeName {
            package: package.to_string(),
            name: name.to_string(),
        };
        let mut fields: Vec<Field> = Vec::new();
        let mut constants: Vec<Constant> = Vec::new();
        let mut names = HashSet::new();
        for (i, raw) in text.lines().enumerate() {
            let err = |reason: String| MsgDefError::Syntax {
                type_name: type_name.full(),
                line: i + 1,
                text: raw.to_string(),
                reason,
            };
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let (type_text, rest) = split_word(line);
            let rest = rest.trim_start();
            let name_len = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            let item_name = &rest[..name_len];
            if item_name.is_empty() {
                return Err(err("expected a name after the type".into()));
            }
            let after = rest[name_len..].trim_start();
            let ty = FieldType::parse(type_text, package).map_err(err)?;
            if !names.insert(item_name.to_string()) {
                return Err(err(format!("`{item_name}` is defined twice")));
            }
            if let Some(value) = after.strip_prefix('=') {
                // Constant.
                if !is_constant_name(item_name) {
                    return Err(err(format!(
                        "constant name `{item_name}` must be upper case ([A-Z][A-Z0-9_]*)"
                    )));
                }
                if ty.array != ArrayKind::Scalar || !ty.base.is_primitive() {
                    return Err(err("constants must have a primitive scalar type".into()));
                }
                let value = if matches!(ty.base, BaseType::String(_) | BaseType::WString(_)) {
                    value.trim().to_string()
                } else {
                    strip_comment(value).trim().to_string()
                };
                if value.is_empty() {
                    return Err(err(format!("constant `{item_name}` has no value")));
                }
                constants.push(Constant {
                    type_text: type_text.to_string(),
                    ty: ty.base,
                    name: item_name.to_string(),
                    value,
                });
            } else {
                if !is_field_name(item_name) {
                    return Err(err(format!(
                        "field name `{item_name}` must be lower case ([a-z][a-z0-9_]*, no `__`, \
                         no trailing `_`)"
                    )));
                }
                let default = strip_comment(after).trim();
                fields.push(Field {
                    type_text: type_text.to_string(),
                    ty,
                    name: item_name.to_string(),
                    default: (!default.is_empty()).then(|| default.to_string()),
                });
            }
        }
        Ok(MsgDef {
            type_name,
            text: text.to_string(),
            fields,
            constants,
        })
    }

    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// The constant called `name`.
    pub fn constant(&self, name: &str) -> Option<&Constant> {
        self.constants.iter().find(|c| c.name == name)
    }
}

fn split_word(s: &str) -> (&str, &str) {
    match s.find(char::is_whitespace) {
        Some(i) => (&s[..i], &s[i..]),
        None => (s, ""),
    }
}

/// Cuts a trailing `# comment`, ignoring `#` inside single or double quotes.
fn strip_comment(s: &str) -> &str {
    let mut quote: Option<char> = None;
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (None, '#') => return &s[..i],
            (None, '"') | (None, '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            _ => {}
        }
    }
    s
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
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !s.contains("__")
        && !s.ends_with('_')
}

fn is_constant_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_uppercase())
        && chars.all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

// ---------------------------------------------------------------------------------------------
// The shipped definitions.

/// Every `.msg` text this crate ships: (package, type, text). Our own package first, then the
/// copies of the public ROS 2 definitions we depend on.
pub const SOURCES: &[(&str, &str, &str)] = &[
    (
        "ride_msgs",
        "RideComfort",
        include_str!("../../msg/msg/RideComfort.msg"),
    ),
    (
        "ride_msgs",
        "AxisRms",
        include_str!("../../msg/msg/AxisRms.msg"),
    ),
    (
        "ride_msgs",
        "RideRms",
        include_str!("../../msg/msg/RideRms.msg"),
    ),
    ("ride_msgs", "Mode", include_str!("../../msg/msg/Mode.msg")),
    (
        "ride_msgs",
        "RideModes",
        include_str!("../../msg/msg/RideModes.msg"),
    ),
    (
        "ride_msgs",
        "RideAdvice",
        include_str!("../../msg/msg/RideAdvice.msg"),
    ),
    (
        "ride_msgs",
        "RideExposure",
        include_str!("../../msg/msg/RideExposure.msg"),
    ),
    (
        "builtin_interfaces",
        "Time",
        include_str!("../../msg/deps/builtin_interfaces/msg/Time.msg"),
    ),
    (
        "std_msgs",
        "Header",
        include_str!("../../msg/deps/std_msgs/msg/Header.msg"),
    ),
    (
        "std_msgs",
        "Float64",
        include_str!("../../msg/deps/std_msgs/msg/Float64.msg"),
    ),
    (
        "rosgraph_msgs",
        "Clock",
        include_str!("../../msg/deps/rosgraph_msgs/msg/Clock.msg"),
    ),
    (
        "diagnostic_msgs",
        "DiagnosticArray",
        include_str!("../../msg/deps/diagnostic_msgs/msg/DiagnosticArray.msg"),
    ),
    (
        "diagnostic_msgs",
        "DiagnosticStatus",
        include_str!("../../msg/deps/diagnostic_msgs/msg/DiagnosticStatus.msg"),
    ),
    (
        "diagnostic_msgs",
        "KeyValue",
        include_str!("../../msg/deps/diagnostic_msgs/msg/KeyValue.msg"),
    ),
];

/// A set of parsed definitions whose nested types all resolve within the set.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    defs: BTreeMap<TypeName, MsgDef>,
}

impl Registry {
    /// Parses `(package, type, text)` triples and checks that every nested type is present.
    pub fn from_sources(sources: &[(&str, &str, &str)]) -> Result<Registry, MsgDefError> {
        let mut defs = BTreeMap::new();
        for (package, name, text) in sources {
            let def = MsgDef::parse(package, name, text)?;
            defs.insert(def.type_name.clone(), def);
        }
        let reg = Registry { defs };
        for def in reg.defs.values() {
            for f in &def.fields {
                if let BaseType::Msg(t) = &f.ty.base {
                    if !reg.defs.contains_key(t) {
                        return Err(MsgDefError::UnknownDependency {
                            owner: def.type_name.full(),
                            field: f.name.clone(),
                            target: t.full(),
                        });
                    }
                }
            }
        }
        Ok(reg)
    }

    /// The definition of `type_name` (`pkg/msg/Type` or `pkg/Type`).
    pub fn get(&self, type_name: &str) -> Result<&MsgDef, MsgDefError> {
        let t = TypeName::parse(type_name)?;
        self.get_type(&t)
    }

    /// The definition of `t`.
    pub fn get_type(&self, t: &TypeName) -> Result<&MsgDef, MsgDefError> {
        self.defs
            .get(t)
            .ok_or_else(|| MsgDefError::UnknownType(t.full()))
    }

    /// All definitions, sorted by type name.
    pub fn iter(&self) -> impl Iterator<Item = &MsgDef> {
        self.defs.values()
    }

    /// Nested message types of `type_name`, depth-first in field order, each once, excluding
    /// the root itself.
    pub fn dependencies(&self, type_name: &str) -> Result<Vec<TypeName>, MsgDefError> {
        let root = self.get(type_name)?;
        let mut seen: HashSet<TypeName> = HashSet::new();
        seen.insert(root.type_name.clone());
        let mut out = Vec::new();
        self.collect_deps(root, &mut seen, &mut out)?;
        Ok(out)
    }

    fn collect_deps(
        &self,
        def: &MsgDef,
        seen: &mut HashSet<TypeName>,
        out: &mut Vec<TypeName>,
    ) -> Result<(), MsgDefError> {
        for f in &def.fields {
            if let BaseType::Msg(t) = &f.ty.base {
                if seen.insert(t.clone()) {
                    out.push(t.clone());
                    let dep = self.get_type(t)?;
                    self.collect_deps(dep, seen, out)?;
                }
            }
        }
        Ok(())
    }

    /// The rosbag2/MCAP `ros2msg` schema text of `type_name`: the root `.msg` text, then for
    /// each dependency (depth-first, each once) a line of 80 `=`, a line `MSG: pkg/msg/Type`,
    /// and that type's `.msg` text.
    pub fn full_definition(&self, type_name: &str) -> Result<String, MsgDefError> {
        let root = self.get(type_name)?;
        let mut out = String::new();
        push_text(&mut out, &root.text);
        for dep in self.dependencies(type_name)? {
            let def = self.get_type(&dep)?;
            out.push_str(&"=".repeat(80));
            out.push('\n');
            out.push_str("MSG: ");
            out.push_str(&dep.full());
            out.push('\n');
            push_text(&mut out, &def.text);
        }
        Ok(out)
    }
}

fn push_text(out: &mut String, text: &str) {
    out.push_str(text);
    if !text.ends_with('\n') {
        out.push('\n');
    }
}

/// The registry of every shipped definition ([`SOURCES`]), parsed once.
pub fn registry() -> Result<&'static Registry, MsgDefError> {
    static REGISTRY: OnceLock<Result<Registry, MsgDefError>> = OnceLock::new();
    REGISTRY
        .get_or_init(|| Registry::from_sources(SOURCES))
        .as_ref()
        .map_err(Clone::clone)
}

/// The shipped definition of `type_name` (`pkg/msg/Type` or `pkg/Type`).
pub fn lookup(type_name: &str) -> Result<&'static MsgDef, MsgDefError> {
    registry()?.get(type_name)
}

/// The rosbag2/MCAP `ros2msg` schema text of a shipped type (see [`Registry::full_definition`]).
pub fn full_definition(type_name: &str) -> Result<String, MsgDefError> {
    registry()?.full_definition(type_name)
}

// ---------------------------------------------------------------------------------------------
// Dynamic values and the CDR codec.

/// A message value typed by its definition (what [`decode_cdr`] returns).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `bool`
    Bool(bool),
    /// `byte`
    Byte(u8),
    /// `char`
    Char(u8),
    /// `int8`
    Int8(i8),
    /// `uint8`
    UInt8(u8),
    /// `int16`
    Int16(i16),
    /// `uint16`
    UInt16(u16),
    /// `int32`
    Int32(i32),
    /// `uint32`
    UInt32(u32),
    /// `int64`
    Int64(i64),
    /// `uint64`
    UInt64(u64),
    /// `float32`
    Float32(f32),
    /// `float64`
    Float64(f64),
    /// `string`
    String(String),
    /// Any array or sequence.
    Array(Vec<Value>),
    /// A nested message: (field name, value) in wire order.
    Struct(Vec<(String, Value)>),
}

impl Value {
    /// The field `name` of a struct value.
    pub fn field(&self, name: &str) -> Option<&Value> {
        match self {
            Value::Struct(fields) => fields.iter().find(|(n, _)| n == name).map(|(_, v)| v),
            _ => None,
        }
    }
}

/// The CDR byte order of a payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endian {
    /// Encapsulation `00 01` (CDR_LE), what ROS 2 writes on x86 and ARM.
    Little,
    /// Encapsulation `00 00` (CDR_BE).
    Big,
}

/// Maximum nesting depth the codec follows (guards against a cyclic definition set).
const MAX_DEPTH: usize = 64;

/// Decodes a CDR payload that starts with its 4-byte encapsulation header.
///
/// Returns the value and the number of payload bytes used, header included. Bytes left over
/// after the value are allowed (writers may pad the payload to a multiple of 4).
pub fn decode_cdr(type_name: &str, bytes: &[u8]) -> Result<(Value, usize), MsgDefError> {
    decode_cdr_in(registry()?, type_name, bytes)
}

/// [`decode_cdr`] against a given registry.
pub fn decode_cdr_in(
    reg: &Registry,
    type_name: &str,
    bytes: &[u8],
) -> Result<(Value, usize), MsgDefError> {
    let def = reg.get(type_name)?;
    let root = def.type_name.full();
    let fail = |offset: usize, reason: &str| MsgDefError::Decode {
        type_name: root.clone(),
        path: String::new(),
        offset,
        reason: reason.to_string(),
    };
    if bytes.len() < 4 {
        return Err(fail(
            0,
            "payload shorter than the 4-byte encapsulation header",
        ));
    }
    let endian = match (bytes[0], bytes[1]) {
        (0, 1) => Endian::Little,
        (0, 0) => Endian::Big,
        _ => {
            return Err(fail(
                0,
                &format!(
                    "encapsulation {:02x} {:02x} is not plain CDR (00 00 or 00 01)",
                    bytes[0], bytes[1]
                ),
            ))
        }
    };
    let mut r = Reader {
        buf: &bytes[4..],
        pos: 0,
        endian,
        root,
        path: Vec::new(),
    };
    let v = r.read_struct(reg, def, 0)?;
    Ok((v, r.pos + 4))
}

/// Encodes `value` (a [`Value::Struct`] of `type_name`) as a little-endian CDR payload,
/// including the `00 01 00 00` encapsulation header.
pub fn encode_cdr(type_name: &str, value: &Value) -> Result<Vec<u8>, MsgDefError> {
    encode_cdr_in(registry()?, type_name, value)
}

/// [`encode_cdr`] against a given registry.
pub fn encode_cdr_in(
    reg: &Registry,
    type_name: &str,
    value: &Value,
) -> Result<Vec<u8>, MsgDefError> {
    let def = reg.get(type_name)?;
    let mut w = Writer {
        buf: Vec::new(),
        root: def.type_name.full(),
        path: Vec::new(),
    };
    w.write_struct(reg, def, value, 0)?;
    let mut out = vec![0u8, 1, 0, 0];
    out.extend_from_slice(&w.buf);
    Ok(out)
}

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    endian: Endian,
    root: String,
    path: Vec<String>,
}

macro_rules! read_num {
    ($self:ident, $t:ty, $n:expr) => {{
        let bytes: [u8; $n] = $self.take_aligned($n)?;
        match $self.endian {
            Endian::Little => <$t>::from_le_bytes(bytes),
            Endian::Big => <$t>::from_be_bytes(bytes),
        }
    }};
}

impl Reader<'_> {
    fn err(&self, reason: String) -> MsgDefError {
        MsgDefError::Decode {
            type_name: self.root.clone(),
            path: self.path.join("."),
            offset: self.pos,
            reason,
        }
    }

    fn take_aligned<const N: usize>(&mut self, align: usize) -> Result<[u8; N], MsgDefError> {
        let rem = self.pos % align;
        if rem != 0 {
            self.pos += align - rem;
        }
        let end = self.pos + N;
        let slice = self.buf.get(self.pos..end).ok_or_else(|| {
            self.err(format!(
                "need {N} bytes, payload ends at {}",
                self.buf.len()
            ))
        })?;
        let mut out = [0u8; N];
        out.copy_from_slice(slice);
        self.pos = end;
        Ok(out)
    }

    fn read_len(&mut self) -> Result<usize, MsgDefError> {
        let n = read_num!(self, u32, 4) as usize;
        // Every element takes at least one byte, so a count beyond the remaining bytes is corrupt
        // (this also stops absurd allocations).
        if n > self.buf.len().saturating_sub(self.pos) {
            return Err(self.err(format!("length {n} exceeds the remaining payload")));
        }
        Ok(n)
    }

    fn read_struct(
        &mut self,
        reg: &Registry,
        def: &MsgDef,
        depth: usize,
    ) -> Result<Value, MsgDefError> {
        if depth > MAX_DEPTH {
            return Err(self.err("nesting too deep".into()));
        }
        let mut out = Vec::with_capacity(def.fields.len());
        for f in &def.fields {
            self.path.push(f.name.clone());
            let v = match f.ty.array {
                ArrayKind::Scalar => self.read_base(reg, &f.ty.base, depth)?,
                ArrayKind::Fixed(n) => self.read_elems(reg, &f.ty.base, n, depth)?,
                ArrayKind::Unbounded | ArrayKind::Bounded(_) => {
                    let n = self.read_len()?;
                    if let ArrayKind::Bounded(max) = f.ty.array {
                        if n > max {
                            return Err(
                                self.err(format!("sequence of {n} exceeds its bound {max}"))
                            );
                        }
                    }
                    self.read_elems(reg, &f.ty.base, n, depth)?
                }
            };
            self.path.pop();
            out.push((f.name.clone(), v));
        }
        Ok(Value::Struct(out))
    }

    fn read_elems(
        &mut self,
        reg: &Registry,
        base: &BaseType,
        n: usize,
        depth: usize,
    ) -> Result<Value, MsgDefError> {
        let mut items = Vec::with_capacity(n.min(4096));
        for i in 0..n {
            self.path.push(i.to_string());
            items.push(self.read_base(reg, base, depth)?);
            self.path.pop();
        }
        Ok(Value::Array(items))
    }

    fn read_base(
        &mut self,
        reg: &Registry,
        base: &BaseType,
        depth: usize,
    ) -> Result<Value, MsgDefError> {
        Ok(match base {
            BaseType::Bool => match self.take_aligned::<1>(1)?[0] {
                0 => Value::Bool(false),
                1 => Value::Bool(true),
                b => return Err(self.err(format!("bool byte {b} is neither 0 nor 1"))),
            },
            BaseType::Byte => Value::Byte(self.take_aligned::<1>(1)?[0]),
            BaseType::Char => Value::Char(self.take_aligned::<1>(1)?[0]),
            BaseType::UInt8 => Value::UInt8(self.take_aligned::<1>(1)?[0]),
            BaseType::Int8 => Value::Int8(i8::from_le_bytes(self.take_aligned::<1>(1)?)),
            BaseType::Int16 => Value::Int16(read_num!(self, i16, 2)),
            BaseType::UInt16 => Value::UInt16(read_num!(self, u16, 2)),
            BaseType::Int32 => Value::Int32(read_num!(self, i32, 4)),
            BaseType::UInt32 => Value::UInt32(read_num!(self, u32, 4)),
            BaseType::Int64 => Value::Int64(read_num!(self, i64, 8)),
            BaseType::UInt64 => Value::UInt64(read_num!(self, u64, 8)),
            BaseType::Float32 => Value::Float32(read_num!(self, f32, 4)),
            BaseType::Float64 => Value::Float64(read_num!(self, f64, 8)),
            BaseType::String(bound) => {
                let n = self.read_len()?;
                if n == 0 {
                    return Err(self.err("string length 0 (the count must include the NUL)".into()));
                }
                let bytes = &self.buf[self.pos..self.pos + n];
                let (body, nul) = bytes.split_at(n - 1);
                if nul != [0] {
                    return Err(self.err("string is not NUL-terminated".into()));
                }
                let s = std::str::from_utf8(body)
                    .map_err(|e| self.err(format!("string is not UTF-8: {e}")))?
                    .to_string();
                if let Some(max) = bound {
                    if s.len() > *max {
                        return Err(self.err(format!(
                            "string of {} bytes exceeds its bound {max}",
                            s.len()
                        )));
                    }
                }
                self.pos += n;
                Value::String(s)
            }
            BaseType::WString(_) => return Err(self.err("wstring is not supported".into())),
            BaseType::Msg(t) => {
                let def = reg.get_type(t)?;
                self.read_struct(reg, def, depth + 1)?
            }
        })
    }
}

struct Writer {
    buf: Vec<u8>,
    root: String,
    path: Vec<String>,
}

impl Writer {
    fn err(&self, reason: String) -> MsgDefError {
        MsgDefError::Encode {
            type_name: self.root.clone(),
            path: self.path.join("."),
            reason,
        }
    }

    fn put(&mut self, align: usize, bytes: &[u8]) {
        let pad = (align - self.buf.len() % align) % align;
        self.buf.resize(self.buf.len() + pad, 0);
        self.buf.extend_from_slice(bytes);
    }

    fn put_len(&mut self, n: usize) -> Result<(), MsgDefError> {
        let n =
            u32::try_from(n).map_err(|_| self.err(format!("length {n} does not fit in uint32")))?;
        self.put(4, &n.to_le_bytes());
        Ok(())
    }

    fn write_struct(
        &mut self,
        reg: &Registry,
        def: &MsgDef,
        value: &Value,
        depth: usize,
    ) -> Result<(), MsgDefError> {
        if depth > MAX_DEPTH {
            return Err(self.err("nesting too deep".into()));
        }
        let Value::Struct(fields) = value else {
            return Err(self.err(format!(
                "expected a {} struct, got {value:?}",
                def.type_name
            )));
        };
        if fields.len() != def.fields.len() {
            return Err(self.err(format!(
                "{} has {} fields, the value has {}",
                def.type_name,
                def.fields.len(),
                fields.len()
            )));
        }
        for (f, (name, v)) in def.fields.iter().zip(fields) {
            self.path.push(f.name.clone());
            if *name != f.name {
                return Err(self.err(format!("value field is named `{name}`")));
            }
            match f.ty.array {
                ArrayKind::Scalar => self.write_base(reg, &f.ty.base, v, depth)?,
                array => {
                    let Value::Array(items) = v else {
                        return Err(self.err(format!("expected an array, got {v:?}")));
                    };
                    match array {
                        ArrayKind::Fixed(n) if items.len() != n => {
                            return Err(
                                self.err(format!("fixed array of {n} given {} items", items.len()))
                            )
                        }
                        ArrayKind::Bounded(max) if items.len() > max => {
                            return Err(
                                self.err(format!("{} items exceed the bound {max}", items.len()))
                            )
                        }
                        ArrayKind::Fixed(_) => {}
                        _ => self.put_len(items.len())?,
                    }
                    for (i, item) in items.iter().enumerate() {
                        self.path.push(i.to_string());
                        self.write_base(reg, &f.ty.base, item, depth)?;
                        self.path.pop();
                    }
                }
            }
            self.path.pop();
        }
        Ok(())
    }

    fn write_base(
        &mut self,
        reg: &Registry,
        base: &BaseType,
        v: &Value,
        depth: usize,
    ) -> Result<(), MsgDefError> {
        match (base, v) {
            (BaseType::Bool, Value::Bool(b)) => self.put(1, &[u8::from(*b)]),
            (BaseType::Byte, Value::Byte(b))
            | (BaseType::Char, Value::Char(b))
            | (BaseType::UInt8, Value::UInt8(b)) => self.put(1, &[*b]),
            (BaseType::Int8, Value::Int8(x)) => self.put(1, &x.to_le_bytes()),
            (BaseType::Int16, Value::Int16(x)) => self.put(2, &x.to_le_bytes()),
            (BaseType::UInt16, Value::UInt16(x)) => self.put(2, &x.to_le_bytes()),
            (BaseType::Int32, Value::Int32(x)) => self.put(4, &x.to_le_bytes()),
            (BaseType::UInt32, Value::UInt32(x)) => self.put(4, &x.to_le_bytes()),
            (BaseType::Int64, Value::Int64(x)) => self.put(8, &x.to_le_bytes()),
            (BaseType::UInt64, Value::UInt64(x)) => self.put(8, &x.to_le_bytes()),
            (BaseType::Float32, Value::Float32(x)) => self.put(4, &x.to_le_bytes()),
            (BaseType::Float64, Value::Float64(x)) => self.put(8, &x.to_le_bytes()),
            (BaseType::String(bound), Value::String(s)) => {
                if let Some(max) = bound {
                    if s.len() > *max {
                        return Err(self.err(format!(
                            "string of {} bytes exceeds its bound {max}",
                            s.len()
                        )));
                    }
                }
                if s.as_bytes().contains(&0) {
                    return Err(self.err("string contains a NUL byte".into()));
                }
                self.put_len(s.len() + 1)?;
                self.buf.extend_from_slice(s.as_bytes());
                self.buf.push(0);
            }
            (BaseType::Msg(t), v) => {
                let def = reg.get_type(t)?;
                self.write_struct(reg, def, v, depth + 1)?;
            }
            (BaseType::WString(_), _) => return Err(self.err("wstring is not supported".into())),
            (base, v) => return Err(self.err(format!("expected a {base}, got {v:?}"))),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_fields_constants_arrays_and_comments() {
        let text = "# header comment\n\
                    uint8 A=0   # trailing\n\
                    string S=has # inside\n\
                    std_msgs/Header header\n\
                    float64 x  # m/s\n\
                    Mode[] modes\n\
                    pkg_a/msg/Other[3] fixed\n\
                    int32[<=4] bounded\n\
                    string<=8 short_name\n\
                    int32 with_default 5 # comment\n";
        let def = MsgDef::parse("ride_msgs", "T", text).expect("parses");
        assert_eq!(def.constants.len(), 2);
        assert_eq!(def.constants[0].value, "0");
        assert_eq!(def.constants[1].value, "has # inside");
        let types: Vec<String> = def.fields.iter().map(|f| f.ty.to_string()).collect();
        assert_eq!(
            types,
            [
                "std_msgs/Header",
                "float64",
                "ride_msgs/Mode[]",
                "pkg_a/Other[3]",
                "int32[<=4]",
                "string<=8",
                "int32"
            ]
        );
        assert_eq!(def.fields[6].default.as_deref(), Some("5"));
        assert_eq!(def.fields[1].default, None);
    }

    #[test]
    fn rejects_bad_lines_with_line_numbers() {
        let cases = [
            ("float64\n", "expected a name"),
            ("float64 X\n", "lower case"),
            ("uint8 lower=1\n", "upper case"),
            ("Foo/Bar/Baz q\n", "not of the form"),
            ("float64[ x\n", "closing"),
            ("float64 x\nint32 x\n", "twice"),
            ("float64[] A=1\n", "primitive scalar"),
            ("uint8 A=\n", "no value"),
            ("notatype x\n", "not a primitive"),
            ("int32[0] x\n", "bad size"),
        ];
        for (text, want) in cases {
            match MsgDef::parse("p", "T", text) {
                Err(e @ MsgDefError::Syntax { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains(want), "{text:?}: {msg}");
                    assert!(msg.contains("p/msg/T.msg line"), "{msg}");
                }
                other => panic!("{text:?} gave {other:?}"),
            }
        }
    }

    #[test]
    fn shipped_registry_resolves() {
        let reg = registry().expect("shipped definitions parse");
        assert_eq!(reg.iter().count(), SOURCES.len());
        let deps: Vec<String> = reg
            .dependencies("ride_msgs/msg/RideRms")
            .expect("deps")
            .iter()
            .map(TypeName::full)
            .collect();
        assert_eq!(
            deps,
            [
                "std_msgs/msg/Header",
                "builtin_interfaces/msg/Time",
                "ride_msgs/msg/AxisRms"
            ]
        );
    }

    #[test]
    fn unknown_dependency_is_reported() {
        let err = Registry::from_sources(&[("a", "A", "b/B x\n")]).expect_err("missing dep");
        assert!(
            matches!(err, MsgDefError::UnknownDependency { .. }),
            "{err}"
        );
        assert!(matches!(
            lookup("ride_msgs/msg/Nope"),
            Err(MsgDefError::UnknownType(_))
        ));
        assert!(matches!(
            lookup("nonsense"),
            Err(MsgDefError::BadTypeName(_))
        ));
    }

    #[test]
    fn full_definition_layout() {
        let text = full_definition("diagnostic_msgs/msg/DiagnosticArray").expect("known type");
        let sep = format!("{}\n", "=".repeat(80));
        let parts: Vec<&str> = text.split(sep.as_str()).collect();
        assert_eq!(parts.len(), 5, "{text}");
        assert!(parts[0].starts_with("# This message is used to send diagnostic"));
        let heads: Vec<&str> = parts[1..]
            .iter()
            .map(|p| p.lines().next().unwrap_or(""))
            .collect();
        assert_eq!(
            heads,
            [
                "MSG: std_msgs/msg/Header",
                "MSG: builtin_interfaces/msg/Time",
                "MSG: diagnostic_msgs/msg/DiagnosticStatus",
                "MSG: diagnostic_msgs/msg/KeyValue"
            ]
        );
        assert!(text.ends_with("string value\n"));
        // A type without nested types is its own text.
        assert_eq!(
            full_definition("std_msgs/Float64").expect("known"),
            "float64 data\n"
        );
    }

    #[test]
    fn decode_rejects_corrupt_payloads() {
        // Header: Time (8 bytes) + string.
        let ok = encode_cdr(
            "std_msgs/msg/Header",
            &Value::Struct(vec![
                (
                    "stamp".into(),
                    Value::Struct(vec![
                        ("sec".into(), Value::Int32(-3)),
                        ("nanosec".into(), Value::UInt32(7)),
                    ]),
                ),
                ("frame_id".into(), Value::String("ab".into())),
            ]),
        )
        .expect("encodes");
        assert_eq!(
            ok,
            [0, 1, 0, 0, 253, 255, 255, 255, 7, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0]
        );
        let (_, used) = decode_cdr("std_msgs/msg/Header", &ok).expect("decodes");
        assert_eq!(used, ok.len());
        // Truncated.
        assert!(decode_cdr("std_msgs/msg/Header", &ok[..ok.len() - 1]).is_err());
        // Missing NUL.
        let mut bad = ok.clone();
        if let Some(last) = bad.last_mut() {
            *last = b'c';
        }
        let e = decode_cdr("std_msgs/msg/Header", &bad).expect_err("no NUL");
        assert!(e.to_string().contains("frame_id"), "{e}");
        // Unknown encapsulation.
        let mut bad = ok.clone();
        bad[1] = 7;
        assert!(decode_cdr("std_msgs/msg/Header", &bad).is_err());
        // Big-endian payloads decode too.
        let be = [0u8, 0, 0, 0, 255, 255, 255, 253, 0, 0, 0, 7, 0, 0, 0, 1, 0];
        let (v, _) = decode_cdr("std_msgs/msg/Header", &be).expect("BE decodes");
        assert_eq!(
            v.field("stamp").and_then(|s| s.field("sec")),
            Some(&Value::Int32(-3))
        );
    }
}
