//! DDS discovery settings from the environment, as rclcpp reads them: `ROS_DOMAIN_ID`,
//! `ROS_LOCALHOST_ONLY` and `ROS_AUTOMATIC_DISCOVERY_RANGE`.
//!
//! How it fits: neither ros2-client nor RustDDS reads these variables, so the node calls
//! [`Discovery::from_env`] at start-up and builds its DDS participant with
//! [`Discovery::participant`]. Loopback-only discovery maps to RustDDS
//! `DomainParticipantBuilder::with_only_networks([127.0.0.1])`; RustDDS then also announces
//! itself by unicast to the well-known localhost ports (`same_host_loopback`, on by default),
//! which is what a Cyclone DDS peer configured for 127.0.0.1 listens on. Given an SROS2 enclave
//! directory (from [`crate::node_config::security`]), the participant is built with RustDDS's
//! builtin DDS Security plugins reading that enclave's files.
//!
//! Rules (an invalid value is a start-up error naming the variable and the value):
//! * `ROS_DOMAIN_ID`: unset or empty → 0; otherwise an integer 0..=232 (the ports of higher
//!   domains do not fit in 16 bits).
//! * `ROS_LOCALHOST_ONLY`: unset, empty or `0` → off; `1` → loopback only (the deprecated
//!   spelling of `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`).
//! * `ROS_AUTOMATIC_DISCOVERY_RANGE` (case-insensitive): unset, empty, `SYSTEM_DEFAULT` or
//!   `SUBNET` → RustDDS's default (every multicast-capable interface); `LOCALHOST` → loopback
//!   only; `OFF` is refused (RustDDS cannot switch discovery off).
//! * If either variable asks for loopback only, discovery is loopback only: the safe reading
//!   of a contradiction such as `ROS_LOCALHOST_ONLY=1` with `..._RANGE=SUBNET`.

use std::net::Ipv4Addr;

use std::path::Path;

use ros2_client::dds::rustdds::{
    dds::CreateError, DomainParticipant, DomainParticipantBuilder,
    DomainParticipantSecurityConfigFiles,
};

use crate::dds::port_guard::{owns_udp_port, well_known_ports, PortGuard};

/// How often the participant is built again when RustDDS ended up without its user port.
const PARTICIPANT_TRIES: u32 = 20;

/// The pause between those tries: an exiting process closes its sockets within milliseconds.
const PARTICIPANT_RETRY_PAUSE: std::time::Duration = std::time::Duration::from_millis(50);

/// Why the node's DDS participant could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ParticipantError {
    /// RustDDS refused.
    #[error("{0}")]
    Create(#[from] CreateError),
    /// Every try ended on an id whose user port another process held.
    #[error(
        "participant id {participant_id}: user-traffic port {port} is held by another process \
         after {tries} tries (peers would send to that port and never reach the node)"
    )]
    UserPortTaken {
        /// RustDDS's participant id of the last try.
        participant_id: u16,
        /// Its well-known user-traffic port.
        port: u16,
        /// How many participants were built.
        tries: u32,
    },
}

/// Highest domain id whose RTPS ports fit in 16 bits.
pub const MAX_DOMAIN_ID: u16 = 232;

/// Where discovery looks for peers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Only this host, over 127.0.0.1.
    Localhost,
    /// RustDDS's default: every multicast-capable interface.
    Subnet,
}

/// The discovery settings of the node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Discovery {
    /// DDS domain.
    pub domain_id: u16,
    /// Discovery range.
    pub range: Range,
    /// The node's enclave name, announced in the participant's USER_DATA as rmw does
    /// (`enclave=/;`), where rcl reads it.
    pub enclave_name: String,
}

/// A discovery environment variable with a value the node does not accept.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("environment variable {variable}={value:?} is invalid: {reason}")]
pub struct DiscoveryError {
    /// The variable.
    pub variable: &'static str,
    /// Its value.
    pub value: String,
    /// What is accepted.
    pub reason: String,
}

impl Discovery {
    /// Reads the process environment.
    pub fn from_env() -> Result<Discovery, DiscoveryError> {
        Self::from_vars(|name| std::env::var_os(name).map(|v| v.to_string_lossy().into_owned()))
    }

    /// Reads the variables through `var` (name → value), so tests need no environment.
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Result<Discovery, DiscoveryError> {
        let domain_id = domain_id(var("ROS_DOMAIN_ID"))?;
        let localhost_only = localhost_only(var("ROS_LOCALHOST_ONLY"))?;
        let range = match (range(var("ROS_AUTOMATIC_DISCOVERY_RANGE"))?, localhost_only) {
            (_, true) => Range::Localhost,
            (r, false) => r,
        };
        Ok(Discovery {
            domain_id,
            range,
            enclave_name: "/".to_string(),
        })
    }

    /// Whether discovery stays on 127.0.0.1.
    pub fn is_localhost_only(&self) -> bool {
        self.range == Range::Localhost
    }

    /// The RustDDS participant for these settings, on a participant id whose SPDP and
    /// user-traffic ports are both its own: RustDDS announces the id's well-known user port
    /// even when another process holds it. [`PortGuard`] steers RustDDS's scan, and a
    /// participant that still ended up without its user port (a process exiting meanwhile) is
    /// dropped and built again.
    /// With `enclave`, the participant runs DDS Security with that SROS2 enclave directory's
    /// files (unencrypted keys: the key password is empty).
    pub fn participant(
        &self,
        enclave: Option<&Path>,
    ) -> Result<DomainParticipant, ParticipantError> {
        let mut last_taken = None;
        for _ in 0..PARTICIPANT_TRIES {
            let participant = self.build_participant(enclave)?;
            let id = participant.participant_id();
            let Some((_, port)) = well_known_ports(self.domain_id, id) else {
                return Ok(participant);
            };
            if owns_udp_port(port) != Some(false) {
                return Ok(participant);
            }
            last_taken = Some((id, port));
            drop(participant);
            std::thread::sleep(PARTICIPANT_RETRY_PAUSE);
        }
        let (participant_id, port) = last_taken.unwrap_or_default();
        Err(ParticipantError::UserPortTaken {
            participant_id,
            port,
            tries: PARTICIPANT_TRIES,
        })
    }

    fn build_participant(&self, enclave: Option<&Path>) -> Result<DomainParticipant, CreateError> {
        let guard = PortGuard::reserve(self.domain_id);
        let mut builder = DomainParticipantBuilder::new(self.domain_id)
            .user_data(format!("enclave={};", self.enclave_name).into_bytes());
        if let Some(dir) = enclave {
            let files =
                DomainParticipantSecurityConfigFiles::with_ros_default_names(dir, String::new());
            builder = builder.builtin_security(files);
        }
        let participant = match self.range {
            Range::Localhost => builder.with_only_networks([Ipv4Addr::LOCALHOST]).build(),
            Range::Subnet => builder.build(),
        };
        drop(guard);
        participant
    }

    /// One line for the start-up log.
    pub fn describe(&self) -> String {
        let range = match self.range {
            Range::Localhost => "localhost only (127.0.0.1)",
            Range::Subnet => "subnet (RustDDS default interfaces)",
        };
        format!("DDS domain {}, discovery {range}", self.domain_id)
    }
}

fn error(variable: &'static str, value: &str, reason: &str) -> DiscoveryError {
    DiscoveryError {
        variable,
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

fn domain_id(value: Option<String>) -> Result<u16, DiscoveryError> {
    let v = value.unwrap_or_default();
    if v.is_empty() {
        return Ok(0);
    }
    let reason = format!("expected an integer from 0 to {MAX_DOMAIN_ID}");
    if !v.chars().all(|c| c.is_ascii_digit()) {
        return Err(error("ROS_DOMAIN_ID", &v, &reason));
    }
    match v.parse::<u16>() {
        Ok(id) if id <= MAX_DOMAIN_ID => Ok(id),
        _ => Err(error("ROS_DOMAIN_ID", &v, &reason)),
    }
}

fn localhost_only(value: Option<String>) -> Result<bool, DiscoveryError> {
    match value.as_deref().unwrap_or_default() {
        "" | "0" => Ok(false),
        "1" => Ok(true),
        v => Err(error("ROS_LOCALHOST_ONLY", v, "expected 0 or 1")),
    }
}

fn range(value: Option<String>) -> Result<Range, DiscoveryError> {
    let v = value.unwrap_or_default();
    match v.to_ascii_uppercase().as_str() {
        "" | "SYSTEM_DEFAULT" | "SUBNET" => Ok(Range::Subnet),
        "LOCALHOST" => Ok(Range::Localhost),
        "OFF" => Err(error(
            "ROS_AUTOMATIC_DISCOVERY_RANGE",
            &v,
            "OFF is not supported (RustDDS cannot disable discovery); use LOCALHOST",
        )),
        _ => Err(error(
            "ROS_AUTOMATIC_DISCOVERY_RANGE",
            &v,
            "expected LOCALHOST, SUBNET, SYSTEM_DEFAULT or OFF",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(vars: &[(&str, &str)]) -> Result<Discovery, DiscoveryError> {
        Discovery::from_vars(|name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn defaults_are_domain_0_subnet() {
        let d = with(&[]).expect("ok");
        assert_eq!(d.domain_id, 0);
        assert_eq!(d.range, Range::Subnet);
        assert!(!d.is_localhost_only());
        assert_eq!(with(&[("ROS_DOMAIN_ID", "")]).map(|d| d.domain_id), Ok(0));
    }

    #[test]
    fn domain_id_range() {
        assert_eq!(
            with(&[("ROS_DOMAIN_ID", "42")]).map(|d| d.domain_id),
            Ok(42)
        );
        assert_eq!(
            with(&[("ROS_DOMAIN_ID", "232")]).map(|d| d.domain_id),
            Ok(232)
        );
        for bad in [
            "233",
            "-1",
            "x",
            "4 2",
            " 7",
            "70000",
            "1e2",
            "99999999999999999999",
        ] {
            let e = with(&[("ROS_DOMAIN_ID", bad)]).expect_err(bad);
            assert_eq!(e.variable, "ROS_DOMAIN_ID");
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("{bad:?}")) && msg.contains("232"),
                "{msg}"
            );
        }
    }

    #[test]
    fn localhost_from_either_variable() {
        let lo = |vars: &[(&str, &str)]| with(vars).map(|d| d.is_localhost_only());
        assert_eq!(lo(&[("ROS_LOCALHOST_ONLY", "1")]), Ok(true));
        assert_eq!(lo(&[("ROS_LOCALHOST_ONLY", "0")]), Ok(false));
        assert_eq!(
            lo(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")]),
            Ok(true)
        );
        assert_eq!(
            lo(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "localhost")]),
            Ok(true)
        );
        assert_eq!(
            lo(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")]),
            Ok(false)
        );
        assert_eq!(
            lo(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SYSTEM_DEFAULT")]),
            Ok(false)
        );
        // A contradiction resolves to the safe side.
        assert_eq!(
            lo(&[
                ("ROS_LOCALHOST_ONLY", "1"),
                ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
            ]),
            Ok(true)
        );
    }

    #[test]
    fn invalid_values_name_variable_and_value() {
        let cases = [
            ("ROS_LOCALHOST_ONLY", "yes"),
            ("ROS_LOCALHOST_ONLY", "true"),
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "LAN"),
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF"),
        ];
        for (var, value) in cases {
            let e = with(&[(var, value)]).expect_err(value);
            assert_eq!(e.variable, var);
            let msg = e.to_string();
            assert!(msg.contains(var) && msg.contains(value), "{msg}");
        }
        let off = with(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")]).expect_err("off");
        assert!(off.reason.contains("LOCALHOST"));
    }
}
