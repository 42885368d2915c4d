//! The study's outputs: the case table (CSV), everything (JSON), a Markdown summary and SVG bar
//! charts like the thesis's Figs. 5.1-5.17, written from a finished [`Study`].
//!
//! This layer sits above [`crate::study`] (which computes) and [`crate::thesis`] (whose
//! numbers and wording it quotes): the summary's last table is the [findings](mod@findings),
//! the sec. 6.3 conclusions checked against the study, and Fig. 5.17 shows the thesis's
//! reductions beside ours. docs/study.md explains the outputs and discusses the results.

pub mod findings;

pub use findings::{change_percent, findings, Finding, INSENSITIVE_PERCENT};

use crate::comfort::assess;
use crate::plot::{bar_chart, BarChart, BarPanel, PlotError};
use crate::study::{Axis, CaseResult, Group, Measure, Parameter, Study};
use crate::thesis::ThesisResults;
use crate::units::KMH_PER_M_PER_S;
use findings::{design_change, pct};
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

/// The reduction the thesis reports for its optimal set (%), from config/thesis_results.yaml:
/// overall from sec. 5.4, weighted and band from sec. 6.3 (NaN if the file has none).
pub fn thesis_reduction_percent(axis: Axis, measure: Measure) -> f64 {
    ThesisResults::embedded()
        .reduction_percent(axis, measure)
        .unwrap_or(f64::NAN)
}

// ------------------------------------------------------------------------------------ files

fn write(path: &Path, text: &str) -> Result<(), ReportError> {
    crate::limits::write::replace(path, text.as_bytes()).map_err(|source| ReportError::Io {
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
            c.case.group.section().to_string(),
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

// --------------------------------------------------------------------------------- Markdown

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
            f.verdict.word()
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
