//! The engine's `/diagnostics`: one status per publication, whose level and message come
//! from [`convert::level_and_message`] (errors, a stale speed, rejected inputs) plus a stalled
//! simulated clock and a suspected wheel or track defect (the measured vibration above the
//! predicted worst case for `measured_hold_s`) and the tyres the latest tyre estimate flagged
//! (`/ride/tyres`), and whose values say what the engine has seen and done. The statuses of the output sinks that report one (the fleet link) follow it.

use std::time::Instant;

use crate::compare::WatchState;
use crate::engine::convert::{self, Health, Stale};
use crate::engine::input::InputKind;
use crate::engine::outputs::Message;
use crate::msg::{DiagnosticStatus, KeyValue};
use crate::response::ImuSite;

use super::Engine;
use crate::engine::logging::site;

impl Engine {
    /// Publishes the diagnostics; output failures since the previous ones are reported in them.
    pub(super) fn publish_diagnostics(&mut self, now: Instant) {
        let header = convert::header(self.time.now(), "");
        let mut msg = convert::diagnostics(header, self.diagnostic_status(now));
        msg.status.extend(self.outputs.statuses());
        let failed = self.output_error.take().is_some();
        if !failed && self.logged_output_error.take().is_some() {
            self.log
                .info(site!(), self.time.now(), "outputs work again");
        }
        self.emit(Message::Diagnostics(&msg));
        self.input.mark_diagnostics(now);
    }

    fn diagnostic_status(&self, now: Instant) -> DiagnosticStatus {
        let s = &self.settings;
        let stale = self.input.is_stale(now).then(|| Stale {
            topic: &s.topics.speed,
            age: self.input.speed_age(now),
            timeout: s.timing.stale_timeout,
        });
        let health = Health {
            error: self.eval_error.as_deref().or(self.output_error.as_deref()),
            stale,
            rejections: self.input.current_rejections(),
        };
        let (mut level, mut message) = convert::level_and_message(&health);
        // A simulated clock that stopped (or never came) is a WARN, listed with the rest.
        if let Some(stall) = self.time.stalled(now, s.timing.stale_timeout) {
            level = level.max(DiagnosticStatus::WARN);
            message = if level == DiagnosticStatus::WARN && message == "OK" {
                stall
            } else {
                format!("{message}; {stall}")
            };
        }
        for warning in [self.defect_text(), self.tyres.flagged_text()]
            .into_iter()
            .flatten()
        {
            level = level.max(DiagnosticStatus::WARN);
            message = if level == DiagnosticStatus::WARN && message == "OK" {
                warning
            } else {
                format!("{message}; {warning}")
            };
        }
        DiagnosticStatus {
            level,
            name: format!("{}: ride comfort", s.node_name),
            message,
            hardware_id: s.hardware_id.clone(),
            values: self.diagnostic_values(now),
        }
    }

    /// The suspected defect of the latest measured window, as the diagnostics say it.
    fn defect_text(&self) -> Option<String> {
        let (c, state) = self.measured.latest()?;
        let WatchState::Alarm { since_s } = state else {
            return None;
        };
        let ks: Vec<String> = c.excess_harmonics.iter().map(u32::to_string).collect();
        let at = if ks.is_empty() {
            String::new()
        } else {
            format!(", excess at k = {} x the wheel frequency", ks.join(", "))
        };
        Some(format!(
            "measured vibration on {} above the predicted worst case since t = {since_s:.1} s (IMU time): probable wheel or track defect{at}",
            self.settings.topics.imu
        ))
    }

    fn diagnostic_values(&self, now: Instant) -> Vec<KeyValue> {
        use convert::key_value as kv;
        let mut v = convert::input_values(
            &self.input,
            now,
            self.settings.timing.stale_timeout,
            self.evaluations,
            self.last_report.as_ref(),
        );
        v.push(kv("modal_decompositions", self.evaluator.decompositions()));
        if self.wall_clock_values {
            v.push(kv(
                "last_evaluation_ms",
                format!("{:.3}", self.last_eval_ms),
            ));
        }
        v.push(kv("advice_sweeps", self.advisor.runs()));
        if let Some(d) = self.advisor.last_sweep().filter(|_| self.wall_clock_values) {
            let ms = d.as_secs_f64() * 1e3;
            v.push(kv("last_advice_sweep_ms", format!("{ms:.3}")));
        }
        if let Some((c, state)) = self.measured.latest() {
            let text = |x: Option<f64>| x.map_or("none".to_string(), |x| format!("{x:.4}"));
            v.push(kv(
                "measured_weighted_rms_m_per_s2",
                text(c.vertical.measured),
            ));
            v.push(kv("measured_ratio", text(c.vertical.ratio)));
            v.push(kv("measured_point_ratio", text(c.point.ratio)));
            let state = match state {
                WatchState::Within => "within the predicted worst case",
                WatchState::Above { .. } => "above the predicted worst case",
                WatchState::Alarm { .. } => "defect suspected",
            };
            v.push(kv("measured_state", state));
        }
        self.tyre_values(&mut v);
        for kind in [InputKind::Speed, InputKind::Load] {
            if let Some(r) = self.input.last_rejection(kind) {
                let ago = now.saturating_duration_since(r.at).as_secs_f64();
                let text = format!("{} ({ago:.3} s ago): {}", r.value, r.reason);
                v.push(kv(&format!("last_rejected_{}", kind.name()), text));
            }
        }
        v
    }

    /// The tyre estimate's values, once it has taken an IMU sample of any site (a node fed no
    /// IMU says nothing of it): estimates made, the latest one's revolutions and worst tyre,
    /// its failure, and each bogie IMU's intake counts (the floor's are in `/ride/measured`).
    fn tyre_values(&self, v: &mut Vec<KeyValue>) {
        use convert::key_value as kv;
        if !self.tyres.has_samples() {
            return;
        }
        v.push(kv("tyres_estimates", self.tyres.estimates()));
        v.push(kv("tyres_revolutions_kept", self.tyres.revolutions()));
        if let Some(report) = self.tyres.latest() {
            let worst = report.worst_tyre.and_then(|p| report.tyres.get(p));
            let text = worst.map_or("none".to_string(), |t| {
                let ratio = t.ratio[1].map_or("none".to_string(), |r| format!("{r:.3}"));
                format!("{} (harmonic-2 ratio {ratio})", t.position)
            });
            v.push(kv("tyres_worst", text));
        }
        if let Some(e) = self.tyres.error() {
            v.push(kv("tyres_last_error", e));
        }
        for site in ImuSite::BOGIES {
            let c = self.tyres.counts(site);
            let name = site.name();
            v.push(kv(&format!("{name}_imu_accepted"), c.accepted));
            v.push(kv(&format!("{name}_imu_dropped"), c.dropped));
            v.push(kv(&format!("{name}_imu_bad_values"), c.bad_values));
        }
    }
}
