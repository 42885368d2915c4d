//! Access control on the fleet link: what each certificate may do, as Zenoh's ACL rules.
//!
//! How it fits: the centre ([`super::centre`]) reads the roster of admitted cars
//! ([`Roster`], `fleet/roster.yaml` in the keystore) and enables [`centre_rules`] on its router;
//! a car ([`super::session`]) enables [`car_rules`] on its own session. Zenoh matches a rule's
//! subject by the common name of the certificate the other side presented on the mutual-TLS
//! link ([`super::tls`]); everything not granted is denied.
//!
//! At the centre, for each face:
//! - a car (common name `metro/<line>/<car_id>`) may publish, declare, reply and hold tokens
//!   under its own prefix only; the router may ask it (subscriber declarations, history and
//!   liveliness queries) but sends it no sample, reply or token: the centre cannot publish to
//!   a car, and a car learns nothing of the others;
//! - a console may subscribe and query the whole fleet, never publish;
//! - another centre (a router joining this one) is trusted with everything.
//!
//! On the car, the same grant seen from its side: it sends only under its own prefix and takes
//! in only the centre's declarations and queries, never a sample.
//!
//! Zenoh's `**` does not cover a verbatim chunk (one starting with `@`), so each grant names
//! the `@adv/**` keys of zenoh-ext's advanced publisher (cache queryable, heartbeat,
//! publisher-detection token) beside the output keys.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::{json, Value};
use thiserror::Error;

use super::keys::{Car, KeyError};
use super::tls::{car_common_name, CENTRE_COMMON_NAME, CONSOLE_COMMON_NAME};
use crate::limits::read::{check_yaml_depth, read_text, MAX_YAML_DEPTH};

/// Size cap of a roster file (4,096 cars take about 100 KB).
const MAX_ROSTER_BYTES: u64 = 1 << 20;
/// The most cars one centre admits; bounds the rules the router checks.
pub const MAX_ROSTER_CARS: usize = 4096;

/// What a car sends on its own keys.
const CAR_SENDS: [&str; 5] = [
    "put",
    "delete",
    "reply",
    "liveliness_token",
    "declare_queryable",
];
/// What a reader (the centre towards a car; a console towards the centre) asks with.
const READER_ASKS: [&str; 4] = [
    "declare_subscriber",
    "query",
    "declare_liveliness_subscriber",
    "liveliness_query",
];
/// Everything Zenoh's ACL knows, for a trusted centre.
const ALL_MESSAGES: [&str; 9] = [
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
];

/// A roster that cannot be used.
#[derive(Debug, Error)]
pub enum RosterError {
    /// The file could not be read.
    #[error("roster {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not a roster.
    #[error("roster {path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the entry.
        reason: String,
    },
}

/// The cars a centre admits, each by the common name of its certificate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Roster {
    /// The cars, in file order, no repeats.
    pub cars: Vec<Car>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RosterFile {
    cars: Vec<String>,
}

impl Roster {
    /// Reads `path`: `cars:` and a list of `<line>/<car_id>`.
    pub fn load(path: &Path) -> Result<Roster, RosterError> {
        let text = read_text(path, MAX_ROSTER_BYTES).map_err(|source| RosterError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Roster::from_yaml_str(&text).map_err(|reason| RosterError::Invalid {
            path: path.to_path_buf(),
            reason,
        })
    }

    /// Parses a roster's text.
    pub fn from_yaml_str(text: &str) -> Result<Roster, String> {
        check_yaml_depth(text, MAX_YAML_DEPTH).map_err(|e| e.to_string())?;
        let file: RosterFile = serde_yaml_ng::from_str(text).map_err(|e| e.to_string())?;
        if file.cars.len() > MAX_ROSTER_CARS {
            return Err(format!(
                "{} cars; at most {MAX_ROSTER_CARS}",
                file.cars.len()
            ));
        }
        let mut seen = BTreeSet::new();
        let mut cars = Vec::with_capacity(file.cars.len());
        for entry in &file.cars {
            let car = parse_entry(entry).map_err(|e| format!("cars entry {entry:?}: {e}"))?;
            if !seen.insert(car.clone()) {
                return Err(format!("cars entry {entry:?} is listed twice"));
            }
            cars.push(car);
        }
        Ok(Roster { cars })
    }
}

fn parse_entry(entry: &str) -> Result<Car, String> {
    let (line, car_id) = entry
        .split_once('/')
        .ok_or_else(|| "expected <line>/<car_id>".to_string())?;
    Car::new(line, car_id).map_err(|e: KeyError| e.to_string())
}

/// The keys a car may send on: its prefix and its advanced publishers' `@adv` keys.
fn own_keys(car: &Car) -> Vec<String> {
    let prefix = car_common_name(car);
    vec![format!("{prefix}/**"), format!("{prefix}/ride/*/@adv/**")]
}

/// Every fleet key, for the readers' grants.
fn fleet_keys() -> Vec<&'static str> {
    vec!["metro/**", "metro/*/*/ride/*/@adv/**"]
}

fn rule(id: &str, messages: &[&str], flow: &str, keys: &[impl AsRef<str>]) -> Value {
    json!({
        "id": id,
        "messages": messages,
        "flows": [flow],
        "permission": "allow",
        "key_exprs": keys.iter().map(AsRef::as_ref).collect::<Vec<_>>(),
    })
}

fn subject(id: &str, common_name: &str) -> Value {
    json!({ "id": id, "cert_common_names": [common_name] })
}

fn policy(rules: &[&str], subjects: &[&str]) -> Value {
    json!({ "rules": rules, "subjects": subjects })
}

fn enabled(rules: Vec<Value>, subjects: Vec<Value>, policies: Vec<Value>) -> Value {
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

/// The centre router's rules for `roster` (see the module doc).
pub fn centre_rules(roster: &Roster) -> Value {
    let mut rules = vec![
        rule("asks-cars", &READER_ASKS, "egress", &fleet_keys()),
        rule("console-asks", &READER_ASKS, "ingress", &fleet_keys()),
        rule("console-receives", &CAR_SENDS, "egress", &fleet_keys()),
        rule("centre-in", &ALL_MESSAGES, "ingress", &["**", "**/@adv/**"]),
        rule("centre-out", &ALL_MESSAGES, "egress", &["**", "**/@adv/**"]),
    ];
    let mut subjects = vec![
        subject("consoles", CONSOLE_COMMON_NAME),
        subject("centres", CENTRE_COMMON_NAME),
    ];
    let mut policies = vec![
        policy(&["console-asks", "console-receives"], &["consoles"]),
        policy(&["centre-in", "centre-out"], &["centres"]),
    ];
    for (index, car) in roster.cars.iter().enumerate() {
        let (rule_id, subject_id) = (format!("car{index}-sends"), format!("car{index}"));
        rules.push(rule(&rule_id, &CAR_SENDS, "ingress", &own_keys(car)));
        subjects.push(subject(&subject_id, &car_common_name(car)));
        policies.push(policy(&[&rule_id, "asks-cars"], &[&subject_id]));
    }
    enabled(rules, subjects, policies)
}

/// A car's own rules: towards the centre it sends only under its prefix and takes in only
/// declarations and queries on it.
pub fn car_rules(car: &Car) -> Value {
    let keys = own_keys(car);
    enabled(
        vec![
            rule("sends-own", &CAR_SENDS, "egress", &keys),
            rule("is-asked", &READER_ASKS, "ingress", &fleet_keys()),
        ],
        vec![subject("centre", CENTRE_COMMON_NAME)],
        vec![policy(&["sends-own", "is-asked"], &["centre"])],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn roster(text: &str) -> Result<Roster, String> {
        Roster::from_yaml_str(text)
    }

    #[test]
    fn a_roster_lists_line_and_car() {
        let r = roster("cars:\n  - green/car01\n  - blue/c-7\n").expect("valid");
        assert_eq!(
            r.cars,
            [
                Car::new("green", "car01").expect("valid"),
                Car::new("blue", "c-7").expect("valid")
            ]
        );
    }

    #[test]
    fn a_bad_roster_names_the_entry() {
        let e = roster("cars: [green]\n").expect_err("no car id");
        assert!(
            e.contains("\"green\"") && e.contains("<line>/<car_id>"),
            "{e}"
        );
        let e = roster("cars: [green/car*1]\n").expect_err("a wildcard");
        assert!(e.contains("\"green/car*1\""), "{e}");
        let e = roster("cars: [green/c1, green/c1]\n").expect_err("twice");
        assert!(e.contains("listed twice"), "{e}");
        assert!(roster("trucks: []\n").is_err());
        let many: String = (0..=MAX_ROSTER_CARS)
            .map(|i| format!("  - l/c{i}\n"))
            .collect();
        let e = roster(&format!("cars:\n{many}")).expect_err("too many");
        assert!(e.contains("at most 4096"), "{e}");
    }

    #[test]
    fn zenoh_takes_both_rule_sets() {
        let r = roster("cars: [green/car01, green/car02]\n").expect("valid");
        for rules in [centre_rules(&r), car_rules(&r.cars[0])] {
            let mut config = zenoh::Config::default();
            config
                .insert_json5("access_control", &rules.to_string())
                .expect("Zenoh takes the rules");
        }
    }

    #[test]
    fn each_car_is_granted_its_own_prefix_only() {
        let r = roster("cars: [green/car01, green/car02]\n").expect("valid");
        let rules = centre_rules(&r);
        assert_eq!(rules["default_permission"], "deny");
        let sends = |id: &str| {
            rules["rules"]
                .as_array()
                .and_then(|all| all.iter().find(|r| r["id"] == id))
                .map(|r| r["key_exprs"].clone())
                .expect(id)
        };
        assert_eq!(
            sends("car1-sends"),
            json!(["metro/green/car02/**", "metro/green/car02/ride/*/@adv/**"])
        );
        let subjects = rules["subjects"].as_array().expect("subjects");
        assert!(subjects
            .iter()
            .any(|s| s["id"] == "car0" && s["cert_common_names"] == json!(["metro/green/car01"])));
        // No grant lets the router send a car a sample, a reply or a token.
        let asks = rules["rules"]
            .as_array()
            .and_then(|all| all.iter().find(|r| r["id"] == "asks-cars"))
            .expect("asks-cars");
        for message in ["put", "delete", "reply", "liveliness_token"] {
            assert!(!asks["messages"]
                .as_array()
                .expect("list")
                .contains(&json!(message)));
        }
    }
}
