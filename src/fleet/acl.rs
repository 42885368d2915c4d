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
//!   under its own prefix only; the router sends it only what the centre's own subscriptions
//!   ask ([`CENTRE_ASKS`]: subscriber declarations, history and liveliness queries on the
//!   output, `@adv` and `alive` keys), never a sample, reply or token: the centre cannot
//!   publish to a car, and a car learns nothing of the others;
//! - a console may subscribe to the fleet summary and receive it, nothing else: no query and
//!   no subscription on a car's keys, so nothing a console asks (its subscriptions, a query
//!   and its payload) is ever forwarded to a car (Zenoh's rules match a declaration or query
//!   by the keys it names, whoever made it, so what a car may be sent must be exactly what
//!   the centre asks, and consoles must not ask on those keys);
//! - another centre (a router joining this one) is trusted with everything.
//!
//! On the car, the same grant seen from its side: it sends only under its own prefix and takes
//! in only the centre's declarations and queries on [`CENTRE_ASKS`], never a sample.
//!
//! Zenoh's `**` does not cover a verbatim chunk (one starting with `@`), so each grant names
//! the `@adv/**` keys of zenoh-ext's advanced publisher (cache queryable, heartbeat,
//! publisher-detection token) beside the output keys.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::{json, Value};
use thiserror::Error;

use super::keys::{Car, KeyError, ALL_ALIVE, ALL_OUTPUTS, SUMMARY};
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
/// What the centre asks a car with.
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

/// The keys the centre's own subscriptions ask a car on: the outputs' subscriber, the `@adv`
/// keys of zenoh-ext's history queries, heartbeat subscriber and late-publisher detection,
/// and the cars' tokens. A grant matches a declaration or query only when one of these keys
/// includes the key it names, so a console's subscription to one car's keys
/// (`metro/green/car07/**`) or to the summary is never one of them.
pub const CENTRE_ASKS: [&str; 3] = [ALL_OUTPUTS, "metro/*/*/ride/*/@adv/**", ALL_ALIVE];

/// What a console reads: the centre's summary, nothing of a car.
const CONSOLE_KEYS: [&str; 1] = [SUMMARY];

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
        rule("asks-cars", &READER_ASKS, "egress", &CENTRE_ASKS),
        rule(
            "console-asks",
            &["declare_subscriber"],
            "ingress",
            &CONSOLE_KEYS,
        ),
        rule("console-receives", &["put"], "egress", &CONSOLE_KEYS),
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
            rule("is-asked", &READER_ASKS, "ingress", &CENTRE_ASKS),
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
    fn grant<'a>(rules: &'a Value, id: &str) -> &'a Value {
        rules["rules"]
            .as_array()
            .and_then(|all| all.iter().find(|r| r["id"] == id))
            .expect(id)
    }

    fn includes(grant: &Value, key: &str) -> bool {
        let key = zenoh::key_expr::KeyExpr::try_from(key.to_string()).expect("a key");
        grant["key_exprs"]
            .as_array()
            .expect("keys")
            .iter()
            .any(|k| {
                let k = zenoh::key_expr::KeyExpr::try_from(k.as_str().expect("text").to_string())
                    .expect("a key");
                k.includes(&key)
            })
    }

    #[test]
    fn a_car_is_asked_only_what_the_centre_asks_and_a_console_reads_only_the_summary() {
        let r = roster("cars: [green/car01]\n").expect("valid");
        let centre = centre_rules(&r);
        let car = car_rules(&r.cars[0]);
        // What the centre's AdvancedSubscriber and liveliness subscriber declare and query.
        let centre_asks = [
            ALL_OUTPUTS,
            "metro/*/*/ride/*/@adv/pub/**",
            "metro/*/*/ride/*/@adv/*/**",
            "metro/green/car01/ride/comfort/@adv/pub/0123/1/**",
            ALL_ALIVE,
        ];
        // Wider than what the centre asks: never sent to a car.
        let wider = ["metro/**", "metro/green/car07/**", "metro/*/*/**", SUMMARY];
        for (rules, id) in [(&centre, "asks-cars"), (&car, "is-asked")] {
            let asks = grant(rules, id);
            for key in centre_asks {
                assert!(includes(asks, key), "{id} does not grant {key}");
            }
            for key in wider {
                assert!(!includes(asks, key), "{id} grants {key}");
            }
        }
        // Narrower ones (one car's comfort) are within the centre's grant, so a console may
        // ask on no car key at all.
        let console = grant(&centre, "console-asks");
        assert_eq!(console["messages"], json!(["declare_subscriber"]));
        assert!(includes(console, SUMMARY));
        let car_keys = [
            "metro/green/car07/ride/comfort",
            "metro/green/car07/ride/comfort/@adv/**",
            "metro/green/car07/alive",
        ];
        for key in centre_asks.iter().chain(&wider[..3]).chain(&car_keys) {
            assert!(!includes(console, key), "a console may ask on {key}");
        }
        assert_eq!(
            grant(&centre, "console-receives")["messages"],
            json!(["put"])
        );
    }
}
