//! ISO 2631-1 metrics of one axis's weighted signal over an evaluation window.
//!
//! Second link of the meter: `stream` hands every counted weighted sample a_w (with the step
//! dt it stands for) to a [`WindowAccumulator`] and a [`RunningRms`]; closing the window turns
//! the sums into [`AxisMetrics`]. Definitions (ISO 2631-1:1997):
//! - weighted rms a_w = (1/T ∫ a_w² dt)^½ (6.1, eq. 1), T the counted samples' time;
//! - running rms, τ = 1 s: linear (6.3.1, eq. 2), a sliding mean of a_w² over the last τ
//!   (zero before the first sample, as a meter switched on then), and exponential (eq. 3),
//!   ms ← ms·e^{−dt/τ} + a_w²·(1 − e^{−dt/τ});
//! - MTVV = the maximum of the running rms in the window (eq. 4), for both kinds;
//! - VDV = (∫ a_w⁴ dt)^¼ (6.3.2, eq. 5), the sum over samples times dt;
//! - MSDV = (∫ a_f² dt)^½ of the Wf-weighted vertical signal (Annex D, D.2);
//! - crest factor = max|a_w| / a_w (6.2.1);
//! - the 6.3.3 checks MTVV/a_w > 1.5 and VDV/(a_w·T^¼) > 1.75: either one says the basic
//!   method underestimates and the additional method's values (MTVV, VDV) are to be reported.

use serde::{Deserialize, Serialize};

/// τ of the running rms, s (ISO 2631-1 6.3.1, "integration time ... 1 s").
pub const RUNNING_RMS_TIME_S: f64 = 1.0;
/// ISO 2631-1 6.3.3: MTVV/a_w above this calls for the additional method.
pub const MTVV_RATIO_LIMIT: f64 = 1.5;
/// ISO 2631-1 6.3.3: VDV/(a_w·T^¼) above this calls for the additional method.
pub const VDV_RATIO_LIMIT: f64 = 1.75;
/// ISO 2631-1 6.2.1: a crest factor above 9 may make the basic method insufficient.
pub const CREST_FACTOR_LIMIT: f64 = 9.0;

/// The 1 s running rms of one axis (linear and exponential), carried across windows.
#[derive(Debug, Clone)]
pub struct RunningRms {
    squares: Vec<f64>,
    next: usize,
    sum: f64,
    exponential_ms: f64,
    decay: f64,
}

impl RunningRms {
    /// A running rms for samples `period_s` apart (τ/period rounded, at least one sample).
    pub fn new(period_s: f64) -> RunningRms {
        let len = (RUNNING_RMS_TIME_S / period_s).round().max(1.0) as usize;
        RunningRms {
            squares: vec![0.0; len],
            next: 0,
            sum: 0.0,
            exponential_ms: 0.0,
            decay: (-period_s / RUNNING_RMS_TIME_S).exp(),
        }
    }

    /// Adds a_w²; returns the running rms values after it.
    #[inline]
    pub fn push(&mut self, square: f64) -> RunningValues {
        let old = std::mem::replace(&mut self.squares[self.next], square);
        self.sum += square - old;
        self.next += 1;
        if self.next == self.squares.len() {
            self.next = 0;
            // The add-subtract sum drifts by rounding; once per τ it is summed afresh.
            self.sum = self.squares.iter().sum();
        }
        self.exponential_ms = self.exponential_ms * self.decay + square * (1.0 - self.decay);
        self.values()
    }

    pub fn values(&self) -> RunningValues {
        RunningValues {
            linear: (self.sum.max(0.0) / self.squares.len() as f64).sqrt(),
            exponential: self.exponential_ms.sqrt(),
        }
    }
}

/// The running rms now, m/s² or rad/s².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunningValues {
    pub linear: f64,
    pub exponential: f64,
}

/// Sums over one axis's counted samples in the current window.
#[derive(Debug, Clone, Default)]
pub struct WindowAccumulator {
    count: u64,
    duration_s: f64,
    square_time: f64,
    fourth_time: f64,
    peak: f64,
    mtvv: f64,
    mtvv_exponential: f64,
    last: Option<RunningValues>,
    sickness_square_time: Option<f64>,
}

/// ISO 2631-1 6.3.3 and 6.2.1 on one axis's window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdditionalMethodChecks {
    /// MTVV/a_w (None when a_w = 0).
    pub mtvv_ratio: Option<f64>,
    /// VDV/(a_w·T^¼) (None when a_w = 0).
    pub vdv_ratio: Option<f64>,
    pub crest_factor_above_9: bool,
    /// MTVV/a_w > 1.5 or VDV/(a_w·T^¼) > 1.75: report MTVV and VDV besides a_w.
    pub additional_method_required: bool,
}

/// One axis's metrics over a window (m/s² for vertical, rad/s² for roll and pitch).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisMetrics {
    pub sample_count: u64,
    /// Σ dt over the counted samples, s.
    pub duration_s: f64,
    pub weighted_rms: f64,
    /// Maximum of the linear 1 s running rms.
    pub mtvv: f64,
    /// Maximum of the exponential 1 s running rms.
    pub mtvv_exponential: f64,
    /// The running rms at the window's last sample.
    pub running_rms_at_end: RunningValues,
    /// m/s^1.75 (rad/s^1.75).
    pub vdv: f64,
    /// m/s^1.5, vertical only (Wf weighting).
    pub msdv: Option<f64>,
    pub peak: f64,
    /// Peak over weighted rms (None when a_w = 0).
    pub crest_factor: Option<f64>,
    pub checks: AdditionalMethodChecks,
}

impl WindowAccumulator {
    /// One counted weighted sample `a_w` standing for `dt_s`, with the running rms after it.
    #[inline]
    pub fn push(&mut self, a_w: f64, dt_s: f64, running: RunningValues) {
        let sq = a_w * a_w;
        self.count += 1;
        self.duration_s += dt_s;
        self.square_time += sq * dt_s;
        self.fourth_time += sq * sq * dt_s;
        self.peak = self.peak.max(a_w.abs());
        self.mtvv = self.mtvv.max(running.linear);
        self.mtvv_exponential = self.mtvv_exponential.max(running.exponential);
        self.last = Some(running);
    }

    /// The Wf-weighted vertical sample of the same step, for the MSDV.
    #[inline]
    pub fn push_sickness(&mut self, a_f: f64, dt_s: f64) {
        *self.sickness_square_time.get_or_insert(0.0) += a_f * a_f * dt_s;
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    /// The window's metrics; `None` when no sample was counted (an absent axis, never a stale
    /// value).
    pub fn finish(&self) -> Option<AxisMetrics> {
        let last = self.last?;
        let t = self.duration_s;
        let rms = (self.square_time / t).sqrt();
        let vdv = self.fourth_time.powf(0.25);
        let ratio = |x: f64| (rms > 0.0).then(|| x / rms);
        let mtvv_ratio = ratio(self.mtvv);
        let vdv_ratio = ratio(vdv / t.powf(0.25));
        let crest_factor = ratio(self.peak);
        let exceeded = mtvv_ratio.is_some_and(|r| r > MTVV_RATIO_LIMIT)
            || vdv_ratio.is_some_and(|r| r > VDV_RATIO_LIMIT);
        Some(AxisMetrics {
            sample_count: self.count,
            duration_s: t,
            weighted_rms: rms,
            mtvv: self.mtvv,
            mtvv_exponential: self.mtvv_exponential,
            running_rms_at_end: last,
            vdv,
            msdv: self.sickness_square_time.map(f64::sqrt),
            peak: self.peak,
            crest_factor,
            checks: AdditionalMethodChecks {
                mtvv_ratio,
                vdv_ratio,
                crest_factor_above_9: crest_factor.is_some_and(|c| c > CREST_FACTOR_LIMIT),
                additional_method_required: exceeded,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sinusoid of amplitude A over whole periods, fed directly as a_w (no filter): the
    /// discrete sums are exact to rounding for ≥ 3 samples per period, so 1e-9 relative.
    fn sinusoid(a: f64, f: f64, rate: f64, seconds: f64) -> AxisMetrics {
        let dt = 1.0 / rate;
        let mut running = RunningRms::new(dt);
        let mut acc = WindowAccumulator::default();
        let n = (seconds * rate).round() as usize;
        for i in 0..n {
            let x = a * (std::f64::consts::TAU * f * i as f64 * dt).sin();
            let r = running.push(x * x);
            acc.push(x, dt, r);
        }
        acc.finish().expect("samples were counted")
    }

    #[test]
    fn sinusoid_rms_vdv_crest_and_mtvv() {
        let (a, f, t) = (0.7, 5.0, 20.0);
        let m = sinusoid(a, f, 1000.0, t);
        let rms = a / 2f64.sqrt();
        assert!(
            (m.weighted_rms / rms - 1.0).abs() < 1e-9,
            "{}",
            m.weighted_rms
        );
        // ∫ sin⁴ over whole periods = 3T/8.
        let vdv = a * (3.0 * t / 8.0).powf(0.25);
        assert!((m.vdv / vdv - 1.0).abs() < 1e-9, "{} vs {vdv}", m.vdv);
        // Crest factor √2: the samples hit the peak exactly (f·4 divides the rate).
        let cf = m.crest_factor.unwrap();
        assert!((cf - 2f64.sqrt()).abs() < 1e-9, "{cf}");
        // A full 1 s window of whole periods holds exactly the rms.
        assert!((m.mtvv / rms - 1.0).abs() < 1e-9, "{}", m.mtvv);
        // The exponential average ripples at 2f around the rms: ripple amplitude
        // (1/τ)/(2·2πf) relative = 1/(4π·5) ≈ 1.6 % in ms, 0.8 % in rms.
        assert!(
            (m.mtvv_exponential / rms - 1.0).abs() < 0.01,
            "{}",
            m.mtvv_exponential
        );
        assert!(!m.checks.additional_method_required);
        // VDV/(a_w T^¼) of a sinusoid is (3/8)^¼·√2 = 1.107.
        let vr = m.checks.vdv_ratio.unwrap();
        assert!((vr - (3.0f64 / 8.0).powf(0.25) * 2f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn empty_window_is_absent_not_zero() {
        assert!(WindowAccumulator::default().finish().is_none());
    }

    #[test]
    fn zero_signal_has_no_ratios() {
        let m = sinusoid(0.0, 5.0, 100.0, 2.0);
        assert_eq!(m.weighted_rms, 0.0);
        assert!(m.crest_factor.is_none() && m.checks.mtvv_ratio.is_none());
        assert!(!m.checks.additional_method_required);
    }

    /// A 1 s burst of amplitude A in 59 s of silence: MTVV = A/√2 (one window holds it all),
    /// a_w = A/√2·√(1/60), so MTVV/a_w = √60 = 7.75 > 1.5: the additional method is required.
    #[test]
    fn burst_trips_the_mtvv_check() {
        let (rate, a, f) = (500.0, 1.2, 10.0);
        let dt = 1.0 / rate;
        let mut running = RunningRms::new(dt);
        let mut acc = WindowAccumulator::default();
        for i in 0..(60.0 * rate) as usize {
            let t = i as f64 * dt;
            let x = if (30.0..31.0).contains(&t) {
                a * (std::f64::consts::TAU * f * t).sin()
            } else {
                0.0
            };
            acc.push(x, dt, running.push(x * x));
        }
        let m = acc.finish().unwrap();
        let mtvv = a / 2f64.sqrt();
        // Whole periods in the 500-sample window: exact to rounding.
        assert!((m.mtvv / mtvv - 1.0).abs() < 1e-9, "{} vs {mtvv}", m.mtvv);
        let ratio = m.checks.mtvv_ratio.unwrap();
        assert!((ratio - 60f64.sqrt()).abs() < 1e-6, "{ratio}");
        assert!(m.checks.additional_method_required);
    }
}
