//! ISO 2631-1 / ISO 8041 frequency weightings as exact analog filters.
//!
//! First link of `weighting` → `metrics` → `class`: [`crate::comfort::metrics`]
//! multiplies the response PSDs by |W(f)|² and the deterministic line mean
//! squares by |W(f_k)|², so this module only answers "how much does the body
//! feel at f Hz".
//!
//! H(p) = K · Hh(p) · Hl(p) · Ht(p) · Hs(p) at p = j2πf with
//! - band limiting Hh = p²/(p² + pω1/Q1 + ω1²), Hl = ω2²/(p² + pω2/Q2 + ω2²), Q1 = Q2 = 1/√2;
//! - acceleration-velocity transition Ht = (1 + p/ω3)/(1 + p/(Q4ω4) + p²/ω4²);
//! - upward step Hs = (p² + pω5/Q5 + ω5²)/(p² + pω6/Q6 + ω6²), NOT squared.
//!   Hs tends to (ω5/ω6)² at low frequency and to 1 at high frequency; that is
//!   what puts Wk at ≈ 0.5 below 2 Hz and ≈ 1 at 4-12.5 Hz (ISO 2631-1 Table 3).
//!
//! The thesis (eq. 5.11, A.4) squares Hs and mixes up its normalisation; ISO's
//! form is the default. The thesis's own weighting, the ISO Hs squared
//! ([`Weighting::WkThesisEq511`], config `analysis.weighting: thesis_eq_5_11`),
//! is kept as a variant so its effect on the thesis's numbers can be shown
//! (docs/validation.md): below 2 Hz it halves Wk again, to ≈ 0.25.

use crate::params::WeightingScheme;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_1_SQRT_2, TAU};

/// The ISO frequency weightings used for ride comfort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Weighting {
    /// Vertical (z) whole-body vibration, seated/standing.
    Wk,
    /// Horizontal (x, y) whole-body vibration.
    Wd,
    /// Rotational (roll, pitch, yaw) vibration.
    We,
    /// Vertical vibration in rail vehicles (ISO 2631-4).
    Wb,
    /// Motion sickness, vertical (ISO 2631-1 Annex D): the MSDV weighting.
    Wf,
    /// Wk with its upward step Hs squared, as the thesis's eq. 5.11 prints it (not ISO).
    WkThesisEq511,
}

impl WeightingScheme {
    /// The weighting of vertical acceleration.
    pub fn vertical(self) -> Weighting {
        match self {
            WeightingScheme::Iso2631 => Weighting::Wk,
            WeightingScheme::ThesisEq511 => Weighting::WkThesisEq511,
        }
    }

    /// The weighting of roll and pitch acceleration.
    pub fn rotational(self) -> Weighting {
        Weighting::We
    }
}

/// Upward-step (jerk-proportional) stage; absent for Wd and We.
struct Step {
    f5: f64,
    q5: f64,
    f6: f64,
    q6: f64,
    /// How many times the stage enters H: 1 (ISO), 2 (the thesis's squared Hs).
    power: usize,
}

/// Filter parameters of ISO 8041 Table 3 (frequencies in Hz).
struct Params {
    f1: f64,
    f2: f64,
    /// `None` for Wf, whose a-v transition has no zero (f3 = ∞ in ISO 8041 Table 3).
    f3: Option<f64>,
    f4: f64,
    q4: f64,
    step: Option<Step>,
    gain: f64,
}

/// Butterworth quality factor of the band-limiting high and low pass.
const Q_BAND_LIMIT: f64 = FRAC_1_SQRT_2;

impl Weighting {
    /// All weightings, e.g. for tables.
    pub const ALL: [Weighting; 6] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::We,
        Weighting::Wb,
        Weighting::Wf,
        Weighting::WkThesisEq511,
    ];

    fn params(self) -> Params {
        match self {
            Weighting::Wk | Weighting::WkThesisEq511 => Params {
                f1: 0.4,
                f2: 100.0,
                f3: Some(12.5),
                f4: 12.5,
                q4: 0.63,
                step: Some(Step {
                    f5: 2.37,
                    q5: 0.91,
                    f6: 3.35,
                    q6: 0.91,
                    power: if self == Weighting::Wk { 1 } else { 2 },
                }),
                gain: 1.0,
            },
            Weighting::Wd => Params {
                f1: 0.4,
                f2: 100.0,
                f3: Some(2.0),
                f4: 2.0,
                q4: 0.63,
                step: None,
                gain: 1.0,
            },
            Weighting::We => Params {
                f1: 0.4,
                f2: 100.0,
                f3: Some(1.0),
                f4: 1.0,
                q4: 0.63,
                step: None,
                gain: 1.0,
            },
            Weighting::Wb => Params {
                f1: 0.4,
                f2: 100.0,
                f3: Some(16.0),
                f4: 16.0,
                q4: 0.55,
                step: Some(Step {
                    f5: 2.5,
                    q5: 0.9,
                    f6: 4.0,
                    q6: 0.95,
                    power: 1,
                }),
                gain: 1.024,
            },
            Weighting::Wf => Params {
                f1: 0.08,
                f2: 0.63,
                f3: None,
                f4: 0.25,
                q4: 0.86,
                step: Some(Step {
                    f5: 0.0625,
                    q5: 0.8,
                    f6: 0.1,
                    q6: 0.8,
                    power: 1,
                }),
                gain: 1.0,
            },
        }
    }

    /// The band-limiting corners f1 (high pass) and f2 (low pass) of ISO 8041 Table 3.
    pub fn band_limits(self) -> BandLimits {
        let p = self.params();
        BandLimits {
            high_pass_hz: p.f1,
            low_pass_hz: p.f2,
        }
    }

    /// |H(j2πf)|, the exact analog weighting magnitude (dimensionless).
    ///
    /// Even in f (real-coefficient filter), 0 at f = 0 (high pass) and at
    /// f = ±∞ (low pass); NaN in gives NaN out.
    pub fn magnitude(self, f_hz: f64) -> f64 {
        self.squared(f_hz).sqrt()
    }

    /// |H(j2πf)|², the factor applied to a PSD or a line mean square.
    pub fn squared(self, f_hz: f64) -> f64 {
        self.sections().squared(f_hz)
    }

    /// The filter as quadratic sections, for evaluating it at many frequencies.
    pub fn sections(self) -> Sections {
        let p = self.params();
        let (w1, w2) = (TAU * p.f1, TAU * p.f2);
        let w4 = TAU * p.f4;
        // Hs = (p² + pω5/Q5 + ω5²)/(p² + pω6/Q6 + ω6²): (ω5/ω6)² at DC, 1 at high f.
        let step = p.step.as_ref().map(|s| {
            let (w5, w6) = (TAU * s.f5, TAU * s.f6);
            (
                [[1.0, w5 / s.q5, w5 * w5], [1.0, w6 / s.q6, w6 * w6]],
                s.power,
            )
        });
        let (step_section, step_power) = step.unwrap_or_default();
        let sections = [
            // Hh = p²/(p² + pω1/Q1 + ω1²).
            [[1.0, 0.0, 0.0], [1.0, w1 / Q_BAND_LIMIT, w1 * w1]],
            // Hl = ω2²/(p² + pω2/Q2 + ω2²).
            [[0.0, 0.0, w2 * w2], [1.0, w2 / Q_BAND_LIMIT, w2 * w2]],
            [transition_numerator(p.f3, w4), [1.0, w4 / p.q4, w4 * w4]],
            step_section,
            // The squared Hs of eq. 5.11 is the same section twice.
            step_section,
        ];
        let count = 3 + step_power;
        Sections {
            gain_sq: p.gain * p.gain,
            sections,
            count,
        }
    }
}

/// Numerator of Ht = (1 + p/ω3)/(1 + p/(Q4ω4) + p²/ω4²) = (ω4²/ω3)(p + ω3)/(p² + pω4/Q4 + ω4²);
/// ω4² alone when f3 = ∞ (Wf).
fn transition_numerator(f3: Option<f64>, w4: f64) -> [f64; 3] {
    match f3 {
        Some(f3) => {
            let w3 = TAU * f3;
            let k = w4 * w4 / w3;
            [0.0, k, k * w3]
        }
        None => [0.0, 0.0, w4 * w4],
    }
}

/// The band-limiting corners of a weighting, Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandLimits {
    pub high_pass_hz: f64,
    pub low_pass_hz: f64,
}

/// One analog quadratic section num(p)/den(p), coefficients [a2, a1, a0] of p², p, 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic {
    pub num: [f64; 3],
    pub den: [f64; 3],
}

impl Quadratic {
    /// |num(j2πf)/den(j2πf)|² at a finite frequency.
    pub fn squared(&self, f_hz: f64) -> f64 {
        let at = Scaled::new(TAU * f_hz.abs());
        at.norm_sqr(self.num) / at.norm_sqr(self.den)
    }
}

/// A weighting as quadratic sections num(p)/den(p) in p = jω, coefficients [a2, a1, a0].
#[derive(Debug, Clone, Copy)]
pub struct Sections {
    gain_sq: f64,
    /// The first `count` are used (3, 4 with the upward step, 5 with it squared).
    sections: [[[f64; 3]; 2]; 5],
    count: usize,
}

impl Sections {
    /// The overall gain K of ISO 8041 Table 3.
    pub fn gain(&self) -> f64 {
        self.gain_sq.sqrt()
    }

    /// The sections in cascade order (band limits, a-v transition, upward step): the time-domain
    /// meter discretises them one by one.
    pub fn quadratics(&self) -> impl Iterator<Item = Quadratic> + '_ {
        self.sections[..self.count]
            .iter()
            .map(|&[num, den]| Quadratic { num, den })
    }

    /// |H(j2πf)|² as one ratio Π|num|²/Π|den|²: the metric weights need it on thousands of
    /// grid points per load, and this takes no square root and a single division.
    pub fn squared(&self, f_hz: f64) -> f64 {
        let f = f_hz.abs();
        if f.is_infinite() {
            return 0.0;
        }
        let at = Scaled::new(TAU * f);
        let (mut num, mut den) = (self.gain_sq, 1.0);
        for &[n, d] in &self.sections[..self.count] {
            num *= at.norm_sqr(n);
            den *= at.norm_sqr(d);
        }
        num / den
    }
}

/// p = jω with the quadratics scaled by 1/m², m = max(1, ω): (a2·p² + a1·p + a0)/m² keeps ω²
/// from overflowing at absurd frequencies, and the factor cancels between the numerators and
/// denominators (one of each per section). The denominators are damped (Q > 0, ω_i > 0), so
/// never zero.
struct Scaled {
    /// ω/m.
    x: f64,
    /// 1/m.
    inv_m: f64,
}

impl Scaled {
    fn new(omega: f64) -> Scaled {
        let m = omega.max(1.0);
        Scaled {
            x: omega / m,
            inv_m: 1.0 / m,
        }
    }

    /// |a2·p² + a1·p + a0|²/m⁴.
    fn norm_sqr(&self, [a2, a1, a0]: [f64; 3]) -> f64 {
        let re = a0 * self.inv_m * self.inv_m - a2 * self.x * self.x;
        let im = a1 * self.x * self.inv_m;
        re * re + im * im
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 8041-1 Annex B design values are given to 4 significant figures;
    /// 0.1 % relative is the acceptance tolerance.
    fn assert_rel(w: Weighting, f: f64, expected: f64) {
        let got = w.magnitude(f);
        let rel = (got - expected).abs() / expected;
        assert!(
            rel < 1e-3,
            "{w:?}({f} Hz) = {got}, ISO 8041 {expected}, rel {rel}"
        );
    }

    #[test]
    fn iso_8041_annex_b_design_values() {
        // True one-third-octave centres f = 10^(n/10).
        assert_rel(Weighting::Wk, 10f64.powf(0.8), 1.054);
        assert_rel(Weighting::Wd, 1.0, 1.011);
        assert_rel(Weighting::We, 10f64.powf(0.9), 0.1263);
        assert_rel(Weighting::Wb, 1.0, 0.3853);
    }

    #[test]
    fn iso_2631_table_3_wk_at_nominal_frequencies() {
        // Table 3 lists factors to 3 decimals: 0.001 absolute.
        let table = [
            (1.0, 0.482),
            (2.0, 0.531),
            (4.0, 0.967),
            (8.0, 1.036),
            (16.0, 0.768),
        ];
        for (f, expected) in table {
            let got = Weighting::Wk.magnitude(f);
            assert!(
                (got - expected).abs() < 1e-3,
                "Wk({f} Hz) = {got}, Table 3 {expected}"
            );
        }
    }

    #[test]
    fn weightings_vanish_outside_the_band_limits() {
        for w in Weighting::ALL {
            assert!(w.magnitude(1e-4) < 1e-6, "{w:?} at 1e-4 Hz");
            assert!(w.magnitude(1e6) < 1e-6, "{w:?} at 1 MHz");
            assert_eq!(w.magnitude(0.0), 0.0);
            assert_eq!(w.magnitude(f64::INFINITY), 0.0);
            let far = w.magnitude(1e300);
            assert!(far.is_finite() && far < 1e-100, "{w:?} at 1e300 Hz = {far}");
        }
    }

    #[test]
    fn wk_falls_monotonically_towards_both_ends() {
        let w = Weighting::Wk;
        assert!(w.magnitude(0.01) < w.magnitude(0.1));
        assert!(w.magnitude(0.1) < w.magnitude(0.4));
        assert!(w.magnitude(100.0) < w.magnitude(50.0));
        assert!(w.magnitude(1000.0) < w.magnitude(100.0));
    }

    #[test]
    fn magnitude_is_even_and_propagates_nan() {
        assert_eq!(Weighting::Wk.magnitude(-6.3), Weighting::Wk.magnitude(6.3));
        assert!(Weighting::We.magnitude(f64::NAN).is_nan());
    }

    /// The module doc's H(p) evaluated directly in complex arithmetic (Wk's parameters):
    /// an independent check of the squared-section products.
    #[test]
    fn squared_matches_the_complex_transfer_function() {
        use num_complex::Complex64;
        let q1 = FRAC_1_SQRT_2;
        let [w1, w2, w3, w4, w5, w6] = [0.4, 100.0, 12.5, 12.5, 2.37, 3.35].map(|f| TAU * f);
        for f in [0.3, 1.0, 2.7, 5.0, 11.0, 40.0] {
            let p = Complex64::new(0.0, TAU * f);
            let hh = p * p / (p * p + p * w1 / q1 + w1 * w1);
            let hl = w2 * w2 / (p * p + p * w2 / q1 + w2 * w2);
            let ht = (1.0 + p / w3) / (1.0 + p / (0.63 * w4) + p * p / (w4 * w4));
            let hs = (p * p + p * w5 / 0.91 + w5 * w5) / (p * p + p * w6 / 0.91 + w6 * w6);
            let expected = (hh * hl * ht * hs).norm_sqr();
            let got = Weighting::Wk.squared(f);
            assert!(
                (got - expected).abs() <= 1e-13 * expected,
                "{f} Hz: {got} vs {expected}"
            );
            assert!((Weighting::Wk.magnitude(f) - expected.sqrt()).abs() <= 1e-13);
        }
    }

    /// Wf (ISO 8041 Table 3: 0.08/0.63 Hz band limits, Ht without zero at f4 0.25 Hz Q4 0.86,
    /// step 0.0625/0.1 Hz Q 0.8) against H(p) in complex arithmetic, and its sections' product.
    #[test]
    fn wf_matches_the_complex_transfer_function() {
        use num_complex::Complex64;
        let q1 = FRAC_1_SQRT_2;
        let [w1, w2, w4, w5, w6] = [0.08, 0.63, 0.25, 0.0625, 0.1].map(|f| TAU * f);
        let sections = Weighting::Wf.sections();
        for f in [0.05, 0.1, 0.2, 0.4, 1.0, 3.0] {
            let p = Complex64::new(0.0, TAU * f);
            let hh = p * p / (p * p + p * w1 / q1 + w1 * w1);
            let hl = w2 * w2 / (p * p + p * w2 / q1 + w2 * w2);
            let ht = 1.0 / (1.0 + p / (0.86 * w4) + p * p / (w4 * w4));
            let hs = (p * p + p * w5 / 0.8 + w5 * w5) / (p * p + p * w6 / 0.8 + w6 * w6);
            let expected = (hh * hl * ht * hs).norm_sqr();
            let got = Weighting::Wf.squared(f);
            assert!(
                (got - expected).abs() <= 1e-13 * expected,
                "{f} Hz: {got} vs {expected}"
            );
            let product: f64 = sections.quadratics().map(|q| q.squared(f)).product();
            let with_gain = product * sections.gain().powi(2);
            assert!(
                (with_gain - expected).abs() <= 1e-13 * expected,
                "{f} Hz sections"
            );
        }
        let limits = Weighting::Wf.band_limits();
        assert_eq!((limits.high_pass_hz, limits.low_pass_hz), (0.08, 0.63));
    }

    /// |Hs(j2πf)| of Wk by hand, in real arithmetic: the ratio of the two quadratics'
    /// moduli, √(((ω5² − ω²)² + (ωω5/Q5)²) / ((ω6² − ω²)² + (ωω6/Q6)²)).
    fn hand_upward_step(f: f64) -> f64 {
        let w = TAU * f;
        let (w5, w6, q) = (TAU * 2.37, TAU * 3.35, 0.91);
        let num = (w5 * w5 - w * w).powi(2) + (w * w5 / q).powi(2);
        let den = (w6 * w6 - w * w).powi(2) + (w * w6 / q).powi(2);
        (num / den).sqrt()
    }

    #[test]
    fn thesis_weighting_is_wk_with_the_upward_step_squared() {
        for f in [0.5, 1.0, 2.37, 3.35, 6.3, 16.0] {
            let hs = hand_upward_step(f);
            let iso = Weighting::Wk.magnitude(f);
            let thesis = Weighting::WkThesisEq511.magnitude(f);
            assert!(
                (thesis - iso * hs).abs() <= 1e-12 * iso,
                "{f} Hz: |W| {thesis} vs ISO {iso} × |Hs| {hs}"
            );
        }
        // At 1 Hz the hand value is |Hs| = √(43 795 / 183 998) = 0.4879, and ISO 2631-1 Table 3
        // lists Wk(1 Hz) = 0.482: the thesis's weighting is 0.482 × 0.488 = 0.235 there.
        assert!((hand_upward_step(1.0) - 0.4879).abs() < 1e-4);
        let at_1_hz = Weighting::WkThesisEq511.magnitude(1.0);
        assert!((at_1_hz - 0.235).abs() < 2e-3, "{at_1_hz}");
        // Far above f6 the step tends to 1, so both weightings meet (0.2 % at 80 Hz).
        let (iso, thesis) = (
            Weighting::Wk.magnitude(80.0),
            Weighting::WkThesisEq511.magnitude(80.0),
        );
        assert!((thesis / iso - 1.0).abs() < 3e-3, "{thesis} vs {iso}");
    }

    #[test]
    fn weighting_scheme_picks_the_vertical_weighting() {
        assert_eq!(WeightingScheme::default(), WeightingScheme::Iso2631);
        assert_eq!(WeightingScheme::Iso2631.vertical(), Weighting::Wk);
        assert_eq!(
            WeightingScheme::ThesisEq511.vertical(),
            Weighting::WkThesisEq511
        );
        for s in [WeightingScheme::Iso2631, WeightingScheme::ThesisEq511] {
            assert_eq!(s.rotational(), Weighting::We);
            let parsed: WeightingScheme = serde_yaml_ng::from_str(s.key()).expect("the key parses");
            assert_eq!(parsed, s);
        }
    }
}
