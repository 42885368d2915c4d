//! Spatial track-elevation spectra `S(n)` (one-sided, m³ = m²/(cycle/m)): the power law of the
//! config (model-notes "Excitation") and a tabulated spectrum (e.g. a Welch estimate from a measured profile).
//!
//! Both implement [`SpatialPsd`]; [`super::temporal_psd`] turns them into the temporal PSD
//! `S(f) = S(f/v)/v` that feeds the 8×8 wheel-input cross-spectra and then the response module.

use serde::{Deserialize, Serialize};

use super::{Result, SpatialPsd, TrackError};
use crate::params::Extrapolation;

/// `S(n) = S0·(n/n0)^(−w)`, one-sided spatial PSD of each rail.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerLaw {
    /// `S0`, spatial PSD at `n0` (m³).
    pub s0_m3: f64,
    /// `n0`, reference spatial frequency (cycle/m); config key `n0_cycle_per_m` also accepted.
    #[serde(alias = "n0_cycle_per_m")]
    pub n0_cyc_per_m: f64,
    /// `w`, waviness (spectral slope, dimensionless).
    pub waviness: f64,
}

impl Default for PowerLaw {
    /// model-notes "Excitation" defaults: `S0 = 1e-6 m³`, `n0 = 0.1 cycle/m`, `w = 2`.
    fn default() -> Self {
        PowerLaw {
            s0_m3: 1e-6,
            n0_cyc_per_m: 0.1,
            waviness: 2.0,
        }
    }
}

impl PowerLaw {
    /// Validating constructor: each parameter finite and `> 0`.
    pub fn new(s0_m3: f64, n0_cyc_per_m: f64, waviness: f64) -> Result<Self> {
        let law = PowerLaw {
            s0_m3,
            n0_cyc_per_m,
            waviness,
        };
        law.validate()?;
        Ok(law)
    }

    /// Checks a (e.g. deserialised) power law: each parameter finite and `> 0`.
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("track.s0_m3", self.s0_m3),
            ("track.n0_cycle_per_m", self.n0_cyc_per_m),
            ("track.waviness", self.waviness),
        ];
        for (name, value) in fields {
            if !(value > 0.0 && value.is_finite()) {
                let name = name.to_string();
                return Err(TrackError::InvalidParameter {
                    name,
                    value,
                    requirement: "finite and > 0",
                });
            }
        }
        Ok(())
    }

    /// Elevation variance `∫ S dn` (m²) over `[n_lo, n_hi]`, exact; 0 unless `0 < n_lo < n_hi`.
    pub fn band_variance_m2(&self, n_lo: f64, n_hi: f64) -> f64 {
        if !(n_lo > 0.0 && n_hi > n_lo) {
            return 0.0;
        }
        let (u_lo, u_hi) = (n_lo / self.n0_cyc_per_m, n_hi / self.n0_cyc_per_m);
        let exponent = 1.0 - self.waviness;
        let integral_u = if exponent.abs() < 1e-9 {
            (u_hi / u_lo).ln()
        } else {
            (u_hi.powf(exponent) - u_lo.powf(exponent)) / exponent
        };
        self.s0_m3 * self.n0_cyc_per_m * integral_u
    }
}

impl SpatialPsd for PowerLaw {
    fn spatial_psd(&self, n_cyc_per_m: f64) -> f64 {
        if !(n_cyc_per_m > 0.0 && n_cyc_per_m.is_finite()) {
            return 0.0;
        }
        self.s0_m3 * (n_cyc_per_m / self.n0_cyc_per_m).powf(-self.waviness)
    }
}

/// A spatial PSD given at increasing frequencies; log-log interpolation inside (linear where an
/// end of the interval is 0), [`Extrapolation`] outside.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedPsd {
    n_cyc_per_m: Vec<f64>,
    s_m3: Vec<f64>,
    extrapolation: Extrapolation,
    low_slope: Option<f64>,
    high_slope: Option<f64>,
}

impl TabulatedPsd {
    /// Table of `S(n)`: `n` finite, `> 0`, strictly increasing; `S` finite, `≥ 0`; ≥ 2 points.
    pub fn new(
        n_cyc_per_m: Vec<f64>,
        s_m3: Vec<f64>,
        extrapolation: Extrapolation,
    ) -> Result<Self> {
        validate_table(&n_cyc_per_m, &s_m3)?;
        let low_slope = end_slope(&n_cyc_per_m, &s_m3, TableEnd::Low);
        let high_slope = end_slope(&n_cyc_per_m, &s_m3, TableEnd::High);
        Ok(TabulatedPsd {
            n_cyc_per_m,
            s_m3,
            extrapolation,
            low_slope,
            high_slope,
        })
    }

    /// Tabulated spatial frequencies (cycle/m).
    pub fn n_cyc_per_m(&self) -> &[f64] {
        &self.n_cyc_per_m
    }

    /// Tabulated PSD values (m³).
    pub fn s_m3(&self) -> &[f64] {
        &self.s_m3
    }

    /// Extrapolation rule outside the table.
    pub fn extrapolation(&self) -> Extrapolation {
        self.extrapolation
    }

    /// Fitted log-log end slopes `(low, high)` used by [`Extrapolation::EndSlope`].
    pub fn end_slopes(&self) -> (Option<f64>, Option<f64>) {
        (self.low_slope, self.high_slope)
    }

    /// `∫ S dn` over the table by the trapezoidal rule (m²).
    pub fn variance_m2(&self) -> f64 {
        let n = &self.n_cyc_per_m;
        let s = &self.s_m3;
        (1..n.len())
            .map(|i| 0.5 * (s[i] + s[i - 1]) * (n[i] - n[i - 1]))
            .sum()
    }

    fn extrapolate(&self, n: f64, end_index: usize, slope: Option<f64>) -> f64 {
        let s_end = self.s_m3[end_index];
        match (self.extrapolation, slope) {
            (Extrapolation::EndSlope, Some(b)) if s_end > 0.0 => {
                s_end * (n / self.n_cyc_per_m[end_index]).powf(b)
            }
            _ => 0.0,
        }
    }
}

impl SpatialPsd for TabulatedPsd {
    fn spatial_psd(&self, n: f64) -> f64 {
        if !(n > 0.0 && n.is_finite()) {
            return 0.0;
        }
        let last = self.n_cyc_per_m.len() - 1;
        if n < self.n_cyc_per_m[0] {
            return self.extrapolate(n, 0, self.low_slope);
        }
        if n > self.n_cyc_per_m[last] {
            return self.extrapolate(n, last, self.high_slope);
        }
        let upper = self.n_cyc_per_m.partition_point(|&x| x < n).clamp(1, last);
        interpolate(
            (self.n_cyc_per_m[upper - 1], self.s_m3[upper - 1]),
            (self.n_cyc_per_m[upper], self.s_m3[upper]),
            n,
        )
    }
}

/// Log-log interpolation between two points; linear if either value is 0.
fn interpolate((n0, s0): (f64, f64), (n1, s1): (f64, f64), n: f64) -> f64 {
    let t_lin = (n - n0) / (n1 - n0);
    if s0 > 0.0 && s1 > 0.0 {
        let t_log = (n / n0).ln() / (n1 / n0).ln();
        (s0.ln() + t_log * (s1 / s0).ln()).exp()
    } else {
        s0 + t_lin * (s1 - s0)
    }
}

fn validate_table(n: &[f64], s: &[f64]) -> Result<()> {
    if s.len() != n.len() {
        return Err(TrackError::LengthMismatch {
            name: "s_m3",
            len: s.len(),
            reference: "n_cyc_per_m",
            expected: n.len(),
        });
    }
    if n.len() < 2 {
        let value = n.len() as f64;
        return Err(TrackError::InvalidParameter {
            name: "tabulated PSD point count".into(),
            value,
            requirement: "at least 2",
        });
    }
    for (i, &ni) in n.iter().enumerate() {
        let problem = if !(ni > 0.0 && ni.is_finite()) {
            Some("spatial frequency must be finite and > 0")
        } else if i > 0 && ni <= n[i - 1] {
            Some("spatial frequencies must increase strictly")
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(TrackError::BadSample {
                name: "n_cyc_per_m",
                index: i,
                value: ni,
                problem,
            });
        }
    }
    match s.iter().position(|&si| !(si >= 0.0 && si.is_finite())) {
        Some(i) => Err(TrackError::BadSample {
            name: "s_m3",
            index: i,
            value: s[i],
            problem: "PSD must be finite and ≥ 0",
        }),
        None => Ok(()),
    }
}

#[derive(Clone, Copy)]
enum TableEnd {
    Low,
    High,
}

/// Least-squares log-log slope over the end octave (or the two end points), positive values only.
fn end_slope(n: &[f64], s: &[f64], end: TableEnd) -> Option<f64> {
    let in_octave = |i: usize| match end {
        TableEnd::Low => n[i] <= 2.0 * n[0],
        TableEnd::High => n[i] >= 0.5 * n[n.len() - 1],
    };
    let mut indices: Vec<usize> = (0..n.len()).filter(|&i| in_octave(i)).collect();
    if indices.len() < 2 {
        indices = match end {
            TableEnd::Low => vec![0, 1],
            TableEnd::High => vec![n.len() - 2, n.len() - 1],
        };
    }
    let points: Vec<(f64, f64)> = indices
        .iter()
        .filter(|&&i| s[i] > 0.0)
        .map(|&i| (n[i].ln(), s[i].ln()))
        .collect();
    least_squares_slope(&points)
}

fn least_squares_slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let count = points.len() as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / count;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / count;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn power_law_defaults_and_reference_value() {
        let p = PowerLaw::default();
        assert_eq!(p.spatial_psd(0.1), 1e-6);
        assert!(close(p.spatial_psd(1.0), 1e-8, 1e-14));
        assert_eq!(p.spatial_psd(0.0), 0.0);
        assert_eq!(p.spatial_psd(-1.0), 0.0);
    }

    #[test]
    fn power_law_constructor_rejects_each_bad_field() {
        let err = PowerLaw::new(-1e-6, 0.1, 2.0).unwrap_err().to_string();
        assert!(
            err.contains("track.s0_m3") && err.contains("-0.000001"),
            "{err}"
        );
        let err = PowerLaw::new(1e-6, f64::NAN, 2.0).unwrap_err().to_string();
        assert!(
            err.contains("track.n0_cycle_per_m") && err.contains("NaN"),
            "{err}"
        );
        let err = PowerLaw::new(1e-6, 0.1, 0.0).unwrap_err().to_string();
        assert!(err.contains("track.waviness = 0"), "{err}");
        assert!(PowerLaw::new(1e-6, 0.1, 2.0).is_ok());
    }

    #[test]
    fn band_variance_matches_closed_form_and_w_equal_one() {
        let p = PowerLaw::default();
        // ∫ 1e-8 n^-2 dn from 0.05 to 3 = 1e-8 (1/0.05 − 1/3)
        assert!(close(
            p.band_variance_m2(0.05, 3.0),
            1e-8 * (20.0 - 1.0 / 3.0),
            1e-12
        ));
        let p1 = PowerLaw::new(2e-6, 0.2, 1.0).unwrap();
        assert!(close(
            p1.band_variance_m2(0.1, 1.0),
            2e-6 * 0.2 * 10f64.ln(),
            1e-12
        ));
        assert_eq!(p.band_variance_m2(1.0, 0.5), 0.0);
    }

    fn power_law_table(extrapolation: Extrapolation) -> TabulatedPsd {
        let p = PowerLaw::default();
        let n: Vec<f64> = (1..=40).map(|k| 0.05 * k as f64).collect();
        let s = n.iter().map(|&x| p.spatial_psd(x)).collect();
        TabulatedPsd::new(n, s, extrapolation).unwrap()
    }

    #[test]
    fn tabulated_power_law_is_exact_inside_and_with_end_slopes_outside() {
        let p = PowerLaw::default();
        let t = power_law_table(Extrapolation::EndSlope);
        for n in [0.001, 0.01, 0.05, 0.0731, 0.5, 1.234, 2.0, 5.0, 40.0] {
            assert!(close(t.spatial_psd(n), p.spatial_psd(n), 1e-10), "n = {n}");
        }
        let (low, high) = t.end_slopes();
        assert!(close(low.unwrap(), -2.0, 1e-12) && close(high.unwrap(), -2.0, 1e-12));
    }

    #[test]
    fn zero_extrapolation_has_no_energy_outside() {
        let t = power_law_table(Extrapolation::Zero);
        assert_eq!(t.spatial_psd(0.01), 0.0);
        assert_eq!(t.spatial_psd(2.5), 0.0);
        assert!(t.spatial_psd(2.0) > 0.0 && t.spatial_psd(0.05) > 0.0);
    }

    #[test]
    fn zero_values_interpolate_linearly() {
        let t = TabulatedPsd::new(vec![1.0, 2.0], vec![0.0, 4.0], Extrapolation::EndSlope).unwrap();
        assert!(close(t.spatial_psd(1.5), 2.0, 1e-15));
        assert_eq!(t.spatial_psd(0.5), 0.0); // end value 0: nothing to extrapolate from
    }

    #[test]
    fn bad_tables_name_index_and_value() {
        let err = TabulatedPsd::new(vec![0.1, 0.2, 0.2], vec![1.0; 3], Extrapolation::Zero)
            .unwrap_err()
            .to_string();
        assert!(err.contains("n_cyc_per_m[2] = 0.2"), "{err}");
        let err = TabulatedPsd::new(vec![0.1, 0.2], vec![1.0, -3.0], Extrapolation::Zero)
            .unwrap_err()
            .to_string();
        assert!(err.contains("s_m3[1] = -3"), "{err}");
        let err = TabulatedPsd::new(vec![0.1, 0.2], vec![1.0], Extrapolation::Zero).unwrap_err();
        assert!(err.to_string().contains("s_m3 has 1 values"), "{err}");
    }
}
