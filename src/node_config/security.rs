//! SROS2 settings as rcl reads them: `ROS_SECURITY_ENABLE`, `ROS_SECURITY_STRATEGY`,
//! `ROS_SECURITY_KEYSTORE`, the enclave (`--ros-args --enclave` or
//! `ROS_SECURITY_ENCLAVE_OVERRIDE`) and the enclave's six files.
//!
//! How it fits: the DDS node calls [`SecurityConfig::from_vars`] at start-up with the
//! environment and the `--enclave` argument; the result says whether its participant runs
//! with DDS Security and from which enclave directory (`<keystore>/enclaves/<enclave>/`). No
//! DDS here: the files are only checked to exist and be non-empty; their content is checked by
//! the DDS Security plugins when the participant is built.
//!
//! Rules (rcl's, `rcl_get_security_options_from_environment`):
//! * security is on only when `ROS_SECURITY_ENABLE` is exactly `true`;
//! * `ROS_SECURITY_STRATEGY=Enforce` refuses to start without a complete enclave; any other
//!   value (or none) is Permissive: a missing enclave or file starts the node unsecured, with a
//!   warning;
//! * the enclave is `ROS_SECURITY_ENCLAVE_OVERRIDE` if set, else `--enclave`, else `/`; it must
//!   be an absolute name (`/a/b`) of alphanumerics and `_`;
//! * an empty or unset `ROS_SECURITY_KEYSTORE` is a missing enclave.

use std::path::{Path, PathBuf};

/// The file names of an SROS2 enclave, as RustDDS's `with_ros_default_names` reads them.
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// What `ROS_SECURITY_STRATEGY` asks for when the credentials are incomplete.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Refuse to start.
    Enforce,
    /// Start without security and warn.
    Permissive,
}

/// The node's security decision.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SecurityConfig {
    /// `ROS_SECURITY_ENABLE` is not `true`.
    Disabled,
    /// DDS Security with the enclave in `dir`.
    Enabled {
        /// `<keystore>/enclaves/<enclave>`.
        dir: PathBuf,
        /// The enclave name (`/metro_ride`).
        enclave: String,
        /// How the strategy was set (Enforce or Permissive with complete credentials).
        strategy: Strategy,
    },
    /// Permissive with incomplete credentials: the node runs unsecured.
    PermissiveFallback {
        /// Why, for the warning.
        reason: SecurityError,
    },
}

/// A security setting or file the node cannot use.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SecurityError {
    /// `ROS_SECURITY_KEYSTORE` unset or empty.
    #[error("ROS_SECURITY_ENABLE=true but ROS_SECURITY_KEYSTORE is not set")]
    NoKeystore,
    /// The enclave name is not an absolute ROS name.
    #[error("enclave {name:?} (from {source_name}) is invalid: {reason}")]
    BadEnclave {
        /// The name.
        name: String,
        /// `--enclave` or `ROS_SECURITY_ENCLAVE_OVERRIDE`.
        source_name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The enclave directory does not exist.
    #[error("security enclave directory {dir} does not exist (keystore layout <keystore>/enclaves/<enclave>/)")]
    NoEnclaveDir {
        /// The directory.
        dir: PathBuf,
    },
    /// One of [`ENCLAVE_FILES`] is missing or empty.
    #[error("security file {path} is {problem}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// `missing`, `empty` or the read error.
        problem: String,
    },
}

impl SecurityConfig {
    /// Reads the settings through `var` (name → value) with the `--enclave` argument
    /// `enclave_arg`, and checks the enclave's files on disk.
    pub fn from_vars(
        var: impl Fn(&str) -> Option<String>,
        enclave_arg: Option<&str>,
    ) -> Result<SecurityConfig, SecurityError> {
        if var("ROS_SECURITY_ENABLE").as_deref() != Some("true") {
            return Ok(SecurityConfig::Disabled);
        }
        let strategy = match var("ROS_SECURITY_STRATEGY").as_deref() {
            Some("Enforce") => Strategy::Enforce,
            _ => Strategy::Permissive,
        };
        match locate(&var, enclave_arg) {
            Ok((dir, enclave)) => Ok(SecurityConfig::Enabled {
                dir,
                enclave,
                strategy,
            }),
            Err(e @ SecurityError::BadEnclave { .. }) => Err(e),
            Err(e) if strategy == Strategy::Enforce => Err(e),
            Err(reason) => Ok(SecurityConfig::PermissiveFallback { reason }),
        }
    }

    /// The warning for a `ROS_SECURITY_ENABLE` that asks for security in another spelling
    /// (`TRUE`, `1`, `yes`, ...): rcl turns security on only for exactly `true` and says
    /// nothing, so such a node would run unsecured without a word. `None` otherwise.
    pub fn enable_misspelt(var: impl Fn(&str) -> Option<String>) -> Option<String> {
        let value = var("ROS_SECURITY_ENABLE")?;
        let asks = ["true", "1", "yes", "on", "enable", "enabled"];
        (value != "true" && asks.contains(&value.trim().to_ascii_lowercase().as_str())).then(|| {
            format!(
                "ROS_SECURITY_ENABLE={value:?} is not exactly `true`, so DDS security is OFF (rcl reads it the same way); set ROS_SECURITY_ENABLE=true to secure the node"
            )
        })
    }

    /// [`SecurityConfig::from_vars`] on the process environment.
    pub fn from_env(enclave_arg: Option<&str>) -> Result<SecurityConfig, SecurityError> {
        Self::from_vars(
            |name| std::env::var_os(name).map(|v| v.to_string_lossy().into_owned()),
            enclave_arg,
        )
    }

    /// The enclave directory when the participant is secured.
    pub fn enclave_dir(&self) -> Option<&Path> {
        match self {
            SecurityConfig::Enabled { dir, .. } => Some(dir),
            _ => None,
        }
    }

    /// One line for the start-up log.
    pub fn describe(&self) -> String {
        match self {
            SecurityConfig::Disabled => "DDS security off".into(),
            SecurityConfig::Enabled {
                enclave, strategy, ..
            } => format!("DDS security on (SROS2 enclave {enclave}, {strategy:?})"),
            SecurityConfig::PermissiveFallback { reason } => {
                format!("DDS security OFF: Permissive strategy and {reason}")
            }
        }
    }
}

/// The enclave files a DDS Security refusal points at, from the plugin's message: identity
/// validation reads the certificates and key, permissions validation the signed documents.
pub fn suspect_files(reason: &str) -> &'static str {
    if reason.contains("local identity") {
        "cert.pem, key.pem or identity_ca.cert.pem"
    } else if reason.contains("local permissions") {
        "permissions.p7s, governance.p7s or permissions_ca.cert.pem"
    } else {
        "one of the enclave files"
    }
}

/// The node's enclave as rcl names it, secured or not: the `--enclave` argument, else the root
/// enclave `/` (`ROS_SECURITY_ENCLAVE_OVERRIDE` only chooses the security files).
pub fn enclave_name(enclave_arg: Option<&str>) -> &str {
    enclave_arg.unwrap_or("/")
}

/// The enclave directory and name, with every file present.
fn locate(
    var: &impl Fn(&str) -> Option<String>,
    enclave_arg: Option<&str>,
) -> Result<(PathBuf, String), SecurityError> {
    let (enclave, source_name) = match (var("ROS_SECURITY_ENCLAVE_OVERRIDE"), enclave_arg) {
        (Some(o), _) if !o.is_empty() => (o, "ROS_SECURITY_ENCLAVE_OVERRIDE"),
        (_, Some(a)) => (a.to_string(), "--enclave"),
        _ => ("/".to_string(), "the default enclave"),
    };
    check_enclave_name(&enclave).map_err(|reason| SecurityError::BadEnclave {
        name: enclave.clone(),
        source_name,
        reason,
    })?;
    let keystore = var("ROS_SECURITY_KEYSTORE")
        .filter(|k| !k.is_empty())
        .ok_or(SecurityError::NoKeystore)?;
    let dir = Path::new(&keystore)
        .join("enclaves")
        .join(enclave.trim_start_matches('/'));
    if !dir.is_dir() {
        return Err(SecurityError::NoEnclaveDir { dir });
    }
    for file in ENCLAVE_FILES {
        check_file(&dir.join(file))?;
    }
    Ok((dir, enclave))
}

/// An enclave name as rcl validates it: absolute, segments of `[A-Za-z0-9_]`, not starting
/// with a digit, no empty segment (`/` alone is the root enclave).
fn check_enclave_name(name: &str) -> Result<(), &'static str> {
    if name == "/" {
        return Ok(());
    }
    let Some(rest) = name.strip_prefix('/') else {
        return Err("must start with /");
    };
    for segment in rest.split('/') {
        if segment.is_empty() {
            return Err("has an empty segment (// or a trailing /)");
        }
        if segment.starts_with(|c: char| c.is_ascii_digit()) {
            return Err("a segment starts with a digit");
        }
        if !segment
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err("only letters, digits, _ and / are allowed");
        }
    }
    Ok(())
}

fn check_file(path: &Path) -> Result<(), SecurityError> {
    let problem = match std::fs::metadata(path) {
        Ok(m) if m.is_file() && m.len() > 0 => return Ok(()),
        Ok(m) if m.is_file() => "empty".to_string(),
        Ok(_) => "not a regular file".to_string(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => "missing".to_string(),
        Err(e) => format!("unreadable ({e})"),
    };
    Err(SecurityError::BadFile {
        path: path.to_path_buf(),
        problem,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// A keystore with the enclave `/metro_ride` holding every file but `skip`.
    fn keystore(tag: &str, skip: Option<&str>) -> PathBuf {
        let root =
            std::env::temp_dir().join(format!("metro_ride_sec_{tag}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let dir = root.join("enclaves/metro_ride");
        std::fs::create_dir_all(&dir).expect("temp dir");
        for f in ENCLAVE_FILES.iter().filter(|f| Some(**f) != skip) {
            std::fs::write(dir.join(f), "x").expect("temp file");
        }
        root
    }

    fn config(vars: &[(&str, &str)], arg: Option<&str>) -> Result<SecurityConfig, SecurityError> {
        let map: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        SecurityConfig::from_vars(|n| map.get(n).cloned(), arg)
    }

    #[test]
    fn off_unless_enable_is_exactly_true() {
        for v in ["", "1", "True", "yes"] {
            assert_eq!(
                config(&[("ROS_SECURITY_ENABLE", v)], None),
                Ok(SecurityConfig::Disabled)
            );
        }
        assert_eq!(config(&[], Some("/x")), Ok(SecurityConfig::Disabled));
    }

    #[test]
    fn a_misspelt_enable_is_named() {
        let var =
            |v: &'static str| move |n: &str| (n == "ROS_SECURITY_ENABLE").then(|| v.to_string());
        for asks in ["TRUE", "True", "1", "yes", " on"] {
            let warning = SecurityConfig::enable_misspelt(var(asks)).expect(asks);
            assert!(
                warning.contains(&format!("{asks:?}")) && warning.contains("OFF"),
                "{warning}"
            );
        }
        for not in ["true", "false", "0", "", "no"] {
            assert_eq!(SecurityConfig::enable_misspelt(var(not)), None, "{not}");
        }
        assert_eq!(SecurityConfig::enable_misspelt(|_| None), None);
    }

    #[test]
    fn enclave_from_argument_and_override() {
        let ks = keystore("arg", None);
        let k = ks.to_str().expect("utf-8 temp path");
        let base = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_KEYSTORE", k),
        ];
        let c = config(&base, Some("/metro_ride")).expect("complete enclave");
        assert_eq!(
            c.enclave_dir(),
            Some(ks.join("enclaves/metro_ride").as_path())
        );
        let mut with_override = base.to_vec();
        with_override.push(("ROS_SECURITY_ENCLAVE_OVERRIDE", "/metro_ride"));
        let c = config(&with_override, Some("/elsewhere")).expect("override wins");
        assert_eq!(
            c.enclave_dir(),
            Some(ks.join("enclaves/metro_ride").as_path())
        );
    }

    #[test]
    fn enforce_names_the_missing_file() {
        let ks = keystore("enforce", Some("permissions.p7s"));
        let k = ks.to_str().expect("utf-8 temp path");
        let vars = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", k),
        ];
        let e = config(&vars, Some("/metro_ride")).expect_err("Enforce refuses");
        let text = e.to_string();
        assert!(
            text.contains("metro_ride/permissions.p7s") && text.contains("missing"),
            "{text}"
        );
        let e = config(&vars, Some("/other")).expect_err("no such enclave");
        assert!(matches!(e, SecurityError::NoEnclaveDir { .. }), "{e}");
    }

    #[test]
    fn permissive_falls_back_without_credentials() {
        let c = config(&[("ROS_SECURITY_ENABLE", "true")], Some("/metro_ride"));
        assert_eq!(
            c,
            Ok(SecurityConfig::PermissiveFallback {
                reason: SecurityError::NoKeystore
            })
        );
        assert_eq!(c.expect("fallback").enclave_dir(), None);
    }

    #[test]
    fn refusals_point_at_the_files_read() {
        let r = "Not allowed by security: Validating local permissions failed: ConfigError";
        assert!(suspect_files(r).starts_with("permissions.p7s"));
        assert!(suspect_files("Validating local identity failed: x").starts_with("cert.pem"));
    }

    #[test]
    fn enclave_names_are_checked() {
        for bad in ["metro_ride", "/a//b", "/a/", "/1a", "/a-b"] {
            let e = config(&[("ROS_SECURITY_ENABLE", "true")], Some(bad));
            assert!(
                matches!(e, Err(SecurityError::BadEnclave { .. })),
                "{bad}: {e:?}"
            );
        }
        for good in ["/", "/a", "/a_1/b2"] {
            assert_eq!(check_enclave_name(good), Ok(()), "{good}");
        }
    }
}
