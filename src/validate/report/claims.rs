//! The tables of `docs/validation.md` for secs. 5.3.3-6.3: the design parameters' claims, the sec.
//! 6.3 conclusions' own claims, the optimal set's reductions and the recommended directions.

use super::super::{Validation, VariantRun};
use super::tables::{keys, level_text, pct, quote, Cell, Row, Table};
use crate::study::{Axis, CaseResult, Group, Measure, Parameter};
use crate::thesis::{ChangeClaim, ChangeDirection, DesignClaim, RowGroup};
use crate::verdict::{self, design_row, recommendation_basis, Judgement, Verdict};

/// The change of `axis`/`measure` of the case `parameter` at `level` % against nominal (%), and
/// of its track and wheel parts.
pub(super) fn change(
    run: &VariantRun,
    parameter: Parameter,
    level: u32,
    axis: Axis,
    measure: Measure,
) -> Option<(f64, f64, f64)> {
    let factor = f64::from(level) / 100.0;
    let case = design_case(&run.cases, parameter, factor)?;
    let pick = |m: &crate::study::Metrics| {
        let a = m.axis(axis);
        match measure {
            Measure::Overall => a.overall,
            Measure::Weighted => a.weighted,
            Measure::Band => a.band,
        }
    };
    let (n, c) = (pick(&run.nominal.metrics), pick(&case.evaluation.metrics));
    let ch = |a: f64, b: f64| 100.0 * (b / a - 1.0);
    Some((
        ch(n.total, c.total),
        ch(n.track, c.track),
        ch(n.wheel, c.wheel),
    ))
}

pub(super) fn design_case(cases: &[CaseResult], p: Parameter, factor: f64) -> Option<&CaseResult> {
    cases
        .iter()
        .find(|c| c.case.group == Group::Design(p) && c.case.factor == factor)
}

pub(super) fn claim_text(c: &DesignClaim, percent_points: f64) -> String {
    let v = c.value.unwrap_or(f64::NAN);
    match c.claim {
        ChangeClaim::Percent => pct(v),
        ChangeClaim::UpTo => format!("up to {}", pct(v)),
        ChangeClaim::MoreThan => format!("more than {}", pct(v)),
        ChangeClaim::Increase => "increase".into(),
        ChangeClaim::Decrease => "decrease".into(),
        ChangeClaim::Small => format!("small (< {:.0} %)", verdict::SMALL_PERCENT),
        ChangeClaim::Changes => format!("changes (≥ {percent_points:.1} % either way)"),
        ChangeClaim::LargerThan => {
            let mut other = Vec::new();
            if let Some(l) = c.other_level {
                other.push(format!("at {}", level_text(l)));
            }
            if let Some(a) = c.other_axis {
                other.push(a.name().to_string());
            }
            if let Some(m) = c.other_measure {
                other.push(m.name().to_string());
            }
            let other = other.join(", ");
            match c.direction {
                Some(ChangeDirection::Decrease) => format!("falls more than {other}"),
                Some(ChangeDirection::Increase) => format!("rises more than {other}"),
                Some(ChangeDirection::Either) | None => {
                    format!("|change| > |change {other}|")
                }
            }
        }
    }
}

/// The rows of one design claim about `p`, one per level × axis × measure.
fn claim_rows(
    v: &Validation,
    p: Parameter,
    c: &DesignClaim,
    section: &str,
    place: &str,
) -> Vec<Row> {
    let keys = keys(v);
    let mut rows = Vec::new();
    for &level in &c.levels {
        for &axis in &c.axes {
            for &measure in &c.measures {
                let cells = v
                    .runs
                    .iter()
                    .map(|r| {
                        let found = design_row(
                            p,
                            c,
                            level,
                            axis,
                            measure,
                            r.variant.config.damping.model,
                            &v.precision,
                            |l, a, m| change(r, p, l, a, m).map(|x| x.0),
                        );
                        found.map_or_else(Cell::missing, |row| {
                            let text = match row.other {
                                Some(o) => format!("{} vs {}", pct(row.ours), pct(o)),
                                None => pct(row.ours),
                            };
                            let cell = Cell::judged(text, row.judgement);
                            match c.value {
                                Some(stated) if c.claim == ChangeClaim::Percent => {
                                    cell.with_gap(row.ours - stated)
                                }
                                _ => cell,
                            }
                        })
                    })
                    .collect();
                let note = v
                    .runs
                    .first()
                    .and_then(|r| change(r, p, level, axis, measure))
                    .map_or(String::new(), |(_, track, wheel)| {
                        format!("default: track {}, wheel {}", pct(track), pct(wheel))
                    });
                rows.push(
                    Row {
                        section: section.to_string(),
                        group: None,
                        parameter: Some(p),
                        place: place.to_string(),
                        quantity: format!(
                            "{} {} at {}",
                            axis.name(),
                            measure.name(),
                            level_text(level)
                        ),
                        thesis: claim_text(c, v.precision.percent_points),
                        cells,
                        note,
                    }
                    .explained(&keys),
                );
            }
        }
    }
    rows
}

pub(super) fn design(v: &Validation, p: Parameter, quotes: &mut Vec<String>) -> Table {
    let mut t = Table::default();
    for s in v.thesis.design.iter().filter(|s| s.parameter == p) {
        quotes.push(quote(
            &s.section,
            &s.figure,
            &s.wording,
            &s.reading,
            &s.alternative,
        ));
        let place = format!("{} Fig. {} [{}]", s.section, s.figure, quotes.len());
        for c in &s.claims {
            t.rows.extend(claim_rows(v, p, c, &s.section, &place));
        }
    }
    t
}

/// The sec. 6.3 conclusions' own claims (`design` in the data file), one row per parameter ×
/// level × axis × measure, in the bullet's section.
pub(super) fn conclusions(v: &Validation) -> Table {
    let mut t = Table::default();
    for c in &v.thesis.conclusions {
        let section = format!("6.3 bullet {}", c.bullet);
        for pc in &c.design {
            let place = format!("{section} ({})", pc.parameter.name());
            for claim in &pc.claims {
                t.rows
                    .extend(claim_rows(v, pc.parameter, claim, &section, &place));
            }
        }
    }
    t
}

pub(super) fn moved_modes_text(run: &VariantRun, p: Parameter) -> String {
    let mut parts = Vec::new();
    for level in [80u32, 120] {
        if let Some(c) = design_case(&run.cases, p, f64::from(level) / 100.0) {
            let moved: Vec<String> = c
                .moved_modes
                .iter()
                .filter(|m| m.nominal_hz <= 20.0)
                .map(|m| format!("{} {:.2} → {:.2} Hz", m.label, m.nominal_hz, m.case_hz))
                .collect();
            parts.push(format!(
                "at {}: {}",
                level_text(level),
                if moved.is_empty() {
                    "none".to_string()
                } else {
                    moved.join("; ")
                }
            ));
        }
    }
    parts.join(". ")
}

// ------------------------------------------------------------------------- optimal set

pub(super) fn reductions(v: &Validation) -> Table {
    let mut t = Table::default();
    for r in &v.thesis.optimal_set.reductions {
        let cells = v
            .runs
            .iter()
            .map(|run| {
                run.discrete
                    .reductions
                    .iter()
                    .find(|x| x.axis == r.axis && x.measure == r.measure)
                    .map_or_else(Cell::missing, |x| {
                        Cell::new(
                            pct(x.reduction_percent),
                            verdict::reduction(x.reduction_percent, r.percent, &v.precision),
                        )
                        .with_gap(x.reduction_percent - r.percent)
                    })
            })
            .collect();
        let restated = r.restated.as_ref().map(|s| {
            format!(
                "sec. {} gives {} (\"{}\")",
                s.section,
                pct(s.percent),
                s.wording
            )
        });
        let note = [restated, r.alternative.clone()]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .join("; ");
        t.rows.push(Row {
            section: "5.4".into(),
            group: Some(RowGroup::OptimalSet),
            parameter: None,
            place: r.section.clone(),
            quantity: format!(
                "reduction of {} {} (%, positive = lower rms)",
                r.axis.name(),
                r.measure.name()
            ),
            thesis: format!("{} — \"{}\"", pct(r.percent), r.wording),
            cells,
            note,
        });
    }
    t
}

pub(super) fn directions(v: &Validation) -> Table {
    let keys = keys(v);
    let mut t = Table::default();
    for p in Parameter::ALL {
        let rec = v.thesis.recommendation(p);
        let cells = v
            .runs
            .iter()
            .map(|run| {
                let factor = run.discrete.factor_array()[p.index()];
                let text = format!("{:.0} %", 100.0 * factor);
                match rec {
                    Some(r) => Cell::judged(
                        text,
                        Judgement::of(
                            recommendation_basis(p, run.variant.config.damping.model),
                            || verdict::recommended(r.direction, factor),
                        ),
                    ),
                    None => Cell::new(text, Verdict::NotAvailable),
                }
            })
            .collect();
        let (thesis, section) = match rec {
            Some(r) => (
                format!("{} — \"{}\"", r.direction.words(), r.wording),
                format!("6.3 bullet {}", r.bullet),
            ),
            None => ("no recommendation".into(), "6.3".into()),
        };
        t.rows.push(
            Row {
                section: section.clone(),
                group: None,
                parameter: Some(p),
                place: section,
                quantity: format!("{}: level in the optimal set", p.name()),
                thesis,
                cells,
                note: String::new(),
            }
            .explained(&keys),
        );
    }
    t
}
