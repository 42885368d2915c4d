//! The optimal design parameters: the thesis's discrete choice (sec. 5.4) and a continuous
//! optimiser over the same box.
//!
//! **Discrete optimum (sec. 5.4).** For each of the 14 parameters the level (80, 100 or 120 %)
//! whose single-parameter case has the lowest objective is picked; the nominal level is kept
//! unless another is strictly lower. The thesis picks "the configuration which resulted in
//! maximum decrease in overall, weighted and band rms" without saying how the nine values are
//! traded off; we use one stated objective ([`super::Objective`], by default
//! J = a_wz + 0.63·a_wθ + 0.40·a_wφ). All picks are then combined into one design and that
//! design is evaluated and re-checked for stability.
//!
//! **Continuous optimum.** A generalised pattern search (compass search; Torczon 1997, Lewis &
//! Torczon 1999 for bound constraints) over the factors x ∈ [0.8, 1.2]¹⁴, started from the
//! discrete optimum:
//! 1. poll the 2n points x ± h·e_i, each projected onto the box (a point equal to x after the
//!    projection is skipped), all evaluated in parallel on rayon's pool;
//! 2. if the best poll point is strictly better, move there and also try the *combined* step
//!    (every improving coordinate direction at once, projected), keeping it if it is better
//!    still; h stays;
//! 3. otherwise halve h;
//!
//! and stop when h < `min_step` or the evaluation budget is spent. A trial design that fails
//! to evaluate (e.g. unstable: [`crate::modal::ModalModel::new`] refuses a non-negative
//! eigenvalue real part) counts as +∞ (extreme barrier).
//!
//! Why this method rather than Nelder-Mead or a gradient method: the objective is a sum of
//! rms values of lightly damped resonances excited by discrete wheel lines, so it is smooth
//! but strongly curved where a mode crosses a wheel harmonic, and gradients would need finite
//! differences of an eigen-decomposition anyway. Nelder-Mead is known to stall in 14
//! dimensions and has no natural way to respect bounds; the coordinate directions of compass
//! search conform to the box, projection keeps every trial feasible, each accepted step
//! strictly lowers J (so the result is never worse than its start, the discrete optimum), the
//! 28-point poll is embarrassingly parallel, and the budget is a hard cap. It needs no new
//! dependency. It finds a local optimum on the mesh of the final step (0.0125 by default,
//! i.e. 1.25 % of nominal), which is the resolution that matters for design factors.

use super::{
    apply_factors, evaluate_config, moved_modes, Axis, CaseResult, Evaluation, Group, Measure,
    MovedMode, Parameter, StudyError, StudySettings, N_PARAMETER,
};
use crate::params::Config;
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::Serialize;

/// Settings of the continuous optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PatternSearchSettings {
    /// Hard cap on evaluations (each builds a model, its eigen-decomposition, grid and response).
    pub max_evaluations: usize,
    /// First step h in factor units (0.1 = 10 % of nominal).
    pub initial_step: f64,
    /// Stop when h falls below this.
    pub min_step: f64,
}

impl Default for PatternSearchSettings {
    fn default() -> Self {
        PatternSearchSettings {
            max_evaluations: 400,
            initial_step: 0.1,
            min_step: 0.0125,
        }
    }
}

/// The chosen factor of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FactorChoice {
    pub parameter: Parameter,
    /// Fraction of nominal.
    pub factor: f64,
    /// The resulting value of the field (SI).
    pub value: f64,
}

/// The change of one measure against the nominal design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reduction {
    pub axis: Axis,
    pub measure: Measure,
    pub nominal: f64,
    pub optimum: f64,
    /// 100·(1 − optimum/nominal): positive is better.
    pub reduction_percent: f64,
}

/// An optimised design with its evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimum {
    pub method: &'static str,
    pub factors: Vec<FactorChoice>,
    pub evaluation: Evaluation,
    pub objective: f64,
    /// 100·(1 − J/J_nominal).
    pub objective_reduction_percent: f64,
    /// All nine measures against nominal (Fig. 5.17).
    pub reductions: Vec<Reduction>,
    /// All eigenvalues of the optimised design in the left half-plane (re-checked).
    pub stable: bool,
    pub moved_modes: Vec<MovedMode>,
    /// Evaluations spent (the discrete optimum: 1, its cases are counted in the study).
    pub evaluations: usize,
    /// Accepted steps (continuous).
    pub iterations: usize,
    /// The final mesh size h (continuous).
    pub final_step: Option<f64>,
    /// (evaluations so far, best objective) after each poll (continuous).
    pub history: Vec<(usize, f64)>,
}

impl Optimum {
    pub fn factor_array(&self) -> [f64; N_PARAMETER] {
        let mut out = [1.0; N_PARAMETER];
        for c in &self.factors {
            out[c.parameter.index()] = c.factor;
        }
        out
    }
}

fn reductions(nominal: &Evaluation, optimum: &Evaluation) -> Vec<Reduction> {
    let mut out = Vec::new();
    for axis in Axis::ALL {
        for measure in Measure::ALL {
            let n = nominal.metrics.get(axis, measure);
            let o = optimum.metrics.get(axis, measure);
            out.push(Reduction {
                axis,
                measure,
                nominal: n,
                optimum: o,
                reduction_percent: 100.0 * (1.0 - o / n),
            });
        }
    }
    out
}

fn choices(nominal: &Config, factors: &[f64; N_PARAMETER]) -> Vec<FactorChoice> {
    let design = apply_factors(nominal, factors);
    Parameter::ALL
        .iter()
        .map(|&p| FactorChoice {
            parameter: p,
            factor: factors[p.index()],
            value: p.value(&design),
        })
        .collect()
}

/// What a pattern search adds to its optimum (see [`Optimum`]'s fields of the same names).
struct SearchTrace {
    iterations: usize,
    final_step: f64,
    history: Vec<(usize, f64)>,
}

#[allow(clippy::too_many_arguments)]
fn optimum(
    method: &'static str,
    nominal: &Config,
    settings: &StudySettings,
    nominal_eval: &Evaluation,
    factors: &[f64; N_PARAMETER],
    evaluation: Evaluation,
    evaluations: usize,
    search: Option<SearchTrace>,
) -> Optimum {
    let objective = settings.objective.value(&evaluation.metrics);
    let nominal_objective = settings.objective.value(&nominal_eval.metrics);
    let (iterations, final_step, history) = match search {
        Some(s) => (s.iterations, Some(s.final_step), s.history),
        None => (0, None, Vec::new()),
    };
    Optimum {
        method,
        factors: choices(nominal, factors),
        objective,
        objective_reduction_percent: 100.0 * (1.0 - objective / nominal_objective),
        reductions: reductions(nominal_eval, &evaluation),
        stable: evaluation.is_stable(),
        moved_modes: moved_modes(
            &nominal_eval.modes,
            &evaluation.modes,
            settings.mode_shift_threshold,
        ),
        evaluation,
        evaluations,
        iterations,
        final_step,
        history,
    }
}

/// The per-parameter best level of the single-parameter cases: the factor with the lowest
/// objective, nominal kept on ties.
pub fn discrete_factors(cases: &[CaseResult]) -> [f64; N_PARAMETER] {
    let mut out = [1.0; N_PARAMETER];
    for p in Parameter::ALL {
        let mut best: Option<(f64, f64)> = None;
        for c in cases.iter().filter(|c| c.case.group == Group::Design(p)) {
            let better = match best {
                None => true,
                Some((_, j)) => c.objective < j || (c.objective == j && c.case.factor == 1.0),
            };
            if better {
                best = Some((c.case.factor, c.objective));
            }
        }
        if let Some((f, _)) = best {
            out[p.index()] = f;
        }
    }
    out
}

/// Sec. 5.4: the best level of each parameter, combined, evaluated and re-checked for
/// stability.
pub fn discrete_optimum(
    nominal: &Config,
    settings: &StudySettings,
    nominal_eval: &Evaluation,
    cases: &[CaseResult],
) -> Result<Optimum, StudyError> {
    let factors = discrete_factors(cases);
    let evaluation = evaluate_config(
        apply_factors(nominal, &factors),
        settings.design_point(),
        "discrete optimum",
    )?;
    Ok(optimum(
        "discrete: best of the levels per parameter (thesis sec. 5.4)",
        nominal,
        settings,
        nominal_eval,
        &factors,
        evaluation,
        1,
        None,
    ))
}

/// The objective of the design `factors`, or +∞ if it does not evaluate (e.g. unstable).
fn trial(
    nominal: &Config,
    settings: &StudySettings,
    factors: &[f64; N_PARAMETER],
) -> (f64, Option<Evaluation>) {
    match evaluate_config(
        apply_factors(nominal, factors),
        settings.design_point(),
        "optimiser trial",
    ) {
        Ok(e) if e.is_stable() => (settings.objective.value(&e.metrics), Some(e)),
        _ => (f64::INFINITY, None),
    }
}

/// Compass (pattern) search over the factor box from the discrete optimum; see the module
/// documentation. Never returns a design worse than `start`.
pub fn pattern_search(
    nominal: &Config,
    settings: &StudySettings,
    nominal_eval: &Evaluation,
    start: &Optimum,
    progress: &ProgressBar,
) -> Result<Optimum, StudyError> {
    let ps = settings.optimiser;
    if !(ps.initial_step > 0.0 && ps.min_step > 0.0 && ps.min_step <= ps.initial_step) {
        return Err(StudyError::Settings(
            "optimiser: need 0 < min_step <= initial_step".into(),
        ));
    }
    let (lo, hi) = settings.factor_bounds();
    let mut x = start.factor_array();
    for v in &mut x {
        *v = v.clamp(lo, hi);
    }
    let mut fx = start.objective;
    let mut best_eval = start.evaluation.clone();
    let mut h = ps.initial_step;
    let mut evaluations = 0usize;
    let mut iterations = 0usize;
    let mut history = vec![(0usize, fx)];
    // Accept only a clear improvement, so that round-off cannot make the search cycle.
    let improves = |f: f64, than: f64| f < than - 1e-12 * than.abs();

    while h >= ps.min_step && evaluations < ps.max_evaluations {
        let mut poll: Vec<(usize, f64, [f64; N_PARAMETER])> = Vec::new();
        for i in 0..N_PARAMETER {
            for sign in [1.0, -1.0] {
                let mut y = x;
                y[i] = (x[i] + sign * h).clamp(lo, hi);
                if y[i] != x[i] {
                    poll.push((i, sign, y));
                }
            }
        }
        poll.truncate(ps.max_evaluations - evaluations);
        if poll.is_empty() {
            break;
        }
        let values: Vec<(f64, Option<Evaluation>)> = poll
            .par_iter()
            .map(|(_, _, y)| {
                let r = trial(nominal, settings, y);
                progress.inc(1);
                r
            })
            .collect();
        evaluations += poll.len();
        let best = values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
            .map(|(k, _)| k);
        match best {
            Some(k) if improves(values[k].0, fx) => {
                let mut next = (poll[k].2, values[k].0, values[k].1.clone());
                // Combined step along every improving coordinate direction.
                let mut direction = [0.0; N_PARAMETER];
                let mut gain = [0.0; N_PARAMETER];
                for ((i, sign, _), (f, _)) in poll.iter().zip(&values) {
                    if improves(*f, fx) && fx - f > gain[*i] {
                        gain[*i] = fx - f;
                        direction[*i] = *sign;
                    }
                }
                let moved = direction.iter().filter(|d| **d != 0.0).count();
                if moved >= 2 && evaluations < ps.max_evaluations {
                    let mut y = x;
                    for i in 0..N_PARAMETER {
                        y[i] = (x[i] + direction[i] * h).clamp(lo, hi);
                    }
                    let (f, e) = trial(nominal, settings, &y);
                    progress.inc(1);
                    evaluations += 1;
                    if improves(f, next.1) {
                        next = (y, f, e);
                    }
                }
                x = next.0;
                fx = next.1;
                if let Some(e) = next.2 {
                    best_eval = e;
                }
                iterations += 1;
            }
            _ => h /= 2.0,
        }
        history.push((evaluations, fx));
    }
    Ok(optimum(
        "continuous: compass search with projection on the box, from the discrete optimum",
        nominal,
        settings,
        nominal_eval,
        &x,
        best_eval,
        evaluations,
        Some(SearchTrace {
            iterations,
            final_step: h,
            history,
        }),
    ))
}
