//! The validation report (`metro_ride validate`, `docs/validation.md`): every result of the thesis
//! in `config/thesis_results.yaml` ([`crate::thesis`]) beside the model's, under the default
//! configuration and each [`Variant`], with a verdict by a stated rule ([`crate::verdict`]).
//!
//! Per variant it runs what the thesis's numbers need and no more ([`run_variant`]): the modes at
//! full load, the operating points of secs. 5.3.1-5.3.2 (one evaluator), the 28 design cases of
//! secs. 5.3.3-5.3.16 with the nominal design and the discrete optimal set of sec. 5.4 (the
//! study's own [`crate::study::run_cases`] and [`crate::study::optimise::discrete_optimum`]), and
//! the modes of the few parameter changes whose frequencies the text states, and the curves of
//! the chapter-4 figures with their peaks ([`figures`]), and the modes of the parameter changes
//! whose mode shifts secs. 5.3.7-5.3.15 state. The study's
//! continuous optimum is not run: the thesis has no counterpart, and it would triple the time.
//! Besides the variants, the load model is shown under both readings of Table 4.1's car body mass
//! (loaded car, the default, or empty car).
//!
//! Everything is deterministic (each case builds its own evaluator; rayon only changes the order
//! of work, not of results), and [`report::markdown`] prints fixed digits, so the report is
//! byte-stable for a given configuration and build.

pub mod figures;
pub mod report;

use crate::comfort::ComfortError;
use crate::comfort::WeightingScheme;
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::modal::{Family, Mode};
use crate::params::{Config, DampingModel, WheelPhases};
use crate::study::optimise::{discrete_optimum, Optimum};
use crate::study::{run_cases, CaseResult, Evaluation, Metrics, StudyError, StudySettings};
use crate::thesis::{family, OperatingGroup, ThesisError, ThesisResults, THESIS_RESULTS_YAML};
use crate::units::KMH_PER_M_PER_S;
use crate::verdict::Precision;
use figures::FigureCurve;
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};

/// The operator point's longitudinal position of the x = 7.0 m variant (m from the car c.g.): the
/// thesis measured "directly behind the metro operator" (sec. 3.2) without a distance.
pub const OPERATOR_BEHIND_X_M: f64 = 7.0;

/// File name of the report inside the output directory.
pub const REPORT_FILE: &str = "validation.md";

#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error(transparent)]
    Thesis(#[from] ThesisError),
    // Boxed: the pipeline's errors are large and these travel up through every caller.
    #[error("variant {variant}: {source}")]
    Study {
        variant: String,
        #[source]
        source: Box<StudyError>,
    },
    #[error("variant {variant}: {source}")]
    Evaluate {
        variant: String,
        #[source]
        source: Box<EvaluateError>,
    },
    #[error("comfort class: {0}")]
    Comfort(#[from] ComfortError),
    #[error(transparent)]
    Peaks(#[from] crate::response::peaks::PeakError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// A configuration the thesis's numbers are compared under.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Short column name.
    pub key: &'static str,
    /// What differs from the default, in words.
    pub description: String,
    pub config: Config,
}

/// The default configuration and its variants: aligned wheel angles, element-built
/// damping, the operator point 7.0 m ahead of the c.g. and the thesis's own weighting (eq. 5.11).
pub fn variants(base: &Config) -> Vec<Variant> {
    let mut out = vec![Variant {
        key: "default",
        description: format!(
            "the configuration as given (`wheels.phases: {}`, `damping.model: {}`, operator point x = {:.2} m, `analysis.weighting: {}`)",
            key_of(&base.wheels.phases),
            key_of(&base.damping.model),
            base.operator_point.x_m,
            base.analysis.weighting.key()
        ),
        config: base.clone(),
    }];
    let mut aligned = base.clone();
    aligned.wheels.phases = WheelPhases::Aligned;
    out.push(Variant {
        key: "aligned",
        description: "`wheels.phases: aligned`: every wheel's out-of-roundness peak at the contact at t = 0, the eight wheels' lines summed coherently".into(),
        config: aligned,
    });
    let mut elements = base.clone();
    elements.damping.model = DampingModel::Elements;
    out.push(Variant {
        key: "elements",
        description: "`damping.model: elements`: the damping matrix built from Table 4.1's dampers as printed".into(),
        config: elements,
    });
    let mut x7 = base.clone();
    x7.operator_point.x_m = OPERATOR_BEHIND_X_M;
    out.push(Variant {
        key: "x = 7.0 m",
        description: format!(
            "operator point at x = {OPERATOR_BEHIND_X_M:.1} m (default {:.2} m): the thesis's measurement point is \"directly behind the metro operator\" (sec. 3.2), position not given",
            base.operator_point.x_m
        ),
        config: x7,
    });
    let mut eq511 = base.clone();
    eq511.analysis.weighting = WeightingScheme::ThesisEq511;
    out.push(Variant {
        key: "eq. 5.11",
        description: "`analysis.weighting: thesis_eq_5_11`: Wk with the upward step Hs squared, as the thesis's eq. 5.11 prints it".into(),
        config: eq511,
    });
    out
}

/// A mode as the comparisons need it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeInfo {
    pub family: Family,
    pub families: Vec<Family>,
    pub label: String,
    pub natural_frequency_hz: f64,
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
}

impl From<&Mode> for ModeInfo {
    fn from(m: &Mode) -> Self {
        ModeInfo {
            family: m.family,
            families: m.families(),
            label: m.label.clone(),
            natural_frequency_hz: m.natural_frequency_hz,
            damped_frequency_hz: m.damped_frequency_hz,
            damping_ratio: m.damping_ratio,
        }
    }
}

/// One evaluated operating point of secs. 5.3.1-5.3.2.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingResult {
    pub group: OperatingGroup,
    /// km/h (speed) or % (load).
    pub level: f64,
    pub metrics: Metrics,
}

/// What one variant gives.
#[derive(Debug, Clone)]
pub struct VariantRun {
    pub variant: Variant,
    /// Modes at full load, by natural frequency.
    pub modes: Vec<ModeInfo>,
    /// Speeds at the design load and loads at the design speed.
    pub operating: Vec<OperatingResult>,
    /// f_w (Hz) at each `wheel_frequency` entry's speed, in the data file's order.
    pub wheel_hz: Vec<f64>,
    /// Modes of each `mode_statements` entry's configuration (the nominal one when the entry
    /// changes no parameter), in the data file's order.
    pub statement_modes: Vec<Vec<ModeInfo>>,
    /// The nominal design at the design point.
    pub nominal: Evaluation,
    /// The 28 design cases (and the 14 nominal-level ones).
    pub cases: Vec<CaseResult>,
    /// The discrete optimal set of sec. 5.4.
    pub discrete: Optimum,
    /// The curves of each `figure_peaks` entry (its bodies in order), with their peaks.
    pub figure_curves: Vec<Vec<FigureCurve>>,
    /// Modes of each `mode_shifts` entry's parameter at each of its levels, in the data file's
    /// order (by natural frequency, like `modes`).
    pub shift_modes: Vec<Vec<Vec<ModeInfo>>>,
}

impl VariantRun {
    /// Metrics of an operating level, if it was evaluated.
    pub fn operating(&self, group: OperatingGroup, level: f64) -> Option<&Metrics> {
        self.operating
            .iter()
            .find(|o| o.group == group && o.level == level)
            .map(|o| &o.metrics)
    }
}

/// The load model under one reading of Table 4.1's car body mass.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadReading {
    /// `load.reference_fraction`: the load Table 4.1's m_c holds at.
    pub reference_fraction: f64,
    pub rows: Vec<LoadRow>,
}

/// One load of a [`LoadReading`].
#[derive(Debug, Clone, PartialEq)]
pub struct LoadRow {
    pub load_percent: f64,
    pub car_body_mass_kg: f64,
    pub car_vertical_hz: Option<f64>,
    pub metrics: Metrics,
}

/// Everything the report shows.
#[derive(Debug, Clone)]
pub struct Validation {
    pub thesis: ThesisResults,
    /// The thesis's reading precision, from the data file.
    pub precision: Precision,
    pub settings: StudySettings,
    pub runs: Vec<VariantRun>,
    /// The default reading (Table 4.1 at full load) and the empty-car reading.
    pub load_readings: Vec<LoadReading>,
}

/// Loads of sec. 5.3.2 and the speeds of sec. 5.3.1 that every variant evaluates, beside the
/// levels the statements name (65 and 70 km/h of sec. 6.3 bullet 4).
fn operating_levels(thesis: &ThesisResults, group: OperatingGroup) -> Vec<f64> {
    let mut levels: Vec<f64> = match group {
        OperatingGroup::Speed => vec![45.0, 60.0, 75.0],
        OperatingGroup::Load => vec![0.0, 50.0, 100.0],
    };
    for s in thesis.operating.iter().filter(|s| s.group == group) {
        for c in &s.claims {
            levels.extend(&c.levels);
        }
    }
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    levels
}

fn metrics_of(r: &crate::evaluate::RideReport) -> Metrics {
    Metrics {
        vertical: r.vertical,
        roll: r.roll,
        pitch: r.pitch,
    }
}

/// Runs one variant (see the module doc for what it evaluates).
pub fn run_variant(
    thesis: &ThesisResults,
    settings: &StudySettings,
    variant: Variant,
) -> Result<VariantRun, ValidateError> {
    let key = variant.key.to_string();
    let eval_err = |source| ValidateError::Evaluate {
        variant: key.clone(),
        source: Box::new(source),
    };
    let study_err = |source| ValidateError::Study {
        variant: key.clone(),
        source: Box::new(source),
    };
    let design = settings.design_point();
    let mut evaluator = Evaluator::new(variant.config.clone()).map_err(eval_err)?;
    let modes: Vec<ModeInfo> = evaluator
        .modes(settings.design_load)
        .map_err(eval_err)?
        .iter()
        .map(ModeInfo::from)
        .collect();

    let mut operating = Vec::new();
    for group in [OperatingGroup::Speed, OperatingGroup::Load] {
        for level in operating_levels(thesis, group) {
            let op = match group {
                OperatingGroup::Speed => OperatingPoint {
                    speed_m_per_s: level / KMH_PER_M_PER_S,
                    load_fraction: settings.design_load,
                },
                OperatingGroup::Load => OperatingPoint {
                    speed_m_per_s: design.speed_m_per_s,
                    load_fraction: level / 100.0,
                },
            };
            let report = evaluator.evaluate(op).map_err(eval_err)?;
            operating.push(OperatingResult {
                group,
                level,
                metrics: metrics_of(&report),
            });
        }
    }
    let wheel_hz = thesis
        .wheel_frequency
        .iter()
        .map(|w| {
            evaluator
                .wheels()
                .wheel_frequency_hz(w.speed_kmh / KMH_PER_M_PER_S)
        })
        .collect();

    let mut statement_modes = Vec::new();
    for s in &thesis.mode_statements {
        let list = match (s.parameter, s.level) {
            (Some(p), Some(level)) => {
                let config = p.scaled(&variant.config, f64::from(level) / 100.0);
                let mut e = Evaluator::new(config).map_err(eval_err)?;
                e.modes(settings.design_load)
                    .map_err(eval_err)?
                    .iter()
                    .map(ModeInfo::from)
                    .collect()
            }
            _ => modes.clone(),
        };
        statement_modes.push(list);
    }

    let mut shift_modes = Vec::new();
    for s in &thesis.mode_shifts {
        let mut per_level = Vec::new();
        for level in &s.levels {
            let config = s
                .parameter
                .scaled(&variant.config, f64::from(*level) / 100.0);
            let mut e = Evaluator::new(config).map_err(eval_err)?;
            let modes: Vec<ModeInfo> = e
                .modes(settings.design_load)
                .map_err(eval_err)?
                .iter()
                .map(ModeInfo::from)
                .collect();
            per_level.push(modes);
        }
        shift_modes.push(per_level);
    }
    let figure_curves = figures::figure_curves(
        &mut evaluator,
        &thesis.figure_peaks,
        settings.design_load,
        &key,
    )?;

    let (nominal, cases) =
        run_cases(&variant.config, settings, &ProgressBar::hidden()).map_err(study_err)?;
    let discrete =
        discrete_optimum(&variant.config, settings, &nominal, &cases).map_err(study_err)?;
    Ok(VariantRun {
        variant,
        modes,
        operating,
        wheel_hz,
        statement_modes,
        nominal,
        cases,
        discrete,
        figure_curves,
        shift_modes,
    })
}

/// The load model with Table 4.1's car body mass held at `reference_fraction` of the rated load:
/// body mass, car vertical frequency and the rms at the loads of sec. 5.3.2 (60 km/h).
pub fn load_reading(
    base: &Config,
    settings: &StudySettings,
    reference_fraction: f64,
) -> Result<LoadReading, ValidateError> {
    let mut config = base.clone();
    config.load.reference_fraction = reference_fraction;
    let eval_err = |source| ValidateError::Evaluate {
        variant: format!("load reference {reference_fraction}"),
        source: Box::new(source),
    };
    let mut e = Evaluator::new(config.clone()).map_err(eval_err)?;
    let mut rows = Vec::new();
    for load_percent in [0.0, 50.0, 100.0] {
        let load = load_percent / 100.0;
        let car_vertical_hz = e
            .modes(load)
            .map_err(eval_err)?
            .iter()
            .find(|m| m.family == Family::CarVertical)
            .map(|m| m.natural_frequency_hz);
        let report = e
            .evaluate(OperatingPoint {
                speed_m_per_s: settings.design_point().speed_m_per_s,
                load_fraction: load,
            })
            .map_err(eval_err)?;
        rows.push(LoadRow {
            load_percent,
            car_body_mass_kg: config.car_body_at_load(load).mass_kg,
            car_vertical_hz,
            metrics: metrics_of(&report),
        });
    }
    Ok(LoadReading {
        reference_fraction,
        rows,
    })
}

/// The study settings the validation runs: the thesis's design point and levels, only the design
/// cases (the operating points are evaluated separately), no continuous optimiser.
pub fn settings() -> StudySettings {
    let mut s = StudySettings {
        speeds_kmh: Vec::new(),
        loads: Vec::new(),
        ..StudySettings::default()
    };
    s.optimiser.max_evaluations = 0;
    s
}

/// Runs every variant and both load readings on `base`.
pub fn run(base: &Config) -> Result<Validation, ValidateError> {
    let thesis = ThesisResults::from_yaml_str(THESIS_RESULTS_YAML)?;
    let precision = Precision::of(&thesis)?;
    let settings = settings();
    let runs = variants(base)
        .into_iter()
        .map(|v| run_variant(&thesis, &settings, v))
        .collect::<Result<Vec<_>, _>>()?;
    // The empty-car reading: Table 4.1's m_c is the car at 0 % load.
    let load_readings = vec![
        load_reading(base, &settings, base.load.reference_fraction)?,
        load_reading(base, &settings, 0.0)?,
    ];
    Ok(Validation {
        thesis,
        precision,
        settings,
        runs,
        load_readings,
    })
}

/// Runs the validation on `base` and writes `dir/validation.md` (the directory is created if
/// needed); returns the path written.
pub fn write_report(base: &Config, dir: &Path) -> Result<PathBuf, ValidateError> {
    let validation = run(base)?;
    let text = report::markdown(&validation)?;
    std::fs::create_dir_all(dir).map_err(|source| ValidateError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let path = dir.join(REPORT_FILE);
    crate::limits::write::replace(&path, text.as_bytes()).map_err(|source| ValidateError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// The snake-case YAML key of a configuration enum (its serde name).
fn key_of<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The family of a data-file key; the data file was checked on parsing, so a miss is a defect
/// of this crate, reported as an error rather than a panic.
pub(crate) fn family_of(key: &str) -> Result<Family, ValidateError> {
    family(key)
        .ok_or_else(|| ValidateError::Thesis(ThesisError::Invalid(format!("unknown family {key}"))))
}
