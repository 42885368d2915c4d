//! The analysis behind the summary's last table: each conclusion of the thesis's sec. 6.3 (and
//! the physics-based trends of secs. 5.3.x behind them) checked against a [`Study`] and
//! reported, agreeing or not. The checks only read the results; nothing is forced. The thesis's
//! wording and numbers come from `config/thesis_results.yaml` ([`crate::thesis`]), the verdicts
//! from the validation's rules ([`crate::verdict`]): a conclusion with its own claims in the data
//! file is judged on them exactly as docs/validation.md judges them. The row by row comparison
//! of every thesis number is `metro_ride validate` (docs/validation.md), and docs/study.md
//! discusses why the findings differ where they do.
//!
//! Also here: the changes against nominal that the writers print.

use crate::comfort::assess;
use crate::study::{Axis, CaseResult, Group, Measure, Parameter, Study};
use crate::thesis::{OrderClaim, ThesisResults};
use crate::units::KMH_PER_M_PER_S;
use crate::verdict::{self, design_row, recommendation_basis, Judgement, Precision, Verdict};
use serde::Serialize;

/// Below this change (%) a measure counts as insensitive to a parameter.
pub const INSENSITIVE_PERCENT: f64 = 1.0;

/// Change of `measure` on `axis` of `case` against the nominal design, %.
pub fn change_percent(study: &Study, case: &CaseResult, axis: Axis, measure: Measure) -> f64 {
    let n = study.nominal.metrics.get(axis, measure);
    100.0 * (case.evaluation.metrics.get(axis, measure) / n - 1.0)
}

/// Change against nominal of a design parameter at `factor` (NaN if that case was not run).
pub fn design_change(
    study: &Study,
    p: Parameter,
    factor: f64,
    axis: Axis,
    measure: Measure,
) -> f64 {
    study
        .design_case(p, factor)
        .map_or(f64::NAN, |c| change_percent(study, c, axis, measure))
}

/// One thesis statement and what our study says.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Where the thesis says it (sec. 6.3 bullet and the section behind it).
    pub source: String,
    /// The conclusion in one line (`summary` in config/thesis_results.yaml).
    pub thesis: String,
    pub ours: String,
    /// By the validation's rules; `NotAvailable` when the study has no counterpart.
    pub verdict: Verdict,
}

/// The verdict on conclusion `id`'s own claims (`design` in the data file) over the study's
/// design cases, by the rules docs/validation.md applies to them.
fn own_claims(study: &Study, results: &ThesisResults, id: &str) -> Verdict {
    let Some(c) = results.conclusion(id) else {
        return Verdict::NotAvailable;
    };
    let p = Precision::embedded();
    let damping = study.config.damping.model;
    let mut verdicts = Vec::new();
    for pc in &c.design {
        let change = |level: u32, axis: Axis, measure: Measure| {
            study
                .design_case(pc.parameter, f64::from(level) / 100.0)
                .map(|case| change_percent(study, case, axis, measure))
        };
        for claim in &pc.claims {
            for &level in &claim.levels {
                for &axis in &claim.axes {
                    for &measure in &claim.measures {
                        let row = design_row(
                            pc.parameter,
                            claim,
                            level,
                            axis,
                            measure,
                            damping,
                            &p,
                            change,
                        );
                        verdicts.push(row.map_or(Verdict::NotAvailable, |r| r.judgement.verdict));
                    }
                }
            }
        }
    }
    Verdict::overall(verdicts)
}

/// A change in percent, signed, as the tables print it.
pub(super) fn pct(v: f64) -> String {
    format!("{v:+.1} %")
}

/// Every sec. 6.3 conclusion (and the trends of sec. 5.3 behind them) against our results.
pub fn findings(study: &Study) -> Vec<Finding> {
    use Axis::*;
    use Measure::*;
    use Parameter::*;
    let results = ThesisResults::embedded();
    // A conclusion's source and one-line summary, from the data file.
    let said = |id: &str| -> (String, String) {
        results.conclusion(id).map_or_else(
            || (format!("6.3 ({id})"), String::new()),
            |c| (c.source(), c.summary.clone()),
        )
    };
    let d = |p, f, a, m| design_change(study, p, f, a, m);
    // Change of the track-induced (random) part alone, which the wheel lines do not mask.
    let track = |p: Parameter, f: f64| {
        study.design_case(p, f).map_or(f64::NAN, |c| {
            let n = study.nominal.metrics.vertical.weighted.track;
            100.0 * (c.evaluation.metrics.vertical.weighted.track / n - 1.0)
        })
    };
    let p = Precision::embedded();
    let mut out = Vec::new();

    // 1. Roll/pitch coupling through the inertias.
    let roll_by_pitch_inertia = [0.8, 1.2]
        .iter()
        .flat_map(|&f| {
            [
                d(CarPitchInertia, f, Roll, Overall),
                d(CarPitchInertia, f, Roll, Weighted),
            ]
        })
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let pitch_by_roll_inertia = [0.8, 1.2]
        .iter()
        .flat_map(|&f| {
            [
                d(CarRollInertia, f, Pitch, Overall),
                d(CarRollInertia, f, Pitch, Weighted),
            ]
        })
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    out.push(Finding {
        source: said("coupling").0,
        thesis: said("coupling").1,
        ours: format!(
            "±20 % car pitch inertia changes roll rms by at most {roll_by_pitch_inertia:.2} %; ±20 % car roll inertia changes pitch rms by at most {pitch_by_roll_inertia:.2} %."
        ),
        verdict: own_claims(study, results, "coupling"),
    });

    // 2. Validation of the model.
    out.push(Finding {
        source: said("validation").0,
        thesis: said("validation").1,
        ours: "Not a study result: the modes match Table 4.3 within 3.3 % (`metro_ride modes`, model tests); measured PSDs are not shipped.".into(),
        verdict: Verdict::NotAvailable,
    });

    // 3. Magnitude of the weighted vertical rms.
    let operating: Vec<&CaseResult> = study
        .cases
        .iter()
        .filter(|c| matches!(c.case.group, Group::Speed | Group::Load))
        .collect();
    let (lo, hi) = operating
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), c| {
            let v = c.evaluation.metrics.vertical.weighted.total;
            (lo.min(v), hi.max(v))
        });
    // The Annex C ranges sec. 6.3 quotes: "a little" from its lower bound to "fairly" up to its
    // upper one.
    let ranges = results
        .conclusion("magnitude")
        .map(|c| c.comfort_ranges.as_slice())
        .unwrap_or_default();
    let comfort_low = ranges.first().map_or(f64::NAN, |r| r.low_m_per_s2);
    let comfort_high = ranges.last().map_or(f64::NAN, |r| r.high_m_per_s2);
    let labels = |v: f64| {
        assess(v)
            .map(|a| {
                a.overlapping
                    .iter()
                    .map(|c| c.label())
                    .collect::<Vec<_>>()
                    .join(" / ")
            })
            .unwrap_or_default()
    };
    out.push(Finding {
        source: said("magnitude").0,
        thesis: said("magnitude").1,
        ours: format!(
            "{lo:.3}-{hi:.3} m/s² over the speed and load cases ({} to {}).",
            labels(lo),
            labels(hi)
        ),
        verdict: if lo >= comfort_low && hi <= comfort_high {
            Verdict::Agrees
        } else {
            Verdict::Differs
        },
    });

    // 4. Speed.
    let speed = study.group(Group::Speed);
    let at = |kmh: f64| {
        speed
            .iter()
            .find(|c| (c.case.operating_point.speed_m_per_s * KMH_PER_M_PER_S - kmh).abs() < 1e-9)
            .copied()
    };
    if let (Some(s45), Some(s60), Some(s75)) = (at(45.0), at(60.0), at(75.0)) {
        let v = |c: &CaseResult, m| c.evaluation.metrics.get(Vertical, m);
        let circumference = 2.0 * std::f64::consts::PI * study.config.vehicle.tyre.radius_m;
        let near = |c: &CaseResult| {
            let fw = c.case.operating_point.speed_m_per_s / circumference;
            let mode = study.nominal.modes.iter().min_by(|a, b| {
                (a.natural_frequency_hz - fw)
                    .abs()
                    .total_cmp(&(b.natural_frequency_hz - fw).abs())
            });
            match mode {
                Some(m) => format!(
                    "f_w {fw:.2} Hz, nearest mode {} at {:.2} Hz",
                    m.label, m.natural_frequency_hz
                ),
                None => format!("f_w {fw:.2} Hz"),
            }
        };
        let worst = [s45, s60, s75]
            .into_iter()
            .max_by(|a, b| v(a, Overall).total_cmp(&v(b, Overall)))
            .map_or(String::new(), |c| c.case.level_label.clone());
        out.push(Finding {
            source: said("speed").0,
            thesis: said("speed").1,
            ours: format!(
                "overall {:.3} / {:.3} / {:.3}, weighted {:.3} / {:.3} / {:.3} m/s² at 45 / 60 / 75 km/h, worst at {worst}. 45 km/h: {}; 60 km/h: {}; 75 km/h: {}.",
                v(s45, Overall), v(s60, Overall), v(s75, Overall),
                v(s45, Weighted), v(s60, Weighted), v(s75, Weighted),
                near(s45), near(s60), near(s75)
            ),
            verdict: Verdict::overall([
                verdict::order(OrderClaim::Higher, &[v(s45, Overall), v(s60, Overall)], &p),
                verdict::order(OrderClaim::Higher, &[v(s75, Overall), v(s60, Overall)], &p),
            ]),
        });
    }

    // 5. Load and car mass.
    let mut load = study.group(Group::Load);
    load.sort_by(|a, b| {
        a.case
            .operating_point
            .load_fraction
            .total_cmp(&b.case.operating_point.load_fraction)
    });
    // "Minimum when the passenger load was maximum": each lighter load visibly above the full.
    let vertical = |c: &CaseResult| c.evaluation.metrics.vertical.overall.total;
    let lowest_at_full_load = load.split_last().map(|(full, lighter)| {
        Verdict::overall(
            lighter
                .iter()
                .map(|c| verdict::order(OrderClaim::Higher, &[vertical(c), vertical(full)], &p)),
        )
    });
    let load_text = load
        .iter()
        .map(|c| {
            format!(
                "{} {:.3}",
                c.case.level_label, c.evaluation.metrics.vertical.overall.total
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    let car_mass_up = d(CarMass, 1.2, Vertical, Overall);
    out.push(Finding {
        source: said("load").0,
        thesis: said("load").1,
        ours: format!(
            "overall vertical rms by load: {load_text} m/s²; car mass +20 %: {} overall, {} weighted; −20 %: {} overall.",
            pct(car_mass_up),
            pct(d(CarMass, 1.2, Vertical, Weighted)),
            pct(d(CarMass, 0.8, Vertical, Overall))
        ),
        verdict: Verdict::overall(
            lowest_at_full_load
                .into_iter()
                .chain([own_claims(study, results, "load")]),
        ),
    });

    // 6. Elastomeric springs.
    let soft = [
        d(SpringStiffness, 0.8, Vertical, Overall),
        d(SpringStiffness, 0.8, Vertical, Weighted),
    ];
    let damped = [
        d(SpringDamping, 1.2, Vertical, Overall),
        d(SpringDamping, 1.2, Vertical, Weighted),
    ];
    out.push(Finding {
        source: said("springs").0,
        thesis: said("springs").1,
        ours: format!(
            "stiffness 80 %: {} overall, {} weighted (track part of the weighted: {}); damping 120 %: {} overall, {} weighted (track part: {}).",
            pct(soft[0]), pct(soft[1]), pct(track(SpringStiffness, 0.8)),
            pct(damped[0]), pct(damped[1]), pct(track(SpringDamping, 1.2))
        ),
        verdict: own_claims(study, results, "springs"),
    });

    // 7. Car roll inertia.
    let roll = [
        d(CarRollInertia, 0.8, Roll, Overall),
        d(CarRollInertia, 1.2, Roll, Overall),
    ];
    out.push(Finding {
        source: said("car_roll_inertia").0,
        thesis: said("car_roll_inertia").1,
        ours: format!(
            "car roll inertia 80 %: {} roll overall; 120 %: {}.",
            pct(roll[0]),
            pct(roll[1])
        ),
        verdict: own_claims(study, results, "car_roll_inertia"),
    });

    // 8. Bogie and axle masses.
    out.push(Finding {
        source: said("unsprung_masses").0,
        thesis: said("unsprung_masses").1,
        ours: format!(
            "bogie mass 80 / 120 %: weighted vertical {} / {}, band {} / {}, roll {} / {}; axle mass 80 / 120 %: weighted vertical {} / {}, band {} / {}, roll {} / {}.",
            pct(d(BogieMass, 0.8, Vertical, Weighted)), pct(d(BogieMass, 1.2, Vertical, Weighted)),
            pct(d(BogieMass, 0.8, Vertical, Band)), pct(d(BogieMass, 1.2, Vertical, Band)),
            pct(d(BogieMass, 0.8, Roll, Overall)), pct(d(BogieMass, 1.2, Roll, Overall)),
            pct(d(AxleMass, 0.8, Vertical, Weighted)), pct(d(AxleMass, 1.2, Vertical, Weighted)),
            pct(d(AxleMass, 0.8, Vertical, Band)), pct(d(AxleMass, 1.2, Vertical, Band)),
            pct(d(AxleMass, 0.8, Roll, Overall)), pct(d(AxleMass, 1.2, Roll, Overall)),
        ),
        verdict: own_claims(study, results, "unsprung_masses"),
    });

    // 9. Rubber mounts.
    out.push(Finding {
        source: said("rubber_mounts").0,
        thesis: said("rubber_mounts").1,
        ours: format!(
            "mount stiffness 80 / 120 %: weighted vertical {} / {}, weighted roll {} / {}; mount damping 80 / 120 %: weighted vertical {} / {}, weighted roll {} / {}.",
            pct(d(RubberMountStiffness, 0.8, Vertical, Weighted)), pct(d(RubberMountStiffness, 1.2, Vertical, Weighted)),
            pct(d(RubberMountStiffness, 0.8, Roll, Weighted)), pct(d(RubberMountStiffness, 1.2, Roll, Weighted)),
            pct(d(RubberMountDamping, 0.8, Vertical, Weighted)), pct(d(RubberMountDamping, 1.2, Vertical, Weighted)),
            pct(d(RubberMountDamping, 0.8, Roll, Weighted)), pct(d(RubberMountDamping, 1.2, Roll, Weighted)),
        ),
        verdict: own_claims(study, results, "rubber_mounts"),
    });

    // 10a. Tyre stiffness: softer tyres lower the overall and weighted vertical and roll rms (the
    // verdict); sec. 5.3.15's "vice-versa" at 120 % is shown beside it.
    let tyre = |f: f64| {
        [
            d(TyreStiffness, f, Vertical, Overall),
            d(TyreStiffness, f, Vertical, Weighted),
            d(TyreStiffness, f, Roll, Overall),
            d(TyreStiffness, f, Roll, Weighted),
        ]
    };
    let (soft_tyre, stiff_tyre) = (tyre(0.8), tyre(1.2));
    out.push(Finding {
        source: said("tyre_stiffness").0,
        thesis: said("tyre_stiffness").1,
        ours: format!(
            "tyre stiffness 80 %: vertical {} overall, {} weighted (track part of the weighted: {}); roll {} overall, {} weighted. 120 %: vertical {} overall, {} weighted; roll {} overall, {} weighted.",
            pct(soft_tyre[0]), pct(soft_tyre[1]), pct(track(TyreStiffness, 0.8)),
            pct(soft_tyre[2]), pct(soft_tyre[3]),
            pct(stiff_tyre[0]), pct(stiff_tyre[1]), pct(stiff_tyre[2]), pct(stiff_tyre[3])
        ),
        verdict: own_claims(study, results, "tyre_stiffness"),
    });

    // 10b. Tyre damping.
    let roll_effect = [0.8, 1.2]
        .iter()
        .map(|&f| d(TyreDamping, f, Roll, Overall).abs())
        .fold(0.0, f64::max);
    let vertical_effect = [0.8, 1.2]
        .iter()
        .map(|&f| d(TyreDamping, f, Vertical, Overall).abs())
        .fold(0.0, f64::max);
    let less_damping_roll = d(TyreDamping, 0.8, Roll, Overall);
    let less_damping_band = d(TyreDamping, 0.8, Vertical, Band);
    out.push(Finding {
        source: said("tyre_damping").0,
        thesis: said("tyre_damping").1,
        ours: format!(
            "largest change ±20 %: roll overall {roll_effect:.2} %, vertical overall {vertical_effect:.2} %; damping 80 %: roll overall {}, vertical band {}.",
            pct(less_damping_roll), pct(less_damping_band)
        ),
        verdict: own_claims(study, results, "tyre_damping"),
    });

    // 11. Optimal set.
    let red = |m: Measure, a: Axis| {
        study
            .discrete
            .reductions
            .iter()
            .find(|r| r.measure == m && r.axis == a)
            .map_or(f64::NAN, |r| r.reduction_percent)
    };
    // Each reduction against the thesis's, on its size alone (verdict::reduction says why).
    let against_thesis = Verdict::overall(
        results
            .optimal_set
            .reductions
            .iter()
            .map(|r| verdict::reduction(red(r.measure, r.axis), r.percent, &p)),
    );
    out.push(Finding {
        source: said("optimal_set").0,
        thesis: said("optimal_set").1,
        ours: format!(
            "discrete optimum: weighted {:.1} / {:.1} / {:.1} %, overall {:.1} / {:.1} / {:.1} %, band {:.1} / {:.1} / {:.1} % (vertical / roll / pitch); continuous optimum J {:.1} % below nominal.",
            red(Weighted, Vertical), red(Weighted, Roll), red(Weighted, Pitch),
            red(Overall, Vertical), red(Overall, Roll), red(Overall, Pitch),
            red(Band, Vertical), red(Band, Roll), red(Band, Pitch),
            study.continuous.objective_reduction_percent
        ),
        verdict: against_thesis,
    });

    // 12. The optimal set's parameter directions against sec. 6.3's recommendations; a damper's
    // under modal damping is not testable (its level cannot change any ζ).
    let factors = study.discrete.factor_array();
    let judged: Vec<(&crate::thesis::Recommendation, Judgement)> = results
        .recommendations
        .iter()
        .map(|r| {
            let factor = factors[r.parameter.index()];
            let basis = recommendation_basis(r.parameter, study.config.damping.model);
            (
                r,
                Judgement::of(basis, || verdict::recommended(r.direction, factor)),
            )
        })
        .collect();
    let named = |keep: fn(Verdict) -> bool| -> Vec<String> {
        judged
            .iter()
            .filter(|(_, j)| keep(j.verdict))
            .map(|(r, _)| {
                format!(
                    "{} {:.0} % (6.3: {})",
                    r.parameter.name(),
                    100.0 * factors[r.parameter.index()],
                    r.direction.words()
                )
            })
            .collect()
    };
    let against = named(|v| v == Verdict::Differs);
    let untested = named(|v| v == Verdict::NotTestable);
    let tested = judged.len() - untested.len();
    let following = tested - against.len();
    out.push(Finding {
        source: "6.3 bullets 5-10 against 5.4".into(),
        thesis: format!(
            "Recommended: {}.",
            results
                .recommendations
                .iter()
                .map(|r| format!("{} {}", r.parameter.name(), r.direction.words()))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        ours: format!(
            "the discrete optimal set follows {following} of the {tested} recommendations it can test{}{}",
            if against.is_empty() {
                String::new()
            } else {
                format!("; against: {}", against.join(", "))
            },
            if untested.is_empty() {
                ".".to_string()
            } else {
                format!(
                    "; not testable under modal damping (a damper's level changes no ζ): {}.",
                    untested.join(", ")
                )
            }
        ),
        verdict: Verdict::overall(judged.iter().map(|(_, j)| j.verdict)),
    });
    out
}
