//! The car's Zenoh configuration: which mode, which endpoints, and the settings that keep a
//! lost link cheap.
//!
//! How it fits: [`super::car`] opens its session with [`car_config`]. In both modes the car
//! never listens (no port opens on the car), multicast and gossip scouting are off and nothing
//! it would learn of is connected to automatically, so it talks to exactly the endpoints of
//! `fleet.connect`: a router that gossips other peers' locators (the default of a Zenoh
//! router) tells a `peer` car nothing it acts on, and the car tells no one of itself. Zenoh itself retries a failed or lost connection, waiting 1 s,
//! then 2 s, then 4 s between attempts (never less), so a dead centre costs one TCP connect
//! every 4 s. With `fleet.keystore` the link is mutual TLS with the car's certificate
//! ([`super::tls`]) and the car's own access-control rules ([`super::acl`]).

use thiserror::Error;

use super::acl::car_rules;
use super::keys::Car;
use super::tls::{Identity, Role};
use super::zenoh_error::reason;
use crate::node_config::settings::{FleetMode, FleetSettings};

/// First wait before Zenoh tries an endpoint again, ms.
pub const RETRY_INITIAL_MS: u64 = 1000;
/// Longest wait between two attempts, ms: a centre back after an outage is found within it.
pub const RETRY_MAX_MS: u64 = 4000;

/// A configuration Zenoh refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("fleet link: Zenoh refused `{key}` = {value}: {reason}")]
pub struct ConfigError {
    /// The configuration key.
    pub key: &'static str,
    /// The value given.
    pub value: String,
    /// Zenoh's reason.
    pub reason: String,
}

/// The session configuration of `car` with `settings`.
pub fn car_config(settings: &FleetSettings, car: &Car) -> Result<zenoh::Config, ConfigError> {
    let mode = match settings.mode {
        FleetMode::Client => "\"client\"",
        FleetMode::Peer => "\"peer\"",
    };
    let endpoints = serde_json::Value::from(settings.connect.clone()).to_string();
    let retry = format!(
        "{{ period_init_ms: {RETRY_INITIAL_MS}, period_max_ms: {RETRY_MAX_MS}, period_increase_factor: 2 }}"
    );
    let entries: [(&'static str, &str); 10] = [
        ("mode", mode),
        ("connect/endpoints", &endpoints),
        ("listen/endpoints", "[]"),
        ("scouting/multicast/enabled", "false"),
        // A Zenoh router gossips the locators of the peers it knows to its peers, and a peer
        // connects to them by default: a `peer` car would open sessions to other cars or to
        // any listening peer that reached the router (issue #30 item 6).
        ("scouting/gossip/enabled", "false"),
        ("scouting/gossip/autoconnect", "[]"),
        ("scouting/multicast/autoconnect", "[]"),
        // Keep trying for ever, in the background: the node starts without its centre.
        ("connect/timeout_ms", "-1"),
        ("connect/exit_on_failure", "false"),
        ("connect/retry", &retry),
    ];
    let mut config = zenoh::Config::default();
    for (key, value) in entries {
        insert(&mut config, key, value)?;
    }
    if let Some(keystore) = &settings.keystore {
        let identity = Identity::in_keystore(keystore, &Role::Car(car.clone()));
        for (key, value) in identity.zenoh_entries() {
            insert(&mut config, key, &value)?;
        }
        insert(&mut config, "access_control", &car_rules(car).to_string())?;
    }
    Ok(config)
}

/// Sets one entry, naming it when Zenoh refuses.
fn insert(config: &mut zenoh::Config, key: &'static str, value: &str) -> Result<(), ConfigError> {
    config.insert_json5(key, value).map_err(|e| ConfigError {
        key,
        value: value.to_string(),
        reason: reason(&e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(mode: FleetMode) -> FleetSettings {
        FleetSettings {
            enabled: true,
            line: "green".into(),
            car_id: "c1".into(),
            connect: vec!["tcp/10.77.0.1:7447".into(), "tcp/10.77.1.1:7447".into()],
            mode,
            keystore: None,
        }
    }

    fn car() -> Car {
        Car::new("green", "c1").expect("valid")
    }

    #[test]
    fn the_car_connects_out_and_never_scouts_or_listens() {
        for mode in [FleetMode::Client, FleetMode::Peer] {
            let config = car_config(&settings(mode), &car()).expect("valid");
            let get = |key: &str| config.get_json(key).expect(key);
            assert_eq!(get("mode"), format!("\"{}\"", mode.name()));
            assert_eq!(get("scouting/multicast/enabled"), "false");
            assert_eq!(get("scouting/gossip/enabled"), "false");
            for key in [
                "scouting/gossip/autoconnect",
                "scouting/multicast/autoconnect",
            ] {
                let matcher = get(key).replace(' ', "");
                assert!(matcher == "[]" || matcher == "\"\"", "{key} = {matcher}");
            }
            assert!(
                get("listen/endpoints").replace(' ', "").contains("[]"),
                "{}",
                get("listen/endpoints")
            );
            let connect = get("connect/endpoints");
            assert!(
                connect.contains("tcp/10.77.0.1:7447") && connect.contains("tcp/10.77.1.1:7447"),
                "{connect}"
            );
            let retry: serde_json::Value =
                serde_json::from_str(&get("connect/retry")).expect("json");
            assert_eq!(retry["period_init_ms"], 1000, "{retry}");
            assert_eq!(retry["period_max_ms"], 4000, "{retry}");
            assert_eq!(retry["period_increase_factor"], 2.0, "{retry}");
            assert_eq!(get("connect/timeout_ms"), "-1");
            assert_eq!(get("connect/exit_on_failure"), "false");
        }
    }

    #[test]
    fn a_keystore_brings_mutual_tls_and_the_cars_rules() {
        let plain = car_config(&settings(FleetMode::Client), &car()).expect("valid");
        assert_eq!(
            plain.get_json("access_control/enabled").expect("key"),
            "false"
        );
        let mut secure = settings(FleetMode::Client);
        secure.keystore = Some("/ks".into());
        let config = car_config(&secure, &car()).expect("valid");
        let get = |key: &str| config.get_json(key).expect(key);
        assert_eq!(get("transport/link/tls/enable_mtls"), "true");
        assert!(get("transport/link/tls/connect_certificate")
            .contains("/ks/fleet/cars/green/c1/cert.pem"));
        assert_eq!(get("access_control/enabled"), "true");
        assert_eq!(get("access_control/default_permission"), "\"deny\"");
    }
}
