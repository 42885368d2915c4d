//! The Markdown of `docs/validation.md`: one table per kind of thesis result, a row per
//! comparison with the thesis's value, ours under each variant with its verdict, and a note;
//! the tallies per variant, the largest differences and the sec. 6.3 conclusions by bullet on
//! top. Numbers have fixed digits so the file is byte-stable.

use super::rules::{self, Verdict};
use super::{family_of, ModeInfo, ValidateError, Validation, VariantRun};
use crate::comfort::assess;
use crate::excitation::wheel::eccentricity_from_oor_m;
use crate::study::{Axis, CaseResult, Group, Measure, Parameter};
use crate::thesis::{
    ChangeClaim, DesignClaim, FrequencyKind, FrequencySource, OperatingGroup, OrderClaim,
};
use std::fmt::Write as _;

/// One comparison.
#[derive(Debug, Clone)]
struct Row {
    /// The thesis section the value comes from (for the tallies by conclusion).
    section: String,
    place: String,
    quantity: String,
    thesis: String,
    /// Ours per variant, with its verdict and, for a stated percentage or frequency, the signed
    /// difference (percentage points, or % of the thesis's value).
    cells: Vec<Cell>,
    note: String,
}

#[derive(Debug, Clone)]
struct Cell {
    text: String,
    verdict: Verdict,
    gap: Option<f64>,
}

impl Cell {
    fn new(text: String, verdict: Verdict) -> Cell {
        Cell {
            text,
            verdict,
            gap: None,
        }
    }

    fn missing() -> Cell {
        Cell::new("–".into(), Verdict::NotAvailable)
    }

    fn with_gap(mut self, gap: f64) -> Cell {
        self.gap = Some(gap);
        self
    }
}

/// A titled group of rows with the quotes its rows refer to.
#[derive(Debug, Clone, Default)]
struct Table {
    rows: Vec<Row>,
}

fn pct(v: f64) -> String {
    format!("{v:+.1} %")
}

fn hz(v: f64) -> String {
    format!("{v:.3}")
}

fn rms(axis: Axis, v: f64) -> String {
    match axis {
        Axis::Vertical => format!("{v:.4}"),
        Axis::Roll | Axis::Pitch => format!("{v:.5}"),
    }
}

fn level_text(level: u32) -> String {
    format!("{level} %")
}

fn escape(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The change of `axis`/`measure` of the case `parameter` at `level` % against nominal (%), and
/// of its track and wheel parts.
fn change(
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

fn design_case(cases: &[CaseResult], p: Parameter, factor: f64) -> Option<&CaseResult> {
    cases
        .iter()
        .find(|c| c.case.group == Group::Design(p) && c.case.factor == factor)
}

fn claim_text(c: &DesignClaim) -> String {
    let v = c.value.unwrap_or(f64::NAN);
    match c.claim {
        ChangeClaim::Percent => pct(v),
        ChangeClaim::UpTo => format!("up to {}", pct(v)),
        ChangeClaim::MoreThan => format!("more than {}", pct(v)),
        ChangeClaim::Increase => "increase".into(),
        ChangeClaim::Decrease => "decrease".into(),
        ChangeClaim::Small => format!("small (< {:.0} %)", rules::SMALL_PERCENT),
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
            format!("|change| > |change {}|", other.join(", "))
        }
    }
}

// ------------------------------------------------------------------------------- eccentricity

/// Table 2.1 against eq. 2.23 as the model evaluates it (`wheels.eccentricity_source:
/// oor_polynomial`); the note gives Table 4.4's eccentricity (the default source) of the tyres
/// with that OOR. Neither depends on a variant.
fn eccentricities(v: &Validation) -> Table {
    let mut t = Table::default();
    let wheels = v.runs.first().map(|r| &r.variant.config.wheels);
    for row in &v.thesis.table_2_1.rows {
        let ours_mm = 1e3 * eccentricity_from_oor_m(row.oor_mm * 1e-3);
        let cell = Cell::new(
            format!("{ours_mm:.4}"),
            rules::magnitude(ours_mm, row.eccentricity_mm),
        )
        .with_gap(100.0 * (ours_mm / row.eccentricity_mm - 1.0));
        let note = wheels
            .map(|w| {
                w.oor_m
                    .iter()
                    .zip(&w.eccentricity_m)
                    .filter(|(oor, _)| (**oor * 1e3 - row.oor_mm).abs() < 1e-9)
                    .map(|(_, e)| {
                        format!(
                            "Table 4.4: {:.3} mm ({:.1}×)",
                            e * 1e3,
                            e * 1e3 / row.eccentricity_mm
                        )
                    })
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default();
        t.rows.push(Row {
            section: "2.4.2".into(),
            place: "Table 2.1".into(),
            quantity: format!("eccentricity at OOR {:.3} mm (mm)", row.oor_mm),
            thesis: format!("{:.4}", row.eccentricity_mm),
            cells: v.runs.iter().map(|_| cell.clone()).collect(),
            note,
        });
    }
    t
}

// ------------------------------------------------------------------------------------ modes

fn table_4_3(v: &Validation) -> Result<[Table; 4], ValidateError> {
    let mut rows: Vec<(usize, &crate::thesis::ModeRow)> =
        v.thesis.table_4_3.rows.iter().enumerate().collect();
    // Compared by rank in frequency order, as `metro_ride modes` does.
    rows.sort_by(|a, b| a.1.natural_hz.total_cmp(&b.1.natural_hz));
    let mut out: [Table; 4] = Default::default();
    for (rank, (_, row)) in rows.iter().enumerate() {
        let fam = family_of(&row.family)?;
        let ours = |run: &VariantRun| run.modes.get(rank).cloned();
        let note = v.runs.first().and_then(ours).map_or(String::new(), |m| {
            if m.families.contains(&fam) {
                format!("ours: {}", m.label)
            } else {
                format!("ours: {} (family differs)", m.label)
            }
        });
        let place = format!("Table 4.3 #{}", rank + 1);
        let quantity = |what: &str| format!("{} {what}", row.label);
        let cells = |f: &dyn Fn(&ModeInfo) -> Cell| -> Vec<Cell> {
            v.runs
                .iter()
                .map(|r| ours(r).map_or_else(Cell::missing, |m| f(&m)))
                .collect()
        };
        let freq_cell = |ours: f64, thesis: f64| {
            Cell::new(hz(ours), rules::frequency(ours, thesis))
                .with_gap(100.0 * (ours / thesis - 1.0))
        };
        out[0].rows.push(Row {
            section: "4.2".into(),
            place: place.clone(),
            quantity: quantity("f_n (Hz)"),
            thesis: hz(row.natural_hz),
            cells: cells(&|m| freq_cell(m.natural_frequency_hz, row.natural_hz)),
            note: note.clone(),
        });
        out[1].rows.push(Row {
            section: "4.2".into(),
            place: place.clone(),
            quantity: quantity("f_d (Hz)"),
            thesis: hz(row.damped_hz),
            cells: cells(&|m| freq_cell(m.damped_frequency_hz, row.damped_hz)),
            note: note.clone(),
        });
        out[2].rows.push(Row {
            section: "4.2".into(),
            place: place.clone(),
            quantity: quantity("ζ"),
            thesis: format!("{:.3}", row.damping_ratio),
            cells: cells(&|m| {
                Cell::new(
                    format!("{:.4}", m.damping_ratio),
                    rules::damping_ratio(m.damping_ratio, row.damping_ratio),
                )
            }),
            note: note.clone(),
        });
        if let Some(measured) = row.measured_hz {
            out[3].rows.push(Row {
                section: "4.2".into(),
                place,
                quantity: quantity("f_n vs measured (Hz)"),
                thesis: format!("{} (thesis model {})", hz(measured), hz(row.natural_hz)),
                cells: cells(&|m| freq_cell(m.natural_frequency_hz, measured)),
                note,
            });
        }
    }
    Ok(out)
}

fn mode_statements(v: &Validation) -> Result<Table, ValidateError> {
    let mut t = Table::default();
    for (i, s) in v.thesis.mode_statements.iter().enumerate() {
        let fam = family_of(&s.family)?;
        let cells = v
            .runs
            .iter()
            .map(|r| {
                let m = r
                    .statement_modes
                    .get(i)
                    .and_then(|modes| modes.get(s.table_row - 1));
                m.map_or_else(Cell::missing, |m| {
                    let ours = match s.quantity {
                        FrequencyKind::Natural => m.natural_frequency_hz,
                        FrequencyKind::Damped => m.damped_frequency_hz,
                    };
                    Cell::new(hz(ours), rules::frequency(ours, s.hz))
                        .with_gap(100.0 * (ours / s.hz - 1.0))
                })
            })
            .collect();
        let at = match (s.parameter, s.level) {
            (Some(p), Some(l)) => format!(" at {} {}", p.name(), level_text(l)),
            _ => String::new(),
        };
        let kind = match s.quantity {
            FrequencyKind::Natural => "f_n",
            FrequencyKind::Damped => "f_d",
        };
        let source = match s.source {
            FrequencySource::Model => "thesis model",
            FrequencySource::Measured => "measured",
        };
        // The model's mode of that rank should belong to the row's family.
        let family_note = v
            .runs
            .first()
            .and_then(|r| r.statement_modes.get(i))
            .and_then(|modes| modes.get(s.table_row - 1))
            .filter(|m| !m.families.contains(&fam))
            .map(|m| format!("ours is {} (family differs)", m.label));
        let note = [s.note.clone(), family_note]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .join("; ");
        t.rows.push(Row {
            section: s.section.clone(),
            place: s.section.clone(),
            quantity: format!(
                "{} (Table 4.3 #{}) {kind}{at} (Hz, {source})",
                fam.name(),
                s.table_row
            ),
            thesis: format!("{} — \"{}\"", hz(s.hz), s.wording),
            cells,
            note,
        });
    }
    Ok(t)
}

fn wheel_frequencies(v: &Validation) -> Table {
    let mut t = Table::default();
    for (i, w) in v.thesis.wheel_frequency.iter().enumerate() {
        let cells = v
            .runs
            .iter()
            .map(|r| {
                r.wheel_hz.get(i).map_or_else(Cell::missing, |&ours| {
                    Cell::new(hz(ours), rules::frequency(ours, w.hz))
                        .with_gap(100.0 * (ours / w.hz - 1.0))
                })
            })
            .collect();
        let radius = w.speed_kmh / crate::study::KMH_PER_M_PER_S / (std::f64::consts::TAU * w.hz);
        t.rows.push(Row {
            section: w.section.clone(),
            place: w.section.clone(),
            quantity: format!("f_w at {:.0} km/h (Hz)", w.speed_kmh),
            thesis: format!("{} — \"{}\"", hz(w.hz), w.wording),
            cells,
            note: format!("implies r = {radius:.3} m"),
        });
    }
    t
}

// ------------------------------------------------------------------------ speed and load

fn level_name(group: OperatingGroup, level: f64) -> String {
    match group {
        OperatingGroup::Speed => format!("{level:.0} km/h"),
        OperatingGroup::Load => format!("{level:.0} %"),
    }
}

fn order_text(claim: OrderClaim, group: OperatingGroup, levels: &[f64]) -> String {
    let names: Vec<String> = levels.iter().map(|l| level_name(group, *l)).collect();
    match claim {
        OrderClaim::Higher => format!("{} > {}", names[0], names[1]),
        OrderClaim::Decreasing => format!("falls over {}", names.join(", ")),
        OrderClaim::Increasing => format!("rises over {}", names.join(", ")),
        OrderClaim::Small => format!(
            "within {:.0} % of {} over {}",
            rules::SMALL_PERCENT,
            names.last().map_or("", String::as_str),
            names.join(", ")
        ),
    }
}

fn operating(v: &Validation, quotes: &mut Vec<String>) -> Table {
    let mut t = Table::default();
    for s in &v.thesis.operating {
        quotes.push(quote(
            &s.section,
            &s.figure,
            &s.wording,
            &s.reading,
            &s.alternative,
        ));
        let n = quotes.len();
        for c in &s.claims {
            for &axis in &c.axes {
                for &measure in &c.measures {
                    let cells = v
                        .runs
                        .iter()
                        .map(|r| {
                            let values: Option<Vec<f64>> = c
                                .levels
                                .iter()
                                .map(|l| r.operating(s.group, *l).map(|m| m.get(axis, measure)))
                                .collect();
                            values.map_or_else(Cell::missing, |vals| {
                                let text = vals
                                    .iter()
                                    .map(|x| rms(axis, *x))
                                    .collect::<Vec<_>>()
                                    .join(" / ");
                                Cell::new(text, rules::order(c.claim, &vals))
                            })
                        })
                        .collect();
                    t.rows.push(Row {
                        section: s.section.clone(),
                        place: format!("{} Fig. {} [{n}]", s.section, s.figure),
                        quantity: format!("{} {} ({})", axis.name(), measure.name(), axis.unit()),
                        thesis: order_text(c.claim, s.group, &c.levels),
                        cells,
                        note: String::new(),
                    });
                }
            }
        }
    }
    t
}

/// Sec. 6.3 bullet 3: the range of the weighted vertical rms over the operating cases of secs.
/// 5.3.1-5.3.2 and its comfort classes.
fn magnitude(v: &Validation) -> Result<Table, ValidateError> {
    let mut t = Table::default();
    let Some(c) = v.thesis.conclusion("magnitude") else {
        return Ok(t);
    };
    let Some([lo, hi]) = c.range_m_per_s2 else {
        return Ok(t);
    };
    // The weighted vertical totals over the operating cases, as `pick` reads them.
    let range_of = |r: &VariantRun, pick: fn(&crate::comfort::Parts) -> f64| {
        let values: Vec<f64> = [
            (OperatingGroup::Speed, 45.0),
            (OperatingGroup::Speed, 60.0),
            (OperatingGroup::Speed, 75.0),
            (OperatingGroup::Load, 0.0),
            (OperatingGroup::Load, 50.0),
            (OperatingGroup::Load, 100.0),
        ]
        .iter()
        .filter_map(|(g, l)| r.operating(*g, *l))
        .map(|m| pick(&m.vertical.weighted))
        .collect();
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (min, max)
    };
    let range = |r: &VariantRun| range_of(r, |p| p.total);
    // The bound over all wheel angles (no set of angles exceeds it), for the note.
    let worst = v.runs.first().map(|r| range_of(r, |p| p.total_worst_case));
    let source = c.source();
    for (name, thesis, pick) in [("lowest", lo, 0usize), ("highest", hi, 1usize)] {
        let cells = v
            .runs
            .iter()
            .map(|r| {
                let (min, max) = range(r);
                let ours = if pick == 0 { min } else { max };
                Cell::new(format!("{ours:.4}"), rules::magnitude(ours, thesis))
                    .with_gap(100.0 * (ours / thesis - 1.0))
            })
            .collect();
        t.rows.push(Row {
            section: "6.3 bullet 3".into(),
            place: source.clone(),
            quantity: format!(
                "{name} weighted vertical rms over 45/60/75 km/h and 0/50/100 % (m/s²)"
            ),
            thesis: format!("{thesis:.2}"),
            cells,
            note: worst.map_or(String::new(), |(min, max)| {
                format!(
                    "default, worst case over wheel angles: {:.4}",
                    if pick == 0 { min } else { max }
                )
            }),
        });
    }
    // The classes: the lowest value must read "a little uncomfortable", the highest "fairly".
    let labels: Vec<&str> = c.comfort_ranges.iter().map(|r| r.label.as_str()).collect();
    let mut cells = Vec::new();
    for r in &v.runs {
        let (min, max) = range(r);
        let (a, b) = (assess(min)?, assess(max)?);
        let names = |x: &crate::comfort::ComfortAssessment| {
            x.overlapping
                .iter()
                .map(|c| c.label())
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let ok = match (labels.first(), labels.last()) {
            (Some(first), Some(last)) => {
                a.overlapping.iter().any(|c| c.label() == *first)
                    && b.overlapping.iter().any(|c| c.label() == *last)
            }
            _ => false,
        };
        cells.push(Cell::new(
            format!("{} to {}", names(&a), names(&b)),
            if ok {
                Verdict::Agrees
            } else {
                Verdict::Differs
            },
        ));
    }
    t.rows.push(Row {
        section: "6.3 bullet 3".into(),
        place: source,
        quantity: "comfort (ISO 2631-1 Annex C) of the lowest and highest".into(),
        thesis: labels.join(" to "),
        cells,
        note: String::new(),
    });
    Ok(t)
}

// ------------------------------------------------------------------------------ design

fn design(v: &Validation, p: Parameter, quotes: &mut Vec<String>) -> Table {
    let mut t = Table::default();
    for s in v.thesis.design.iter().filter(|s| s.parameter == p) {
        quotes.push(quote(
            &s.section,
            &s.figure,
            &s.wording,
            &s.reading,
            &s.alternative,
        ));
        let n = quotes.len();
        for c in &s.claims {
            for &level in &c.levels {
                for &axis in &c.axes {
                    for &measure in &c.measures {
                        let other = |run: &VariantRun| {
                            c.other_level
                                .or(c.other_axis.map(|_| level))
                                .or(c.other_measure.map(|_| level))
                                .and_then(|l| {
                                    change(
                                        run,
                                        p,
                                        l,
                                        c.other_axis.unwrap_or(axis),
                                        c.other_measure.unwrap_or(measure),
                                    )
                                })
                                .map(|x| x.0)
                        };
                        let cells = v
                            .runs
                            .iter()
                            .map(|r| {
                                change(r, p, level, axis, measure).map_or_else(
                                    Cell::missing,
                                    |(total, _, _)| {
                                        let o = other(r);
                                        let text = match o {
                                            Some(o) => format!("{} vs {}", pct(total), pct(o)),
                                            None => pct(total),
                                        };
                                        let cell = Cell::new(
                                            text,
                                            rules::change(c.claim, c.value, total, o),
                                        );
                                        match c.value {
                                            Some(stated) if c.claim == ChangeClaim::Percent => {
                                                cell.with_gap(total - stated)
                                            }
                                            _ => cell,
                                        }
                                    },
                                )
                            })
                            .collect();
                        let note = v
                            .runs
                            .first()
                            .and_then(|r| change(r, p, level, axis, measure))
                            .map_or(String::new(), |(_, track, wheel)| {
                                format!("default: track {}, wheel {}", pct(track), pct(wheel))
                            });
                        t.rows.push(Row {
                            section: s.section.clone(),
                            place: format!("{} Fig. {} [{n}]", s.section, s.figure),
                            quantity: format!(
                                "{} {} at {}",
                                axis.name(),
                                measure.name(),
                                level_text(level)
                            ),
                            thesis: claim_text(c),
                            cells,
                            note,
                        });
                    }
                }
            }
        }
    }
    t
}

fn moved_modes_text(run: &VariantRun, p: Parameter) -> String {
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

fn reductions(v: &Validation) -> Table {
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
                            rules::percent(x.reduction_percent, r.percent),
                        )
                        .with_gap(x.reduction_percent - r.percent)
                    })
            })
            .collect();
        t.rows.push(Row {
            section: "5.4".into(),
            place: r.section.clone(),
            quantity: format!(
                "reduction of {} {} (%, positive = lower rms)",
                r.axis.name(),
                r.measure.name()
            ),
            thesis: format!("{} — \"{}\"", pct(r.percent), r.wording),
            cells,
            note: r.alternative.clone().unwrap_or_default(),
        });
    }
    t
}

fn directions(v: &Validation) -> Table {
    let mut t = Table::default();
    for p in Parameter::ALL {
        let rec = v.thesis.recommendation(p);
        let cells = v
            .runs
            .iter()
            .map(|run| {
                let factor = run.discrete.factor_array()[p.index()];
                let text = format!("{:.0} %", 100.0 * factor);
                let verdict = match rec {
                    Some(r) if r.direction.holds(factor) => Verdict::Agrees,
                    Some(_) => Verdict::Differs,
                    None => Verdict::NotAvailable,
                };
                Cell::new(text, verdict)
            })
            .collect();
        let (thesis, section) = match rec {
            Some(r) => (
                format!("{} — \"{}\"", r.direction.words(), r.wording),
                format!("6.3 bullet {}", r.bullet),
            ),
            None => ("no recommendation".into(), "6.3".into()),
        };
        t.rows.push(Row {
            section: section.clone(),
            place: section,
            quantity: format!("{}: level in the optimal set", p.name()),
            thesis,
            cells,
            note: String::new(),
        });
    }
    t
}

// ----------------------------------------------------------------------------- output

fn quote(
    section: &str,
    figure: &str,
    wording: &str,
    reading: &Option<String>,
    alternative: &Option<String>,
) -> String {
    let mut q = format!("sec. {section}, Fig. {figure}: \"{wording}\"");
    if let Some(r) = reading {
        let _ = write!(q, " Reading used: {r}.");
    }
    if let Some(a) = alternative {
        let _ = write!(q, " Other reading: {a}.");
    }
    q
}

fn write_table(out: &mut String, v: &Validation, t: &Table) {
    out.push_str("| where | quantity | thesis |");
    for r in &v.runs {
        let _ = write!(out, " {} |", r.variant.key);
    }
    out.push_str(" note |\n|---|---|---|");
    for _ in &v.runs {
        out.push_str("---|");
    }
    out.push_str("---|\n");
    for row in &t.rows {
        let _ = write!(
            out,
            "| {} | {} | {} |",
            escape(&row.place),
            escape(&row.quantity),
            escape(&row.thesis)
        );
        for c in &row.cells {
            let _ = write!(out, " {} {} |", escape(&c.text), c.verdict.word());
        }
        let _ = writeln!(out, " {} |", escape(&row.note));
    }
    out.push('\n');
}

fn write_quotes(out: &mut String, quotes: &[String], from: usize) {
    for (i, q) in quotes.iter().enumerate().skip(from) {
        let _ = writeln!(out, "{}. {}", i + 1, escape(q));
    }
    out.push('\n');
}

fn tally(rows: &[&Row], variant: usize) -> [usize; 4] {
    let mut n = [0; 4];
    for r in rows {
        if let Some(c) = r.cells.get(variant) {
            let k = Verdict::ALL
                .iter()
                .position(|x| *x == c.verdict)
                .unwrap_or(3);
            n[k] += 1;
        }
    }
    n
}

fn tally_text(n: [usize; 4]) -> String {
    format!("{} / {} / {} / {}", n[0], n[1], n[2], n[3])
}

/// Whether a row's section belongs to a conclusion's list of sections ("5.3.4, 5.3.5").
fn in_sections(row: &Row, sections: &str, bullet: u32) -> bool {
    let bullet_tag = format!("6.3 bullet {bullet}");
    row.section == bullet_tag
        || sections
            .split(',')
            .map(str::trim)
            .any(|s| row.section == s || (s == "ch. 4" && row.section == "4.2"))
}

/// The whole report.
pub fn markdown(v: &Validation) -> Result<String, ValidateError> {
    let mut quotes: Vec<String> = Vec::new();
    let [f_n, f_d, zeta, measured] = table_4_3(v)?;
    let text_modes = mode_statements(v)?;
    let wheels = wheel_frequencies(v);
    let ops = operating(v, &mut quotes);
    let operating_quotes = quotes.len();
    let mags = magnitude(v)?;
    let mut design_tables = Vec::new();
    for p in Parameter::ALL {
        let from = quotes.len();
        let t = design(v, p, &mut quotes);
        design_tables.push((p, from, quotes.len(), t));
    }
    let reds = reductions(v);
    let dirs = directions(v);
    let ecc = eccentricities(v);

    let mut all: Vec<&Row> = Vec::new();
    for t in [
        &ecc,
        &f_n,
        &f_d,
        &zeta,
        &measured,
        &text_modes,
        &wheels,
        &ops,
        &mags,
    ] {
        all.extend(t.rows.iter());
    }
    for (_, _, _, t) in &design_tables {
        all.extend(t.rows.iter());
    }
    all.extend(reds.rows.iter());
    all.extend(dirs.rows.iter());

    let mut out = String::from("# Validation against the thesis\n\n");
    out.push_str(
        "Generated by `metro_ride validate` (`src/validate/`) from `config/thesis_results.yaml`, the \
         one source of the thesis's numbers; do not edit by hand. `tests/validate.rs` fails when this \
         file differs from what the command writes. Each row is one thesis result: its value, ours under \
         the default configuration and each variant, the verdict by the rules below, and a note.\n\n",
    );
    out.push_str("## Variants\n\n| column | configuration |\n|---|---|\n");
    for r in &v.runs {
        let _ = writeln!(
            out,
            "| {} | {} |",
            r.variant.key,
            escape(&r.variant.description)
        );
    }
    let s = &v.settings;
    let _ = writeln!(
        out,
        "\nEach variant runs the modes at {:.0} % load, the speeds and loads of secs. 5.3.1-5.3.2, the 14 \
         design parameters at {} % of nominal ({:.0} km/h, {:.0} % load) and the discrete optimal set of \
         sec. 5.4 (best level per parameter by the study's objective, {}). The study's continuous \
         optimum is not run: the thesis has no counterpart.\n",
        100.0 * s.design_load,
        s.factors
            .iter()
            .map(|f| format!("{:.0}", 100.0 * f))
            .collect::<Vec<_>>()
            .join(" / "),
        s.design_speed_kmh,
        100.0 * s.design_load,
        s.objective.description()
    );
    out.push_str("## Rules\n\n");
    let _ = writeln!(
        out,
        "- Frequencies agree within {:.0} % relative; damping ratios within ±{:.3} or {:.0} % of the \
         thesis's value, whichever is larger; rms magnitudes within {:.0} %.",
        100.0 * rules::FREQUENCY_TOLERANCE,
        rules::DAMPING_ABSOLUTE,
        100.0 * rules::DAMPING_RELATIVE,
        100.0 * rules::MAGNITUDE_TOLERANCE
    );
    let _ = writeln!(
        out,
        "- Changes are 100·(rms at the level / nominal rms − 1) %, negative = lower. A stated percentage \
         agrees when ours has its sign and lies within {:.1} percentage points or {:.0} % of it, whichever \
         is larger; with the sign right but the size not, the verdict is *sign only*. \"Up to x\" agrees \
         with the sign of x and at most |x| plus that tolerance, \"more than x\" with at least |x| less it.",
        rules::PERCENT_POINTS,
        100.0 * rules::PERCENT_RELATIVE
    );
    let _ = writeln!(
        out,
        "- A stated direction (increase, decrease, an ordering of speeds or loads) needs a change of at \
         least {:.0} % that way; \"little or no change\" agrees below {:.0} %; \"larger than\" compares \
         magnitudes of change.",
        rules::NEGLIGIBLE_PERCENT,
        rules::SMALL_PERCENT
    );
    out.push_str(
        "- Reductions of the optimal set follow the percentage rule (positive = lower rms). A \
         recommended direction agrees when our optimal set moves the parameter that way.\n\
         - Table 4.3's rows are matched to our modes by rank in frequency order (as `metro_ride modes`), \
         and so are the text's mode frequencies, through the table row they are about.\n\n",
    );

    out.push_str("## Summary\n\nVerdicts per variant: agrees / sign only / differs / n/a.\n\n");
    out.push_str("| results |");
    for r in &v.runs {
        let _ = write!(out, " {} |", r.variant.key);
    }
    out.push_str("\n|---|");
    for _ in &v.runs {
        out.push_str("---|");
    }
    out.push('\n');
    let groups: Vec<(&str, Vec<&Row>)> = vec![
        ("eccentricity (Table 2.1)", ecc.rows.iter().collect()),
        (
            "modes: Table 4.3 and the text",
            [&f_n, &f_d, &zeta, &measured, &text_modes]
                .iter()
                .flat_map(|t| t.rows.iter())
                .collect(),
        ),
        ("tyre rolling frequency", wheels.rows.iter().collect()),
        (
            "speed and load (5.3.1, 5.3.2, 6.3 bullet 3)",
            ops.rows.iter().chain(mags.rows.iter()).collect(),
        ),
        (
            "design parameters (5.3.3-5.3.16)",
            design_tables
                .iter()
                .flat_map(|(_, _, _, t)| t.rows.iter())
                .collect(),
        ),
        (
            "optimal set: reductions and directions (5.4, 6.3)",
            reds.rows.iter().chain(dirs.rows.iter()).collect(),
        ),
        ("all", all.clone()),
    ];
    for (name, rows) in &groups {
        let _ = write!(out, "| {name} ({} rows) |", rows.len());
        for i in 0..v.runs.len() {
            let _ = write!(out, " {} |", tally_text(tally(rows, i)));
        }
        out.push('\n');
    }
    out.push('\n');

    // The largest stated-value differences of the default configuration.
    let mut gaps: Vec<(&Row, f64)> = all
        .iter()
        .filter(|r| r.section.starts_with('5') || r.section.starts_with("6.3"))
        .filter_map(|r| r.cells.first().and_then(|c| c.gap).map(|g| (*r, g)))
        .collect();
    gaps.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    out.push_str(
        "Largest differences from a stated percentage or magnitude (default configuration; \
         percentage points for changes and reductions, % of the thesis's value for magnitudes):\n\n",
    );
    for (row, gap) in gaps.iter().take(10) {
        let ours = row.cells.first().map_or("", |c| c.text.as_str());
        let _ = writeln!(
            out,
            "- {}: {} — thesis {}, ours {} ({:+.1}){}",
            row.place,
            row.quantity,
            row.thesis.split(" — ").next().unwrap_or(&row.thesis),
            ours,
            gap,
            if row.note.is_empty() {
                String::new()
            } else {
                format!("; {}", row.note)
            }
        );
    }
    out.push('\n');

    out.push_str("## Known reasons for the differences\n\n");
    write_reasons(&mut out, v);

    out.push_str("## Sec. 6.3 conclusions by bullet\n\n");
    out.push_str(
        "The rows behind each conclusion (those of its sections below), tallied per variant as \
         agrees / sign only / differs / n/a.\n\n| bullet | conclusion |",
    );
    for r in &v.runs {
        let _ = write!(out, " {} |", r.variant.key);
    }
    out.push_str("\n|---|---|");
    for _ in &v.runs {
        out.push_str("---|");
    }
    out.push('\n');
    for c in &v.thesis.conclusions {
        let rows: Vec<&Row> = all
            .iter()
            .copied()
            .filter(|r| in_sections(r, &c.sections, c.bullet))
            .collect();
        let _ = write!(out, "| {} | {} |", c.source(), escape(&c.summary));
        for i in 0..v.runs.len() {
            let _ = write!(out, " {} |", tally_text(tally(&rows, i)));
        }
        out.push('\n');
    }
    out.push('\n');

    out.push_str("## Eccentricity of an out-of-round tyre (sec. 2.4.2, Table 2.1)\n\n");
    out.push_str(
        "Ours: eq. 2.23 as the model evaluates it for `wheels.eccentricity_source: oor_polynomial` \
         (floored at 0 below 0.22 mm OOR). The default source is Table 4.4, whose values for the same \
         OOR the note gives with their ratio to Table 2.1.\n\n",
    );
    write_table(&mut out, v, &ecc);
    out.push_str("## Modes (sec. 4.2, Table 4.3)\n\n### Natural frequency\n\n");
    write_table(&mut out, v, &f_n);
    out.push_str("### Damped natural frequency\n\n");
    write_table(&mut out, v, &f_d);
    out.push_str("### Damping ratio\n\n");
    write_table(&mut out, v, &zeta);
    let worst = v
        .thesis
        .table_4_3
        .rows
        .iter()
        .filter_map(|r| r.measured_hz.map(|m| (r, 100.0 * (r.natural_hz / m - 1.0))))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    out.push_str("### Against the measured frequencies\n\n");
    if let Some((row, d)) = worst {
        let _ = writeln!(
            out,
            "The thesis's own model differs from these by up to {d:+.0} % ({}, {:.2} Hz against {:.1} Hz \
             measured); sec. 4.2 discusses why.\n",
            row.label,
            row.natural_hz,
            row.measured_hz.unwrap_or(f64::NAN)
        );
    }
    write_table(&mut out, v, &measured);
    out.push_str("### Mode frequencies stated in the text\n\n");
    write_table(&mut out, v, &text_modes);

    out.push_str("## Tyre rolling frequency\n\n");
    let radius = v
        .runs
        .first()
        .map_or(f64::NAN, |r| r.variant.config.vehicle.tyre.radius_m);
    let _ = writeln!(
        out,
        "Ours: f_w = v/(2πr), r = {radius:.3} m (`vehicle.tyre.radius_m`).\n"
    );
    write_table(&mut out, v, &wheels);

    out.push_str("## Speed and load (secs. 5.3.1, 5.3.2; sec. 6.3 bullets 3-5)\n\n");
    out.push_str(
        "The thesis gives no rms values for Figs. 5.1 and 5.2 in its text, only orderings; ours are the \
         rms values at the listed levels (speeds at 100 % load, loads at 60 km/h).\n\n",
    );
    write_table(&mut out, v, &ops);
    write_quotes(&mut out, &quotes[..operating_quotes], 0);
    write_table(&mut out, v, &mags);

    write_load_model(&mut out, v);

    out.push_str("## Design parameters (secs. 5.3.3-5.3.16)\n\n");
    out.push_str(
        "Change against the nominal design at 60 km/h, 100 % load. The note gives the default \
         configuration's change of the track and wheel parts of the same rms (they add in mean \
         square), which shows which excitation drives the total.\n\n",
    );
    for (p, from, to, t) in &design_tables {
        let _ = writeln!(
            out,
            "### {} ({}, `{}`)\n",
            p.name(),
            p.section(),
            p.config_path()
        );
        write_table(&mut out, v, t);
        write_quotes(&mut out, &quotes[..*to], *from);
        if let Some(run) = v.runs.first() {
            let _ = writeln!(
                out,
                "Modes below 20 Hz that moved by more than {:.0} % (default): {}.\n",
                100.0 * v.settings.mode_shift_threshold,
                moved_modes_text(run, *p)
            );
        }
    }

    out.push_str("## Optimal set (sec. 5.4, Fig. 5.17; sec. 6.3 bullet 11)\n\n");
    let _ = writeln!(
        out,
        "\"{}\" The thesis does not list the levels it chose; the directions below are sec. 6.3's \
         recommendations.\n",
        escape(&v.thesis.optimal_set.wording)
    );
    write_table(&mut out, v, &reds);
    out.push_str("### Parameter directions against sec. 6.3's recommendations\n\n");
    write_table(&mut out, v, &dirs);

    out.push_str("## Slips of the text\n\n");
    for s in &v.thesis.slips {
        let _ = writeln!(
            out,
            "- sec. {}: \"{}\" — read as: {}",
            s.section,
            escape(&s.text),
            escape(&s.reading)
        );
    }
    Ok(out)
}

/// The load model under both readings of Table 4.1 (issue 18, item 4).
fn write_load_model(out: &mut String, v: &Validation) {
    let facts = &v.thesis.load_model;
    out.push_str("## The load model (Table 4.1, sec. 5.3.2)\n\n");
    let pass = v
        .runs
        .first()
        .map_or(f64::NAN, |r| r.variant.config.load.rated_passenger_mass_kg);
    let _ = writeln!(
        out,
        "Table 4.1 gives m_c = {:.0} kg without saying at which load; {} passengers (sec. {}) at 75 kg \
         are {pass:.0} kg. Read as the loaded car (the default, `load.reference_fraction: 1`), the empty \
         body is {:.0} kg; read as the empty car (`load.reference_fraction: 0`), the full one is {:.0} kg. \
         The car's roll and pitch inertias scale with its mass in both. Speed 60 km/h.\n",
        facts.car_body_mass_kg,
        facts.passengers,
        facts.passengers_section,
        facts.car_body_mass_kg - pass,
        facts.car_body_mass_kg + pass
    );
    out.push_str(
        "| Table 4.1 read as | load | car body (kg) | car vertical f_n (Hz) | vertical overall | vertical weighted | vertical band | roll overall | pitch overall |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for reading in &v.load_readings {
        let name = if reading.reference_fraction == 0.0 {
            "empty car".to_string()
        } else {
            format!("car at {:.0} % load", 100.0 * reading.reference_fraction)
        };
        for row in &reading.rows {
            let m = &row.metrics;
            let _ = writeln!(
                out,
                "| {name} | {:.0} % | {:.0} | {} | {:.4} | {:.4} | {:.4} | {:.5} | {:.5} |",
                row.load_percent,
                row.car_body_mass_kg,
                row.car_vertical_hz.map_or("–".into(), hz),
                m.vertical.overall.total,
                m.vertical.weighted.total,
                m.vertical.band.total,
                m.roll.overall.total,
                m.pitch.overall.total
            );
        }
    }
    out.push('\n');
    // The thesis's sec. 5.3.2 direction under each reading.
    for reading in &v.load_readings {
        let values: Vec<f64> = reading
            .rows
            .iter()
            .map(|r| r.metrics.vertical.overall.total)
            .collect();
        let verdict = rules::order(OrderClaim::Decreasing, &values);
        let _ = writeln!(
            out,
            "- Table 4.1 at {:.0} % load: vertical overall rms {} with load (sec. 5.3.2: falls): {}.",
            100.0 * reading.reference_fraction,
            values
                .iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(" / "),
            verdict.word()
        );
    }
    out.push('\n');
}

/// The causes known from the model notes and the study, with the model's numbers behind them.
fn write_reasons(out: &mut String, v: &Validation) {
    let Some(run) = v.runs.first() else {
        return;
    };
    let r = run.variant.config.vehicle.tyre.radius_m;
    let f_w = v.settings.design_point().speed_m_per_s / (std::f64::consts::TAU * r);
    let near = run
        .modes
        .iter()
        .min_by(|a, b| {
            (a.natural_frequency_hz - f_w)
                .abs()
                .total_cmp(&(b.natural_frequency_hz - f_w).abs())
        })
        .map_or(String::new(), |m| {
            format!(
                "{} at {:.2} Hz (ζ {:.3})",
                m.label, m.natural_frequency_hz, m.damping_ratio
            )
        });
    let n = &run.nominal.metrics.vertical.weighted;
    let _ = writeln!(
        out,
        "- **Wheel lines at the design point.** With r = {r:.3} m, f_w = {f_w:.2} Hz at 60 km/h; the \
         nearest mode is {near}. The weighted vertical rms there is {:.4} m/s² of which the wheel part \
         {:.4} and the track part {:.4} (they add in mean square). A parameter that moves that mode away \
         from f_w lowers the wheel part, one that moves it towards f_w raises it, whatever the track \
         part does: the rows' notes show the two parts separately.",
        n.total, n.wheel, n.track
    );
    let d = &run.variant.config.damping.model;
    let modal = *d == crate::params::DampingModel::Modal;
    out.push_str(
        "- **Wheel angles.** `wheels.phases` decides how the eight wheels' lines add: the expected \
         value over independent angles, given angles, or all aligned (the `aligned` column, the \
         coherent sum). The bound over all angles is in the notes of the sec. 6.3 bullet 3 rows.\n",
    );
    if modal {
        out.push_str(
            "- **Damping.** The default moves every mode to the ζ of `damping.modal_ratios` \
             (Table 4.3's), so the ζ rows agree by construction and the damping parameters of \
             secs. 5.3.7, 5.3.12 and 5.3.16 cannot change any mode's ζ: their rows show only the \
             dampers' part in the road input and the mode shapes. The `elements` column, with \
             Table 4.1's dampers as printed, is the one that shows what a damper change does \
             (and its ζ rows show how far those dampers are from Table 4.3).\n",
        );
    }
    out.push_str(
        "- **Track spectrum.** Ours is the power law S(n) = S0 (n/n0)^−w on both rails with a \
         left/right coherence (docs/model-notes.md); the thesis used the measured metro track, whose \
         spectrum is not shipped. Orderings of roll and pitch over speed and the 'decreases either \
         way' claims (a nominal design at a peak of the excitation) cannot come out of a smooth \
         spectrum and a linear model.\n\
         - **Roll-pitch coupling.** The car's roll and pitch are practically uncoupled with Table \
         4.2's geometry (docs/study.md, bullet 1), so claims of roll changing with pitch inertia and \
         vice versa differ.\n\
         - **Weighting.** The thesis squares Hs (eq. 5.11); the `eq. 5.11` column shows what that \
         does to every weighted row (Wk ≈ 0.25 instead of 0.5 below 2 Hz, so the car-body modes count \
         half as much).\n\
         - **Measurement point.** The `x = 7.0 m` column moves the floor point forward, which weights \
         the car pitch more in the vertical rms.\n\n",
    );
}
