//! The node's speed advice: the [`Advice`] of the current model load, kept between evaluations,
//! and the `/ride/advice` message ([`RideAdvice`]) of each evaluation.
//!
//! How it fits: the engine ([`crate::engine::Engine`], in the live node and in bag replay
//! alike) hands every evaluation's report to [`Advisor::message`], so a replay
//! publishes `/ride/advice` exactly as the node does. The sweep ([`advise`]: about 100 speeds,
//! each a speed-only evaluation on the cached modal model of that load) runs only when the
//! report's load differs from the kept advice's, that is at start and after a model load change
//! (never on a speed change). The current-speed part ("now": predicted weighted vertical rms,
//! wheel frequency, in band, resonance) is taken from the report the caller already has
//! ([`Advice::now_of`]), so an evaluation is never run twice.
//!
//! `metro_ride replay --check` (the replay's check) goes the other way with the same pieces:
//! [`settings_of`] a recorded message, a new sweep at its load, and [`message_of`] at its
//! current speed give the message the node must have published.

use std::time::{Duration, Instant};

use crate::advice::{advise, Advice, AdviceError, AdviceSettings};
use crate::evaluate::{Evaluator, RideReport};

use crate::msg::{Header, RideAdvice};

/// The advice of the current load and how often it was swept.
#[derive(Debug, Clone)]
pub struct Advisor {
    settings: AdviceSettings,
    advice: Option<Advice>,
    runs: u64,
    last_sweep: Option<Duration>,
}

impl Advisor {
    /// An advisor with no advice yet (the first report sweeps).
    pub fn new(settings: AdviceSettings) -> Advisor {
        Advisor {
            settings,
            advice: None,
            runs: 0,
            last_sweep: None,
        }
    }

    /// The search and warning settings.
    pub fn settings(&self) -> &AdviceSettings {
        &self.settings
    }

    /// New search and warning settings: the kept advice was swept with the old ones, so the
    /// next report sweeps again.
    pub fn set_settings(&mut self, settings: AdviceSettings) {
        if settings != self.settings {
            self.settings = settings;
            self.advice = None;
        }
    }

    /// How many sweeps ran (one per model load).
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// How long the latest sweep took (wall time).
    pub fn last_sweep(&self) -> Option<Duration> {
        self.last_sweep
    }

    /// The `/ride/advice` message of `report`: the kept advice if it is for the report's load,
    /// else a new sweep at that load; the current-speed part from `report`.
    pub fn message(
        &mut self,
        evaluator: &mut Evaluator,
        report: &RideReport,
        header: Header,
    ) -> Result<RideAdvice, AdviceError> {
        let load = report.operating_point.load_fraction;
        let kept = self.advice.take().filter(|a| a.load_fraction == load);
        let advice = match kept {
            Some(a) => a,
            None => self.sweep(evaluator, load)?,
        };
        Ok(message_of(self.advice.insert(advice), report, header))
    }

    fn sweep(&mut self, evaluator: &mut Evaluator, load: f64) -> Result<Advice, AdviceError> {
        let t0 = Instant::now();
        let advice = advise(evaluator, load, &self.settings)?;
        self.runs += 1;
        self.last_sweep = Some(t0.elapsed());
        Ok(advice)
    }
}

/// The `/ride/advice` message of `advice` at `report`'s operating point: the current-speed part
/// from the report (kept in `advice.now`), the band from the sweep.
pub fn message_of(advice: &mut Advice, report: &RideReport, header: Header) -> RideAdvice {
    advice.now = Some(advice.now_of(report));
    crate::engine::convert::advice(header, advice)
}

/// The settings a recorded message was made with, as far as it says: the range, band tolerance
/// and resonance margin are in the message; the sweep step, the harmonics and the
/// lightly-damped criteria are not, and are taken from `base`.
pub fn settings_of(recorded: &RideAdvice, base: &AdviceSettings) -> AdviceSettings {
    AdviceSettings {
        from_m_per_s: recorded.range_min_speed,
        to_m_per_s: recorded.range_max_speed,
        band_tolerance: recorded.band_tolerance,
        resonance_margin: recorded.resonance_margin,
        ..*base
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::advice::advise_at;
    use crate::evaluate::OperatingPoint;
    use crate::params::Config;

    fn op(speed_m_per_s: f64, load_fraction: f64) -> OperatingPoint {
        OperatingPoint {
            speed_m_per_s,
            load_fraction,
        }
    }

    #[test]
    fn sweeps_once_per_load_and_matches_the_library() {
        let settings = AdviceSettings::default();
        let mut ev = Evaluator::new(Config::mr73()).expect("evaluator");
        let mut advisor = Advisor::new(settings);
        let mut last = None;
        for (i, p) in [op(10.0, 1.0), op(15.0, 1.0), op(15.0, 0.5), op(12.0, 0.5)]
            .into_iter()
            .enumerate()
        {
            let report = ev.evaluate(p).expect("evaluate");
            let decompositions = ev.decompositions();
            let msg = advisor
                .message(&mut ev, &report, Header::default())
                .expect("advice");
            // The sweep is at the report's load: it reuses the cached modal model.
            assert_eq!(ev.decompositions(), decompositions, "point {i}");
            assert_eq!(advisor.runs(), [1, 1, 2, 2][i], "point {i}");
            let mut fresh = Evaluator::new(Config::mr73()).expect("evaluator");
            let want = advise_at(&mut fresh, p, &settings).expect("advise_at");
            assert_eq!(
                msg,
                crate::engine::convert::advice(Header::default(), &want)
            );
            // What `replay --check` rebuilds from the message alone.
            assert_eq!(settings_of(&msg, &AdviceSettings::default()), settings);
            last = Some(msg);
        }
        let msg = last.expect("a message");
        assert_eq!((msg.current_speed, msg.load_fraction), (12.0, 0.5));
        assert!(advisor.last_sweep().is_some());
    }
}
