//! Track-roughness excitation: from a spatial elevation spectrum to the 8 wheel inputs.
//!
//! Chain (model-notes "Excitation", thesis §2.4.1):
//!
//! 1. a one-sided spatial PSD `S(n)` of rail elevation, in m³ = m²/(cycle/m): the power law
//!    [`PowerLaw`] (config default), or a [`TabulatedPsd`] estimated by Welch's method from a
//!    measured profile ([`Profile`] → [`MeasuredTrack`], in `profile.rs`);
//! 2. the temporal PSD seen by a wheel at speed `v`: `S(f) = S(n = f/v)/v` in m²/Hz
//!    ([`temporal_psd`], eq. 2.21);
//! 3. the 8×8 cross-spectral matrix of the wheel displacement inputs `{q_o}` with the axle delays
//!    and the left/right coherence ρ ([`wheel_input_cross_spectrum`]), and its exact low-rank
//!    factorisation `S_F = Σ_r a_r a_rᴴ` ([`wheel_input_factors`]) that the response module uses as
//!    `S_out = Σ_r |H a_r|²` instead of `H S_F Hᴴ`.
//!
//! [`synthetic`] makes deterministic test profiles of a known spectrum (the shipped
//! `tests/data/synthetic_profile.csv`, written by `examples/make_synthetic_profile.rs`).
//!
//! # Input order (used by the model's K_F, C_F columns)
//! `crate::model::Wheel::index`: `[axle1 left, axle1 right, …, axle4 right]` (the column order of
//! the thesis's K_F, eq. 4.14, and of Table 4.4).
//!
//! # Delay sign convention
//! The car c.g. is at `X(t) = v t`; wheel `j` sits at `x_j` (m, positive forward of the c.g.), so it
//! meets the rail elevation `h(v t + x_j)`: with `z(t) = h(v t)` the input at the c.g.,
//! `z_j(t) = z(t + x_j/v)` — a leading wheel sees the profile `x_j/v` earlier. With the Fourier
//! convention `Z(ω) = ∫ z(t) e^{−iωt} dt` this gives `Z_j(ω) = Z(ω)·e^{iωx_j/v}`, and the response
//! is `Y = Σ_j H_j Z_j`. Hence `S_jk = E[Z_j Z_k*] = sqrt(S_pj S_pk)·g_jk·e^{iω(x_j − x_k)/v}`.

mod power_law;
mod profile;
pub mod synthetic;
mod welch;

pub use crate::params::{Extrapolation, WelchOptions, Window};
pub use power_law::{PowerLaw, TabulatedPsd};
pub use profile::Profile;
pub use rustfft::num_complex::Complex64;
pub use welch::{welch_psd, Coherency, MeasuredTrack};

use crate::model::{Side, Wheel};
use crate::params::{Config, TrackPsdKind};
use std::f64::consts::PI;

/// Number of wheel displacement inputs (4 axles × 2 rails).
pub const WHEEL_INPUTS: usize = 8;
/// Default left/right rail coherence ρ (model-notes "Excitation", `lr_coherence`).
pub const DEFAULT_LR_COHERENCE: f64 = 0.5;

/// Errors of the track-excitation module; each message names the field, file or line and the value.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// A numeric parameter outside its valid range.
    #[error("{name} = {value}: must be {requirement}")]
    InvalidParameter {
        name: String,
        value: f64,
        requirement: &'static str,
    },
    /// A profile file could not be opened or read.
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// The CSV layer rejected the text (e.g. invalid UTF-8, unterminated quote).
    #[error("{file} line {line}: malformed CSV: {detail}")]
    CsvSyntax {
        file: String,
        line: u64,
        detail: String,
    },
    /// The file has no header line at all.
    #[error("{file}: empty file, expected the header line `x_m,left_m,right_m`")]
    EmptyFile { file: String },
    /// The header line lacks a required column.
    #[error("{file} line {line}: header `{header}` has no column `{column}` (expected `x_m,left_m,right_m`)")]
    MissingColumn {
        file: String,
        line: u64,
        column: &'static str,
        header: String,
    },
    /// A data row is shorter than the header.
    #[error("{file} line {line}: no value for column `{column}` in row `{row}`")]
    MissingField {
        file: String,
        line: u64,
        column: &'static str,
        row: String,
    },
    /// A value is not a finite number.
    #[error("{file} line {line}: column `{column}` = `{value}` is not a finite number")]
    BadNumber {
        file: String,
        line: u64,
        column: &'static str,
        value: String,
    },
    /// Distances must increase strictly.
    #[error("{file} line {line}: x_m = {x_m} is not greater than the previous x_m = {previous_m}")]
    NonMonotoneX {
        file: String,
        line: u64,
        x_m: f64,
        previous_m: f64,
    },
    /// Too few data rows to define a profile.
    #[error("{file}: {rows} data row(s); at least 2 are needed")]
    TooFewRows { file: String, rows: usize },
    /// Vectors that must have equal length do not.
    #[error("{name} has {len} values but {reference} has {expected}")]
    LengthMismatch {
        name: &'static str,
        len: usize,
        reference: &'static str,
        expected: usize,
    },
    /// A table or sample value at a given index is invalid.
    #[error("{name}[{index}] = {value}: {problem}")]
    BadSample {
        name: &'static str,
        index: usize,
        value: f64,
        problem: &'static str,
    },
    /// Not enough samples for one Welch segment.
    #[error("{samples} samples are fewer than one Welch segment of nfft = {nfft}")]
    TooShortForWelch { samples: usize, nfft: usize },
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, TrackError>;

/// A one-sided spatial PSD of rail elevation.
pub trait SpatialPsd {
    /// `S(n)` in m³ (m² per cycle/m) at spatial frequency `n` (cycle/m); 0 for `n ≤ 0` or non-finite.
    fn spatial_psd(&self, n_cyc_per_m: f64) -> f64;
}

/// Temporal PSD (m²/Hz) seen at speed `v`: `S(f) = S(n = f/v)/v` (eq. 2.21).
///
/// A standing car (`v = 0`, or any non-positive or non-finite speed) has no track excitation: 0.
pub fn temporal_psd(psd: &dyn SpatialPsd, f_hz: f64, speed_m_per_s: f64) -> f64 {
    if !(speed_m_per_s > 0.0 && speed_m_per_s.is_finite()) {
        return 0.0;
    }
    psd.spatial_psd(f_hz / speed_m_per_s) / speed_m_per_s
}

/// Track spectrum used by the model: the power law on both rails, or a measured pair of rails.
#[derive(Debug, Clone)]
pub enum TrackSpectrum {
    PowerLaw(PowerLaw),
    Measured(MeasuredTrack),
}

impl TrackSpectrum {
    /// The track spectrum of the configuration: the power law, or Welch on a measured profile.
    pub fn from_config(config: &Config) -> Result<TrackSpectrum> {
        let t = &config.track;
        Ok(match (t.psd, &t.profile_csv) {
            (TrackPsdKind::Measured, Some(path)) => {
                let profile = Profile::from_csv_path(path)?;
                TrackSpectrum::Measured(MeasuredTrack::from_profile(&profile, &t.welch)?)
            }
            _ => TrackSpectrum::PowerLaw(PowerLaw::new(t.s0_m3, t.n0_cycle_per_m, t.waviness)?),
        })
    }

    /// Temporal PSDs `(left, right)` in m²/Hz at `f_hz` and speed `v` (0 for a standing car).
    pub fn rail_temporal_psds(&self, f_hz: f64, speed_m_per_s: f64) -> (f64, f64) {
        match self {
            TrackSpectrum::PowerLaw(p) => {
                let s = temporal_psd(p, f_hz, speed_m_per_s);
                (s, s)
            }
            TrackSpectrum::Measured(m) => (
                temporal_psd(&m.left, f_hz, speed_m_per_s),
                temporal_psd(&m.right, f_hz, speed_m_per_s),
            ),
        }
    }
}

/// Rail (side) of wheel input `j`.
fn rail_of_input(j: usize) -> Side {
    Wheel::all()[j].side
}

/// Position of a side in the `[left, right]` rail-factor arrays.
fn side_slot(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// Checks the arguments shared by the two wheel-input functions.
fn validate_wheel_args(
    s_left: f64,
    s_right: f64,
    coherence: f64,
    axle_x_m: &[f64; 4],
    speed_m_per_s: f64,
    f_hz: f64,
) -> Result<()> {
    let bad = |name: String, value: f64, requirement| {
        Err(TrackError::InvalidParameter {
            name,
            value,
            requirement,
        })
    };
    for (name, s) in [("s_left", s_left), ("s_right", s_right)] {
        if !(s >= 0.0 && s.is_finite()) {
            return bad(name.into(), s, "finite and ≥ 0 (m²/Hz)");
        }
    }
    if !(0.0..=1.0).contains(&coherence) {
        return bad("lr_coherence".into(), coherence, "in [0, 1]");
    }
    for (i, x) in axle_x_m.iter().enumerate() {
        if !x.is_finite() {
            return bad(
                format!("axle_x_m[{i}]"),
                *x,
                "finite (m forward of the car c.g.)",
            );
        }
    }
    if !(speed_m_per_s >= 0.0 && speed_m_per_s.is_finite()) {
        return bad("speed_m_per_s".into(), speed_m_per_s, "finite and ≥ 0");
    }
    if !f_hz.is_finite() {
        return bad("f_hz".into(), f_hz, "finite");
    }
    Ok(())
}

/// Delay phasors `e^{iωx_a/v}` of the four axles.
pub fn axle_phasors(axle_x_m: &[f64; 4], speed_m_per_s: f64, f_hz: f64) -> [Complex64; 4] {
    let omega = 2.0 * PI * f_hz;
    axle_x_m.map(|x| Complex64::from_polar(1.0, omega * x / speed_m_per_s))
}

/// Full 8×8 cross-spectral matrix (m²/Hz) of the wheel inputs, in the documented input order:
/// `S_jk = sqrt(S_pj S_pk)·g_jk·e^{iω(x_j − x_k)/v}`, `g = 1` on one rail, `ρ` between rails.
///
/// `s_left`, `s_right` are the rails' temporal PSDs at `f_hz` (from [`temporal_psd`]). A standing
/// car (`v = 0`) gives the zero matrix. Use [`wheel_input_factors`] in hot loops.
pub fn wheel_input_cross_spectrum(
    s_left: f64,
    s_right: f64,
    coherence: f64,
    axle_x_m: &[f64; 4],
    speed_m_per_s: f64,
    f_hz: f64,
) -> Result<[[Complex64; WHEEL_INPUTS]; WHEEL_INPUTS]> {
    validate_wheel_args(s_left, s_right, coherence, axle_x_m, speed_m_per_s, f_hz)?;
    let mut s = [[Complex64::new(0.0, 0.0); WHEEL_INPUTS]; WHEEL_INPUTS];
    if speed_m_per_s == 0.0 {
        return Ok(s);
    }
    let omega = 2.0 * PI * f_hz;
    let rail_psd = |r: Side| if r == Side::Left { s_left } else { s_right };
    for (j, row) in s.iter_mut().enumerate() {
        for (k, s_jk) in row.iter_mut().enumerate() {
            let (rj, rk) = (rail_of_input(j), rail_of_input(k));
            let g = if rj == rk { 1.0 } else { coherence };
            let delay_m = axle_x_m[j / 2] - axle_x_m[k / 2];
            let magnitude = (rail_psd(rj) * rail_psd(rk)).sqrt() * g;
            *s_jk = Complex64::from_polar(magnitude, omega * delay_m / speed_m_per_s);
        }
    }
    Ok(s)
}

/// Exact low-rank factors of the wheel-input cross-spectrum: `S_F = Σ_r a_r a_rᴴ` (m²/Hz).
///
/// The matrix is `S_jk = R_{p(j) p(k)} e_j e_k*` with the rail matrix
/// `R = [[S_r, ρ√(S_r S_l)], [ρ√(S_r S_l), S_l]]` (order right, left) and `e_j = e^{iωx_j/v}`.
/// With the Cholesky factors of `R`, `b₁ = (√S_r, ρ√S_l)` and `b₂ = (0, √(1−ρ²)·√S_l)`
/// (`b₁b₁ᵀ + b₂b₂ᵀ = R` for any `S_l, S_r ≥ 0`, `ρ ∈ [0, 1]`, no division), the factors are
/// `a_r[j] = b_r[p(j)]·e_j`. So the rank is at most 2; all-zero factors are omitted (ρ = 1 with
/// equal rails gives one factor, a standing car none). The response module sums `|H a_r|²`.
pub fn wheel_input_factors(
    s_left: f64,
    s_right: f64,
    coherence: f64,
    axle_x_m: &[f64; 4],
    speed_m_per_s: f64,
    f_hz: f64,
) -> Result<Vec<[Complex64; WHEEL_INPUTS]>> {
    validate_wheel_args(s_left, s_right, coherence, axle_x_m, speed_m_per_s, f_hz)?;
    if speed_m_per_s == 0.0 {
        return Ok(Vec::new());
    }
    let phasors = axle_phasors(axle_x_m, speed_m_per_s, f_hz);
    let factors = rail_cholesky_factors(s_left, s_right, coherence)
        .into_iter()
        .filter(|b| b.iter().any(|&c| c != 0.0))
        .map(|b| spread_over_axles(b, &phasors))
        .collect();
    Ok(factors)
}

/// Cholesky factors `[b₁, b₂]` of the 2×2 rail matrix (right rail first), each stored as
/// `[left, right]` amplitudes: the per-frequency part of [`wheel_input_factors`] that the
/// response stage uses directly in its hot loop.
pub fn rail_cholesky_factors(s_left: f64, s_right: f64, coherence: f64) -> [[f64; 2]; 2] {
    let (amp_r, amp_l) = (s_right.sqrt(), s_left.sqrt());
    let independent = (1.0 - coherence * coherence).max(0.0).sqrt();
    [[coherence * amp_l, amp_r], [independent * amp_l, 0.0]]
}

/// One 8-vector factor from a rail factor `b` and the axle phasors: `a[j] = b[side(j)]·e_axle(j)`.
fn spread_over_axles(b: [f64; 2], phasors: &[Complex64; 4]) -> [Complex64; WHEEL_INPUTS] {
    let mut a = [Complex64::new(0.0, 0.0); WHEEL_INPUTS];
    for (j, a_j) in a.iter_mut().enumerate() {
        *a_j = phasors[j / 2] * b[side_slot(rail_of_input(j))];
    }
    a
}

#[cfg(test)]
mod tests {
    use super::synthetic::SplitMix64;
    use super::*;

    type Matrix = [[Complex64; WHEEL_INPUTS]; WHEEL_INPUTS];

    /// MR-73 axles: bogie centres at ±l (here ±5.38 m), axles ±0.819 m from each bogie centre.
    const AXLES: [f64; 4] = [5.38 + 0.819, 5.38 - 0.819, -5.38 + 0.819, -5.38 - 0.819];

    fn from_factors(factors: &[[Complex64; WHEEL_INPUTS]]) -> Matrix {
        let mut s = [[Complex64::new(0.0, 0.0); WHEEL_INPUTS]; WHEEL_INPUTS];
        for a in factors {
            for j in 0..WHEEL_INPUTS {
                for k in 0..WHEEL_INPUTS {
                    s[j][k] += a[j] * a[k].conj();
                }
            }
        }
        s
    }

    fn max_abs(s: &Matrix) -> f64 {
        s.iter().flatten().map(|c| c.norm()).fold(0.0, f64::max)
    }

    fn random_complex_vector(rng: &mut SplitMix64) -> [Complex64; WHEEL_INPUTS] {
        std::array::from_fn(|_| Complex64::new(rng.next_gaussian(), rng.next_gaussian()))
    }

    /// `xᴴ S x` (real part; the imaginary part is checked to vanish).
    fn quadratic_form(s: &Matrix, x: &[Complex64; WHEEL_INPUTS]) -> Complex64 {
        let mut q = Complex64::new(0.0, 0.0);
        for j in 0..WHEEL_INPUTS {
            for k in 0..WHEEL_INPUTS {
                q += x[j].conj() * s[j][k] * x[k];
            }
        }
        q
    }

    /// Cases (S_l, S_r, ρ, v, f) covering equal/unequal rails, ρ at 0, default and 1.
    fn cases() -> Vec<(f64, f64, f64, f64, f64)> {
        vec![
            (2e-6, 2e-6, 0.5, 16.7, 3.1),
            (3e-6, 1e-7, 0.5, 16.7, 7.9),
            (1e-6, 4e-6, 0.0, 5.0, 0.6),
            (1e-6, 4e-6, 1.0, 25.0, 19.0),
            (5e-7, 5e-7, 1.0, 10.0, 1.3),
            (0.0, 2e-6, 0.7, 12.0, 4.4),
        ]
    }

    #[test]
    fn temporal_psd_is_spatial_over_speed_and_zero_when_standing() {
        let p = PowerLaw::default();
        let (f, v) = (2.0, 16.0);
        assert!((temporal_psd(&p, f, v) - p.spatial_psd(f / v) / v).abs() < 1e-24);
        assert_eq!(temporal_psd(&p, f, 0.0), 0.0);
        assert_eq!(temporal_psd(&p, f, f64::NAN), 0.0);
        // ∫S(f) df over [v n1, v n2] equals ∫S(n) dn over [n1, n2] (variance conserved)
        let steps = 20_000;
        let df = v * (1.0 - 0.1) / steps as f64;
        let temporal: f64 = (0..steps)
            .map(|i| temporal_psd(&p, v * 0.1 + (i as f64 + 0.5) * df, v) * df)
            .sum();
        assert!((temporal / p.band_variance_m2(0.1, 1.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn factors_reproduce_the_full_matrix() {
        for (s_l, s_r, rho, v, f) in cases() {
            let full = wheel_input_cross_spectrum(s_l, s_r, rho, &AXLES, v, f).unwrap();
            let factors = wheel_input_factors(s_l, s_r, rho, &AXLES, v, f).unwrap();
            assert!(factors.len() <= 2);
            let rebuilt = from_factors(&factors);
            let scale = s_l.max(s_r);
            for j in 0..WHEEL_INPUTS {
                for k in 0..WHEEL_INPUTS {
                    let err = (rebuilt[j][k] - full[j][k]).norm() / scale;
                    assert!(
                        err < 1e-12,
                        "case {s_l},{s_r},{rho}: S[{j}][{k}] off by {err}"
                    );
                }
            }
        }
    }

    #[test]
    fn matrix_is_hermitian_and_positive_semidefinite() {
        let mut rng = SplitMix64::new(11);
        for (s_l, s_r, rho, v, f) in cases() {
            let s = wheel_input_cross_spectrum(s_l, s_r, rho, &AXLES, v, f).unwrap();
            let scale = max_abs(&s);
            for j in 0..WHEEL_INPUTS {
                for k in 0..WHEEL_INPUTS {
                    assert_eq!(s[j][k], s[k][j].conj(), "not Hermitian at {j},{k}");
                    let bound = s[j][j].re * s[k][k].re;
                    assert!(
                        s[j][k].norm_sqr() <= bound * (1.0 + 1e-12),
                        "|S_{j}{k}|² > S_jj S_kk"
                    );
                }
            }
            for _ in 0..200 {
                let x = random_complex_vector(&mut rng);
                let norm2: f64 = x.iter().map(|c| c.norm_sqr()).sum();
                let q = quadratic_form(&s, &x);
                assert!(q.re >= -1e-12 * scale * norm2, "xᴴSx = {q}");
                assert!(q.im.abs() <= 1e-12 * scale * norm2);
            }
        }
    }

    #[test]
    fn identical_fully_coherent_rails_give_rank_one() {
        let s = wheel_input_cross_spectrum(2e-6, 2e-6, 1.0, &AXLES, 16.7, 5.0).unwrap();
        // rank 1 ⇔ every 2×2 minor vanishes
        for (j, l) in (0..8).flat_map(|j| (0..8).map(move |l| (j, l))) {
            for (k, m) in (0..8).flat_map(|k| (0..8).map(move |m| (k, m))) {
                let minor = s[j][k] * s[l][m] - s[j][m] * s[l][k];
                assert!(
                    minor.norm() < 1e-12 * 4e-12,
                    "minor ({j},{l};{k},{m}) = {minor}"
                );
            }
        }
        let factors = wheel_input_factors(2e-6, 2e-6, 1.0, &AXLES, 16.7, 5.0).unwrap();
        assert_eq!(factors.len(), 1);
    }

    #[test]
    fn delay_sign_leading_wheel_leads() {
        // S_jk = sqrt(S_j S_k) e^{iω(x_j − x_k)/v}: axle 1 (front) vs axle 2, same rail.
        let (v, f) = (10.0, 1.0);
        let s = wheel_input_cross_spectrum(1e-6, 1e-6, 0.5, &AXLES, v, f).unwrap();
        let expected = 2.0 * std::f64::consts::PI * f * (AXLES[0] - AXLES[1]) / v;
        let got = s[0][2].arg();
        let wrapped = (got - expected).rem_euclid(2.0 * std::f64::consts::PI);
        assert!(wrapped.min(2.0 * std::f64::consts::PI - wrapped) < 1e-12);
        assert!((s[0][1].re - 0.5e-6).abs() < 1e-18 && s[0][1].im.abs() < 1e-18);
        // same axle, ρ S
    }

    #[test]
    fn standing_car_has_no_excitation() {
        let s = wheel_input_cross_spectrum(1e-6, 1e-6, 0.5, &AXLES, 0.0, 3.0).unwrap();
        assert_eq!(max_abs(&s), 0.0);
        assert!(wheel_input_factors(1e-6, 1e-6, 0.5, &AXLES, 0.0, 3.0)
            .unwrap()
            .is_empty());
    }

    #[test]
    fn invalid_arguments_name_field_and_value() {
        let err = wheel_input_factors(1e-6, 1e-6, 1.2, &AXLES, 10.0, 1.0)
            .unwrap_err()
            .to_string();
        assert_eq!(err, "lr_coherence = 1.2: must be in [0, 1]");
        let err = wheel_input_cross_spectrum(-1.0, 1e-6, 0.5, &AXLES, 10.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("s_left = -1"), "{err}");
        let axles = [1.0, f64::INFINITY, 0.0, 0.0];
        let err = wheel_input_factors(1e-6, 1e-6, 0.5, &axles, 10.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("axle_x_m[1] = inf"), "{err}");
        let err = wheel_input_factors(1e-6, 1e-6, 0.5, &AXLES, -3.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("speed_m_per_s = -3"), "{err}");
    }

    #[test]
    fn track_spectrum_gives_both_rails() {
        let law = TrackSpectrum::PowerLaw(PowerLaw::default());
        let (l, r) = law.rail_temporal_psds(2.0, 10.0);
        assert_eq!(l, r);
        assert!((l - PowerLaw::default().spatial_psd(0.2) / 10.0).abs() < 1e-24);
        assert_eq!(law.rail_temporal_psds(2.0, 0.0), (0.0, 0.0));
    }
}
