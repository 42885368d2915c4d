//! The predicted EN 12299 values at an operating point, to set beside the measured ones of
//! [`crate::meter::en12299`].
//!
//! Vertical: the operator point's predicted acceleration PSD S(f) (track) weighted by |Wb|²
//! and integrated on the response grid over the analysis band, plus the wheel lines' mean
//! squares through |Wb(f_k)|². Its square root is the expected C_Cz. The 5 s values of a
//! stationary Gaussian record scatter around it: the track part's 5 s mean square is taken as
//! a scaled χ² with ν = 2·B_e·T degrees of freedom, T = 5 s and B_e = (∫G df)²/∫G² df the
//! statistical bandwidth of G = |Wb|²S (Bendat & Piersol's random error of a mean-square
//! estimate, ε² = 1/(B_e·T) = 2/ν); the wheel lines are deterministic and add a constant. So
//! The wheel lines are not constant either: the model's expectation is for independent wheel
//! angles, and the angles slip slowly against each other (tyre radii differ by parts per
//! thousand, docs/synthetic.md), so within 5 s each harmonic is one fixed phasor sum of the
//! eight wheels and over a zone that sum takes the angles' spread: taken as a circular
//! Gaussian, its 5 s mean square is the expectation times χ²₂/2. The sum of the parts is
//! taken as one scaled χ² with Satterthwaite's ν_eff = (Σ m_i)² / Σ (m_i²/ν_i), so
//! a_ZP95 = √(ms·χ²_ν_eff(0.95)/ν_eff), capped by the track part's percentile plus the wheel
//! lines' bound over all angles; the quantile by Wilson-Hilferty's cube (within 1 % of the
//! exact one for ν ≥ 2).
//!
//! Lateral and longitudinal are not in the model: its car body has vertical, roll and pitch
//! only (no lateral or longitudinal DOF), so neither C_Cx nor C_Cy is predicted, and a
//! predicted N_MV cannot be formed. They are said so, never filled with zero.

use serde::Serialize;

use crate::comfort::{line_mean_square, Band, Weighting};
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::meter::en12299::{Axis, RMS_INTERVAL_S};
use crate::response::Output;

/// z of the standard normal's 0.95 quantile.
const Z_95: f64 = 1.644_853_626_951_472_2;

/// The predicted values of one axis, m/s².
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PredictedAxis {
    /// √(expected 5 s mean square): the expected C_C.
    pub rms_m_per_s2: f64,
    /// The 95th percentile of the 5 s rms values (a_P95 of a long stationary record).
    pub p95_m_per_s2: f64,
    /// ν_eff of the 5 s mean square (track and wheel lines).
    pub degrees_of_freedom: f64,
    pub track_rms_m_per_s2: f64,
    pub wheel_rms_m_per_s2: f64,
}

/// An axis's prediction, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum AxisPrediction {
    Predicted(PredictedAxis),
    NotInModel { reason: &'static str },
}

/// The predicted EN 12299 values at one operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictedEn12299 {
    pub longitudinal: AxisPrediction,
    pub lateral: AxisPrediction,
    pub vertical: AxisPrediction,
}

const NO_LATERAL: &str = "the model's car body has no lateral DOF (vertical, roll, pitch only)";
const NO_LONGITUDINAL: &str =
    "the model's car body has no longitudinal DOF (vertical, roll, pitch only)";

impl PredictedEn12299 {
    pub fn get(&self, axis: Axis) -> &AxisPrediction {
        match axis {
            Axis::Longitudinal => &self.longitudinal,
            Axis::Lateral => &self.lateral,
            Axis::Vertical => &self.vertical,
        }
    }
}

/// χ²_ν(0.95)/ν by Wilson-Hilferty: (1 − 2/(9ν) + z·√(2/(9ν)))³.
pub fn chi_square_95_over_nu(nu: f64) -> f64 {
    let c = 2.0 / (9.0 * nu);
    (1.0 - c + Z_95 * c.sqrt()).powi(3)
}

/// The predicted values at `op`.
pub fn predict(
    evaluator: &mut Evaluator,
    op: OperatingPoint,
) -> Result<PredictedEn12299, EvaluateError> {
    let spectra = evaluator.spectra(op)?;
    let a = &evaluator.config().analysis;
    let band = Band {
        lo_hz: a.band_low_hz,
        hi_hz: a.band_high_hz,
    };
    let output = Output::OperatorVertical;
    let weights = evaluator
        .response_model(op.load_fraction)?
        .weights(output)
        .overall;
    let weighting = Axis::Vertical.weighting();
    let psd = &spectra.track_psd[output.index()];
    let (mut ms_track, mut g_squared) = (0.0, 0.0);
    for ((&f, &s), &w) in spectra.grid_hz.iter().zip(psd).zip(weights) {
        let g = weighting.squared(f) * s;
        ms_track += w * g;
        g_squared += w * g * g;
    }
    let lines = &spectra.wheel_lines[output.index()];
    let ms_wheel = line_mean_square(lines, band, Some(Weighting::Wb))?;
    let ms_wheel_worst = line_mean_square(
        &spectra.wheel_lines_worst_case[output.index()],
        band,
        Some(Weighting::Wb),
    )?;
    // Σ m_i²/ν_i: the track part with ν = 2·B_e·T (B_e = (∫G)²/∫G²), each line with ν = 2.
    let mut spread_sum = if ms_track > 0.0 {
        g_squared / (2.0 * RMS_INTERVAL_S)
    } else {
        0.0
    };
    for line in lines {
        let m = line_mean_square(std::slice::from_ref(line), band, Some(Weighting::Wb))?;
        spread_sum += m * m / 2.0;
    }
    let ms = ms_track + ms_wheel;
    let track_nu = if g_squared > 0.0 {
        2.0 * RMS_INTERVAL_S * ms_track * ms_track / g_squared
    } else {
        f64::INFINITY
    };
    // No random part at all (a standing car without wheel lines): ν is infinite.
    let nu = if spread_sum > 0.0 {
        ms * ms / spread_sum
    } else {
        f64::INFINITY
    };
    let quantile = |nu: f64| {
        if nu.is_finite() {
            chi_square_95_over_nu(nu)
        } else {
            1.0
        }
    };
    let p95_ms = (ms * quantile(nu)).min(ms_track * quantile(track_nu) + ms_wheel_worst);
    Ok(PredictedEn12299 {
        longitudinal: AxisPrediction::NotInModel {
            reason: NO_LONGITUDINAL,
        },
        lateral: AxisPrediction::NotInModel { reason: NO_LATERAL },
        vertical: AxisPrediction::Predicted(PredictedAxis {
            rms_m_per_s2: (ms_track + ms_wheel).sqrt(),
            p95_m_per_s2: p95_ms.sqrt(),
            degrees_of_freedom: nu,
            track_rms_m_per_s2: ms_track.sqrt(),
            wheel_rms_m_per_s2: ms_wheel.sqrt(),
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comfort::{mean_square, Spectrum};
    use crate::params::Config;

    /// At 60 km/h, full load: the track part, summed with the grid's own quadrature weights,
    /// is the plain trapezoid of |Wb|²S on the same nodes (`comfort::mean_square`) within that
    /// rule's O(h²) error on this grid (docs/model-notes.md: ≤ 1.5e-3 on an rms with a
    /// 0.02 Hz step, so 3e-3 on a mean square); the wheel part is the lines' Wb mean square;
    /// the percentile lies between the expected rms and the track percentile plus the wheel
    /// lines' worst case; x and y are not in the model.
    #[test]
    fn the_vertical_prediction_is_the_wb_weighted_psd_and_lines() {
        let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
        let op = OperatingPoint {
            speed_m_per_s: 60.0 / 3.6,
            load_fraction: 1.0,
        };
        let p = predict(&mut evaluator, op).expect("prediction");
        let AxisPrediction::Predicted(z) = p.vertical else {
            panic!("vertical is predicted: {:?}", p.vertical);
        };
        let spectra = evaluator.spectra(op).expect("spectra");
        let a = &evaluator.config().analysis;
        let band = Band {
            lo_hz: a.band_low_hz,
            hi_hz: a.band_high_hz,
        };
        let i = Output::OperatorVertical.index();
        let spectrum = Spectrum {
            freq_hz: &spectra.grid_hz,
            psd: &spectra.track_psd[i],
        };
        let track = mean_square(spectrum, band, Some(Weighting::Wb)).expect("trapezoid");
        let rel = z.track_rms_m_per_s2.powi(2) / track - 1.0;
        assert!(rel.abs() < 3e-3, "track mean square {rel:+.2e}");
        let wheel =
            line_mean_square(&spectra.wheel_lines[i], band, Some(Weighting::Wb)).expect("lines");
        assert!((z.wheel_rms_m_per_s2.powi(2) / wheel - 1.0).abs() < 1e-12);
        let total = z.track_rms_m_per_s2.powi(2) + z.wheel_rms_m_per_s2.powi(2);
        assert!((z.rms_m_per_s2.powi(2) / total - 1.0).abs() < 1e-12);
        assert!(z.p95_m_per_s2 > z.rms_m_per_s2, "{z:?}");
        assert!(z.degrees_of_freedom > 0.0 && z.degrees_of_freedom.is_finite());
        assert!(matches!(p.lateral, AxisPrediction::NotInModel { .. }));
        assert!(matches!(p.longitudinal, AxisPrediction::NotInModel { .. }));
    }

    /// Exact χ²_ν(0.95) from tables (Abramowitz & Stegun 26.8): ν = 2: 5.99146 (= 2·ln 20),
    /// 5: 11.0705, 30: 43.7730, 100: 124.342; Wilson-Hilferty within 1 %.
    #[test]
    fn wilson_hilferty_matches_the_tables() {
        for (nu, table) in [
            (2.0, 5.99146),
            (5.0, 11.0705),
            (30.0, 43.7730),
            (100.0, 124.342),
        ] {
            let q = chi_square_95_over_nu(nu) * nu;
            assert!((q / table - 1.0).abs() < 1e-2, "ν = {nu}: {q} vs {table}");
        }
    }
}
