//! Wheel excitation: tyre out-of-roundness (eqs. 2.24-2.27) and mass unbalance (eq. 2.22) of
//! the 8 wheels, as deterministic lines at the harmonics k·f_w of the wheel rotation frequency
//! f_w = v/(2πr).
//!
//! Each tread is half a semi-ellipse (a = r + OOR, b = r) and half a semi-circle of radius r;
//! its radius deviation Δr(ψ), with ψ the angle of the OOR peak from the contact point, is
//! expanded once in harmonics (FFT of one revolution, DC dropped) when the excitation is built,
//! not per evaluation. At speed v, wheel j's contact sees ψ_j(t) = ωt − φ_j, so harmonic k is a
//! road-like displacement input of complex amplitude D_k(OOR_j)·e^{−ikφ_j} at that tyre (it acts
//! through K_F + iωC_F like the track). The unbalance of the same wheel is a vertical force at the
//! tyre's lateral position: the extra tread mass shifts the mass centre toward the OOR peak, so
//! with the peak at the contact (ψ = 0) the centrifugal force points down (model-notes "Excitation"):
//! F_j(t) = −m e_j ω² cos(ωt − φ_j), m = m_a/2, a line at k = 1 only.
//!
//! How the wheels combine depends on their angles φ_j ([`WheelPhases`]): with given (or
//! aligned) angles the response stage sums the 8 wheels' complex responses per harmonic; with
//! independent uniform angles the expected mean square of a harmonic is the sum of each
//! wheel's own (its OOR and unbalance together, sharing its angle). Each wheel's own input is
//! therefore also kept as a pattern of its own ([`WheelExcitation::wheel_patterns`]), which
//! also gives the bound no set of angles can exceed, (Σ_j |a_j|)² per harmonic.

use crate::model::N_WHEEL;
use crate::params::{Config, EccentricitySource, WheelPhases};
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Samples per revolution used to expand the tread shape in harmonics.
const SAMPLES_PER_REVOLUTION: usize = 4096;

/// The 8 wheels' defects, with their tread harmonics and per-harmonic input patterns
/// precomputed.
#[derive(Debug, Clone)]
pub struct WheelExcitation {
    enabled: bool,
    phases: WheelPhases,
    radius_m: f64,
    /// m = m_a/2, the unbalanced half axle assembly of eq. 2.22 (kg).
    unbalanced_mass_kg: f64,
    eccentricity_m: [f64; N_WHEEL],
    phase_rad: [f64; N_WHEEL],
    /// patterns[k-1]: harmonic k's input (radius-deviation amplitudes D_k, phased per wheel,
    /// and for k = 1 the unbalance force per ω²).
    patterns: Vec<HarmonicPattern>,
    /// wheel_patterns[(k-1)·8 + j]: harmonic k's input of wheel j alone, at angle 0.
    wheel_patterns: Vec<HarmonicPattern>,
}

/// One wheel line: the inputs of all 8 wheels at harmonic k.
#[derive(Debug, Clone, Copy)]
pub struct WheelLine {
    pub harmonic: usize,
    pub freq_hz: f64,
    /// Radius-deviation displacement input at each tyre (m, complex amplitude).
    pub displacement_m: [Complex64; N_WHEEL],
    /// Unbalance force at each tyre contact, upward positive (N, complex amplitude).
    pub force_n: [Complex64; N_WHEEL],
}

impl WheelExcitation {
    pub fn from_config(config: &Config) -> WheelExcitation {
        let w = &config.wheels;
        let radius = config.vehicle.tyre.radius_m;
        let eccentricity = match w.eccentricity_source {
            EccentricitySource::Table => w.eccentricity_m,
            EccentricitySource::OorPolynomial => w.oor_m.map(eccentricity_from_oor_m),
        };
        let per_wheel: Vec<Vec<f64>> = w
            .oor_m
            .iter()
            .map(|&oor| tread_harmonics(radius, oor, w.harmonics))
            .collect();
        let harmonics: Vec<[f64; N_WHEEL]> = (0..w.harmonics)
            .map(|k| std::array::from_fn(|j| per_wheel[j][k]))
            .collect();
        let phase_rad = match w.phases {
            WheelPhases::Aligned => [0.0; N_WHEEL],
            WheelPhases::Given | WheelPhases::Independent => w.phase_rad,
        };
        let mut excitation = WheelExcitation {
            enabled: w.enabled,
            phases: w.phases,
            radius_m: radius,
            unbalanced_mass_kg: config.vehicle.axle.mass_kg / 2.0,
            eccentricity_m: eccentricity,
            phase_rad,
            patterns: Vec::new(),
            wheel_patterns: Vec::new(),
        };
        excitation.patterns = harmonics
            .iter()
            .enumerate()
            .map(|(i, d)| excitation.pattern(i + 1, d))
            .collect();
        excitation.wheel_patterns = harmonics
            .iter()
            .enumerate()
            .flat_map(|(i, d)| (0..N_WHEEL).map(move |j| (i + 1, j, d[j])))
            .map(|(k, j, d)| excitation.wheel_pattern(k, j, d))
            .collect();
        excitation
    }

    /// How the wheels' angles combine their lines.
    pub fn phases(&self) -> WheelPhases {
        self.phases
    }

    /// The nominal rolling radius r of every tyre (m), the one of [`Self::wheel_frequency_hz`].
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// f_w = v/(2πr), Hz.
    pub fn wheel_frequency_hz(&self, speed_m_per_s: f64) -> f64 {
        speed_m_per_s / (2.0 * PI * self.radius_m)
    }

    pub fn eccentricity_m(&self) -> &[f64; N_WHEEL] {
        &self.eccentricity_m
    }

    /// The lines at k·f_w up to `f_max_hz` (none when the defects are switched off or v = 0).
    pub fn lines(&self, speed_m_per_s: f64, f_max_hz: f64) -> Vec<WheelLine> {
        let f_w = self.wheel_frequency_hz(speed_m_per_s);
        let omega = 2.0 * PI * f_w;
        self.patterns
            .iter()
            .take(self.line_count(speed_m_per_s, f_max_hz))
            .map(|p| WheelLine {
                harmonic: p.harmonic,
                freq_hz: p.harmonic as f64 * f_w,
                displacement_m: p.displacement_m,
                force_n: p.force_per_w2.map(|f| f * (omega * omega)),
            })
            .collect()
    }

    /// How many harmonics k·f_w lie at or below `f_max_hz` (0 when switched off or v = 0).
    pub fn line_count(&self, speed_m_per_s: f64, f_max_hz: f64) -> usize {
        let f_w = self.wheel_frequency_hz(speed_m_per_s);
        if !self.enabled || !(f_w > 0.0) {
            return 0;
        }
        (1..=self.patterns.len())
            .take_while(|&k| k as f64 * f_w <= f_max_hz)
            .count()
    }

    /// The speed-independent input of every harmonic (none when switched off): line k at speed
    /// v is this pattern at k·f_w with the force times ω² = (2πf_w)². The response stage
    /// projects these on the modes once per load.
    pub fn patterns(&self) -> &[HarmonicPattern] {
        if self.enabled {
            &self.patterns
        } else {
            &[]
        }
    }

    /// Each wheel's own input per harmonic, at angle 0 (none when switched off): entry
    /// (k − 1)·8 + j is wheel j at harmonic k. A wheel's line amplitude does not depend on its
    /// angle, so these give the independent-angle expectation and the worst-case bound.
    pub fn wheel_patterns(&self) -> &[HarmonicPattern] {
        if self.enabled {
            &self.wheel_patterns
        } else {
            &[]
        }
    }

    fn pattern(&self, k: usize, d: &[f64; N_WHEEL]) -> HarmonicPattern {
        let kf = k as f64;
        let displacement_m =
            std::array::from_fn(|j| Complex64::from_polar(d[j], -kf * self.phase_rad[j]));
        let force_per_w2 = std::array::from_fn(|j| {
            -Complex64::from_polar(self.unbalance_per_w2(k, j), -self.phase_rad[j])
        });
        HarmonicPattern {
            harmonic: k,
            displacement_m,
            force_per_w2,
        }
    }

    /// Harmonic k of wheel j alone, at angle 0: tread harmonic `d` and (k = 1) its unbalance.
    fn wheel_pattern(&self, k: usize, j: usize, d: f64) -> HarmonicPattern {
        let zero = Complex64::new(0.0, 0.0);
        let only_j = |value: f64| std::array::from_fn(|i| if i == j { value.into() } else { zero });
        HarmonicPattern {
            harmonic: k,
            displacement_m: only_j(d),
            force_per_w2: only_j(-self.unbalance_per_w2(k, j)),
        }
    }

    /// m·e_j, the unbalance force of wheel j per ω², at harmonic k (zero for k > 1).
    fn unbalance_per_w2(&self, k: usize, j: usize) -> f64 {
        if k == 1 {
            self.unbalanced_mass_kg * self.eccentricity_m[j]
        } else {
            0.0
        }
    }
}

/// The input pattern of harmonic k, independent of speed.
#[derive(Debug, Clone, Copy)]
pub struct HarmonicPattern {
    pub harmonic: usize,
    /// Radius-deviation displacement input at each tyre (m, complex amplitude).
    pub displacement_m: [Complex64; N_WHEEL],
    /// Unbalance force at each tyre per ω² (N·s², complex amplitude; zero for k > 1).
    pub force_per_w2: [Complex64; N_WHEEL],
}

/// Eq. 2.23: e = 0.0088·OOR² + 0.0281·OOR − 0.0064 (both in mm), floored at 0 (the fit goes
/// negative below 0.22 mm of OOR, where no eccentricity is physical).
pub fn eccentricity_from_oor_m(oor_m: f64) -> f64 {
    let oor_mm = oor_m * 1e3;
    let e_mm = 0.0088 * oor_mm * oor_mm + 0.0281 * oor_mm - 0.0064;
    e_mm.max(0.0) * 1e-3
}

/// Radius deviation (eq. 2.26) at angle ψ from the OOR peak: the semi-ellipse for |ψ| < π/2,
/// the circle (zero deviation) elsewhere.
pub fn radius_deviation_m(radius_m: f64, oor_m: f64, psi: f64) -> f64 {
    let (a, b) = (radius_m + oor_m, radius_m);
    if psi.cos() <= 0.0 {
        return 0.0;
    }
    let (s, c) = psi.sin_cos();
    a * b / (b * b * c * c + a * a * s * s).sqrt() - b
}

/// Real amplitudes D_1..D_n of Δr(ψ) = D_0 + Σ D_k cos(kψ) (Δr is even in ψ).
fn tread_harmonics(radius_m: f64, oor_m: f64, n: usize) -> Vec<f64> {
    let len = SAMPLES_PER_REVOLUTION.max(4 * n);
    let mut samples: Vec<Complex64> = (0..len)
        .map(|i| {
            let psi = 2.0 * PI * i as f64 / len as f64;
            Complex64::new(radius_deviation_m(radius_m, oor_m, psi), 0.0)
        })
        .collect();
    FftPlanner::new()
        .plan_fft_forward(len)
        .process(&mut samples);
    (1..=n).map(|k| 2.0 * samples[k].re / len as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tread_shape_peaks_at_the_oor_and_is_round_elsewhere() {
        let (r, oor) = (0.45, 0.00275);
        assert!((radius_deviation_m(r, oor, 0.0) - oor).abs() < 1e-15);
        assert!(radius_deviation_m(r, oor, PI / 2.0).abs() < 1e-15);
        assert_eq!(radius_deviation_m(r, oor, PI), 0.0);
    }

    #[test]
    fn harmonics_rebuild_the_tread_shape() {
        let (r, oor) = (0.45, 0.002);
        let d = tread_harmonics(r, oor, 400);
        // D_0 is the mean deviation: the ellipse half-area excess over the circle.
        let mean: f64 = (0..20000)
            .map(|i| radius_deviation_m(r, oor, 2.0 * PI * i as f64 / 20000.0))
            .sum::<f64>()
            / 20000.0;
        for psi in [0.0, 0.4, 1.2, 2.5] {
            let rebuilt: f64 = mean
                + d.iter()
                    .enumerate()
                    .map(|(i, dk)| dk * ((i + 1) as f64 * psi).cos())
                    .sum::<f64>();
            let exact = radius_deviation_m(r, oor, psi);
            // The kink at ±π/2 makes the series converge like 1/k²: 400 terms give ~1e-7 m.
            assert!(
                (rebuilt - exact).abs() < 2e-3 * oor,
                "psi {psi}: {rebuilt} vs {exact}"
            );
        }
        // The first harmonic carries about half the peak (a half-wave cosine bump).
        assert!(d[0] > 0.4 * oor && d[0] < 0.6 * oor, "D1 = {}", d[0]);
    }

    #[test]
    fn unbalance_force_points_down_with_the_peak_at_the_contact() {
        let c = Config::mr73();
        let w = WheelExcitation::from_config(&c);
        let v = 16.0;
        let lines = w.lines(v, 20.0);
        let first = &lines[0];
        let omega = v / c.vehicle.tyre.radius_m;
        let expected = c.vehicle.axle.mass_kg / 2.0 * c.wheels.eccentricity_m[0] * omega * omega;
        assert!((first.force_n[0].re + expected).abs() < 1e-9 * expected);
        assert!(
            first.displacement_m[0].re > 0.0,
            "OOR peak at contact lifts the axle"
        );
        assert!(lines
            .iter()
            .skip(1)
            .all(|l| l.force_n.iter().all(|f| f.norm() == 0.0)));
        assert!(lines.iter().all(|l| l.freq_hz <= 20.0));
    }

    #[test]
    fn standing_or_disabled_wheels_give_no_lines() {
        let mut c = Config::mr73();
        assert!(WheelExcitation::from_config(&c).lines(0.0, 20.0).is_empty());
        c.wheels.enabled = false;
        assert!(WheelExcitation::from_config(&c)
            .lines(15.0, 20.0)
            .is_empty());
    }

    #[test]
    fn eq_2_23_reproduces_table_2_1() {
        // Table 2.1: OOR 1.0 mm → 0.0303 mm, 2.0 mm → 0.0852 mm (the fit's own data).
        assert!((eccentricity_from_oor_m(1.0e-3) - 0.0305e-3).abs() < 0.001e-3);
        assert!((eccentricity_from_oor_m(2.0e-3) - 0.0850e-3).abs() < 0.001e-3);
        assert_eq!(eccentricity_from_oor_m(0.1e-3), 0.0);
    }
}
