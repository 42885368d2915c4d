//! Speed advice: for the current passenger load, the speed band within the operating range
//! that minimises the predicted Wk-weighted vertical rms at the operator point, and a resonance
//! warning when the wheel rotation frequency f_w = v/(2πr), or one of its harmonics k·f_w, is
//! within a margin of a lightly damped mode below 20 Hz.
//!
//! Pure library: [`advise`] sweeps the range with one [`Evaluator`] (a speed change only
//! recombines excitation and response, model-notes "Response and metrics", so the sweep costs one modal model per
//! load), [`Advice::at_speed`] assesses the current speed against the sweep. The ROS node keeps the
//! [`Advice`] of its current load, re-runs [`advise`] on a load change, fills the current-speed
//! part from each evaluation's report with [`Advice::now_of`] (its advisor), and
//! publishes it as a `RideAdvice` message on `/ride/advice`; the CLI prints it
//! (`metro_ride advise`).
//!
//! **The band.** The range is swept at `step_m_per_s`. Speeds where the resonance warning fires
//! are excluded. From the warning-free speed with the lowest predicted rms, the band grows to
//! both sides while the speeds stay warning-free and their rms stays within `band_tolerance`
//! (default 10 %) of that minimum. So the band never contains a speed at which k·f_w is within
//! the margin of a lightly damped mode.
//!
//! **The warning.** A mode is lightly damped when ζ ≤ `max_damping_ratio` (default 0.1: its
//! resonance amplifies a line input more than 5×, Q = 1/(2ζ)) and f_n ≤ `max_mode_hz` (20 Hz, the
//! top of the comfort band). The warning fires when |k·f_w − f_n| ≤ `margin`·f_n for some
//! k ≤ `harmonics` (default margin 5 %, k = 1, 2: the out-of-roundness and unbalance lines are
//! strongest at f_w and 2f_w). The nearest such pair (smallest relative detuning) is reported.

use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint, RideReport};
use crate::modal::Mode;
use crate::units::KMH_PER_M_PER_S;
use serde::Serialize;
use std::f64::consts::PI;

#[derive(Debug, thiserror::Error)]
pub enum AdviceError {
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    #[error("advice settings: {0}")]
    Settings(String),
}

/// What the advice searches and when it warns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AdviceSettings {
    /// Lowest speed of the operating range, m/s (default 30 km/h).
    pub from_m_per_s: f64,
    /// Highest speed of the operating range, m/s (default 80 km/h).
    pub to_m_per_s: f64,
    /// Sweep step, m/s (default 0.5 km/h).
    pub step_m_per_s: f64,
    /// The band keeps speeds whose rms is at most (1 + this) × the minimum (default 0.1).
    pub band_tolerance: f64,
    /// Relative frequency margin of the resonance warning (default 0.05).
    pub resonance_margin: f64,
    /// Wheel harmonics k·f_w checked, k = 1..=harmonics (default 2).
    pub harmonics: usize,
    /// Modes with ζ up to this are lightly damped (default 0.1).
    pub max_damping_ratio: f64,
    /// Only modes up to this frequency, Hz (default 20).
    pub max_mode_hz: f64,
}

impl Default for AdviceSettings {
    fn default() -> Self {
        AdviceSettings {
            from_m_per_s: 30.0 / KMH_PER_M_PER_S,
            to_m_per_s: 80.0 / KMH_PER_M_PER_S,
            step_m_per_s: 0.5 / KMH_PER_M_PER_S,
            band_tolerance: 0.1,
            resonance_margin: 0.05,
            harmonics: 2,
            max_damping_ratio: 0.1,
            max_mode_hz: 20.0,
        }
    }
}

impl AdviceSettings {
    pub fn validate(&self) -> Result<(), AdviceError> {
        let bad = |m: &str| Err(AdviceError::Settings(m.into()));
        let (a, b) = (self.from_m_per_s, self.to_m_per_s);
        if !(a.is_finite() && b.is_finite() && a > 0.0 && b >= a) {
            return bad("need 0 < from <= to (m/s)");
        }
        if !(self.step_m_per_s.is_finite() && self.step_m_per_s > 0.0) {
            return bad("step must be > 0");
        }
        if (b - a) / self.step_m_per_s > 100_000.0 {
            return bad("too many speeds: increase the step");
        }
        if !(self.band_tolerance.is_finite() && self.band_tolerance >= 0.0) {
            return bad("band tolerance must be >= 0");
        }
        if !(self.resonance_margin.is_finite() && self.resonance_margin >= 0.0) {
            return bad("resonance margin must be >= 0");
        }
        if self.harmonics == 0 {
            return bad("harmonics must be >= 1");
        }
        if !(self.max_damping_ratio.is_finite() && self.max_mode_hz.is_finite()) {
            return bad("max damping ratio and max mode frequency must be finite");
        }
        Ok(())
    }

    /// The swept speeds: from, from + step, …, and `to` itself.
    pub fn speeds(&self) -> Vec<f64> {
        let n = ((self.to_m_per_s - self.from_m_per_s) / self.step_m_per_s + 1e-9).floor() as usize;
        let mut out: Vec<f64> = (0..=n)
            .map(|i| self.from_m_per_s + i as f64 * self.step_m_per_s)
            .collect();
        if out
            .last()
            .is_some_and(|v| (self.to_m_per_s - v) > 1e-9 * self.to_m_per_s)
        {
            out.push(self.to_m_per_s);
        }
        out
    }
}

/// A wheel harmonic near a lightly damped mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resonance {
    /// k of k·f_w.
    pub harmonic: usize,
    /// 1-based mode number (frequency order).
    pub mode: usize,
    pub label: String,
    pub natural_frequency_hz: f64,
    pub damping_ratio: f64,
    /// k·f_w, Hz.
    pub excitation_hz: f64,
    /// k·f_w / f_n − 1.
    pub detuning: f64,
}

/// The nearest lightly damped mode within the margin of a wheel harmonic at `wheel_frequency_hz`.
pub fn resonance_at(
    modes: &[Mode],
    wheel_frequency_hz: f64,
    settings: &AdviceSettings,
) -> Option<Resonance> {
    let mut best: Option<Resonance> = None;
    for (i, m) in modes.iter().enumerate() {
        if m.damping_ratio > settings.max_damping_ratio
            || m.natural_frequency_hz > settings.max_mode_hz
        {
            continue;
        }
        for k in 1..=settings.harmonics {
            let f = k as f64 * wheel_frequency_hz;
            let detuning = f / m.natural_frequency_hz - 1.0;
            if detuning.abs() <= settings.resonance_margin
                && best
                    .as_ref()
                    .is_none_or(|b| detuning.abs() < b.detuning.abs())
            {
                best = Some(Resonance {
                    harmonic: k,
                    mode: i + 1,
                    label: m.label.clone(),
                    natural_frequency_hz: m.natural_frequency_hz,
                    damping_ratio: m.damping_ratio,
                    excitation_hz: f,
                    detuning,
                });
            }
        }
    }
    best
}

/// A speed where k·f_w equals a lightly damped mode: v* = 2πr·f_n/k.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResonanceSpeed {
    pub speed_m_per_s: f64,
    pub harmonic: usize,
    pub mode: usize,
    pub label: String,
    pub natural_frequency_hz: f64,
    pub damping_ratio: f64,
}

/// One point of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedPoint {
    pub speed_m_per_s: f64,
    /// Predicted Wk-weighted vertical rms at the operator point, m/s².
    pub weighted_vertical_rms: f64,
    /// The resonance warning fires here.
    pub warning: bool,
}

/// The advice at the current speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Now {
    pub speed_m_per_s: f64,
    pub wheel_frequency_hz: f64,
    /// Predicted weighted vertical rms now, m/s².
    pub weighted_vertical_rms: f64,
    /// True when the current speed is inside the recommended band.
    pub in_band: bool,
    /// The mode being excited, if the warning fires.
    pub resonance: Option<Resonance>,
}

/// The speed advice for one load.
#[derive(Debug, Clone, Serialize)]
pub struct Advice {
    pub load_fraction: f64,
    pub settings: AdviceSettings,
    /// Recommended band, m/s.
    pub band_min_m_per_s: f64,
    pub band_max_m_per_s: f64,
    /// The swept point with the lowest predicted rms inside the band.
    pub best: SpeedPoint,
    /// The highest predicted rms inside the band, m/s².
    pub band_max_rms: f64,
    /// False when every swept speed warned (the band is then the single lowest speed point).
    pub warning_free: bool,
    /// Speeds in the range where a checked harmonic meets a lightly damped mode exactly.
    pub resonance_speeds: Vec<ResonanceSpeed>,
    pub sweep: Vec<SpeedPoint>,
    /// Filled by [`advise_at`] (see [`Advice::at_speed`]).
    pub now: Option<Now>,
    #[serde(skip)]
    modes: Vec<Mode>,
    #[serde(skip)]
    wheel_circumference_m: f64,
}

impl Advice {
    pub fn contains(&self, speed_m_per_s: f64) -> bool {
        (self.band_min_m_per_s..=self.band_max_m_per_s).contains(&speed_m_per_s)
    }

    /// f_w at `speed_m_per_s`, Hz.
    pub fn wheel_frequency_hz(&self, speed_m_per_s: f64) -> f64 {
        speed_m_per_s / self.wheel_circumference_m
    }

    /// The resonance warning at `speed_m_per_s` (the load's modes, this advice's settings).
    pub fn resonance(&self, speed_m_per_s: f64) -> Option<Resonance> {
        resonance_at(
            &self.modes,
            self.wheel_frequency_hz(speed_m_per_s),
            &self.settings,
        )
    }

    /// The assessment at the current speed: predicted rms (one speed-only evaluation) and the
    /// excited mode, if any. `evaluator` must hold the same configuration as for [`advise`].
    pub fn at_speed(
        &self,
        evaluator: &mut Evaluator,
        speed_m_per_s: f64,
    ) -> Result<Now, AdviceError> {
        let report = evaluator.evaluate(OperatingPoint {
            speed_m_per_s,
            load_fraction: self.load_fraction,
        })?;
        Ok(self.now_of(&report))
    }

    /// The assessment at the operating point of a report already evaluated (the node's way:
    /// no second evaluation). The report should be at this advice's load; its speed, wheel
    /// frequency and weighted vertical rms are taken as they are.
    pub fn now_of(&self, report: &RideReport) -> Now {
        let speed_m_per_s = report.operating_point.speed_m_per_s;
        Now {
            speed_m_per_s,
            wheel_frequency_hz: report.wheel_frequency_hz,
            weighted_vertical_rms: report.vertical.weighted.total,
            in_band: self.contains(speed_m_per_s),
            resonance: self.resonance(speed_m_per_s),
        }
    }
}

/// Sweeps the operating range at `load` and picks the band (see the module documentation).
pub fn advise(
    evaluator: &mut Evaluator,
    load: f64,
    settings: &AdviceSettings,
) -> Result<Advice, AdviceError> {
    settings.validate()?;
    let radius = evaluator.config().vehicle.tyre.radius_m;
    let circumference = 2.0 * PI * radius;
    let modes: Vec<Mode> = evaluator.modes(load)?.to_vec();
    let mut sweep = Vec::new();
    for v in settings.speeds() {
        let report = evaluator.evaluate(OperatingPoint {
            speed_m_per_s: v,
            load_fraction: load,
        })?;
        sweep.push(SpeedPoint {
            speed_m_per_s: v,
            weighted_vertical_rms: report.vertical.weighted.total,
            warning: resonance_at(&modes, v / circumference, settings).is_some(),
        });
    }
    let min_of = |points: &mut dyn Iterator<Item = (usize, &SpeedPoint)>| {
        points
            .min_by(|a, b| {
                a.1.weighted_vertical_rms
                    .total_cmp(&b.1.weighted_vertical_rms)
            })
            .map(|(i, _)| i)
    };
    let free = min_of(&mut sweep.iter().enumerate().filter(|(_, p)| !p.warning));
    let warning_free = free.is_some();
    let centre = match free.or_else(|| min_of(&mut sweep.iter().enumerate())) {
        Some(i) => i,
        None => return Err(AdviceError::Settings("empty speed range".into())),
    };
    let limit = sweep[centre].weighted_vertical_rms * (1.0 + settings.band_tolerance);
    let keep = |p: &SpeedPoint| !p.warning && p.weighted_vertical_rms <= limit;
    let (mut lo, mut hi) = (centre, centre);
    if warning_free {
        while lo > 0 && keep(&sweep[lo - 1]) {
            lo -= 1;
        }
        while hi + 1 < sweep.len() && keep(&sweep[hi + 1]) {
            hi += 1;
        }
    }
    let band_max_rms = sweep[lo..=hi]
        .iter()
        .map(|p| p.weighted_vertical_rms)
        .fold(0.0, f64::max);
    let mut resonance_speeds = Vec::new();
    for (i, m) in modes.iter().enumerate() {
        if m.damping_ratio > settings.max_damping_ratio
            || m.natural_frequency_hz > settings.max_mode_hz
        {
            continue;
        }
        for k in 1..=settings.harmonics {
            let v = circumference * m.natural_frequency_hz / k as f64;
            if (settings.from_m_per_s..=settings.to_m_per_s).contains(&v) {
                resonance_speeds.push(ResonanceSpeed {
                    speed_m_per_s: v,
                    harmonic: k,
                    mode: i + 1,
                    label: m.label.clone(),
                    natural_frequency_hz: m.natural_frequency_hz,
                    damping_ratio: m.damping_ratio,
                });
            }
        }
    }
    resonance_speeds.sort_by(|a, b| a.speed_m_per_s.total_cmp(&b.speed_m_per_s));
    Ok(Advice {
        load_fraction: load,
        settings: *settings,
        band_min_m_per_s: sweep[lo].speed_m_per_s,
        band_max_m_per_s: sweep[hi].speed_m_per_s,
        best: sweep[centre],
        band_max_rms,
        warning_free,
        resonance_speeds,
        sweep,
        now: None,
        modes,
        wheel_circumference_m: circumference,
    })
}

/// [`advise`] at `op.load_fraction`, with the assessment at `op.speed_m_per_s` filled in.
pub fn advise_at(
    evaluator: &mut Evaluator,
    op: OperatingPoint,
    settings: &AdviceSettings,
) -> Result<Advice, AdviceError> {
    let mut advice = advise(evaluator, op.load_fraction, settings)?;
    advice.now = Some(advice.at_speed(evaluator, op.speed_m_per_s)?);
    Ok(advice)
}
