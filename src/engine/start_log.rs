//! The engine's start-up log: who the node is, how it discovers peers, what it subscribes to
//! and publishes (with each endpoint's QoS), when it evaluates and how it advises and meters
//! exposure, one INFO line each.

use crate::node_config::qos;

use super::Engine;
use crate::engine::logging::site;

impl Engine {
    /// Logs the node's name, how it discovers peers (`discovery`, one line from the DDS
    /// side), its endpoints, timing and (if any) the demo feed.
    pub fn log_start(&self, discovery: &str, demo: Option<String>) {
        let s = &self.settings;
        self.info(
            site!(),
            &format!(
                "metro_ride_node {} started as {}; {}",
                env!("CARGO_PKG_VERSION"),
                s.fully_qualified_name(),
                discovery
            ),
        );
        for e in qos::endpoints(&s.topics, s.use_sim_time) {
            let role = match e.role {
                qos::Role::Subscription => "subscribing to",
                qos::Role::Publisher => "publishing",
            };
            let q = qos::describe(&e.qos);
            self.info(
                site!(),
                &format!("{role} {} [{}] ({q})", e.topic, e.type_name),
            );
        }
        self.info(site!(), &self.timing_text());
        self.info(site!(), &self.advice_exposure_text());
        if let Some(text) = demo {
            self.info(site!(), &text);
        }
    }

    pub(super) fn timing_text(&self) -> String {
        let s = &self.settings;
        format!(
            "evaluating every {:.3} s and on change (speed >= {} m/s, load >= {}), at most every {:.3} s; speed stale after {} s{}",
            s.timing.period.as_secs_f64(),
            s.thresholds.speed_m_per_s,
            s.thresholds.load_fraction,
            s.timing.min_interval.as_secs_f64(),
            s.timing.stale_timeout.as_secs_f64(),
            if s.use_sim_time { "; stamps follow /clock (use_sim_time)" } else { "" },
        )
    }

    pub(super) fn advice_exposure_text(&self) -> String {
        let a = &self.settings.advice;
        let e = &self.settings.exposure;
        let start = e.schedule.start_s_of_day as u64;
        format!(
            "speed advice over {:.3}-{:.3} m/s every {:.3} m/s (band tolerance {}, resonance margin {}, harmonics 1-{}), swept again on each load change; exposure A(8) of the Wk-weighted vertical rms (k = 1), restarting daily at {:02}:{:02} local time (UTC{:+} s), caution zone {}-{} m/s²",
            a.from_m_per_s,
            a.to_m_per_s,
            a.step_m_per_s,
            a.band_tolerance,
            a.resonance_margin,
            a.harmonics,
            start / 3600,
            start % 3600 / 60,
            e.schedule.utc_offset_s,
            e.limits.caution_lower,
            e.limits.caution_upper,
        )
    }
}
