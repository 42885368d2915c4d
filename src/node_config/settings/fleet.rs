//! The settings of the fleet link (`fleet.*`): whether the node also publishes its outputs to a
//! control centre over Zenoh, as which car, and how it reaches the centre.
//!
//! How it fits: only the shape of each value is checked here (mode, endpoints, a client's need
//! of an endpoint); the line and car id become key-expression chunks and are checked by the
//! fleet layer's key rules when the link starts, so the two checks cannot drift apart.

use std::path::PathBuf;

use ros2_client::ParameterValue;

use super::{invalid, type_error, SettingsError, Values};

/// How the car's Zenoh session joins the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FleetMode {
    /// Through one router (the control centre's, or a site router): the default.
    Client,
    /// As a peer: a link to every endpoint given (routers or listening peers) at once, where a
    /// client keeps one router at a time.
    Peer,
}

impl FleetMode {
    /// The parameter value.
    pub fn name(self) -> &'static str {
        match self {
            FleetMode::Client => "client",
            FleetMode::Peer => "peer",
        }
    }
}

/// The fleet link.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FleetSettings {
    /// Whether the link runs at all.
    pub enabled: bool,
    /// The car's line (a key chunk, checked when the link starts).
    pub line: String,
    /// The car's id on its line (a key chunk, checked when the link starts).
    pub car_id: String,
    /// Zenoh endpoints to connect to, e.g. `tcp/10.77.0.1:7447`.
    pub connect: Vec<String>,
    /// Client or peer.
    pub mode: FleetMode,
    /// The keystore with the car's fleet certificate (`fleet.keystore`): mutual TLS and the
    /// car's access-control rules on every endpoint; none: plain TCP.
    pub keystore: Option<PathBuf>,
}

/// The transport without a keystore.
const PLAIN: &str = "tcp/";
/// The transport with one.
const TLS: &str = "tls/";
/// More endpoints than any real deployment lists; bounds what the link keeps retrying.
const MAX_ENDPOINTS: usize = 16;

pub(super) fn settings(v: &Values) -> Result<FleetSettings, SettingsError> {
    let enabled = v.boolean("fleet.enabled")?;
    let mode = mode(v)?;
    let keystore = Some(v.string("fleet.keystore")?)
        .filter(|k| !k.is_empty())
        .map(PathBuf::from);
    let connect = endpoints(v, keystore.is_some())?;
    // The car never listens (no port open on the car; multicast scouting is off), so in
    // either mode it reaches nobody without an endpoint to connect to.
    if enabled && connect.is_empty() {
        let reason = format!(
            "fleet.enabled is true: a {} needs at least one endpoint to connect to, e.g. ['tcp/10.77.0.1:7447']",
            mode.name()
        );
        return Err(invalid("fleet.connect", v.get("fleet.connect"), &reason));
    }
    Ok(FleetSettings {
        enabled,
        line: v.string("fleet.line")?,
        car_id: v.string("fleet.car_id")?,
        connect,
        mode,
        keystore,
    })
}

fn mode(v: &Values) -> Result<FleetMode, SettingsError> {
    let name = "fleet.mode";
    match v.string(name)?.as_str() {
        "client" => Ok(FleetMode::Client),
        "peer" => Ok(FleetMode::Peer),
        other => Err(invalid(
            name,
            &ParameterValue::String(other.to_string()),
            "expected client or peer",
        )),
    }
}

fn endpoints(v: &Values, tls: bool) -> Result<Vec<String>, SettingsError> {
    let name = "fleet.connect";
    let value = v.get(name);
    let list = match value {
        ParameterValue::StringArray(list) => list.clone(),
        // `-p fleet.connect:=tcp/host:port` reads as one string: one endpoint.
        ParameterValue::String(s) if !s.is_empty() => vec![s.clone()],
        other => return Err(type_error(name, "a list of strings", other)),
    };
    if list.len() > MAX_ENDPOINTS {
        let reason = format!("{} endpoints; at most {MAX_ENDPOINTS}", list.len());
        return Err(invalid(name, value, &reason));
    }
    for endpoint in &list {
        check_endpoint(endpoint, tls).map_err(|reason| invalid(name, value, &reason))?;
    }
    Ok(list)
}

/// `tcp/<host>:<port>` without a keystore, `tls/<host>:<port>` with one (never a plain
/// endpoint beside TLS ones): the transport, a host, a port number.
fn check_endpoint(endpoint: &str, tls: bool) -> Result<(), String> {
    let bad = |why: &str| Err(format!("endpoint {endpoint:?} {why}"));
    let (transport, other) = if tls { (TLS, PLAIN) } else { (PLAIN, TLS) };
    let Some(address) = endpoint.strip_prefix(transport) else {
        return match (endpoint.starts_with(other), tls) {
            (true, true) => {
                bad("is plain TCP: with fleet.keystore every endpoint is tls/<host>:<port>")
            }
            (true, false) => bad("is TLS: set fleet.keystore (the car's certificate) or use tcp/"),
            (false, _) => bad(&format!(
                "is not {transport}<host>:<port> (this build of Zenoh has TCP and TLS)"
            )),
        };
    };
    // `?metadata` and `#configuration` are Zenoh's per-endpoint settings, applied over the
    // session's: `#enable_mtls=false` beside a keystore would turn mutual TLS off for that link.
    if let Some(suffix) = address.find(['?', '#']).map(|at| &address[at..]) {
        if tls {
            return bad(&format!(
                "carries the Zenoh suffix {suffix:?}: with fleet.keystore an endpoint is exactly tls/<host>:<port> (a suffix would override the keystore's TLS settings)"
            ));
        }
    }
    let address = address.split(['?', '#']).next().unwrap_or_default();
    let Some((host, port)) = address.rsplit_once(':') else {
        return bad("has no :<port>");
    };
    if host.is_empty() || host.contains('/') {
        return bad("has no host");
    }
    match port.parse::<u16>() {
        Ok(p) if p > 0 => Ok(()),
        _ => bad("has no valid port (1 to 65535)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node_config::args::RosArgs;
    use crate::node_config::settings::{NodeSettings, DEFAULT_NODE_NAME};

    fn parse(args: &[&str]) -> Result<NodeSettings, SettingsError> {
        let a = RosArgs::parse(args.iter().copied(), DEFAULT_NODE_NAME).expect("args parse");
        NodeSettings::from_args(&a, false)
    }

    fn refusal(args: &[&str]) -> String {
        match parse(args) {
            Ok(s) => panic!("accepted {:?}", s.fleet),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn the_link_is_off_by_default() {
        let fleet = parse(&[]).expect("defaults").fleet;
        assert!(!fleet.enabled);
        assert_eq!(fleet.mode, FleetMode::Client);
        assert!(fleet.connect.is_empty());
    }

    #[test]
    fn a_list_given_with_p_is_the_endpoints() {
        let fleet = parse(&[
            "--ros-args",
            "-p",
            "fleet.enabled:=true",
            "-p",
            "fleet.line:=green",
            "-p",
            "fleet.car_id:=car01",
            "-p",
            "fleet.connect:=['tcp/10.77.0.1:7447', 'tcp/10.77.1.1:7447']",
        ])
        .expect("valid")
        .fleet;
        assert!(fleet.enabled);
        assert_eq!(
            (fleet.line.as_str(), fleet.car_id.as_str()),
            ("green", "car01")
        );
        assert_eq!(fleet.connect, ["tcp/10.77.0.1:7447", "tcp/10.77.1.1:7447"]);
        let one = parse(&["--ros-args", "-p", "fleet.connect:=tcp/10.77.0.1:7447"]).expect("one");
        assert_eq!(one.fleet.connect, ["tcp/10.77.0.1:7447"]);
    }

    #[test]
    fn a_params_file_nests_the_fleet_keys() {
        let path =
            std::env::temp_dir().join(format!("metro_ride_fleet_{}.yaml", std::process::id()));
        let text = "metro_ride:\n  ros__parameters:\n    fleet:\n      enabled: true\n      line: blue\n      car_id: c-7\n      mode: peer\n      connect: [tcp/127.0.0.1:7447]\n";
        std::fs::write(&path, text).expect("write params file");
        let parsed = parse(&["--ros-args", "--params-file", path.to_str().expect("utf-8")]);
        let _ = std::fs::remove_file(&path);
        let fleet = parsed.expect("valid file").fleet;
        assert_eq!(fleet.mode, FleetMode::Peer);
        assert_eq!(
            (fleet.line.as_str(), fleet.car_id.as_str()),
            ("blue", "c-7")
        );
        assert_eq!(fleet.connect, ["tcp/127.0.0.1:7447"]);
    }

    #[test]
    fn refusals_name_the_parameter_and_the_value() {
        let e = refusal(&[
            "--ros-args",
            "-p",
            "fleet.enabled:=true",
            "-p",
            "fleet.car_id:=c1",
        ]);
        assert!(e.starts_with("parameter `fleet.connect` = []"), "{e}");
        let e = refusal(&["--ros-args", "-p", "fleet.mode:=router"]);
        assert_eq!(
            e,
            "parameter `fleet.mode` = \"router\": expected client or peer"
        );
        let e = refusal(&["--ros-args", "-p", "fleet.connect:=[udp/10.0.0.1:7447]"]);
        assert!(
            e.starts_with("parameter `fleet.connect` = [\"udp/10.0.0.1:7447\"]: endpoint"),
            "{e}"
        );
        let e = refusal(&["--ros-args", "-p", "fleet.enabled:=1"]);
        assert_eq!(e, "parameter `fleet.enabled` must be a boolean, got 1");
        let e = refusal(&[
            "--ros-args",
            "-p",
            "fleet.enabled:=true",
            "-p",
            "fleet.mode:=peer",
        ]);
        assert!(e.contains("a peer needs at least one endpoint"), "{e}");
    }

    #[test]
    fn a_keystore_makes_every_endpoint_tls() {
        let base = ["--ros-args", "-p", "fleet.keystore:=/ks"];
        let e = refusal(&[&base[..], &["-p", "fleet.connect:=[tcp/10.0.0.1:7447]"]].concat());
        assert!(
            e.contains("with fleet.keystore every endpoint is tls/"),
            "{e}"
        );
        let fleet = parse(&[&base[..], &["-p", "fleet.connect:=[tls/10.0.0.1:7447]"]].concat())
            .expect("valid")
            .fleet;
        assert_eq!(fleet.keystore.as_deref(), Some(std::path::Path::new("/ks")));
        let e = refusal(&["--ros-args", "-p", "fleet.connect:=[tls/10.0.0.1:7447]"]);
        assert!(e.contains("set fleet.keystore"), "{e}");
        assert_eq!(parse(&[]).expect("defaults").fleet.keystore, None);
    }

    #[test]
    fn endpoints_of_the_tcp_transport_are_accepted() {
        for good in [
            "tcp/10.77.0.1:7447",
            "tcp/[::1]:7447",
            "tcp/centre.example:1",
        ] {
            assert_eq!(check_endpoint(good, false), Ok(()), "{good}");
            let tls = good.replacen("tcp/", "tls/", 1);
            assert_eq!(check_endpoint(&tls, true), Ok(()), "{tls}");
            assert!(
                check_endpoint(good, true).is_err(),
                "{good} beside a keystore"
            );
            assert!(
                check_endpoint(&tls, false).is_err(),
                "{tls} without a keystore"
            );
        }
        for suffix in [
            "#enable_mtls=false",
            "?iface=lo",
            "#root_ca_certificate=/tmp/x",
        ] {
            let tls = format!("tls/10.77.0.1:7447{suffix}");
            let e = check_endpoint(&tls, true).expect_err(&tls);
            assert!(e.contains(suffix) && e.contains("fleet.keystore"), "{e}");
        }
        let e = refusal(&[
            "--ros-args",
            "-p",
            "fleet.keystore:=/ks",
            "-p",
            "fleet.connect:=['tls/10.0.0.1:7447#enable_mtls=false']",
        ]);
        assert!(
            e.starts_with("parameter `fleet.connect` = [\"tls/10.0.0.1:7447#enable_mtls=false\"]"),
            "{e}"
        );
        for bad in [
            "udp/10.0.0.1:7447",
            "tcp/10.0.0.1",
            "tcp/:7447",
            "tcp/h:0",
            "tcp/h:70000",
            "",
        ] {
            assert!(check_endpoint(bad, false).is_err(), "{bad}");
            assert!(check_endpoint(bad, true).is_err(), "{bad}");
        }
    }
}
