//! ROS 2 parameters YAML files (`--params-file`) and the parameter values of `-p`, read as
//! rclcpp reads them.
//!
//! How it fits: [`args`](super::args) loads each `--params-file` with [`load_params_file`]
//! (through the bounded reads of [`crate::limits::read`]) and reads each `-p` value with the
//! same YAML rules, so a value means the same wherever it is given; it then picks the entries
//! whose node pattern matches the node ([`node_pattern_matches`]). Values are YAML 1.2
//! scalars or flat lists of one kind (`yes`/`on` are strings, where rcl's parser would read
//! booleans).

use std::path::{Path, PathBuf};

use ros2_client::ParameterValue;
use serde_yaml_ng::Value as Yaml;

/// Errors of a params file; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ParamsFileError {
    /// The file could not be read.
    #[error("cannot read params file `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not YAML.
    #[error("params file `{}` is not valid YAML: {source}", path.display())]
    Yaml {
        /// The file.
        path: PathBuf,
        /// The YAML error.
        source: serde_yaml_ng::Error,
    },
    /// The file is YAML but not laid out as ROS 2 expects.
    #[error("params file `{}`: {reason}", path.display())]
    Layout {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Where a parameter value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParamSource {
    /// A `--params-file`.
    File(PathBuf),
    /// A `-p` argument.
    CommandLine,
}

/// One parameter assignment before it is resolved for a node.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamEntry {
    /// Fully qualified node name or pattern it applies to (`/**` for all nodes).
    pub node: String,
    /// Parameter name, nested keys joined with `.`.
    pub name: String,
    /// The value.
    pub value: ParameterValue,
    /// Its origin.
    pub source: ParamSource,
}

/// Converts a YAML scalar or flat list to a parameter value (`Err` says why it cannot).
pub(super) fn yaml_to_param(y: &Yaml) -> Result<ParameterValue, String> {
    Ok(match y {
        Yaml::Bool(b) => ParameterValue::Boolean(*b),
        Yaml::Number(n) => number_to_param(n)?,
        Yaml::String(s) => ParameterValue::String(s.clone()),
        Yaml::Null => return Err("the value is empty (null)".into()),
        Yaml::Mapping(_) => return Err("a map is not a parameter value".into()),
        Yaml::Tagged(_) => return Err("tagged YAML values are not supported".into()),
        Yaml::Sequence(items) => {
            let first = items
                .first()
                .ok_or("an empty list has no parameter type; give at least one element")?;
            let all = |f: fn(&Yaml) -> bool| items.iter().all(f);
            if all(|v| matches!(v, Yaml::Bool(_))) {
                ParameterValue::BooleanArray(items.iter().filter_map(Yaml::as_bool).collect())
            } else if all(|v| matches!(v, Yaml::Number(n) if n.is_i64())) {
                ParameterValue::IntegerArray(items.iter().filter_map(Yaml::as_i64).collect())
            } else if all(|v| matches!(v, Yaml::Number(_))) {
                let mut out = Vec::with_capacity(items.len());
                for v in items {
                    match v.as_f64() {
                        Some(x) => out.push(x),
                        None => return Err(format!("list element {v:?} is not a number")),
                    }
                }
                ParameterValue::DoubleArray(out)
            } else if all(|v| matches!(v, Yaml::String(_))) {
                ParameterValue::StringArray(
                    items
                        .iter()
                        .filter_map(|v| v.as_str().map(str::to_string))
                        .collect(),
                )
            } else {
                return Err(format!(
                    "list elements must all be booleans, all numbers or all strings (first is {first:?})"
                ));
            }
        }
    })
}

fn number_to_param(n: &serde_yaml_ng::Number) -> Result<ParameterValue, String> {
    if let Some(i) = n.as_i64() {
        Ok(ParameterValue::Integer(i))
    } else if n.is_u64() {
        Err(format!("integer {n} does not fit in int64"))
    } else {
        n.as_f64()
            .map(ParameterValue::Double)
            .ok_or_else(|| format!("number {n} is not representable"))
    }
}

/// A node key of a params file made absolute: `node` → `/node`, `/ns/node` kept.
pub(super) fn normalize_node_key(key: &str) -> String {
    let k = key.trim_matches('/');
    format!("/{k}")
}

/// Whether the node pattern of a params file or `-p` (`/**`, `/*/node`, `/ns/node`) matches the
/// fully qualified node name, as rclcpp does: a `*` segment is one name segment, a `**` segment
/// any number of them (including none).
pub fn node_pattern_matches(pattern: &str, fqn: &str) -> bool {
    fn go(p: &[&str], n: &[&str]) -> bool {
        match (p.first(), n.first()) {
            (None, None) => true,
            (Some(&"**"), _) => go(&p[1..], n) || (!n.is_empty() && go(p, &n[1..])),
            (Some(&"*"), Some(_)) => go(&p[1..], &n[1..]),
            (Some(a), Some(b)) if a == b => go(&p[1..], &n[1..]),
            _ => false,
        }
    }
    let p: Vec<&str> = pattern.split('/').filter(|s| !s.is_empty()).collect();
    let n: Vec<&str> = fqn.split('/').filter(|s| !s.is_empty()).collect();
    go(&p, &n)
}

/// Reads a ROS 2 parameters YAML file.
///
/// Layout: a map whose keys are node names or patterns (`/**`, `/node`, `node`, `/ns/node`, or
/// namespaces nested as maps, `ns: {node: ...}`), each holding `ros__parameters:`, a map of
/// parameters whose nested maps are flattened with `.` (`a: {b: 1}` → `a.b`). Values are YAML
/// scalars or flat lists of one kind.
pub fn load_params_file(path: &Path) -> Result<Vec<ParamEntry>, ParamsFileError> {
    let max = crate::limits::read::MAX_PARAMS_FILE_BYTES;
    let text =
        crate::limits::read::read_text(path, max).map_err(|source| ParamsFileError::Read {
            path: path.to_path_buf(),
            source,
        })?;
    parse_params_yaml(&text, path)
}

/// [`load_params_file`] on text already read; `path` is only used in errors and [`ParamSource`].
pub fn parse_params_yaml(text: &str, path: &Path) -> Result<Vec<ParamEntry>, ParamsFileError> {
    let layout = |reason: String| ParamsFileError::Layout {
        path: path.to_path_buf(),
        reason,
    };
    crate::limits::read::check_yaml_depth(text, crate::limits::read::MAX_YAML_DEPTH)
        .map_err(|e| layout(e.to_string()))?;
    let yaml: Yaml = serde_yaml_ng::from_str(text).map_err(|source| ParamsFileError::Yaml {
        path: path.to_path_buf(),
        source,
    })?;
    let Yaml::Mapping(top) = &yaml else {
        return Err(layout(format!(
            "the top level must be a map of node names, found {}",
            yaml_kind(&yaml)
        )));
    };
    let mut out = Vec::new();
    walk_nodes(top, "", path, &mut out).map_err(layout)?;
    Ok(out)
}

fn yaml_kind(y: &Yaml) -> &'static str {
    match y {
        Yaml::Null => "nothing (null)",
        Yaml::Bool(_) => "a boolean",
        Yaml::Number(_) => "a number",
        Yaml::String(_) => "a string",
        Yaml::Sequence(_) => "a list",
        Yaml::Mapping(_) => "a map",
        Yaml::Tagged(_) => "a tagged value",
    }
}

fn key_text(k: &Yaml) -> Result<String, String> {
    match k {
        Yaml::String(s) => Ok(s.clone()),
        Yaml::Number(n) => Ok(n.to_string()),
        Yaml::Bool(b) => Ok(b.to_string()),
        other => Err(format!("a key must be a name, found {}", yaml_kind(other))),
    }
}

fn walk_nodes(
    map: &serde_yaml_ng::Mapping,
    node_path: &str,
    path: &Path,
    out: &mut Vec<ParamEntry>,
) -> Result<(), String> {
    for (k, v) in map {
        let key = key_text(k)?;
        if key == "ros__parameters" {
            if node_path.is_empty() {
                return Err("`ros__parameters` must sit under a node name".into());
            }
            let node = normalize_node_key(node_path);
            match v {
                Yaml::Mapping(params) => flatten_params(params, "", &node, path, out)?,
                Yaml::Null => {}
                other => {
                    return Err(format!(
                        "`{node}: ros__parameters` must be a map, found {}",
                        yaml_kind(other)
                    ))
                }
            }
        } else {
            let child = format!(
                "{}/{}",
                node_path.trim_end_matches('/'),
                key.trim_matches('/')
            );
            match v {
                Yaml::Mapping(m) => walk_nodes(m, &child, path, out)?,
                other => {
                    return Err(format!(
                        "`{child}` must be a map holding `ros__parameters`, found {}",
                        yaml_kind(other)
                    ))
                }
            }
        }
    }
    Ok(())
}

fn flatten_params(
    map: &serde_yaml_ng::Mapping,
    prefix: &str,
    node: &str,
    path: &Path,
    out: &mut Vec<ParamEntry>,
) -> Result<(), String> {
    for (k, v) in map {
        let key = key_text(k)?;
        let name = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match v {
            Yaml::Mapping(m) => flatten_params(m, &name, node, path, out)?,
            other => {
                let value = yaml_to_param(other)
                    .map_err(|r| format!("`{node}` parameter `{name}`: {r}"))?;
                out.push(ParamEntry {
                    node: node.to_string(),
                    name,
                    value,
                    source: ParamSource::File(path.to_path_buf()),
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_patterns() {
        assert!(node_pattern_matches("/**", "/a"));
        assert!(node_pattern_matches("/**", "/a/b/c"));
        assert!(node_pattern_matches("/**/c", "/c"));
        assert!(node_pattern_matches("/**/c", "/a/b/c"));
        assert!(!node_pattern_matches("/**/c", "/a/b/d"));
        assert!(node_pattern_matches("/*/c", "/a/c"));
        assert!(!node_pattern_matches("/*/c", "/c"));
        assert!(!node_pattern_matches("/*/c", "/a/b/c"));
        assert!(node_pattern_matches("/a/c", "/a/c"));
        assert!(!node_pattern_matches("/a/c", "/a/c/d"));
    }

    #[test]
    fn params_file_errors() {
        match load_params_file(Path::new("/nonexistent/dir/params.yaml")) {
            Err(e @ ParamsFileError::Read { .. }) => {
                assert!(
                    e.to_string().contains("/nonexistent/dir/params.yaml"),
                    "{e}"
                )
            }
            other => panic!("{other:?}"),
        }
        let cases = [
            ("list", "- a\n- b\n", "top level must be a map"),
            ("scalar", "42\n", "top level must be a map"),
            ("empty", "", "top level must be a map"),
            (
                "noparams",
                "node: 3\n",
                "must be a map holding `ros__parameters`",
            ),
            (
                "toplevel",
                "ros__parameters:\n  x: 1\n",
                "under a node name",
            ),
            (
                "paramslist",
                "n:\n  ros__parameters: [1]\n",
                "must be a map",
            ),
            ("null", "n:\n  ros__parameters:\n    x:\n", "parameter `x`"),
            (
                "mixed",
                "n:\n  ros__parameters:\n    x: [1, true]\n",
                "list elements",
            ),
        ];
        for (tag, text, want) in cases {
            let path = PathBuf::from(format!("/params/{tag}.yaml"));
            match parse_params_yaml(text, &path) {
                Err(e @ ParamsFileError::Layout { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains(want), "{tag}: {msg}");
                    assert!(msg.contains(&format!("/params/{tag}.yaml")), "{tag}: {msg}");
                }
                other => panic!("{tag}: {other:?}"),
            }
        }
        assert!(matches!(
            parse_params_yaml("a: [1, 2\n", Path::new("/params/bad.yaml")),
            Err(ParamsFileError::Yaml { .. })
        ));
    }
}
