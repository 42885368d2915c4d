//! The tables of `docs/validation.md`: one builder per kind of thesis result, each row the
//! thesis's value beside ours under every variant with its verdict (`super` writes them).

use super::super::rules::{self, Verdict};
use super::super::{family_of, ModeInfo, ValidateError, Validation, VariantRun};
use crate::comfort::assess;
use crate::excitation::wheel::eccentricity_from_oor_m;
use crate::study::{Axis, CaseResult, Group, Measure, Parameter};
use crate::thesis::{
    ChangeClaim, DesignClaim, FrequencyKind, FrequencySource, OperatingGroup, OrderClaim,
};
use std::fmt::Write as _;

/// One comparison.
#[derive(Debug, Clone)]
pub(super) struct Row {
    /// The thesis section the value comes from (for the tallies by conclusion).
    pub(super) section: String,
    pub(super) place: String,
    pub(super) quantity: String,
    pub(super) thesis: String,
    /// Ours per variant, with its verdict and, for a stated percentage or frequency, the signed
    /// difference (percentage points, or % of the thesis's value).
    pub(super) cells: Vec<Cell>,
    pub(super) note: String,
}

#[derive(Debug, Clone)]
pub(super) struct Cell {
    pub(super) text: String,
    pub(super) verdict: Verdict,
    pub(super) gap: Option<f64>,
}

impl Cell {
    pub(super) fn new(text: String, verdict: Verdict) -> Cell {
        Cell {
            text,
            verdict,
            gap: None,
        }
    }

    pub(super) fn missing() -> Cell {
        Cell::new("–".into(), Verdict::NotAvailable)
    }

    pub(super) fn with_gap(mut self, gap: f64) -> Cell {
        self.gap = Some(gap);
        self
    }
}

/// A titled group of rows with the quotes its rows refer to.
#[derive(Debug, Clone, Default)]
pub(super) struct Table {
    pub(super) rows: Vec<Row>,
}

pub(super) fn pct(v: f64) -> String {
    format!("{v:+.1} %")
}

pub(super) fn hz(v: f64) -> String {
    format!("{v:.3}")
}

pub(super) fn rms(axis: Axis, v: f64) -> String {
    match axis {
        Axis::Vertical => format!("{v:.4}"),
        Axis::Roll | Axis::Pitch => format!("{v:.5}"),
    }
}

pub(super) fn level_text(level: u32) -> String {
    format!("{level} %")
}

pub(super) fn escape(text: &str) -> String {
    text.replace('|', "\\|")
}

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

pub(super) fn claim_text(c: &DesignClaim) -> String {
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
pub(super) fn eccentricities(v: &Validation) -> Table {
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

pub(super) fn table_4_3(v: &Validation) -> Result<[Table; 4], ValidateError> {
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

pub(super) fn mode_statements(v: &Validation) -> Result<Table, ValidateError> {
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

pub(super) fn wheel_frequencies(v: &Validation) -> Table {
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
        let radius = w.speed_kmh / crate::units::KMH_PER_M_PER_S / (std::f64::consts::TAU * w.hz);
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

pub(super) fn level_name(group: OperatingGroup, level: f64) -> String {
    match group {
        OperatingGroup::Speed => format!("{level:.0} km/h"),
        OperatingGroup::Load => format!("{level:.0} %"),
    }
}

pub(super) fn order_text(claim: OrderClaim, group: OperatingGroup, levels: &[f64]) -> String {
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

pub(super) fn operating(v: &Validation, quotes: &mut Vec<String>) -> Table {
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
pub(super) fn magnitude(v: &Validation) -> Result<Table, ValidateError> {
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

pub(super) fn directions(v: &Validation) -> Table {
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

pub(super) fn quote(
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
