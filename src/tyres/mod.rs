//! Which tyre: each tyre's out-of-roundness and rolling radius from the order-tracked IMU
//! channels, in service.
//!
//! How it fits: above [`crate::orders`] (the revolutions of each IMU site) and the model (each
//! tyre's line response at each channel, through [`LineModel`]); `metro_ride tyres` reads a
//! bag into it. The eight tyres never share a rolling radius exactly, so tyre p's harmonic-k
//! line sits at order k·(1 + e_p), e_p = r₀/r_p − 1, and over M revolutions the lines
//! separate once their offsets differ by more than ~1/M. The chain:
//! - [`rows`]: the sites' revolutions joined into one row per revolution, whitened per
//!   channel by the noise floor of its order spectrum;
//! - [`search`]: the lines, by the matched filter of each tyre's model pattern (a GLRT, the
//!   largest over the tyres) and CLEAN subtraction, each with its offset's uncertainty;
//! - [`assign`]: the tyres given to the lines by the explained energy of every group of
//!   tyres at every line (two tyres closer than the run resolves share a line, and may or may
//!   not be split by their patterns over the channels);
//! - [`fit`]: every assigned tyre's complex amplitude at harmonics 1 and 2 by one least-squares
//!   fit per piece, in units of its configured line.
//!
//! [`record`] feeds a synthetic record through the tracker, for the tests, the accuracy
//! script and the benchmark.
//!
//! The method, its limits and what a maintainer does with the output: docs/tyres.md.

pub mod assign;
pub mod fit;
pub mod model;
pub mod record;
pub mod rows;
pub mod search;

pub use record::track_record;
pub use rows::SiteRevolutions;

use crate::model::{Wheel, N_WHEEL};
use crate::orders::N_HARMONIC;
use num_complex::Complex64;
use serde::Serialize;

/// A channel's response to each tyre's configured defect at one revolution's speed and load:
/// `[harmonic][tyre]`, complex peak amplitude in the channel's measured unit (m/s², rad/s).
pub type ChannelLines = [[Complex64; N_WHEEL]; N_HARMONIC];

/// The model's side: each channel's [`ChannelLines`] at a speed and load, in the order the
/// sites' channels are joined.
pub trait LineModel {
    fn channel_lines(
        &mut self,
        speed_m_per_s: f64,
        load_fraction: f64,
    ) -> Result<Vec<ChannelLines>, TyreError>;
}

#[derive(Debug, thiserror::Error)]
pub enum TyreError {
    #[error(
        "tyres: no revolution counted (none run above the minimum speed with its samples whole)"
    )]
    NoRevolutions,
    #[error("tyres: a piece of {0} revolutions is longer than the order spectra allow")]
    TooLong(u64),
    #[error("tyres: the model gave {got} channels, the sites have {expected}")]
    Channels { got: usize, expected: usize },
    #[error("tyres: model: {0}")]
    Model(String),
}

/// The span of motion an estimate uses by default (s): the last 10 minutes (issue 32).
pub const DEFAULT_SPAN_S: f64 = 600.0;
/// Slowest revolution counted by default (m/s, 18 km/h): below it the lines sit under 2 Hz,
/// among the car-body modes, and the tyre's response is small.
pub const DEFAULT_MIN_SPEED_M_PER_S: f64 = 5.0;
/// Out-of-roundness ratio flagged by default: twice the spread a healthy car's estimates
/// show in the tests (within 25 % of 1), half the smallest defect the issue plants (2×).
pub const DEFAULT_FLAG_RATIO: f64 = 1.5;
/// Largest |e| searched by default: a 3 % radius difference, twice the widest spread the
/// issue asks to handle.
pub const DEFAULT_MAX_OFFSET: f64 = 0.03;
/// False-line probability per run by default.
pub const DEFAULT_FALSE_ALARM: f64 = 1e-3;
/// Longest speed silence bridged by default (s).
pub const DEFAULT_MAX_SPEED_GAP_S: f64 = 2.0;

/// How to estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreSettings {
    /// r₀ (m).
    pub radius_m: f64,
    /// Largest |e_p| searched (relative order offset).
    pub max_offset: f64,
    /// False-line probability over the whole search of one run.
    pub false_alarm: f64,
    /// Out-of-roundness ratio (estimated over configured) from which a tyre is flagged.
    pub flag_ratio: f64,
    /// The configured radius-deviation amplitude of each tyre's harmonics 1 and 2 (m).
    pub nominal_harmonic_m: [[f64; N_WHEEL]; N_HARMONIC],
}

impl TyreSettings {
    /// The defaults for the evaluator's configuration (its rolling radius and tyres).
    pub fn for_model(evaluator: &crate::evaluate::Evaluator) -> TyreSettings {
        TyreSettings {
            radius_m: evaluator.config().vehicle.tyre.radius_m,
            max_offset: DEFAULT_MAX_OFFSET,
            false_alarm: DEFAULT_FALSE_ALARM,
            flag_ratio: DEFAULT_FLAG_RATIO,
            nominal_harmonic_m: model::nominal_harmonics(evaluator),
        }
    }

    /// The order tracker's settings that go with these.
    pub fn tracker(&self, span_s: f64, min_speed_m_per_s: f64) -> crate::orders::TrackerConfig {
        crate::orders::TrackerConfig {
            radius_m: self.radius_m,
            min_speed_m_per_s,
            span_s,
            max_speed_gap_s: DEFAULT_MAX_SPEED_GAP_S,
        }
    }
}

/// One line found, and the tyres at it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TyreLine {
    /// e = r₀/r − 1 of the tyres at it.
    pub order_offset: f64,
    /// Its 1σ uncertainty.
    pub order_offset_sigma: f64,
    /// Detection statistic (explained energy over the noise, the GLRT's value).
    pub statistic: f64,
    /// The tyres given to it (indices, the model's wheel order).
    pub tyres: Vec<usize>,
    /// The tyre whose pattern alone matches it best, and the explained-energy margin to the
    /// second best.
    pub best_tyre: usize,
    pub margin: f64,
    /// √(statistic / the energy of the best tyre's configured line): about the line's
    /// amplitude over that tyre's configured one.
    pub excess: f64,
    /// Whether the tyres sharing it are told apart by their patterns (one tyre: true).
    pub separable: bool,
}

/// One tyre's estimates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TyreEstimate {
    /// Its position as the model labels it (e.g. "axle 1 left").
    pub position: String,
    /// The line it was given, if it showed one.
    pub line: Option<usize>,
    /// Rolling radius minus the mean of [`TyreReport::radius_reference`] (m), with 1σ.
    pub relative_radius_m: Option<f64>,
    pub relative_radius_sigma_m: Option<f64>,
    /// Estimated over configured amplitude of harmonics 1 and 2, with 1σ.
    pub ratio: [Option<f64>; N_HARMONIC],
    pub ratio_sigma: [Option<f64>; N_HARMONIC],
    /// Radius-deviation amplitude of harmonics 1 and 2 (m): the ratio times the configured.
    pub harmonic_m: [Option<f64>; N_HARMONIC],
    /// Out of round beyond [`TyreSettings::flag_ratio`]: judged at harmonic 2, the tread's
    /// shape alone (harmonic 1 carries the unbalance too), and only for the tyre whose pattern
    /// matches its line best (a tyre the assignment put on another's line, as the floor IMU
    /// alone does with the axles of a bogie, carries that tyre's ratio: 13 of 50 healthy
    /// floor-alone runs flagged one before this rule, docs/tyres.md).
    pub flagged: bool,
}

/// The estimate of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TyreReport {
    pub revolutions: usize,
    pub pieces: usize,
    /// 1/M of the longest piece: lines closer than this are not resolved.
    pub resolution: f64,
    pub lines: Vec<TyreLine>,
    pub tyres: Vec<TyreEstimate>,
    /// The tyres whose mean radius the relative radii are against: those alone on their line
    /// and its best match (all the tyres seen when none is).
    pub radius_reference: Vec<usize>,
    /// The best-matching tyre of the line that stands highest above its configured size
    /// ([`TyreLine::excess`]): unlike the ratios, it does not depend on how tyres the IMUs
    /// barely tell apart were assigned (with the floor IMU alone the leading and trailing
    /// axles of a bogie).
    pub worst_tyre: Option<usize>,
}

/// Estimates the tyres from the revolutions of each site against `evaluator`'s model (the
/// car as configured), with the load at each revolution's time from `load_at`.
pub fn estimate(
    sites: &[SiteRevolutions],
    load_at: &dyn Fn(f64) -> f64,
    evaluator: &mut crate::evaluate::Evaluator,
    settings: &TyreSettings,
) -> Result<TyreReport, TyreError> {
    let mut model = model::ImuLines {
        evaluator,
        channels: sites.iter().flat_map(|s| s.site.channels()).collect(),
    };
    let rows = rows::Rows::join(sites, load_at, &mut model, settings)?;
    let found = search::lines(&rows, settings)?;
    let assignment = assign::assign(&rows, &found, settings);
    let fitted = fit::fit(&rows, &found, &assignment);
    Ok(report(&rows, &found, &assignment, &fitted, settings))
}

fn report(
    rows: &rows::Rows,
    found: &[search::Found],
    assignment: &assign::Assignment,
    fitted: &fit::Fitted,
    settings: &TyreSettings,
) -> TyreReport {
    let radius = |e: f64| settings.radius_m / (1.0 + e);
    let radius_reference = reference_tyres(found, assignment);
    let mean_radius = radius_reference
        .iter()
        .filter_map(|&p| assignment.line_of[p].map(|l| radius(found[l].offset)))
        .sum::<f64>()
        / radius_reference.len().max(1) as f64;
    let tyres: Vec<TyreEstimate> = Wheel::all()
        .iter()
        .enumerate()
        .map(|(p, wheel)| {
            let line = assignment.line_of[p];
            let ratio: [Option<f64>; N_HARMONIC] = std::array::from_fn(|h| fitted.ratio[h][p]);
            let ratio_sigma = std::array::from_fn(|h| fitted.sigma[h][p]);
            TyreEstimate {
                position: wheel.to_string(),
                line,
                relative_radius_m: line.map(|l| radius(found[l].offset) - mean_radius),
                relative_radius_sigma_m: line.map(|l| {
                    settings.radius_m * found[l].offset_sigma / (1.0 + found[l].offset).powi(2)
                }),
                ratio,
                ratio_sigma,
                harmonic_m: std::array::from_fn(|h| {
                    ratio[h].map(|r| r * settings.nominal_harmonic_m[h][p])
                }),
                flagged: ratio[1].is_some_and(|r| r >= settings.flag_ratio)
                    && line.is_some_and(|l| found[l].best_tyre == p),
            }
        })
        .collect();
    let lines: Vec<TyreLine> = found
        .iter()
        .enumerate()
        .map(|(l, f)| TyreLine {
            order_offset: f.offset,
            order_offset_sigma: f.offset_sigma,
            statistic: f.statistic,
            tyres: (0..N_WHEEL)
                .filter(|&p| assignment.line_of[p] == Some(l))
                .collect(),
            best_tyre: f.best_tyre,
            margin: f.margin,
            excess: excess(rows, f),
            separable: assignment.separable[l],
        })
        .collect();
    let worst_tyre = lines
        .iter()
        .max_by(|a, b| a.excess.total_cmp(&b.excess))
        .map(|l| l.best_tyre);
    TyreReport {
        revolutions: rows.len(),
        pieces: rows.pieces(),
        resolution: rows.resolution(),
        lines,
        tyres,
        radius_reference,
        worst_tyre,
    }
}

/// The tyres alone on their line and its best match: a tyre given to a line another tyre
/// matches better, or sharing one, may carry another tyre's radius, and one such radius 10 mm
/// off moves the mean of eight by 1.2 mm (the accuracy runs in docs/tyres.md).
fn reference_tyres(found: &[search::Found], assignment: &assign::Assignment) -> Vec<usize> {
    let alone = |p: usize| {
        assignment.line_of[p].is_some_and(|l| {
            found[l].best_tyre == p
                && assignment.line_of.iter().filter(|x| **x == Some(l)).count() == 1
        })
    };
    let sure: Vec<usize> = (0..N_WHEEL).filter(|&p| alone(p)).collect();
    if sure.is_empty() {
        (0..N_WHEEL)
            .filter(|&p| assignment.line_of[p].is_some())
            .collect()
    } else {
        sure
    }
}

/// √(T / N) of a line: N the energy of its best tyre's configured line over the run.
fn excess(rows: &rows::Rows, f: &search::Found) -> f64 {
    let energy: f64 = (0..rows.channels())
        .flat_map(|c| rows.pattern[c].iter())
        .flat_map(|h| h.iter())
        .map(|g| g[f.best_tyre].norm_sqr())
        .sum();
    if energy > 0.0 {
        (f.statistic / energy).sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests;
