//! The ISO 8041-1 frequency weightings as time-domain filters at the sensor's rate.
//!
//! First link of the meter: `stream` feeds each axis's samples through a [`DigitalWeighting`]
//! and `metrics` accumulates what comes out. The analog cascade K·Hh·Hl·Ht·Hs is the one of
//! [`crate::comfort::weighting`] (its quadratic sections, so the parameters have one source);
//! each section becomes one digital biquad:
//! - poles by the matched z-transform z = e^{sT}: exact pole positions, no frequency warping;
//! - numerator by magnitude matching: |B(e^{jωT})|² is linear in three coefficients
//!   (B0, B1, B2 below), so B0 is set to match the analog DC gain exactly (the band-limiting high
//!   pass keeps its double zero at DC, which removes gravity), and B1, B2 minimise the relative
//!   squared-magnitude error of the whole cascade on 80 log-spaced frequencies from f1/4 to
//!   min(f2, 0.8·Nyquist); Gauss-Seidel passes over the sections fit each one against the
//!   analog cascade divided by the other sections' digital responses, and the best cascade of
//!   the passes (worst relative error on the fit points) is kept.
//!
//! For the rotational axes the input is the measured rate and the weighting is that of its
//! derivative, s·W(s) ([`Input::Rate`]): the factor s joins the a-v transition's numerator
//! (second order there, as that numerator is first order), so every section stays a biquad and
//! the derivative's zero at s = 0 maps, like the poles, to z = 1 exactly.
//!
//! With φ1 = sin²(ωT/2), φ0 = 1 − φ1, φ2 = 4φ0φ1 a biquad b0 + b1z⁻¹ + b2z⁻² has
//! |B|² = B0φ0 + B1φ1 + B2φ2 with B0 = (b0+b1+b2)², B1 = (b0−b1+b2)², B2 = −4b0b2; the inverse
//! map picks the minimum-phase numerator. docs/meter.md has the error tables.

use std::f64::consts::PI;

use super::MeterError;
use crate::comfort::weighting::{Quadratic, Weighting};

/// Frequencies the numerators are fitted on.
const FIT_POINTS: usize = 80;
/// Gauss-Seidel passes over the sections.
const FIT_PASSES: usize = 20;
/// The fitted (and guaranteed) band ends at this fraction of the Nyquist frequency.
pub const GUARANTEED_FRACTION_OF_NYQUIST: f64 = 0.8;
/// Rates the design accepts, Hz: below 1.25 Hz the guaranteed band (from 0.5 Hz to
/// 0.8·Nyquist) is empty. The top serves a 20 kHz sensor whose stamps are f64 seconds since
/// the epoch (quantised to 2.4e-7 s, 0.5 % of its period, so its learnt rate can read
/// 20.1 kHz), with the fit's rounding floor (4e-8 at 25 kHz) far inside the bound.
pub const RATE_RANGE_HZ: [f64; 2] = [1.25, 25_000.0];
/// Lower end of the guaranteed band, Hz: ISO 2631-1's range for health, comfort and perception
/// (0.5-80 Hz), and for motion sickness (Wf, 0.1-0.5 Hz; its fit reaches f2 = 0.63 Hz).
const BAND_LOW_HZ: f64 = 0.5;
const BAND_LOW_WF_HZ: f64 = 0.1;

/// What the filter's input is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// An acceleration sampled at the rate (m/s² or rad/s²).
    Acceleration,
    /// A sampled rate (rad/s), weighted as its derivative: s·W(s).
    Rate,
}

/// One digital second-order section, a0 = 1, run in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    pub b: [f64; 3],
    pub a1: f64,
    pub a2: f64,
}

/// A weighting discretised at one rate, with its running state.
#[derive(Debug, Clone)]
pub struct DigitalWeighting {
    weighting: Weighting,
    input: Input,
    rate_hz: f64,
    gain: f64,
    sections: Vec<Biquad>,
    state: Vec<[f64; 2]>,
}

/// φ0, φ1, φ2 at f for the sampling period.
#[derive(Debug, Clone, Copy)]
struct Phi {
    p0: f64,
    p1: f64,
    p2: f64,
}

impl Phi {
    fn at(f_hz: f64, rate_hz: f64) -> Phi {
        let p1 = (PI * f_hz / rate_hz).sin().powi(2);
        let p0 = 1.0 - p1;
        Phi {
            p0,
            p1,
            p2: 4.0 * p0 * p1,
        }
    }

    fn dot(self, c: [f64; 3]) -> f64 {
        c[0] * self.p0 + c[1] * self.p1 + c[2] * self.p2
    }
}

/// [B0, B1, B2] (or [A0, A1, A2]) of a section's coefficients.
fn squared_coefficients(c: [f64; 3]) -> [f64; 3] {
    [
        (c[0] + c[1] + c[2]).powi(2),
        (c[0] - c[1] + c[2]).powi(2),
        -4.0 * c[0] * c[2],
    ]
}

impl Biquad {
    /// |H(e^{j2πf/rate})|².
    fn squared(&self, phi: Phi) -> f64 {
        let a = squared_coefficients([1.0, self.a1, self.a2]);
        phi.dot(squared_coefficients(self.b)) / phi.dot(a)
    }

    /// Gain at DC.
    fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a1 + self.a2)
    }
}

/// Denominator 1 + a1 z⁻¹ + a2 z⁻² whose poles are e^{sT} of the analog den's roots.
fn matched_poles(den: [f64; 3], period_s: f64) -> (f64, f64) {
    let (b, c) = (den[1] / den[0], den[2] / den[0]);
    let disc = b * b - 4.0 * c;
    if disc < 0.0 {
        let (re, im) = (-0.5 * b, 0.5 * (-disc).sqrt());
        let r = (re * period_s).exp();
        (-2.0 * r * (im * period_s).cos(), r * r)
    } else {
        let (r1, r2) = (0.5 * (-b + disc.sqrt()), 0.5 * (-b - disc.sqrt()));
        let (z1, z2) = ((r1 * period_s).exp(), (r2 * period_s).exp());
        (-(z1 + z2), z1 * z2)
    }
}

/// The minimum-phase numerator with |B|² coefficients [B0, B1, B2]; rounding can leave B1 or
/// the discriminant a hair below zero where the exact value is zero (a double zero at z = ±1).
fn numerator(sq: [f64; 3]) -> [f64; 3] {
    let (r0, r1) = (sq[0].max(0.0).sqrt(), sq[1].max(0.0).sqrt());
    let w = 0.5 * (r0 + r1);
    let b0 = 0.5 * (w + (w * w + sq[2]).max(0.0).sqrt());
    [b0, 0.5 * (r0 - r1), w - b0]
}

/// Index of the a-v transition Ht among [`crate::comfort::weighting::Sections::quadratics`]
/// (cascade order: high pass, low pass, transition, upward step).
const TRANSITION_SECTION: usize = 2;

/// p·q(p): a first-order numerator [0, a1, a0] becomes [a1, a0, 0]; None if it is second order.
fn times_p(q: Quadratic) -> Option<Quadratic> {
    let [a2, a1, a0] = q.num;
    (a2 == 0.0).then_some(Quadratic {
        num: [a1, a0, 0.0],
        den: q.den,
    })
}

/// Log-spaced fit frequencies from f1/4 to min(f2, 0.8·Nyquist).
fn fit_frequencies(weighting: Weighting, rate_hz: f64) -> Vec<f64> {
    let limits = weighting.band_limits();
    let lo = 0.25 * limits.high_pass_hz;
    let hi = limits
        .low_pass_hz
        .min(GUARANTEED_FRACTION_OF_NYQUIST * 0.5 * rate_hz);
    let ratio = (hi / lo).ln() / (FIT_POINTS - 1) as f64;
    (0..FIT_POINTS)
        .map(|i| lo * (ratio * i as f64).exp())
        .collect()
}

/// Least squares B1, B2 (B0 fixed) of a section so that its |H|² over the fit points matches
/// `target` in relative terms: B1φ1 + B2φ2 = (B1 + 4B2)φ1 − 4B2φ1², so the columns φ1/t and
/// φ1²/t (t = target·|A|²) against 1 − B0φ0/t, solved by Gram-Schmidt (the normal equations
/// square a condition number that reaches 1e12 at 1 kHz).
fn fit_numerator(q: &Quadratic, poles: (f64, f64), points: &[(Phi, f64)]) -> Option<[f64; 3]> {
    let a = squared_coefficients([1.0, poles.0, poles.1]);
    if q.num[1] == 0.0 && q.num[2] == 0.0 {
        return fit_high_pass_gain(a, points);
    }
    let b0_sq = dc_target(q, poles);
    let rows: Vec<[f64; 3]> = points
        .iter()
        .map(|&(phi, target)| {
            let t = target * phi.dot(a);
            [phi.p1 / t, phi.p1 * phi.p1 / t, 1.0 - b0_sq * phi.p0 / t]
        })
        .collect();
    let dot = |i: usize, j: usize| rows.iter().map(|r| r[i] * r[j]).sum::<f64>();
    let r11 = dot(0, 0).sqrt();
    let r12 = dot(0, 1) / r11;
    let q1y = dot(0, 2) / r11;
    // The second column less its projection on the first.
    let residual: Vec<f64> = rows.iter().map(|r| r[1] - r12 * r[0] / r11).collect();
    let r22 = residual.iter().map(|x| x * x).sum::<f64>().sqrt();
    let q2y = residual
        .iter()
        .zip(&rows)
        .map(|(x, r)| x * r[2])
        .sum::<f64>()
        / r22;
    let ok = r11 > 0.0 && r22 > f64::EPSILON * r11.abs().max(1.0) && (q1y + q2y).is_finite();
    ok.then(|| {
        let quadratic = q2y / r22;
        let linear = (q1y - r12 * quadratic) / r11;
        let b2 = -0.25 * quadratic;
        numerator([b0_sq, linear - 4.0 * b2, b2])
    })
}

/// The band-limiting high pass p²/(…) keeps its double zero at z = 1 exactly, g(1 − z⁻¹)²
/// (|B|² = 16g²φ1²), and only g is fitted: a fitted pair of zeros would move off z = 1 by the
/// square root of the fit's residual, which at 1 kHz is a 1 % error at 0.1 Hz.
fn fit_high_pass_gain(a: [f64; 3], points: &[(Phi, f64)]) -> Option<[f64; 3]> {
    let (mut uu, mut u1) = (0.0, 0.0);
    for &(phi, target) in points {
        let u = 16.0 * phi.p1 * phi.p1 / (target * phi.dot(a));
        uu += u * u;
        u1 += u;
    }
    let g_sq = u1 / uu;
    (g_sq.is_finite() && g_sq > 0.0).then(|| {
        let g = g_sq.sqrt();
        [g, -2.0 * g, g]
    })
}

impl DigitalWeighting {
    /// The weighting discretised at `rate_hz`, state at rest. Wk, We, Wd and Wb hold the design
    /// bound at 100 Hz-1 kHz; Wf's sub-hertz poles need a rate of about 100 Hz or less (the
    /// meter runs it on block means), far above it the fit can fail ([`MeterError::Design`]).
    pub fn design(weighting: Weighting, input: Input, rate_hz: f64) -> Result<Self, MeterError> {
        check_rate(rate_hz)?;
        let analog = weighting.sections();
        let mut quads: Vec<Quadratic> = analog.quadratics().collect();
        if input == Input::Rate {
            let transition = quads
                .get_mut(TRANSITION_SECTION)
                .ok_or(MeterError::Design { weighting, rate_hz })?;
            *transition = times_p(*transition).ok_or(MeterError::Design { weighting, rate_hz })?;
        }
        let period = 1.0 / rate_hz;
        let poles: Vec<(f64, f64)> = quads.iter().map(|q| matched_poles(q.den, period)).collect();
        let freqs = fit_frequencies(weighting, rate_hz);
        let phis: Vec<Phi> = freqs.iter().map(|&f| Phi::at(f, rate_hz)).collect();
        let total: Vec<f64> = freqs
            .iter()
            .map(|&f| quads.iter().map(|q| q.squared(f)).product::<f64>())
            .collect();
        let mut sections: Vec<Biquad> = Vec::with_capacity(quads.len());
        let design_error = || MeterError::Design { weighting, rate_hz };
        for (q, &p) in quads.iter().zip(&poles) {
            let points: Vec<(Phi, f64)> = phis
                .iter()
                .zip(&freqs)
                .map(|(&phi, &f)| (phi, q.squared(f)))
                .collect();
            let b = fit_numerator(q, p, &points).ok_or_else(design_error)?;
            sections.push(Biquad {
                b,
                a1: p.0,
                a2: p.1,
            });
        }
        // Each pass may only improve the cascade: where the fit reaches the rounding floor of
        // poles crowding z = 1 (≈ 1e-8 at 10 kHz and above), a further pass fits rounding and
        // can leap to a far worse solution, so the best cascade seen is kept.
        let worst = |sections: &[Biquad]| -> f64 {
            phis.iter()
                .zip(&total)
                .map(|(&phi, &t)| {
                    let h: f64 = sections.iter().map(|s| s.squared(phi)).product();
                    (h / t - 1.0).abs()
                })
                .fold(
                    0.0,
                    |m, e| if e.is_nan() { f64::INFINITY } else { m.max(e) },
                )
        };
        let mut best = (worst(&sections), sections.clone());
        'passes: for _ in 0..FIT_PASSES {
            for i in 0..sections.len() {
                let points: Vec<(Phi, f64)> = phis
                    .iter()
                    .zip(&total)
                    .map(|(&phi, &t)| {
                        let others: f64 = sections
                            .iter()
                            .enumerate()
                            .filter(|&(j, _)| j != i)
                            .map(|(_, s)| s.squared(phi))
                            .product();
                        (phi, t / others)
                    })
                    .collect();
                match fit_numerator(&quads[i], poles[i], &points) {
                    Some(b) => sections[i].b = b,
                    None => break 'passes,
                }
            }
            let e = worst(&sections);
            if e < best.0 {
                best = (e, sections.clone());
            }
        }
        let sections = best.1;
        let state = vec![[0.0; 2]; sections.len()];
        let designed = DigitalWeighting {
            weighting,
            input,
            rate_hz,
            gain: analog.gain(),
            sections,
            state,
        };
        // The meter only runs a filter that holds the bound it states, so a rate or weighting
        // the fit cannot serve is refused here rather than measured wrong.
        let bound = design_bound(weighting, rate_hz);
        let [lo, hi] = guaranteed_band(weighting, rate_hz);
        let holds = (0..=CHECK_POINTS).all(|i| {
            let f = lo * (hi / lo).powf(i as f64 / CHECK_POINTS as f64);
            designed.relative_error(f).abs() <= bound
        });
        if holds {
            Ok(designed)
        } else {
            Err(design_error())
        }
    }

    /// Designed anew at `rate_hz`, the running state kept.
    pub fn retune(&mut self, rate_hz: f64) -> Result<(), MeterError> {
        let state = std::mem::take(&mut self.state);
        *self = DigitalWeighting::design(self.weighting, self.input, rate_hz)?;
        self.state = state;
        Ok(())
    }

    pub fn weighting(&self) -> Weighting {
        self.weighting
    }

    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The digital sections (a0 = 1), the overall gain K applied after them.
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Sets the state to the steady state of a constant input `x0`: a record starting at 1 g
    /// begins without the step response of the band-limiting high pass.
    pub fn settle_at(&mut self, x0: f64) {
        let mut x = x0;
        for (s, st) in self.sections.iter().zip(self.state.iter_mut()) {
            let y = s.dc_gain() * x;
            let s2 = s.b[2] * x - s.a2 * y;
            *st = [s.b[1] * x - s.a1 * y + s2, s2];
            x = y;
        }
    }

    /// One sample through the cascade.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let mut v = x;
        for (s, st) in self.sections.iter().zip(self.state.iter_mut()) {
            let y = s.b[0] * v + st[0];
            st[0] = s.b[1] * v - s.a1 * y + st[1];
            st[1] = s.b[2] * v - s.a2 * y;
            v = y;
        }
        self.gain * v
    }

    /// |H(e^{j2πf/rate})| of the digital chain; for an [`Input::Rate`] filter relative to ω
    /// (so comparable with |W(f)|).
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        let phi = Phi::at(f_hz, self.rate_hz);
        let sq: f64 = self.sections.iter().map(|s| s.squared(phi)).product();
        let per = match self.input {
            Input::Acceleration => 1.0,
            Input::Rate => 1.0 / (2.0 * PI * f_hz),
        };
        self.gain * sq.sqrt() * per
    }

    /// |H_digital(f)| / |W(f)| − 1.
    pub fn relative_error(&self, f_hz: f64) -> f64 {
        self.magnitude(f_hz) / self.weighting.magnitude(f_hz) - 1.0
    }
}

/// B0 = |H_analog(0)|²·A0: the section's DC gain exactly (zero for the high pass).
fn dc_target(q: &Quadratic, poles: (f64, f64)) -> f64 {
    let a0 = squared_coefficients([1.0, poles.0, poles.1])[0];
    let dc = if q.den[2] == 0.0 {
        0.0
    } else {
        (q.num[2] / q.den[2]).powi(2)
    };
    dc * a0
}

/// Why a rate is refused before any design: outside [`RATE_RANGE_HZ`] (NaN and ∞ included).
pub fn check_rate(rate_hz: f64) -> Result<(), MeterError> {
    let [lo, hi] = RATE_RANGE_HZ;
    if rate_hz >= lo && rate_hz <= hi {
        Ok(())
    } else {
        Err(MeterError::RateOutOfRange { rate_hz })
    }
}

/// Log-spaced frequencies of the guaranteed band a design is checked on before it is used.
const CHECK_POINTS: usize = 64;

/// The band the design bound holds on, Hz: from 0.5 Hz (Wf: 0.1 Hz) to
/// [`guaranteed_top_hz`] (Wf: and at most its f2, 0.63 Hz).
pub fn guaranteed_band(weighting: Weighting, rate_hz: f64) -> [f64; 2] {
    let top = guaranteed_top_hz(rate_hz);
    match weighting {
        Weighting::Wf => [BAND_LOW_WF_HZ, top.min(weighting.band_limits().low_pass_hz)],
        _ => [BAND_LOW_HZ, top],
    }
}

/// The stated bound on |H_digital(f)/W(f)| − 1 over [`guaranteed_band`] (docs/meter.md, "Design
/// bound", has the measured worst cases): 1e-5 from 1 kHz, 1e-4 from 500 Hz; below, 2 % for
/// Wk, Wd, We and Wf, 4 % for Wb and the thesis's Wk, whose steeper upward step the two-zero
/// numerators follow less well near 0.8·Nyquist.
pub fn design_bound(weighting: Weighting, rate_hz: f64) -> f64 {
    if rate_hz >= 1000.0 {
        1e-5
    } else if rate_hz >= 500.0 {
        1e-4
    } else {
        match weighting {
            Weighting::Wb | Weighting::WkThesisEq511 => 0.04,
            Weighting::Wk | Weighting::Wd | Weighting::We | Weighting::Wf => 0.02,
        }
    }
}

/// Highest one-third-octave centre 10^(n/10) Hz the rate guarantees (≤ 0.8·Nyquist and ≤ 80 Hz).
pub fn guaranteed_top_hz(rate_hz: f64) -> f64 {
    (GUARANTEED_FRACTION_OF_NYQUIST * 0.5 * rate_hz).min(80.0)
}

/// True one-third-octave centres 10^(n/10) Hz from 0.5 Hz up to `top_hz`.
pub fn third_octave_centres(top_hz: f64) -> Vec<f64> {
    (-3..=19)
        .map(|n| 10f64.powf(f64::from(n) / 10.0))
        .filter(|&f| f <= top_hz * (1.0 + 1e-9))
        .collect()
}

#[cfg(test)]
mod tests;
