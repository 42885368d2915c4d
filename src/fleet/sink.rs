//! The fleet sink: an engine output that hands every published ride message to the car's link,
//! and the link's status on `/diagnostics`.
//!
//! How it fits: the DDS node adds a [`FleetSink`] to its sinks when `fleet.enabled` is true.
//! On each comfort, rms, exposure, advice, modes and measured message it serialises the CDR
//! (the bytes DDS sends) and queues it ([`CarLink::send`], never waits). Its status, named
//! `<node>: fleet link`, is OK while samples flow, WARN while samples are being dropped or no
//! router or peer is connected, ERROR when the session could not open at all.

use std::time::Duration;

use serde::Serialize;

use crate::engine::outputs::{Message, OutputError, Outputs, Record};
use crate::fleet::car::{CarLink, LinkReport, CLOSE_BUDGET};
use crate::fleet::keys::Output;
use crate::msg::{to_cdr, DiagnosticStatus, KeyValue};
use crate::node_config::settings::FleetSettings;

/// The sink's name in errors and logs.
const NAME: &str = "fleet";

/// Queues the node's ride outputs on the fleet link.
pub struct FleetSink {
    link: CarLink,
    status_name: String,
    hardware_id: String,
    endpoints: String,
    /// Drops counted at the previous status: new ones make it a WARN.
    dropped_before: u64,
    close_budget: Duration,
}

impl FleetSink {
    /// A sink on `link`; its status is `<node_name>: fleet link`.
    pub fn new(
        link: CarLink,
        settings: &FleetSettings,
        node_name: &str,
        hardware_id: &str,
    ) -> FleetSink {
        FleetSink {
            link,
            status_name: format!("{node_name}: fleet link"),
            hardware_id: hardware_id.to_string(),
            endpoints: settings.connect.join(", "),
            dropped_before: 0,
            close_budget: CLOSE_BUDGET,
        }
    }

    /// The link's counts and state now.
    pub fn report(&self) -> LinkReport {
        self.link.report()
    }

    fn queue<T: Serialize>(&self, output: Output, message: &T) -> Result<(), OutputError> {
        let payload = to_cdr(message).map_err(|e| OutputError::new(NAME, e))?;
        self.link.send(output, payload);
        Ok(())
    }

    fn level_and_message(&self, report: &LinkReport, new_drops: u64) -> (u8, String) {
        if let Some(failure) = &report.failure {
            return (DiagnosticStatus::ERROR, failure.clone());
        }
        let mut problems = Vec::new();
        if new_drops > 0 {
            problems.push(format!("{new_drops} samples dropped since the last report (the link is slower than the outputs)"));
        }
        if !report.connected {
            problems.push(format!(
                "no router or peer connected (connecting to {})",
                self.endpoints
            ));
        }
        if problems.is_empty() {
            (DiagnosticStatus::OK, "OK".to_string())
        } else {
            (DiagnosticStatus::WARN, problems.join("; "))
        }
    }
}

impl Outputs for FleetSink {
    fn name(&self) -> &str {
        NAME
    }

    fn published(&mut self, record: &Record<'_>) -> Result<(), OutputError> {
        match record.message {
            Message::Comfort(m) => self.queue(Output::Comfort, m),
            Message::Rms(m) => self.queue(Output::Rms, m),
            Message::Exposure(m) => self.queue(Output::Exposure, m),
            Message::Advice(m) => self.queue(Output::Advice, m),
            Message::Modes(m) => self.queue(Output::Modes, m),
            Message::Measured(m) => self.queue(Output::Measured, m),
            Message::Diagnostics(_)
            | Message::En12299(_)
            | Message::Tyres(_)
            | Message::Speed(_)
            | Message::Load(_)
            | Message::Clock(_)
            | Message::Imu(_) => Ok(()),
        }
    }

    fn finish(&mut self) -> Result<(), OutputError> {
        // A sender still waiting for its first router is left to end with the process.
        self.link.close(self.close_budget);
        Ok(())
    }

    fn status(&mut self) -> Option<DiagnosticStatus> {
        let report = self.link.report();
        let new_drops = report.queue.dropped.saturating_sub(self.dropped_before);
        self.dropped_before = report.queue.dropped;
        let (level, message) = self.level_and_message(&report, new_drops);
        let kv = |key: &str, value: String| KeyValue {
            key: key.to_string(),
            value,
        };
        let values = vec![
            kv("car", self.link.car().to_string()),
            kv("sent", report.sent.to_string()),
            kv("dropped", report.queue.dropped.to_string()),
            kv("queue_length", report.queue.len.to_string()),
            kv("queued", report.queue.pushed.to_string()),
            kv("put_errors", report.put_errors.to_string()),
            kv("connected", report.connected.to_string()),
            kv("session_open", report.session_open.to_string()),
            kv("endpoints", self.endpoints.clone()),
        ];
        Some(DiagnosticStatus {
            level,
            name: self.status_name.clone(),
            message,
            hardware_id: self.hardware_id.clone(),
            values,
        })
    }
}
