//! The sampling statistics of a synthetic record's weighted mean square (docs/synthetic.md
//! "Tolerance"), shared by the tests that measure such records: `synthetic_signals.rs` (by FFT)
//! and `measured.rs` (through the node's meter).

#![allow(dead_code)]

use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::model::N_WHEEL;
use metro_ride::params::Config;
use metro_ride::synthetic::{Record, CHANNELS};
use std::f64::consts::PI;

/// What the model predicts for one channel, with the statistics of the tolerance.
pub struct Expected {
    /// Weighted mean square, track + wheels (the report's total²).
    pub mean_square: f64,
    /// 1σ of a record's estimate of it.
    pub sigma: f64,
    pub b_eff_hz: f64,
}

/// Trapezoid ∫ y df on the prediction's grid within [lo, hi].
fn integrate(grid: &[f64], y: &[f64], lo: f64, hi: f64) -> f64 {
    grid.windows(2)
        .zip(y.windows(2))
        .filter(|(f, _)| f[0] >= lo && f[1] <= hi)
        .map(|(f, y)| 0.5 * (y[0] + y[1]) * (f[1] - f[0]))
        .sum()
}

pub fn expected(
    config: &Config,
    op: OperatingPoint,
    record: &Record,
    c: usize,
    t: f64,
) -> Expected {
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let report = evaluator.evaluate(op).expect("report");
    let axis = [report.vertical, report.roll, report.pitch][c];
    let spectra = evaluator.spectra(op).expect("spectra");
    let output = CHANNELS[c];
    let weighting = output.weighting(config.analysis.weighting);
    let (lo, hi) = (config.analysis.band_low_hz, config.analysis.band_high_hz);
    let grid = &spectra.grid_hz;
    let ws: Vec<f64> = grid
        .iter()
        .zip(&spectra.track_psd[output.index()])
        .map(|(&f, &s)| weighting.squared(f) * s)
        .collect();
    let track_ms = integrate(grid, &ws, lo, hi);
    let squared: Vec<f64> = ws.iter().map(|x| x * x).collect();
    let track_var = integrate(grid, &squared, lo, hi) / t;
    let psd_at = |f: f64| {
        let i = grid.partition_point(|&g| g < f).clamp(1, grid.len() - 1);
        let u = (f - grid[i - 1]) / (grid[i] - grid[i - 1]);
        (1.0 - u) * ws[i - 1] + u * ws[i]
    };
    let mut cross_var = 0.0;
    let mut lines_var = 0.0;
    let lines = evaluator.wheels().lines(op.speed_m_per_s, hi);
    let response = evaluator
        .response_model(op.load_fraction)
        .expect("response");
    let terms = response.wheel_line_terms(&lines, &[output]);
    let f_w = op.speed_m_per_s / (2.0 * PI * config.vehicle.tyre.radius_m);
    for term in terms[0].iter().filter(|l| (lo..=hi).contains(&l.freq_hz)) {
        let w2 = weighting.squared(term.freq_hz);
        let c2: Vec<f64> = term.each_wheel.iter().map(|x| x.norm_sqr() * w2).collect();
        cross_var += c2.iter().sum::<f64>() * psd_at(term.freq_hz) / t;
        for j in 0..N_WHEEL {
            for l in j + 1..N_WHEEL {
                let rate = |e: f64| 2.0 * PI * term.harmonic as f64 * f_w / (1.0 + e);
                let dw = rate(record.drift.radius_offset[j]) - rate(record.drift.radius_offset[l]);
                let x = 0.5 * dw * t;
                let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
                lines_var += c2[j] * c2[l] * sinc * sinc / 2.0;
            }
        }
    }
    let mean_square = axis.weighted.total.powi(2);
    eprintln!(
        "  σ/E: track {:.4} cross {:.4} lines {:.4}",
        track_var.sqrt() / mean_square,
        cross_var.sqrt() / mean_square,
        lines_var.sqrt() / mean_square
    );
    Expected {
        mean_square,
        sigma: (track_var + cross_var + lines_var).sqrt(),
        b_eff_hz: track_ms * track_ms / (track_var * t),
    }
}

/// The prediction of a channel's unweighted mean square in [lo, hi] from its track PSD `psd`
/// on `grid` and its lines (each wheel's complex part `terms`, acceleration), with the same
/// sampling statistics as [`expected`]: ∫S df + Σ_k Σ_j |c_jk|²/2 with Var from the track's
/// ∫S² df/T, the track × line terms and the wheels' cross terms at the record's drift.
#[allow(clippy::too_many_arguments)]
pub fn expected_unweighted(
    grid: &[f64],
    psd: &[f64],
    line_mean_square: f64,
    terms: &[metro_ride::response::WheelLineTerms],
    record: &Record,
    f_w: f64,
    (lo, hi): (f64, f64),
    t: f64,
) -> Expected {
    let track_ms = integrate(grid, psd, lo, hi);
    let squared: Vec<f64> = psd.iter().map(|x| x * x).collect();
    let track_var = integrate(grid, &squared, lo, hi) / t;
    let psd_at = |f: f64| {
        let i = grid.partition_point(|&g| g < f).clamp(1, grid.len() - 1);
        let u = (f - grid[i - 1]) / (grid[i] - grid[i - 1]);
        (1.0 - u) * psd[i - 1] + u * psd[i]
    };
    let (mut cross_var, mut lines_var) = (0.0, 0.0);
    for term in terms.iter().filter(|l| (lo..=hi).contains(&l.freq_hz)) {
        let c2: Vec<f64> = term.each_wheel.iter().map(|x| x.norm_sqr()).collect();
        cross_var += c2.iter().sum::<f64>() * psd_at(term.freq_hz) / t;
        for j in 0..N_WHEEL {
            for l in j + 1..N_WHEEL {
                let rate = |e: f64| 2.0 * PI * term.harmonic as f64 * f_w / (1.0 + e);
                let dw = rate(record.drift.radius_offset[j]) - rate(record.drift.radius_offset[l]);
                let x = 0.5 * dw * t;
                let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
                lines_var += c2[j] * c2[l] * sinc * sinc / 2.0;
            }
        }
    }
    Expected {
        mean_square: track_ms + line_mean_square,
        sigma: (track_var + cross_var + lines_var).sqrt(),
        b_eff_hz: track_ms * track_ms / (track_var * t),
    }
}
