//! The parametric study itself: the sensitivity analysis of the thesis's chapter 5, the optimal
//! parameter set of sec. 5.4, and a continuous optimiser over the same ±20 % box. It computes
//! and returns a [`Study`]; writing it out is the job of `study_report`, and comparing it with
//! the thesis's numbers that of `validate`, both layers above this one.
//!
//! A study *case* is a named transformation of the nominal [`Config`] plus an operating point:
//! - operating parameters (secs. 5.3.1-5.3.2): speed 45 / 60 / 75 km/h at 100 % load, load
//!   0 / 50 / 100 % at 60 km/h, the nominal design;
//! - design parameters (secs. 5.3.3-5.3.16): one [`Parameter`] at 80 / 100 / 120 % of nominal,
//!   one at a time, at 60 km/h and 100 % load.
//!
//! [`parameter`] describes what a case varies (one table row per design parameter). Each case
//! changes exactly one configuration field ([`Parameter::config_path`]), on a clone of the
//! nominal configuration; `tests/study.rs` compares the two configurations leaf by leaf.
//! Every case builds its own [`Evaluator`] (model, 46-state eigen-decomposition and frequency
//! grid) and the cases run in parallel on rayon's pool. For each case we keep the overall,
//! weighted and band rms of the three axes (track, wheel and total parts), the objective, the
//! modes, and the modes whose natural frequency moved by more than 1 % against the nominal
//! design (compared by index, both sorted by frequency).
//!
//! [`run`] does the whole study: cases, the discrete optimum (best of 80 / 100 / 120 % per
//! parameter, [`optimise::discrete_optimum`]) and the continuous optimum
//! ([`optimise::pattern_search`]). docs/study.md describes the study and its results.

pub mod optimise;
pub mod parameter;

pub use parameter::{apply_factors, Group, Parameter, Plane, N_PARAMETER};

use crate::comfort::metrics::{PITCH_COMFORT_FACTOR_M_PER_RAD, ROLL_COMFORT_FACTOR_M_PER_RAD};
use crate::evaluate::{AxisMetrics, EvaluateError, Evaluator, ModeSummary, OperatingPoint};
use crate::params::{Config, ConfigError};
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

use crate::units::KMH_PER_M_PER_S;

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("case {case}: {source}")]
    Evaluate {
        case: String,
        #[source]
        source: EvaluateError,
    },
    #[error("case {case}: the configuration is invalid: {source}")]
    Config {
        case: String,
        #[source]
        source: ConfigError,
    },
    #[error("study settings: {0}")]
    Settings(String),
}

/// The three axes of the performance measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    Vertical,
    Roll,
    Pitch,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::Vertical, Axis::Roll, Axis::Pitch];

    pub fn name(self) -> &'static str {
        match self {
            Axis::Vertical => "vertical",
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Axis::Vertical => "m/s²",
            Axis::Roll | Axis::Pitch => "rad/s²",
        }
    }
}

/// The three performance measures of sec. 5.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// Unweighted, 0.5-20 Hz (eqs. 5.1-5.3).
    Overall,
    /// ISO 2631-1 weighted (Wk vertical, We roll and pitch), 0.5-20 Hz.
    Weighted,
    /// Unweighted, 4-8 Hz (sec. 5.2.3).
    Band,
}

impl Measure {
    pub const ALL: [Measure; 3] = [Measure::Overall, Measure::Weighted, Measure::Band];

    pub fn name(self) -> &'static str {
        match self {
            Measure::Overall => "overall",
            Measure::Weighted => "weighted",
            Measure::Band => "band",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Measure::Overall => "overall rms (0.5-20 Hz)",
            Measure::Weighted => "weighted rms (Wk / We, 0.5-20 Hz)",
            Measure::Band => "band rms (4-8 Hz)",
        }
    }

    /// [`Measure::description`] naming the weighting of `axis`.
    pub fn description_for(self, axis: Axis) -> &'static str {
        match (self, axis) {
            (Measure::Weighted, Axis::Vertical) => "weighted rms (Wk, 0.5-20 Hz)",
            (Measure::Weighted, _) => "weighted rms (We, 0.5-20 Hz)",
            _ => self.description(),
        }
    }
}

/// The performance measures of one evaluation: three axes × three measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Operator floor point, m/s².
    pub vertical: AxisMetrics,
    /// Car-body roll, rad/s².
    pub roll: AxisMetrics,
    /// Car-body pitch, rad/s².
    pub pitch: AxisMetrics,
}

impl Metrics {
    pub fn axis(&self, axis: Axis) -> &AxisMetrics {
        match axis {
            Axis::Vertical => &self.vertical,
            Axis::Roll => &self.roll,
            Axis::Pitch => &self.pitch,
        }
    }

    /// The total (track + wheel) rms of one axis and measure.
    pub fn get(&self, axis: Axis, measure: Measure) -> f64 {
        let a = self.axis(axis);
        match measure {
            Measure::Overall => a.overall.total,
            Measure::Weighted => a.weighted.total,
            Measure::Band => a.band.total,
        }
    }
}

/// What the optimisers minimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// J = a_wz + 0.63·a_wθ + 0.40·a_wφ (m/s²): weighted vertical rms plus the weighted roll and
    /// pitch rms times the ISO 2631-1 rotational comfort factors (m/rad). The default.
    #[default]
    WeightedSum,
    /// The point vibration total value √(a_wz² + (0.63 a_wθ)² + (0.40 a_wφ)²), m/s².
    PointVibrationTotalValue,
    /// The weighted vertical rms a_wz alone, m/s².
    WeightedVertical,
}

impl Objective {
    pub fn value(self, m: &Metrics) -> f64 {
        let z = m.vertical.weighted.total;
        let roll = ROLL_COMFORT_FACTOR_M_PER_RAD * m.roll.weighted.total;
        let pitch = PITCH_COMFORT_FACTOR_M_PER_RAD * m.pitch.weighted.total;
        match self {
            Objective::WeightedSum => z + roll + pitch,
            Objective::PointVibrationTotalValue => (z * z + roll * roll + pitch * pitch).sqrt(),
            Objective::WeightedVertical => z,
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Objective::WeightedSum => {
                "J = a_wz + 0.63·a_wθ + 0.40·a_wφ (m/s²; weighted vertical rms plus weighted roll and pitch rms times the ISO 2631-1 rotational factors in m/rad)"
            }
            Objective::PointVibrationTotalValue => {
                "J = √(a_wz² + (0.63·a_wθ)² + (0.40·a_wφ)²) (m/s²; ISO 2631-1 point vibration total value)"
            }
            Objective::WeightedVertical => "J = a_wz (m/s²; Wk-weighted vertical rms)",
        }
    }
}

/// One study case: a group, its level and the operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// e.g. `speed_45`, `load_50`, `tyre_stiffness_80`.
    pub id: String,
    pub group: Group,
    /// Human label of the level: `45 km/h`, `50 %`, `80 %`.
    pub level_label: String,
    /// The design factor (1 for the operating-parameter cases).
    pub factor: f64,
    pub operating_point: OperatingPoint,
    /// True for the level that is the nominal design at the design point.
    pub is_nominal: bool,
}

impl Case {
    /// The case's configuration: a clone of `nominal` with at most one field changed.
    pub fn config(&self, nominal: &Config) -> Config {
        match self.group {
            Group::Design(p) if self.factor != 1.0 => p.scaled(nominal, self.factor),
            _ => nominal.clone(),
        }
    }
}

/// The levels and operating points of the study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudySettings {
    /// Speeds of sec. 5.3.1 (km/h), at `design_load`.
    pub speeds_kmh: Vec<f64>,
    /// Loads of sec. 5.3.2 (fraction of rated), at `design_speed_kmh`.
    pub loads: Vec<f64>,
    /// Design-parameter factors (fraction of nominal).
    pub factors: Vec<f64>,
    /// Operating point of the design cases: 60 km/h ...
    pub design_speed_kmh: f64,
    /// ... and 100 % load.
    pub design_load: f64,
    pub objective: Objective,
    /// A mode "moved" when its natural frequency changed by more than this fraction.
    pub mode_shift_threshold: f64,
    pub optimiser: optimise::PatternSearchSettings,
}

impl Default for StudySettings {
    fn default() -> Self {
        StudySettings {
            speeds_kmh: vec![45.0, 60.0, 75.0],
            loads: vec![0.0, 0.5, 1.0],
            factors: vec![0.8, 1.0, 1.2],
            design_speed_kmh: 60.0,
            design_load: 1.0,
            objective: Objective::default(),
            mode_shift_threshold: 0.01,
            optimiser: optimise::PatternSearchSettings::default(),
        }
    }
}

impl StudySettings {
    /// The design operating point (60 km/h, 100 % load by default).
    pub fn design_point(&self) -> OperatingPoint {
        OperatingPoint {
            speed_m_per_s: self.design_speed_kmh / KMH_PER_M_PER_S,
            load_fraction: self.design_load,
        }
    }

    /// The box of the continuous optimiser: the smallest and largest factor.
    pub fn factor_bounds(&self) -> (f64, f64) {
        let lo = self.factors.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .factors
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    pub fn validate(&self) -> Result<(), StudyError> {
        let bad = |m: &str| Err(StudyError::Settings(m.to_string()));
        if self.factors.is_empty() || self.factors.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
            return bad("factors must be finite and > 0");
        }
        if !self.factors.contains(&1.0) {
            return bad("factors must include 1.0 (the nominal level)");
        }
        if self
            .speeds_kmh
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return bad("speeds must be finite and >= 0 km/h");
        }
        if !(self.design_speed_kmh.is_finite() && self.design_speed_kmh > 0.0) {
            return bad("design speed must be > 0 km/h");
        }
        if !(self.mode_shift_threshold.is_finite() && self.mode_shift_threshold >= 0.0) {
            return bad("mode shift threshold must be >= 0");
        }
        Ok(())
    }

    /// Every case, in the order of the thesis's figures: speed, load, then the 14 design
    /// parameters, each with its levels in the given order.
    pub fn cases(&self) -> Vec<Case> {
        let design = self.design_point();
        let mut out = Vec::new();
        for &kmh in &self.speeds_kmh {
            out.push(Case {
                id: format!("speed_{}", trim(kmh)),
                group: Group::Speed,
                level_label: format!("{} km/h", trim(kmh)),
                factor: 1.0,
                operating_point: OperatingPoint {
                    speed_m_per_s: kmh / KMH_PER_M_PER_S,
                    load_fraction: self.design_load,
                },
                is_nominal: kmh == self.design_speed_kmh,
            });
        }
        for &load in &self.loads {
            out.push(Case {
                id: format!("load_{}", trim(100.0 * load)),
                group: Group::Load,
                level_label: format!("{} %", trim(100.0 * load)),
                factor: 1.0,
                operating_point: OperatingPoint {
                    speed_m_per_s: design.speed_m_per_s,
                    load_fraction: load,
                },
                is_nominal: load == self.design_load,
            });
        }
        for p in Parameter::ALL {
            for &f in &self.factors {
                out.push(Case {
                    id: format!("{}_{}", p.key(), trim(100.0 * f)),
                    group: Group::Design(p),
                    level_label: format!("{} %", trim(100.0 * f)),
                    factor: f,
                    operating_point: design,
                    is_nominal: f == 1.0,
                });
            }
        }
        out
    }
}

/// A number without a trailing `.0` (45, 62.5).
fn trim(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    if r.fract() == 0.0 {
        format!("{r:.0}")
    } else {
        format!("{r}")
    }
}

/// One evaluation of a configuration at an operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    pub metrics: Metrics,
    pub point_vibration_total_value_m_per_s2: f64,
    /// The modes at the evaluation's load, sorted by natural frequency.
    pub modes: Vec<ModeSummary>,
    /// The largest real part of the 46 eigenvalues (1/s); < 0 means stable.
    pub max_eigenvalue_real_part: f64,
}

impl Evaluation {
    /// All 46 eigenvalues in the left half-plane.
    pub fn is_stable(&self) -> bool {
        self.max_eigenvalue_real_part < 0.0
    }
}

/// Builds an evaluator for `config` (validated first) and evaluates it at `op`.
///
/// An unstable model is an error of [`crate::modal::ModalModel::new`]
/// ([`crate::modal::ModalError::Unstable`]); the largest real part is kept as well.
pub fn evaluate_config(
    config: Config,
    op: OperatingPoint,
    name: &str,
) -> Result<Evaluation, StudyError> {
    config.validate().map_err(|source| StudyError::Config {
        case: name.to_string(),
        source,
    })?;
    let wrap = |source| StudyError::Evaluate {
        case: name.to_string(),
        source,
    };
    let mut e = Evaluator::new(config).map_err(wrap)?;
    let report = e.evaluate(op).map_err(wrap)?;
    let response = e.response_model(op.load_fraction).map_err(wrap)?;
    let modes = response.modal.modes.iter().map(ModeSummary::from).collect();
    Ok(Evaluation {
        metrics: Metrics {
            vertical: report.vertical,
            roll: report.roll,
            pitch: report.pitch,
        },
        point_vibration_total_value_m_per_s2: report.point_vibration_total_value_m_per_s2,
        modes,
        max_eigenvalue_real_part: response.modal.max_real_part(),
    })
}

/// A mode whose natural frequency changed against the nominal design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MovedMode {
    /// 1-based mode number (frequency order).
    pub mode: usize,
    /// The case's label of the mode.
    pub label: String,
    pub nominal_hz: f64,
    pub case_hz: f64,
    pub change_percent: f64,
}

/// The modes of `case` whose natural frequency differs from `nominal`'s (same index) by more
/// than `threshold` (fraction).
pub fn moved_modes(
    nominal: &[ModeSummary],
    case: &[ModeSummary],
    threshold: f64,
) -> Vec<MovedMode> {
    nominal
        .iter()
        .zip(case)
        .enumerate()
        .filter_map(|(i, (n, c))| {
            let change = c.natural_frequency_hz / n.natural_frequency_hz - 1.0;
            (change.abs() > threshold).then(|| MovedMode {
                mode: i + 1,
                label: c.label.clone(),
                nominal_hz: n.natural_frequency_hz,
                case_hz: c.natural_frequency_hz,
                change_percent: 100.0 * change,
            })
        })
        .collect()
}

/// The result of one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    pub case: Case,
    /// The value of the varied field (SI), for design cases.
    pub parameter_value: Option<f64>,
    pub evaluation: Evaluation,
    pub objective: f64,
    pub moved_modes: Vec<MovedMode>,
}

/// Wall-clock times of the study's phases (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Timing {
    pub cases_s: f64,
    pub discrete_s: f64,
    pub continuous_s: f64,
    pub total_s: f64,
    /// Evaluator builds + evaluations, over all phases.
    pub evaluations: usize,
    pub threads: usize,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    pub settings: StudySettings,
    /// The nominal configuration the cases were derived from.
    pub config: Config,
    pub objective_description: &'static str,
    /// The nominal design at the design point.
    pub nominal: Evaluation,
    pub nominal_objective: f64,
    pub cases: Vec<CaseResult>,
    pub discrete: optimise::Optimum,
    pub continuous: optimise::Optimum,
    pub timing: Timing,
}

impl Study {
    /// The cases of one group, in level order.
    pub fn group(&self, group: Group) -> Vec<&CaseResult> {
        self.cases
            .iter()
            .filter(|c| c.case.group == group)
            .collect()
    }

    /// The case of `parameter` at `factor`, if it was run.
    pub fn design_case(&self, parameter: Parameter, factor: f64) -> Option<&CaseResult> {
        self.cases
            .iter()
            .find(|c| c.case.group == Group::Design(parameter) && c.case.factor == factor)
    }
}

/// Runs every case of `settings` in parallel and compares its modes to the nominal design's.
///
/// Returns the nominal evaluation (design point) and the case results in case order.
pub fn run_cases(
    nominal: &Config,
    settings: &StudySettings,
    progress: &ProgressBar,
) -> Result<(Evaluation, Vec<CaseResult>), StudyError> {
    settings.validate()?;
    let design = settings.design_point();
    let nominal_eval = evaluate_config(nominal.clone(), design, "nominal")?;
    progress.inc(1);
    let cases = settings.cases();
    let results = cases
        .into_par_iter()
        .map(|case| {
            let config = case.config(nominal);
            let evaluation = evaluate_config(config, case.operating_point, &case.id)?;
            progress.inc(1);
            let moved = moved_modes(
                &nominal_eval.modes,
                &evaluation.modes,
                settings.mode_shift_threshold,
            );
            let parameter_value = match case.group {
                Group::Design(p) => Some(p.value(&case.config(nominal))),
                _ => None,
            };
            Ok(CaseResult {
                objective: settings.objective.value(&evaluation.metrics),
                parameter_value,
                evaluation,
                moved_modes: moved,
                case,
            })
        })
        .collect::<Result<Vec<_>, StudyError>>()?;
    Ok((nominal_eval, results))
}

/// The whole study: cases, discrete optimum (sec. 5.4) and continuous optimum, timed.
///
/// `progress` is ticked once per evaluation (pass `ProgressBar::hidden()` for none).
pub fn run(
    nominal: &Config,
    settings: &StudySettings,
    progress: &ProgressBar,
) -> Result<Study, StudyError> {
    let start = Instant::now();
    let n_cases = settings.cases().len() as u64 + 1;
    progress.set_length(n_cases + 1 + settings.optimiser.max_evaluations as u64);
    progress.set_message("cases");
    let (nominal_eval, cases) = run_cases(nominal, settings, progress)?;
    let cases_s = start.elapsed().as_secs_f64();

    progress.set_message("discrete optimum");
    let t = Instant::now();
    let discrete = optimise::discrete_optimum(nominal, settings, &nominal_eval, &cases)?;
    progress.inc(1);
    let discrete_s = t.elapsed().as_secs_f64();

    progress.set_message("continuous optimum");
    let t = Instant::now();
    let continuous =
        optimise::pattern_search(nominal, settings, &nominal_eval, &discrete, progress)?;
    let continuous_s = t.elapsed().as_secs_f64();
    progress.set_length(progress.position());

    let nominal_objective = settings.objective.value(&nominal_eval.metrics);
    Ok(Study {
        objective_description: settings.objective.description(),
        nominal_objective,
        timing: Timing {
            cases_s,
            discrete_s,
            continuous_s,
            total_s: start.elapsed().as_secs_f64(),
            evaluations: n_cases as usize + 1 + continuous.evaluations,
            threads: rayon::current_num_threads(),
        },
        settings: settings.clone(),
        config: nominal.clone(),
        nominal: nominal_eval,
        cases,
        discrete,
        continuous,
    })
}
