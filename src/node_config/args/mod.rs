//! The `--ros-args` command line of a ROS 2 node, tokenized as rclcpp does for the subset the
//! metro_ride node supports.
//!
//! How it fits: ros2-client 0.12 does not read `--ros-args`, yet `ros2 run` and `ros2 launch`
//! pass the node's name, namespace, parameters and remappings that way. `metro_ride_node` calls
//! [`RosArgs::parse`] on its arguments (without `argv[0]`), creates its node with
//! [`RosArgs::node_name`] / [`RosArgs::namespace`], declares the values of
//! [`RosArgs::parameters`] (they are `ros2_client::ParameterValue`s, ready for
//! `NodeOptions::declare_parameter`), and passes every topic name through
//! [`RosArgs::remap_topic`] before `Name::new`. Its own arguments are [`RosArgs::node_args`].
//! The rules themselves live beside: names and remapping in [`names`](super::names), params
//! files and parameter values in [`params_file`](super::params_file).
//!
//! Supported inside a `--ros-args` scope (which ends at `--` or at the end; several scopes are
//! allowed; everything outside them is the node's own arguments):
//! * `-p`/`--param [node:]name:=value`: the value is read as a YAML scalar or a flat list
//!   (`true`, `3`, `2.5`, `text`, `[1, 2]`); YAML 1.2 rules, so `yes`/`on` are strings (rcl's
//!   parser would read them as booleans); `node` is a fully qualified node name or pattern, a
//!   bare name meaning the root namespace, as in rclcpp;
//! * `--params-file FILE`: a ROS 2 parameters YAML; see [`load_params_file`];
//! * `-r`/`--remap [node:]from:=to` for topic names, `-r [node:]__ns:=/ns` and
//!   `-r [node:]__node:=name` (also the older spelling `__name`); a `node:` prefix limits a rule
//!   to the node of that (original) name (see [`names`](super::names));
//! * `--log-level LEVEL` or `--log-level logger:=LEVEL` (checked and kept; applying it is up to
//!   the caller);
//! * `-e`/`--enclave X`: kept for [`super::security`] ([`RosArgs::enclave`]);
//! * accepted and kept, not acted on: `--log-config-file F`,
//!   `--log-file-name N`, `--enable-`/`--disable-` `rosout-logs`, `stdout-logs`,
//!   `external-lib-logs`.
//!
//! Anything else inside a scope is an error, as in rclcpp (`UnknownROSArgsError`).
//!
//! Parameter precedence (later wins): params files in command-line order with wildcard node
//! entries (`/**`, `/*/x`, ...) before exact ones, then `-p` without a node prefix, then `-p`
//! with one. This follows the documented rclcpp intent; note that rcl itself merges `-p` and
//! files in command-line order, so a `-p` placed before a `--params-file` setting the same
//! name could lose there.

use std::collections::BTreeMap;
use std::path::PathBuf;

use ros2_client::ParameterValue;
use serde_yaml_ng::Value as Yaml;

use crate::node_config::names::{remap_rule, RemapRule, Remapping};
use crate::node_config::params_file::{
    load_params_file, node_pattern_matches, normalize_node_key, yaml_to_param, ParamEntry,
    ParamSource, ParamsFileError,
};

/// Errors in ROS arguments; each names the offending argument or file.
#[derive(Debug, thiserror::Error)]
pub enum ArgsError {
    /// A flag that takes a value was the last argument.
    #[error("ROS argument `{flag}` needs a value after it")]
    MissingValue {
        /// The flag.
        flag: String,
    },
    /// A `-p` value is malformed.
    #[error("bad parameter argument `{arg}`: {reason}")]
    BadParam {
        /// The argument after `-p`.
        arg: String,
        /// Why.
        reason: String,
    },
    /// A `-r` rule is malformed.
    #[error("bad remap rule `{arg}`: {reason}")]
    BadRemap {
        /// The argument after `-r`.
        arg: String,
        /// Why.
        reason: String,
    },
    /// A `--log-level` value is malformed.
    #[error(
        "bad log level `{arg}`: expected debug, info, warn, error, fatal or unset, \
             optionally as logger:=level"
    )]
    BadLogLevel {
        /// The argument after `--log-level`.
        arg: String,
    },
    /// An argument inside `--ros-args` that is not supported.
    #[error("unknown ROS argument `{arg}`")]
    UnknownRosArg {
        /// The argument.
        arg: String,
    },
    /// A command-line argument is not valid Unicode.
    #[error("argument {index} is not valid Unicode: {arg}")]
    NotUnicode {
        /// 1-based position on the command line.
        index: usize,
        /// Lossy rendering of it.
        arg: String,
    },
    /// A params file.
    #[error(transparent)]
    ParamsFile(#[from] ParamsFileError),
}

/// The parsed command line of a node.
#[derive(Debug, Clone)]
pub struct RosArgs {
    node_args: Vec<String>,
    names: Remapping,
    params: Vec<ParamEntry>,
    params_files: Vec<PathBuf>,
    log_levels: Vec<String>,
    other_ros_args: Vec<String>,
}

const LOG_LEVELS: [&str; 6] = ["debug", "info", "warn", "error", "fatal", "unset"];
const FLAGS_WITH_VALUE: [&str; 4] = ["-e", "--enclave", "--log-config-file", "--log-file-name"];
const FLAGS_WITHOUT_VALUE: [&str; 6] = [
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
];

impl RosArgs {
    /// Parses the command line `args` (without the program name) of a node whose name in code is
    /// `default_node_name`. Params files are read here, so a missing or malformed file fails now.
    pub fn parse<I, S>(args: I, default_node_name: &str) -> Result<RosArgs, ArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut out = RosArgs {
            node_args: Vec::new(),
            names: Remapping::new(default_node_name),
            params: Vec::new(),
            params_files: Vec::new(),
            log_levels: Vec::new(),
            other_ros_args: Vec::new(),
        };
        let mut cli_params: Vec<ParamEntry> = Vec::new();
        let mut file_params: Vec<ParamEntry> = Vec::new();
        let mut in_ros_args = false;
        let mut it = args.into_iter().map(Into::into);
        while let Some(arg) = it.next() {
            if !in_ros_args {
                if arg == "--ros-args" {
                    in_ros_args = true;
                } else {
                    out.node_args.push(arg);
                }
                continue;
            }
            let mut value_of = |flag: &str| {
                it.next().ok_or_else(|| ArgsError::MissingValue {
                    flag: flag.to_string(),
                })
            };
            match arg.as_str() {
                "--" => in_ros_args = false,
                "--ros-args" => {}
                "-p" | "--param" => cli_params.push(parse_param_arg(&value_of(&arg)?)?),
                "-r" | "--remap" => out.names.push(parse_remap_arg(&value_of(&arg)?)?),
                "--params-file" => {
                    let path = PathBuf::from(value_of(&arg)?);
                    file_params.extend(load_params_file(&path)?);
                    out.params_files.push(path);
                }
                "--log-level" => {
                    let level = value_of(&arg)?;
                    check_log_level(&level)?;
                    out.log_levels.push(level);
                }
                flag if FLAGS_WITH_VALUE.contains(&flag) => {
                    let v = value_of(flag)?;
                    out.other_ros_args.push(arg.clone());
                    out.other_ros_args.push(v);
                }
                flag if FLAGS_WITHOUT_VALUE.contains(&flag) => out.other_ros_args.push(arg.clone()),
                _ => return Err(ArgsError::UnknownRosArg { arg }),
            }
        }
        out.params = file_params;
        out.params.extend(cli_params);
        Ok(out)
    }

    /// [`RosArgs::parse`] on this process's arguments (skipping the program name).
    pub fn from_env(default_node_name: &str) -> Result<RosArgs, ArgsError> {
        let mut args = Vec::new();
        for (i, a) in std::env::args_os().enumerate().skip(1) {
            match a.into_string() {
                Ok(s) => args.push(s),
                Err(os) => {
                    return Err(ArgsError::NotUnicode {
                        index: i,
                        arg: os.to_string_lossy().into_owned(),
                    })
                }
            }
        }
        RosArgs::parse(args, default_node_name)
    }

    /// The arguments outside every `--ros-args` scope, in order: the node's own arguments.
    pub fn node_args(&self) -> &[String] {
        &self.node_args
    }

    /// The remap rules, in command-line order.
    pub fn remap_rules(&self) -> &[RemapRule] {
        self.names.rules()
    }

    /// Every parameter assignment (files first, then `-p`), before resolution for a node.
    pub fn parameter_entries(&self) -> &[ParamEntry] {
        &self.params
    }

    /// The `--params-file` paths, in order.
    pub fn params_files(&self) -> &[PathBuf] {
        &self.params_files
    }

    /// The `--log-level` values, in order (`info`, or `logger:=debug`).
    pub fn log_levels(&self) -> &[String] {
        &self.log_levels
    }

    /// Accepted ROS arguments this module does not act on (flags and their values).
    pub fn other_ros_args(&self) -> &[String] {
        &self.other_ros_args
    }

    /// The `-e`/`--enclave` value (the last one given), for [`super::security`].
    pub fn enclave(&self) -> Option<&str> {
        let mut enclave = None;
        let mut it = self.other_ros_args.iter();
        while let Some(flag) = it.next() {
            if FLAGS_WITH_VALUE.contains(&flag.as_str()) {
                let value = it.next().map(String::as_str);
                if matches!(flag.as_str(), "-e" | "--enclave") {
                    enclave = value;
                }
            }
        }
        enclave
    }

    /// The node name: the first `__node` rule that applies, else the default given to `parse`.
    pub fn node_name(&self) -> &str {
        self.names.node_name()
    }

    /// The node namespace: the first `__ns` rule that applies, else `default_ns` (made absolute).
    pub fn namespace(&self, default_ns: &str) -> String {
        self.names.namespace(default_ns)
    }

    /// The fully qualified node name, e.g. `/ride/metro_ride_node`.
    pub fn fully_qualified_name(&self, default_ns: &str) -> String {
        self.names.fully_qualified_name(default_ns)
    }

    /// The parameter values for this node (resolved name and namespace), by name, with the
    /// precedence described in the module documentation.
    pub fn parameters(&self, default_ns: &str) -> BTreeMap<String, ParameterValue> {
        let fqn = self.fully_qualified_name(default_ns);
        let rank = |e: &ParamEntry| {
            let exact = !e.node.contains('*');
            match e.source {
                ParamSource::File(_) => u8::from(exact),
                ParamSource::CommandLine => 2 + u8::from(e.node != "/**"),
            }
        };
        let mut matching: Vec<&ParamEntry> = self
            .params
            .iter()
            .filter(|e| node_pattern_matches(&e.node, &fqn))
            .collect();
        matching.sort_by_key(|e| rank(e)); // stable: command-line order within a rank
        matching
            .into_iter()
            .map(|e| (e.name.clone(), e.value.clone()))
            .collect()
    }

    /// Resolves `name` for this node and applies the remap rules ([`Remapping::remap_topic`]).
    pub fn remap_topic(&self, name: &str, node_ns: &str) -> String {
        self.names.remap_topic(name, node_ns)
    }
}

/// Splits `[node:]lhs:=rhs`. The node prefix is a `:` left of the `:=`.
fn split_rule(arg: &str) -> Option<(Option<&str>, &str, &str)> {
    let sep = arg.find(":=")?;
    let (left, right) = (&arg[..sep], &arg[sep + 2..]);
    match left.find(':') {
        Some(colon) => Some((Some(&left[..colon]), &left[colon + 1..], right)),
        None => Some((None, left, right)),
    }
}

fn parse_remap_arg(arg: &str) -> Result<RemapRule, ArgsError> {
    let bad = |reason: String| ArgsError::BadRemap {
        arg: crate::limits::shorten(arg),
        reason,
    };
    let (node, from, to) = split_rule(arg).ok_or_else(|| bad("expected from:=to".into()))?;
    remap_rule(node, from, to).map_err(bad)
}

fn parse_param_arg(arg: &str) -> Result<ParamEntry, ArgsError> {
    let bad = |reason: String| ArgsError::BadParam {
        arg: crate::limits::shorten(arg),
        reason,
    };
    let (node, name, value) = split_rule(arg).ok_or_else(|| bad("expected name:=value".into()))?;
    let node = match node {
        None => "/**".to_string(),
        Some(n) if !n.is_empty() => normalize_node_key(n),
        Some(_) => return Err(bad("empty node name before `:`".into())),
    };
    if name.is_empty() {
        return Err(bad("empty parameter name".into()));
    }
    if !name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '/')
    {
        return Err(bad(format!(
            "parameter name `{name}` holds characters other than [A-Za-z0-9_./]"
        )));
    }
    if value.is_empty() {
        return Err(bad(
            "empty value (quote it, '' , for an empty string)".into()
        ));
    }
    let yaml: Yaml =
        serde_yaml_ng::from_str(value).map_err(|e| bad(format!("value is not YAML: {e}")))?;
    let value = yaml_to_param(&yaml).map_err(bad)?;
    Ok(ParamEntry {
        node,
        name: name.to_string(),
        value,
        source: ParamSource::CommandLine,
    })
}

fn check_log_level(arg: &str) -> Result<(), ArgsError> {
    let level = match arg.split_once(":=") {
        Some((logger, level)) if !logger.is_empty() => level,
        Some(_) => {
            return Err(ArgsError::BadLogLevel {
                arg: arg.to_string(),
            })
        }
        None => arg,
    };
    if LOG_LEVELS.contains(&level.to_ascii_lowercase().as_str()) {
        Ok(())
    } else {
        Err(ArgsError::BadLogLevel {
            arg: arg.to_string(),
        })
    }
}

#[cfg(test)]
mod tests;
