//! The rules that judge a model value against a thesis result (`docs/validation.md`, the study's
//! sec. 6.3 findings): one function per kind of result, each tolerance with the reason for its
//! size ([`tolerances`] lists them for the report), and before any rule the [`Basis`] of the
//! comparison: whether our value is independent of the thesis's at all.
//!
//! A comparison cannot test the model when the model has no mechanism for the effect, so that our
//! value says nothing either way ([`Verdict::NotTestable`]): a parameter of one set of motions
//! read on an axis of the other (bounce/pitch against roll, [`crate::study::Plane`]), a damper or
//! a damping ratio under modal damping. It restates a choice when the configuration was picked to
//! reproduce that very value ([`Verdict::Calibrated`]). Neither is ever "agrees".

#[cfg(test)]
mod tests;

use crate::modal::Family;
use crate::params::DampingModel;
use crate::study::{Axis, Measure, Parameter};
use crate::thesis::{
    ChangeClaim, ChangeDirection, DesignClaim, Direction, OrderClaim, ThesisError, ThesisResults,
};
use serde::Serialize;
use std::sync::OnceLock;

/// The outcome of one comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Agrees,
    /// The direction is right, the size is not.
    SignOnly,
    Differs,
    /// The model has no mechanism for the effect: our value cannot confirm or refute it.
    NotTestable,
    /// The configuration was chosen to reproduce this value.
    Calibrated,
    /// The model has no counterpart.
    NotAvailable,
}

impl Verdict {
    pub const ALL: [Verdict; 6] = [
        Verdict::Agrees,
        Verdict::SignOnly,
        Verdict::Differs,
        Verdict::NotTestable,
        Verdict::Calibrated,
        Verdict::NotAvailable,
    ];

    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::SignOnly => "sign only",
            Verdict::Differs => "differs",
            Verdict::NotTestable => "not testable",
            Verdict::Calibrated => "calibrated",
            Verdict::NotAvailable => "n/a",
        }
    }

    /// The verdict on a claim made of several comparisons: it agrees when every tested one
    /// agrees, differs when any differs, else is *sign only*; with none tested, the claim is
    /// calibrated or not testable (not testable when both occur), or n/a without any.
    pub fn overall(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
        let all: Vec<Verdict> = verdicts.into_iter().collect();
        let has = |v: Verdict| all.contains(&v);
        if has(Verdict::Differs) {
            Verdict::Differs
        } else if has(Verdict::SignOnly) {
            Verdict::SignOnly
        } else if has(Verdict::Agrees) {
            Verdict::Agrees
        } else if has(Verdict::NotTestable) {
            Verdict::NotTestable
        } else if has(Verdict::Calibrated) {
            Verdict::Calibrated
        } else {
            Verdict::NotAvailable
        }
    }
}

/// What a comparison rests on, decided before its rule is applied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Basis {
    /// Our value owes nothing to the thesis's: the rule decides.
    Independent,
    /// The configuration was chosen to reproduce the value (why).
    Calibrated(String),
    /// The model cannot test the claim (why).
    NotTestable(String),
}

/// A verdict and, when it is not the rule's, why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Judgement {
    pub verdict: Verdict,
    pub why: Option<String>,
}

impl Judgement {
    /// The rule's verdict on an independent basis, else the basis's.
    pub fn of(basis: Basis, rule: impl FnOnce() -> Verdict) -> Judgement {
        match basis {
            Basis::Independent => Judgement {
                verdict: rule(),
                why: None,
            },
            Basis::Calibrated(why) => Judgement {
                verdict: Verdict::Calibrated,
                why: Some(why),
            },
            Basis::NotTestable(why) => Judgement {
                verdict: Verdict::NotTestable,
                why: Some(why),
            },
        }
    }
}

// ---------------------------------------------------------------------------------- tolerances

/// The thesis's own precision, read from the data file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Precision {
    /// How far apart (percentage points) the thesis's two quotes of one bar of Fig. 5.17 lie
    /// (sec. 5.4 against sec. 6.3 bullet 11): its reading precision of its bar charts. A stated
    /// percentage agrees within it, and a stated direction needs at least this much change: a
    /// smaller one would not show in its bar charts.
    pub percent_points: f64,
}

impl Precision {
    /// The compiled-in data file's precision, found once. `ThesisResults`'s parsing requires a
    /// restatement and a unit test reads it, so a failure here is a build defect, reported like
    /// [`ThesisResults::embedded`]'s.
    pub fn embedded() -> Precision {
        static PRECISION: OnceLock<Precision> = OnceLock::new();
        *PRECISION.get_or_init(|| match Precision::of(ThesisResults::embedded()) {
            Ok(p) => p,
            Err(e) => panic!("embedded config/thesis_results.yaml: {e}"),
        })
    }

    /// The largest gap between a reduction of the optimal set and its restatement.
    pub fn of(thesis: &ThesisResults) -> Result<Precision, ThesisError> {
        let gap = thesis
            .optimal_set
            .reductions
            .iter()
            .filter_map(|r| r.restated.as_ref().map(|s| (r.percent - s.percent).abs()))
            .fold(None, |m: Option<f64>, g| Some(m.map_or(g, |m| m.max(g))));
        match gap {
            Some(points) if points > 0.0 => Ok(Precision {
                percent_points: points,
            }),
            _ => Err(ThesisError::Invalid(
                "optimal_set: no reduction is restated with another number, so the thesis's reading precision is unknown".into(),
            )),
        }
    }
}

/// "Little", "no", "very small" or "minimal" change: below this (%). The largest change the
/// thesis calls "very small" is 2 % (sec. 5.3.16, band roll), the smallest it names as a change
/// 3 % (sec. 5.3.5, band vertical).
pub const SMALL_PERCENT: f64 = 3.0;

/// A change (%) below this on an axis its parameter does not belong to is no coupling: the
/// springs' offsets couple bounce/pitch with roll by less than 1e-4 (docs/study.md, bullet 1),
/// which leaves at most 1.3e-3 % (measured over the 14 parameters and the report's variants);
/// the smallest real effect is 0.06 % (bogie pitch inertia on pitch), and the integration grid is
/// good to 4e-5 % at 45-90 km/h (docs/model-notes.md, "Response and metrics").
pub const DECOUPLED_PERCENT: f64 = 0.01;

/// Table 4.3 prints ζ to 0.01: two ratios agree when they round to the same printed value.
pub const DAMPING_PRINTED: f64 = 0.005;

/// Eq. 2.23 against Table 2.1, the points it was fitted to (relative): the fit itself leaves up
/// to 2.7 % (at 0.625 mm), while dropping or flipping any of its three terms moves e by more
/// than 40 % somewhere in the table, so this checks our transcription of the equation.
pub const ECCENTRICITY_RELATIVE: f64 = 0.05;

/// One kind of comparison, its tolerance and the reason for it, as the report prints them.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerance {
    pub kind: &'static str,
    pub tolerance: String,
    pub reason: &'static str,
}

/// Every tolerance the rules use.
pub fn tolerances(p: &Precision) -> Vec<Tolerance> {
    vec![
        Tolerance {
            kind: "mode frequency (Table 4.3, the text; measured or the thesis's model)",
            tolerance: "±ζ·f, ζ of the thesis's Table 4.3 row".into(),
            reason: "the half-power half-bandwidth of that resonance: within it the two peaks overlap above half power, so they are the same resonance to any input; a measured peak is that wide, so the thesis could not read it closer",
        },
        Tolerance {
            kind: "peak frequency of a chapter-4 figure (Figs. 4.1-4.20), the model's nearest peak",
            tolerance: format!(
                "±(half a unit of the last digit printed + half our grid step, {} Hz): ±0.055 Hz for \"2.3\", ±0.505 Hz for \"6\"",
                0.5 * PEAK_GRID_STEP_HZ
            ),
            reason: "the text prints its peaks to that digit, so it cannot have read them closer; our peak lies on the 0.01 Hz grid, within half a step of the curve's maximum. A peak is a local maximum at least 3 dB above its col, maxima closer than 0.1 Hz merged (`response::peaks`); none within the tolerance differs",
        },
        Tolerance {
            kind: "mode shift with a design parameter (secs. 5.3.7-5.3.15): natural frequency, damping ratio",
            tolerance: format!("a mode moves when its f_n changes by at least {FREQUENCY_PRINTED_HZ} Hz, its ζ by at least {DAMPING_PRINTED}; \"minimal\" is within the mode's ζ·f_n (f_n) or {DAMPING_PRINTED} (ζ); every selected mode must move"),
            reason: "half a unit of the last digit of Table 4.3's frequencies (0.01 Hz) and ζ (0.01): a smaller change would not show in a table like it; within ζ·f_n a shifted resonance is the same one to any input",
        },
        Tolerance {
            kind: "tyre rolling frequency f_w = v/(2πr)",
            tolerance: "±half a unit of the last digit printed (0.5 Hz for \"6 Hz\", 0.05 Hz for \"4.5 Hz\")".into(),
            reason: "r = 0.45 m is the thesis's own (sec. 2.4.3), so the only slack is the thesis's rounding",
        },
        Tolerance {
            kind: "damping ratio ζ",
            tolerance: format!("±{DAMPING_PRINTED}"),
            reason: "Table 4.3 prints ζ to 0.01",
        },
        Tolerance {
            kind: "stated percentage change (secs. 5.3.3-5.3.16) and reduction (sec. 5.4)",
            tolerance: format!("±{:.1} percentage points", p.percent_points),
            reason: "the thesis quotes two bars of Fig. 5.17 twice, 12.1 % and 11 % (vertical overall), 14.5 % and 14 % (pitch overall): its percentages, read off its bar charts, are good to the larger gap",
        },
        Tolerance {
            kind: "stated direction (increase, decrease, \"up to\", \"more than\", \"affected by\", \"larger than\", an order of speeds or loads)",
            tolerance: format!("a change of at least {:.1} % that way", p.percent_points),
            reason: "a smaller change would not show in the thesis's bar charts, so it cannot be the change the thesis saw",
        },
        Tolerance {
            kind: "\"little or no change\"",
            tolerance: format!("|change| < {SMALL_PERCENT:.0} %"),
            reason: "the largest change the thesis calls \"very small\" is 2 % (sec. 5.3.16), the smallest it names as a change 3 % (sec. 5.3.5)",
        },
        Tolerance {
            kind: "rms magnitude (sec. 6.3 bullet 3)",
            tolerance: "±half a unit of the last digit printed (0.005 m/s²)".into(),
            reason: "the only precision the thesis states; our track spectrum is an assumption, so the size is not expected to match",
        },
        Tolerance {
            kind: "eccentricity, eq. 2.23 against Table 2.1",
            tolerance: format!("±{:.0} %", 100.0 * ECCENTRICITY_RELATIVE),
            reason: "the fit leaves up to 2.7 % at the points it was fitted to; a dropped or flipped term moves e by more than 40 % somewhere: this checks our transcription of eq. 2.23",
        },
        Tolerance {
            kind: "no coupling (not testable)",
            tolerance: format!("|change| < {DECOUPLED_PERCENT} % on an axis the parameter's motions do not reach"),
            reason: "the springs' offsets couple bounce/pitch with roll by < 1e-4: at most 1.3e-3 % measured, against 0.06 % for the smallest real effect; the grid is good to 4e-5 %",
        },
    ]
}

// -------------------------------------------------------------------------------------- rules

fn within(ours: f64, thesis: f64, tolerance: f64) -> Verdict {
    if (ours - thesis).abs() <= tolerance {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// The half-power half-bandwidth (Hz) of a resonance at `hz` with damping ratio `zeta`.
pub fn half_bandwidth_hz(hz: f64, zeta: f64) -> f64 {
    zeta * hz
}

/// A mode frequency (Hz) against the thesis's, within that resonance's half-bandwidth.
pub fn frequency(ours: f64, thesis: f64, thesis_zeta: f64) -> Verdict {
    within(ours, thesis, half_bandwidth_hz(thesis, thesis_zeta))
}

/// The step of the grid the chapter-4 peaks are found on (Hz).
pub const PEAK_GRID_STEP_HZ: f64 = crate::response::bodies::SpectrumGrid::THESIS_FIGURES.step_hz;

/// A stated peak frequency (Hz, printed to `precision_hz`) against the model's nearest peak of
/// the same quantity: agrees within the printed precision plus half our grid step; no peak at all
/// differs.
pub fn peak_frequency(ours: Option<f64>, stated: f64, precision_hz: f64) -> Verdict {
    match ours {
        Some(ours) => within(ours, stated, precision_hz + 0.5 * PEAK_GRID_STEP_HZ),
        None => Verdict::Differs,
    }
}

/// A tyre rolling frequency (Hz) against the thesis's as printed.
pub fn wheel_frequency(ours: f64, thesis: f64, precision_hz: f64) -> Verdict {
    within(ours, thesis, precision_hz)
}

/// Two damping ratios.
pub fn damping_ratio(ours: f64, thesis: f64) -> Verdict {
    within(ours, thesis, DAMPING_PRINTED)
}

/// An rms magnitude against the thesis's as printed.
pub fn magnitude(ours: f64, thesis: f64, precision: f64) -> Verdict {
    within(ours, thesis, precision)
}

/// Eq. 2.23 against Table 2.1.
pub fn eccentricity(ours: f64, thesis: f64) -> Verdict {
    within(ours / thesis, 1.0, ECCENTRICITY_RELATIVE)
}

/// Whether `ours` (%) moves `sign`'s way by at least the minimum effect.
fn toward(ours: f64, sign: f64, p: &Precision) -> bool {
    ours * sign >= p.percent_points
}

/// A stated signed change (%) against ours.
pub fn percent(ours: f64, stated: f64, p: &Precision) -> Verdict {
    if !toward(ours, stated.signum(), p) {
        Verdict::Differs
    } else if (ours - stated).abs() <= p.percent_points {
        Verdict::Agrees
    } else {
        Verdict::SignOnly
    }
}

/// A reduction of the optimal set (%, positive = lower rms) against the thesis's. Only its size
/// is judged: each level is the best of three for the objective, so a positive reduction is what
/// the selection makes, not a finding.
pub fn reduction(ours: f64, stated: f64, p: &Precision) -> Verdict {
    within(ours, stated, p.percent_points)
}

/// A change claim of secs. 5.3.3-5.3.16 (or a sec. 6.3 conclusion's own) against our change
/// `ours` (%); `other` is the change a [`ChangeClaim::LargerThan`] compares with.
pub fn change(claim: &DesignClaim, ours: f64, other: Option<f64>, p: &Precision) -> Verdict {
    let stated = claim.value;
    match (claim.claim, stated) {
        (ChangeClaim::Percent, Some(v)) => percent(ours, v, p),
        (ChangeClaim::UpTo, Some(v)) => {
            if !toward(ours, v.signum(), p) {
                Verdict::Differs
            } else if ours.abs() <= v.abs() + p.percent_points {
                Verdict::Agrees
            } else {
                Verdict::SignOnly
            }
        }
        (ChangeClaim::MoreThan, Some(v)) => {
            if !toward(ours, v.signum(), p) {
                Verdict::Differs
            } else if ours.abs() >= v.abs() - p.percent_points {
                Verdict::Agrees
            } else {
                Verdict::SignOnly
            }
        }
        (ChangeClaim::Percent | ChangeClaim::UpTo | ChangeClaim::MoreThan, None) => {
            Verdict::NotAvailable
        }
        (ChangeClaim::Increase, _) => direction(ours, 1.0, p),
        (ChangeClaim::Decrease, _) => direction(ours, -1.0, p),
        (ChangeClaim::Small, _) => {
            if ours.abs() < SMALL_PERCENT {
                Verdict::Agrees
            } else {
                Verdict::Differs
            }
        }
        (ChangeClaim::Changes, _) => {
            if ours.abs() >= p.percent_points {
                Verdict::Agrees
            } else {
                Verdict::Differs
            }
        }
        (ChangeClaim::LargerThan, _) => match (other, claim.direction) {
            (Some(o), Some(d)) => larger(ours, o, d, p),
            _ => Verdict::NotAvailable,
        },
    }
}

fn direction(ours: f64, sign: f64, p: &Precision) -> Verdict {
    if toward(ours, sign, p) {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// "Ours changes more than `other` in direction `d`": ours must itself be a change that way, and
/// exceed the other's by the minimum effect (else, the way right, *sign only*).
fn larger(ours: f64, other: f64, d: ChangeDirection, p: &Precision) -> Verdict {
    let sign = match d {
        ChangeDirection::Increase => 1.0,
        ChangeDirection::Decrease => -1.0,
        ChangeDirection::Either => {
            return if ours.abs() - other.abs() >= p.percent_points {
                Verdict::Agrees
            } else {
                Verdict::Differs
            };
        }
    };
    if !toward(ours, sign, p) {
        Verdict::Differs
    } else if (ours - other) * sign >= p.percent_points {
        Verdict::Agrees
    } else {
        Verdict::SignOnly
    }
}

/// An ordering claim of secs. 5.3.1-5.3.2 over the rms values at its levels, in the claim's
/// order: each step must be a change of at least the minimum effect.
pub fn order(claim: OrderClaim, values: &[f64], p: &Precision) -> Verdict {
    if values.len() < 2 {
        return Verdict::NotAvailable;
    }
    let step = |a: f64, b: f64| 100.0 * (b / a - 1.0);
    let mut steps = values.windows(2).map(|w| step(w[0], w[1]));
    let ok = match claim {
        // Higher: the first exceeds the second, i.e. the step from first to second is a fall.
        OrderClaim::Higher | OrderClaim::Decreasing => steps.all(|s| toward(s, -1.0, p)),
        OrderClaim::Increasing => steps.all(|s| toward(s, 1.0, p)),
        OrderClaim::Small => {
            let last = values[values.len() - 1];
            values.iter().all(|v| step(last, *v).abs() < SMALL_PERCENT)
        }
    };
    if ok {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// A recommended direction against the level our optimal set chose (a factor of nominal).
pub fn recommended(direction: Direction, factor: f64) -> Verdict {
    if direction.holds(factor) {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

// -------------------------------------------------------------------------------------- basis

/// The mode families whose frequencies the configuration was chosen to reproduce, and how.
pub const CALIBRATED_MODES: [(Family, &str); 2] = [
    (
        Family::CarBogieLateral,
        "`car_body.lateral_share_per_bogie = 0.5` was chosen to reproduce Table 4.3's 1.55 Hz (the car body has no lateral DOF; the literal eq. 2.5 gives 2.26 Hz; docs/model-notes.md, Elements 3)",
    ),
    (
        Family::AxleLateral,
        "the lateral readings of the rubber mount (k_r' for k_r) and the motor mount (k_m' acting laterally) were chosen because without them the axle lateral modes are 26 % and 16 % below Table 4.3 (docs/model-notes.md, Elements 1-2)",
    ),
];

/// What a mode comparison is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeQuantity {
    Frequency,
    DampingRatio,
}

/// Why a damper or a ζ is not testable under modal damping.
const MODAL_DAMPING: &str = "modal damping keeps every mode at Table 4.3's ζ, so a damper's value reaches none (`damping.model: elements` tests it)";

/// The basis of a comparison of a mode of `family` (the thesis row's) under `damping`.
pub fn mode_basis(family: Family, quantity: ModeQuantity, damping: DampingModel) -> Basis {
    match quantity {
        ModeQuantity::DampingRatio if damping == DampingModel::Modal => Basis::NotTestable(
            "ζ is an input under modal damping: `damping.modal_ratios` restates Table 4.3's ζ"
                .into(),
        ),
        ModeQuantity::DampingRatio => Basis::Independent,
        ModeQuantity::Frequency => CALIBRATED_MODES
            .iter()
            .find(|(f, _)| *f == family)
            .map_or(Basis::Independent, |(_, why)| {
                Basis::Calibrated((*why).to_string())
            }),
    }
}

/// The basis of a change of `axis` with `parameter` under `damping`; `largest_change_percent` is
/// the largest |change| of that axis over its three measures and both levels.
pub fn design_basis(
    parameter: Parameter,
    axis: Axis,
    damping: DampingModel,
    largest_change_percent: f64,
) -> Basis {
    if parameter.is_damping() && damping == DampingModel::Modal {
        return Basis::NotTestable(MODAL_DAMPING.into());
    }
    // Both conditions: the parameter's motions do not reach the axis, and the model confirms it.
    if !parameter.plane().reaches(axis) && largest_change_percent < DECOUPLED_PERCENT {
        return Basis::NotTestable(format!(
            "{} does not couple to {}: bounce/pitch and roll are separate motions of the car (every change below {DECOUPLED_PERCENT} %)",
            parameter.name(),
            axis.name(),
        ));
    }
    Basis::Independent
}

/// The basis of a recommended direction for `parameter` against our optimal set under `damping`.
pub fn recommendation_basis(parameter: Parameter, damping: DampingModel) -> Basis {
    if parameter.is_damping() && damping == DampingModel::Modal {
        Basis::NotTestable(MODAL_DAMPING.into())
    } else {
        Basis::Independent
    }
}

// ------------------------------------------------------------------------------ design rows

/// Our side of one row of a design claim (one level, axis and measure).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRow {
    /// Our change (%).
    pub ours: f64,
    /// The change a "larger than" compares with (%).
    pub other: Option<f64>,
    pub judgement: Judgement,
}

/// One row of `claim` about `parameter` at `level` on `axis` and `measure`, judged under
/// `damping`; `change(level, axis, measure)` is our change against nominal (%), `None` when that
/// case was not run (then the row has no counterpart).
#[allow(clippy::too_many_arguments)] // the row's coordinates, the model and the lookup
pub fn design_row(
    parameter: Parameter,
    claim: &DesignClaim,
    level: u32,
    axis: Axis,
    measure: Measure,
    damping: DampingModel,
    p: &Precision,
    change_of: impl Fn(u32, Axis, Measure) -> Option<f64>,
) -> Option<DesignRow> {
    let ours = change_of(level, axis, measure)?;
    let other = match claim.claim {
        ChangeClaim::LargerThan => change_of(
            claim.other_level.unwrap_or(level),
            claim.other_axis.unwrap_or(axis),
            claim.other_measure.unwrap_or(measure),
        ),
        _ => None,
    };
    // Whether the parameter couples to the axis at all: its largest change there over the
    // three measures and both levels.
    let largest = [80, 120]
        .iter()
        .flat_map(|&l| Measure::ALL.map(|m| change_of(l, axis, m)))
        .flatten()
        .fold(0.0_f64, |m, c| m.max(c.abs()));
    let judgement = Judgement::of(design_basis(parameter, axis, damping, largest), || {
        change(claim, ours, other, p)
    });
    Some(DesignRow {
        ours,
        other,
        judgement,
    })
}

// -------------------------------------------------------------------------------- mode shifts

/// Table 4.3 prints frequencies to 0.01 Hz: a mode moves (for "increase", "decrease",
/// "affects") when its f_n changes by at least half of that, as a table like it would show.
pub const FREQUENCY_PRINTED_HZ: f64 = 0.005;

/// One selected mode's change with a parameter (nominal → level).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeChange {
    /// Hz for f_n, plain for ζ.
    pub change: f64,
    /// The smallest change a printed table shows ([`FREQUENCY_PRINTED_HZ`], [`DAMPING_PRINTED`]).
    pub printed: f64,
    /// A "minimal" change stays within it: the mode's half-power half-width ζ·f_n for f_n (the
    /// same resonance to any input), the printed digit for ζ.
    pub same_within: f64,
}

/// A stated shift of a set of modes: "increase"/"decrease" agrees when every mode moves that way
/// by at least the printed digit, is *sign only* when some do and none moves the other way, and
/// differs otherwise; "changes" needs every mode to move either way by the printed digit;
/// "small" every mode within `same_within`. No mode selected: no counterpart.
pub fn mode_shift(claim: crate::thesis::ShiftClaim, modes: &[ModeChange]) -> Verdict {
    use crate::thesis::ShiftClaim;
    if modes.is_empty() {
        return Verdict::NotAvailable;
    }
    let all = |f: &dyn Fn(&ModeChange) -> bool| modes.iter().all(f);
    let way = |sign: f64| {
        let right = modes
            .iter()
            .filter(|m| m.change * sign >= m.printed)
            .count();
        let wrong = modes.iter().any(|m| m.change * sign <= -m.printed);
        if wrong || right == 0 {
            Verdict::Differs
        } else if right == modes.len() {
            Verdict::Agrees
        } else {
            Verdict::SignOnly
        }
    };
    let judged = |ok: bool| {
        if ok {
            Verdict::Agrees
        } else {
            Verdict::Differs
        }
    };
    match claim {
        ShiftClaim::Increase => way(1.0),
        ShiftClaim::Decrease => way(-1.0),
        ShiftClaim::Changes => judged(all(&|m| m.change.abs() >= m.printed)),
        ShiftClaim::Small => judged(all(&|m| m.change.abs() <= m.same_within)),
    }
}

/// The basis of a stated mode shift of `quantity` under `damping`: ζ is an input under modal
/// damping. A natural frequency is the model's under either damping: modal damping keeps each
/// mode's ω_n = |λ| of the element-damped poles (`modal::calibration`), so a damper does reach it.
pub fn shift_basis(quantity: crate::thesis::ShiftQuantity, damping: DampingModel) -> Basis {
    use crate::thesis::ShiftQuantity;
    match (quantity, damping) {
        (ShiftQuantity::DampingRatio, DampingModel::Modal) => Basis::NotTestable(
            "ζ is an input under modal damping: every mode keeps `damping.modal_ratios` whatever the parameter".into(),
        ),
        _ => Basis::Independent,
    }
}
