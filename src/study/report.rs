//! Writers of the study's outputs: the case table (CSV), everything (JSON), a Markdown summary,
//! and SVG bar charts like the thesis's Figs. 5.1-5.17.
//!
//! The summary also holds the *findings*: each conclusion of the thesis's sec. 6.3 (and the
//! physics-based trends of secs. 5.3.x behind them) checked against our study and reported,
//! agreeing or not. They are never forced: the checks only read the results. The thesis's
//! wording and numbers come from `config/thesis_results.yaml` ([`crate::thesis`]); the row by
//! row comparison of every thesis number is `metro_ride validate` (docs/validation.md).

use super::{Axis, CaseResult, Group, Measure, Parameter, Study, KMH_PER_M_PER_S};
use crate::comfort::assess;
use crate::plot::{bar_chart, BarChart, BarPanel, PlotError};
use crate::thesis::ThesisResults;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("CSV: {0}")]
    Csv(#[from] csv::Error),
}

/// Below this change (%) a measure counts as insensitive to a parameter.
pub const INSENSITIVE_PERCENT: f64 = 1.0;

/// Change of `measure` on `axis` of `case` against the nominal design, %.
pub fn change_percent(study: &Study, case: &CaseResult, axis: Axis, measure: Measure) -> f64 {
    let n = study.nominal.metrics.get(axis, measure);
    100.0 * (case.evaluation.metrics.get(axis, measure) / n - 1.0)
}

/// Change against nominal of a design parameter at `factor` (NaN if that case was not run).
fn design_change(study: &Study, p: Parameter, factor: f64, axis: Axis, measure: Measure) -> f64 {
    study
        .design_case(p, factor)
        .map_or(f64::NAN, |c| change_percent(study, c, axis, measure))
}

/// The reduction the thesis reports for its optimal set (%), from config/thesis_results.yaml:
/// overall from sec. 5.4, weighted and band from sec. 6.3 (NaN if the file has none).
pub fn thesis_reduction_percent(axis: Axis, measure: Measure) -> f64 {
    ThesisResults::embedded()
        .reduction_percent(axis, measure)
        .unwrap_or(f64::NAN)
}

// ------------------------------------------------------------------------------------ files

fn write(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes every output into `dir` (created if needed); returns the paths written.
pub fn write_all(study: &Study, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    let mut text = |name: &str, body: String| -> Result<(), ReportError> {
        let path = dir.join(name);
        write(&path, &body)?;
        written.push(path);
        Ok(())
    };
    text("cases.csv", csv_table(study)?)?;
    text("study.json", serde_json::to_string_pretty(study)? + "\n")?;
    text("summary.md", markdown(study))?;
    written.extend(write_figures(study, dir)?);
    Ok(written)
}

// -------------------------------------------------------------------------------------- CSV

/// One row per case: the level, the operating point, all 27 rms values (axis × measure ×
/// track/wheel/total), the objective, stability, and the modes that moved.
pub fn csv_table(study: &Study) -> Result<String, ReportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "case",
        "group",
        "section",
        "config_field",
        "level",
        "factor",
        "parameter_value",
        "speed_kmh",
        "load_fraction",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for axis in Axis::ALL {
        for measure in Measure::ALL {
            for part in ["track", "wheel", "total"] {
                header.push(format!("{}_{}_{}", axis.name(), measure.name(), part));
            }
        }
    }
    header.extend(
        [
            "point_vibration_total_value",
            "objective",
            "stable",
            "max_eigenvalue_real_part",
            "moved_modes",
        ]
        .map(String::from),
    );
    w.write_record(&header)?;
    for c in &study.cases {
        let op = c.case.operating_point;
        let mut row = vec![
            c.case.id.clone(),
            c.case.group.key().to_string(),
            c.case.group.section(),
            match c.case.group {
                Group::Design(p) => p.config_path().to_string(),
                _ => String::new(),
            },
            c.case.level_label.clone(),
            c.case.factor.to_string(),
            c.parameter_value.map_or(String::new(), |v| v.to_string()),
            (op.speed_m_per_s * KMH_PER_M_PER_S).to_string(),
            op.load_fraction.to_string(),
        ];
        for axis in Axis::ALL {
            let a = c.evaluation.metrics.axis(axis);
            for parts in [a.overall, a.weighted, a.band] {
                row.extend([parts.track, parts.wheel, parts.total].map(|v| v.to_string()));
            }
        }
        row.push(
            c.evaluation
                .point_vibration_total_value_m_per_s2
                .to_string(),
        );
        row.push(c.objective.to_string());
        row.push(c.evaluation.is_stable().to_string());
        row.push(c.evaluation.max_eigenvalue_real_part.to_string());
        row.push(moved_text(c));
        w.write_record(&row)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

fn moved_text(c: &CaseResult) -> String {
    c.moved_modes
        .iter()
        .map(|m| {
            format!(
                "#{} {}: {:.2} -> {:.2} Hz ({:+.1} %)",
                m.mode, m.label, m.nominal_hz, m.case_hz, m.change_percent
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

// --------------------------------------------------------------------------------- findings

/// One thesis statement and what our study says.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Where the thesis says it (sec. 6.3 bullet and the section behind it).
    pub source: String,
    /// The conclusion in one line (`summary` in config/thesis_results.yaml).
    pub thesis: String,
    pub ours: String,
    /// `Some(true)` agrees, `Some(false)` disagrees, `None` not decidable from the study.
    pub agrees: Option<bool>,
}

fn pct(v: f64) -> String {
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
        agrees: Some(roll_by_pitch_inertia > INSENSITIVE_PERCENT && pitch_by_roll_inertia > INSENSITIVE_PERCENT),
    });

    // 2. Validation of the model.
    out.push(Finding {
        source: said("validation").0,
        thesis: said("validation").1,
        ours: "Not a study result: the modes match Table 4.3 within 3.3 % (`metro_ride modes`, model tests); measured PSDs are not shipped.".into(),
        agrees: None,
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
        agrees: Some(lo >= comfort_low && hi <= comfort_high),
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
            agrees: Some(v(s45, Overall) > v(s60, Overall) && v(s75, Overall) > v(s60, Overall)),
        });
    }

    // 5. Load and car mass.
    let load = study.group(Group::Load);
    let heaviest = load.iter().max_by(|a, b| {
        a.case
            .operating_point
            .load_fraction
            .total_cmp(&b.case.operating_point.load_fraction)
    });
    let quietest = load.iter().min_by(|a, b| {
        a.evaluation
            .metrics
            .vertical
            .overall
            .total
            .total_cmp(&b.evaluation.metrics.vertical.overall.total)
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
        agrees: match (heaviest, quietest) {
            (Some(h), Some(q)) => Some(h.case.id == q.case.id && car_mass_up < 0.0),
            _ => None,
        },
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
        agrees: Some(soft.iter().chain(&damped).all(|v| *v < 0.0)),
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
        agrees: Some(roll[0] < 0.0 && roll[1] < 0.0),
    });

    // 8. Bogie and axle masses.
    let masses = [BogieMass, AxleMass];
    let weighted_both = masses
        .iter()
        .all(|&p| d(p, 0.8, Vertical, Weighted) > 0.0 && d(p, 1.2, Vertical, Weighted) > 0.0);
    let band_lighter = masses.iter().all(|&p| d(p, 0.8, Vertical, Band) < 0.0);
    let roll_lighter = masses.iter().all(|&p| d(p, 0.8, Roll, Overall) < 0.0);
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
        agrees: Some(weighted_both && band_lighter && roll_lighter),
    });

    // 9. Rubber mounts.
    let mounts = [RubberMountStiffness, RubberMountDamping];
    let vertical_min_at_nominal = mounts
        .iter()
        .all(|&p| d(p, 0.8, Vertical, Weighted) > 0.0 && d(p, 1.2, Vertical, Weighted) > 0.0);
    let roll_either = mounts
        .iter()
        .all(|&p| d(p, 0.8, Roll, Weighted) < 0.0 && d(p, 1.2, Roll, Weighted) < 0.0);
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
        agrees: Some(vertical_min_at_nominal && roll_either),
    });

    // 10a. Tyre stiffness: softer tyres lower, and (sec. 5.3.15: "and vice-versa") stiffer tyres
    // raise, the overall and weighted vertical and roll rms.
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
        agrees: Some(soft_tyre.iter().all(|v| *v < 0.0) && stiff_tyre.iter().all(|v| *v > 0.0)),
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
        agrees: Some(roll_effect > vertical_effect && less_damping_roll < 0.0 && less_damping_band > 0.0),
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
    let reds: Vec<f64> = Axis::ALL
        .iter()
        .flat_map(|&a| Measure::ALL.map(|m| red(m, a)))
        .collect();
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
        agrees: Some(reds.iter().all(|v| *v > 0.0)),
    });

    // 12. The optimal set's parameter directions against sec. 6.3's recommendations.
    let factors = study.discrete.factor_array();
    let against: Vec<String> = results
        .recommendations
        .iter()
        .filter(|r| !r.direction.holds(factors[r.parameter.index()]))
        .map(|r| {
            format!(
                "{} {:.0} % (6.3: {})",
                r.parameter.name(),
                100.0 * factors[r.parameter.index()],
                r.direction.words()
            )
        })
        .collect();
    let following = results.recommendations.len() - against.len();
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
            "the discrete optimal set follows {following} of the {} recommendations{}",
            results.recommendations.len(),
            if against.is_empty() {
                ".".to_string()
            } else {
                format!("; against: {}.", against.join(", "))
            }
        ),
        agrees: Some(against.is_empty()),
    });
    out
}

// --------------------------------------------------------------------------------- Markdown

fn verdict(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "agrees",
        Some(false) => "disagrees",
        None => "n/a",
    }
}

/// The level of `p` that lowers `measure` on `axis` most, in words with its change.
fn helps(study: &Study, p: Parameter, axis: Axis, measure: Measure) -> String {
    let best = study
        .settings
        .factors
        .iter()
        .filter(|f| **f != 1.0)
        .map(|&f| (f, design_change(study, p, f, axis, measure)))
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let spread = study
        .settings
        .factors
        .iter()
        .map(|&f| design_change(study, p, f, axis, measure).abs())
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    match best {
        _ if spread < INSENSITIVE_PERCENT => format!("insensitive (< {INSENSITIVE_PERCENT:.0} %)"),
        Some((f, v)) if v < 0.0 => {
            let word = if f < 1.0 { "lower" } else { "higher" };
            format!("{word}: {} at {:.0} %", pct(v), 100.0 * f)
        }
        _ => "nominal is best".into(),
    }
}

/// The Markdown summary: nominal, operating and design cases, which parameter helps which
/// axis, the optimal sets, and the thesis findings.
pub fn markdown(study: &Study) -> String {
    let s = &study.settings;
    let mut out =
        String::from("# Parametric sensitivity study of the MR-73 model (thesis ch. 5)\n\n");
    let _ = writeln!(
        out,
        "Design point: {} km/h, {:.0} % load. Design parameters at {} of nominal, one at a time. \
         Objective of the optima: {}.\n",
        s.design_speed_kmh,
        100.0 * s.design_load,
        s.factors
            .iter()
            .map(|f| format!("{:.0} %", 100.0 * f))
            .collect::<Vec<_>>()
            .join(" / "),
        study.objective_description
    );
    let t = &study.timing;
    let _ = writeln!(
        out,
        "Run: {} evaluations in {:.2} s on {} threads (cases {:.2} s, discrete optimum {:.2} s, continuous optimum {:.2} s).\n",
        t.evaluations, t.total_s, t.threads, t.cases_s, t.discrete_s, t.continuous_s
    );
    out.push_str(
        "Units: vertical at the operator floor point in m/s², car-body roll and pitch in rad/s². \
         Overall and weighted rms over 0.5-20 Hz (weighted: ISO 2631-1 Wk vertical, We roll and pitch), band rms over 4-8 Hz.\n\n",
    );

    out.push_str("## Nominal design\n\n| axis | overall | weighted | band |\n|---|---|---|---|\n");
    for axis in Axis::ALL {
        let m = &study.nominal.metrics;
        let _ = writeln!(
            out,
            "| {} ({}) | {:.4} | {:.4} | {:.4} |",
            axis.name(),
            axis.unit(),
            m.get(axis, Measure::Overall),
            m.get(axis, Measure::Weighted),
            m.get(axis, Measure::Band)
        );
    }
    let _ = writeln!(
        out,
        "\nObjective J = {:.4} m/s².\n",
        study.nominal_objective
    );

    out.push_str("## Operating parameters (secs. 5.3.1-5.3.2, Figs. 5.1-5.2)\n\n");
    out.push_str("| case | vertical overall | vertical weighted | vertical band | roll weighted | pitch weighted | J | comfort |\n|---|---|---|---|---|---|---|---|\n");
    for group in [Group::Speed, Group::Load] {
        for c in study.group(group) {
            let m = &c.evaluation.metrics;
            let comfort = assess(c.evaluation.point_vibration_total_value_m_per_s2)
                .map(|a| a.class.label().to_string())
                .unwrap_or_default();
            let _ = writeln!(
                out,
                "| {} {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} |",
                group.name(),
                c.case.level_label,
                m.vertical.overall.total,
                m.vertical.weighted.total,
                m.vertical.band.total,
                m.roll.weighted.total,
                m.pitch.weighted.total,
                c.objective,
                comfort
            );
        }
    }

    out.push_str("\n## Design parameters: change against nominal (%), secs. 5.3.3-5.3.16\n\n");
    out.push_str("| parameter | level | vert. overall | vert. weighted | vert. band | roll overall | roll weighted | roll band | pitch overall | pitch weighted | pitch band | J | modes that moved (> 1 %) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for p in Parameter::ALL {
        for c in study
            .group(Group::Design(p))
            .into_iter()
            .filter(|c| !c.case.is_nominal)
        {
            let mut row = format!(
                "| {} (Fig. {}) | {} ",
                p.name(),
                p.figure(),
                c.case.level_label
            );
            for axis in Axis::ALL {
                for measure in Measure::ALL {
                    let _ = write!(row, "| {:+.1} ", change_percent(study, c, axis, measure));
                }
            }
            let _ = writeln!(
                row,
                "| {:+.1} | {} |",
                100.0 * (c.objective / study.nominal_objective - 1.0),
                moved_text(c).replace('|', "/")
            );
            out.push_str(&row);
        }
    }

    out.push_str("\n## Which parameters help which axis\n\n");
    out.push_str("The level (of the ±20 % ones) that lowers each measure most, with its change; \"nominal is best\" when neither does.\n\n");
    out.push_str("| parameter | vertical weighted | vertical band | roll weighted | pitch weighted |\n|---|---|---|---|---|\n");
    for p in Parameter::ALL {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} |",
            p.name(),
            helps(study, p, Axis::Vertical, Measure::Weighted),
            helps(study, p, Axis::Vertical, Measure::Band),
            helps(study, p, Axis::Roll, Measure::Weighted),
            helps(study, p, Axis::Pitch, Measure::Weighted),
        );
    }

    out.push_str("\n## Optimal parameter sets (sec. 5.4, Fig. 5.17)\n\n");
    let _ = writeln!(
        out,
        "Methods: {}; {} ({} evaluations, {} accepted steps, final step {}).\n",
        study.discrete.method,
        study.continuous.method,
        study.continuous.evaluations,
        study.continuous.iterations,
        study
            .continuous
            .final_step
            .map_or("-".into(), |h| format!("{h}"))
    );
    out.push_str("| parameter | discrete factor | continuous factor |\n|---|---|---|\n");
    for (a, b) in study.discrete.factors.iter().zip(&study.continuous.factors) {
        let _ = writeln!(
            out,
            "| {} | {:.0} % | {:.2} % |",
            a.parameter.name(),
            100.0 * a.factor,
            100.0 * b.factor
        );
    }
    out.push_str("\n| measure | nominal | discrete | reduction | continuous | reduction |\n|---|---|---|---|---|---|\n");
    for (a, b) in study
        .discrete
        .reductions
        .iter()
        .zip(&study.continuous.reductions)
    {
        let _ = writeln!(
            out,
            "| {} {} ({}) | {:.4} | {:.4} | {:.1} % | {:.4} | {:.1} % |",
            a.axis.name(),
            a.measure.name(),
            a.axis.unit(),
            a.nominal,
            a.optimum,
            a.reduction_percent,
            b.optimum,
            b.reduction_percent
        );
    }
    let _ = writeln!(
        out,
        "| objective J (m/s²) | {:.4} | {:.4} | {:.1} % | {:.4} | {:.1} % |",
        study.nominal_objective,
        study.discrete.objective,
        study.discrete.objective_reduction_percent,
        study.continuous.objective,
        study.continuous.objective_reduction_percent
    );
    let _ = writeln!(
        out,
        "\nStability re-checked on the optimised designs: discrete {} (max Re λ = {:.4} 1/s), continuous {} (max Re λ = {:.4} 1/s).\n",
        if study.discrete.stable { "stable" } else { "UNSTABLE" },
        study.discrete.evaluation.max_eigenvalue_real_part,
        if study.continuous.stable { "stable" } else { "UNSTABLE" },
        study.continuous.evaluation.max_eigenvalue_real_part
    );
    for (name, o) in [
        ("discrete", &study.discrete),
        ("continuous", &study.continuous),
    ] {
        if !o.moved_modes.is_empty() {
            let _ = writeln!(out, "Modes moved by the {name} optimum:\n");
            for m in &o.moved_modes {
                let _ = writeln!(
                    out,
                    "- #{} {}: {:.3} → {:.3} Hz ({:+.1} %)",
                    m.mode, m.label, m.nominal_hz, m.case_hz, m.change_percent
                );
            }
            out.push('\n');
        }
    }

    out.push_str("## The thesis's conclusions (sec. 6.3) against ours\n\n");
    out.push_str("Checked and reported, never forced; see docs/study.md for why they differ.\n\n");
    out.push_str("| where | thesis | ours | verdict |\n|---|---|---|---|\n");
    for f in findings(study) {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            f.source,
            f.thesis,
            f.ours.replace('|', "/"),
            verdict(f.agrees)
        );
    }
    out
}

// -------------------------------------------------------------------------------------- SVG

fn series_names(cases: &[&CaseResult]) -> Vec<String> {
    cases.iter().map(|c| c.case.level_label.clone()).collect()
}

/// Panels (one per axis, groups overall / weighted / band) of a set of cases, as Figs. 5.x.
fn axis_panels(cases: &[&CaseResult]) -> Vec<BarPanel> {
    Axis::ALL
        .iter()
        .map(|&axis| BarPanel {
            title: axis.name().to_string(),
            y_label: format!("rms acceleration ({})", axis.unit()),
            groups: Measure::ALL
                .iter()
                .map(|m| m.description_for(axis).to_string())
                .collect(),
            values: Measure::ALL
                .iter()
                .map(|&m| {
                    cases
                        .iter()
                        .map(|c| c.evaluation.metrics.get(axis, m))
                        .collect()
                })
                .collect(),
        })
        .collect()
}

/// The file name of a group's figure, e.g. `fig_5_6_spring_stiffness.svg`.
pub fn figure_file(group: Group) -> String {
    format!(
        "fig_{}_{}.svg",
        group.figure().replace('.', "_"),
        group.key()
    )
}

/// Figs. 5.1-5.16 (one per group), the overview, and Fig. 5.17 (the optima).
pub fn write_figures(study: &Study, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let s = &study.settings;
    let mut groups = vec![Group::Speed, Group::Load];
    groups.extend(Parameter::ALL.map(Group::Design));
    for group in groups {
        let cases = study.group(group);
        if cases.is_empty() {
            continue;
        }
        let title = match group {
            Group::Design(_) => format!(
                "Fig. {}: influence of {} ({} km/h, {:.0} % load)",
                group.figure(),
                group.name(),
                s.design_speed_kmh,
                100.0 * s.design_load
            ),
            Group::Speed => format!(
                "Fig. 5.1: influence of speed ({:.0} % load)",
                100.0 * s.design_load
            ),
            Group::Load => format!(
                "Fig. 5.2: influence of passenger load ({} km/h)",
                s.design_speed_kmh
            ),
        };
        let path = dir.join(figure_file(group));
        bar_chart(
            &path,
            &BarChart {
                title: &title,
                series: &series_names(&cases),
                panels: &axis_panels(&cases),
                columns: 3,
                value_labels: true,
                panel_size: (460, 420),
            },
        )?;
        written.push(path);
    }

    // Overview: weighted and band changes of every design parameter.
    let off_levels: Vec<f64> = s.factors.iter().copied().filter(|f| *f != 1.0).collect();
    let series: Vec<String> = off_levels
        .iter()
        .map(|f| format!("{:.0} %", 100.0 * f))
        .collect();
    let panels: Vec<BarPanel> = [
        (Axis::Vertical, Measure::Weighted),
        (Axis::Vertical, Measure::Band),
        (Axis::Roll, Measure::Weighted),
        (Axis::Pitch, Measure::Weighted),
    ]
    .iter()
    .map(|&(axis, measure)| BarPanel {
        title: format!("{} {}", axis.name(), measure.description_for(axis)),
        y_label: "change against nominal (%)".into(),
        groups: Parameter::ALL
            .iter()
            .map(|p| p.name().to_string())
            .collect(),
        values: Parameter::ALL
            .iter()
            .map(|&p| {
                off_levels
                    .iter()
                    .map(|&f| design_change(study, p, f, axis, measure))
                    .collect()
            })
            .collect(),
    })
    .collect();
    let path = dir.join("overview.svg");
    bar_chart(
        &path,
        &BarChart {
            title: "Overview: change of the rms against nominal per design parameter (60 km/h, 100 % load)",
            series: &series,
            panels: &panels,
            columns: 1,
            value_labels: false,
            panel_size: (1500, 330),
        },
    )?;
    written.push(path);

    // Fig. 5.17: reductions of the optima, with the thesis's.
    let optima = [
        ("discrete (sec. 5.4)", &study.discrete),
        ("continuous", &study.continuous),
    ];
    let mut series: Vec<String> = optima.iter().map(|(n, _)| n.to_string()).collect();
    series.push("thesis (sec. 5.4, 6.3)".into());
    let panels: Vec<BarPanel> = Measure::ALL
        .iter()
        .map(|&measure| BarPanel {
            title: measure.description().to_string(),
            y_label: "reduction against nominal (%)".into(),
            groups: Axis::ALL.iter().map(|a| a.name().to_string()).collect(),
            values: Axis::ALL
                .iter()
                .map(|&axis| {
                    optima
                        .iter()
                        .map(|(_, o)| {
                            o.reductions
                                .iter()
                                .find(|r| r.axis == axis && r.measure == measure)
                                .map_or(f64::NAN, |r| r.reduction_percent)
                        })
                        .chain(std::iter::once(thesis_reduction_percent(axis, measure)))
                        .collect()
                })
                .collect(),
        })
        .collect();
    let path = dir.join("fig_5_17_optimal.svg");
    bar_chart(
        &path,
        &BarChart {
            title: "Fig. 5.17: reduction of the rms by the optimal parameter sets (60 km/h, 100 % load)",
            series: &series,
            panels: &panels,
            columns: 3,
            value_labels: true,
            panel_size: (460, 420),
        },
    )?;
    written.push(path);
    Ok(written)
}
