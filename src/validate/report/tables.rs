//! The tables of `docs/validation.md` for chs. 2-4 and secs. 5.3.1-5.3.2 and the types all
//! tables share: one builder per kind of thesis result, each row the thesis's value beside ours
//! under every variant with its verdict (`super` writes them; `claims` has those of secs.
//! 5.3.3-6.3).

use super::super::{family_of, ModeInfo, ValidateError, Validation, VariantRun};
use crate::comfort::assess;
use crate::excitation::wheel::eccentricity_from_oor_m;
use crate::study::Axis;
use crate::thesis::{
    FrequencyKind, FrequencySource, ModeRow, OperatingGroup, OrderClaim, RowGroup,
};
use crate::verdict::{self, mode_basis, Judgement, ModeQuantity, Verdict};
use std::fmt::Write as _;

/// One comparison.
#[derive(Debug, Clone)]
pub(super) struct Row {
    /// The thesis section the value comes from (for the tallies by conclusion).
    pub(super) section: String,
    /// The report table it belongs to, when a conclusion is judged on that table.
    pub(super) group: Option<RowGroup>,
    /// The design parameter it is about, if one: a bullet with two conclusions (bullet 10)
    /// takes the rows of its own parameters.
    pub(super) parameter: Option<crate::study::Parameter>,
    pub(super) place: String,
    pub(super) quantity: String,
    pub(super) thesis: String,
    /// Ours per variant, with its verdict and, for a stated percentage or frequency, the signed
    /// difference (percentage points, or % of the thesis's value).
    pub(super) cells: Vec<Cell>,
    pub(super) note: String,
}

impl Row {
    /// The note with the reasons of the cells whose verdict is not the rule's (not testable,
    /// calibrated), each once, naming the variants when not all share it.
    pub(super) fn explained(mut self, keys: &[&str]) -> Row {
        let mut reasons: Vec<(Verdict, &str, Vec<&str>)> = Vec::new();
        for (cell, key) in self.cells.iter().zip(keys) {
            if let Some(why) = cell.why.as_deref() {
                match reasons
                    .iter_mut()
                    .find(|(v, w, _)| *v == cell.verdict && *w == why)
                {
                    Some((_, _, ks)) => ks.push(key),
                    None => reasons.push((cell.verdict, why, vec![key])),
                }
            }
        }
        let mut parts: Vec<String> = Vec::new();
        if !self.note.is_empty() {
            parts.push(self.note.clone());
        }
        for (v, why, ks) in reasons {
            if ks.len() == keys.len() {
                parts.push(format!("{}: {why}", v.word()));
            } else {
                parts.push(format!("{} ({}): {why}", v.word(), ks.join(", ")));
            }
        }
        self.note = parts.join("; ");
        self
    }
}

#[derive(Debug, Clone)]
pub(super) struct Cell {
    pub(super) text: String,
    pub(super) verdict: Verdict,
    /// Why, when the verdict is not the rule's.
    pub(super) why: Option<String>,
    pub(super) gap: Option<f64>,
}

impl Cell {
    pub(super) fn new(text: String, verdict: Verdict) -> Cell {
        Cell {
            text,
            verdict,
            why: None,
            gap: None,
        }
    }

    pub(super) fn judged(text: String, judgement: Judgement) -> Cell {
        Cell {
            text,
            verdict: judgement.verdict,
            why: judgement.why,
            gap: None,
        }
    }

    pub(super) fn missing() -> Cell {
        Cell::new("–".into(), Verdict::NotAvailable)
    }

    /// The signed difference from a stated value; only a tested value has one (a calibrated or
    /// untestable one is not a difference of the model).
    pub(super) fn with_gap(mut self, gap: f64) -> Cell {
        if self.why.is_none() {
            self.gap = Some(gap);
        }
        self
    }
}

/// The column keys, in the cells' order.
pub(super) fn keys(v: &Validation) -> Vec<&str> {
    v.runs.iter().map(|r| r.variant.key).collect()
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

/// A thesis frequency with the band ours must fall in.
fn within_text(hz_value: f64, tolerance_hz: f64) -> String {
    format!("{} ± {}", hz(hz_value), hz(tolerance_hz))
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
            verdict::eccentricity(ours_mm, row.eccentricity_mm),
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
            group: None,
            parameter: None,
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

/// Table 4.3's rows by rank in frequency order, as `metro_ride modes` compares them.
fn rows_by_frequency(v: &Validation) -> Vec<&ModeRow> {
    let mut rows: Vec<&ModeRow> = v.thesis.table_4_3.rows.iter().collect();
    rows.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    rows
}

/// A mode frequency of family `fam` under `run`, against the thesis's resonance (ζ `zeta`).
fn frequency_cell(
    run: &VariantRun,
    fam: crate::modal::Family,
    ours: f64,
    thesis: f64,
    zeta: f64,
) -> Cell {
    let basis = mode_basis(
        fam,
        ModeQuantity::Frequency,
        run.variant.config.damping.model,
    );
    Cell::judged(
        hz(ours),
        Judgement::of(basis, || verdict::frequency(ours, thesis, zeta)),
    )
    .with_gap(100.0 * (ours / thesis - 1.0))
}

pub(super) fn table_4_3(v: &Validation) -> Result<[Table; 4], ValidateError> {
    let keys = keys(v);
    let mut out: [Table; 4] = Default::default();
    for (rank, row) in rows_by_frequency(v).into_iter().enumerate() {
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
        let cells = |f: &dyn Fn(&VariantRun, &ModeInfo) -> Cell| -> Vec<Cell> {
            v.runs
                .iter()
                .map(|r| ours(r).map_or_else(Cell::missing, |m| f(r, &m)))
                .collect()
        };
        let zeta = row.damping_ratio;
        out[0].rows.push(
            Row {
                section: "4.2".into(),
                group: None,
                parameter: None,
                place: place.clone(),
                quantity: quantity("f_n (Hz)"),
                thesis: within_text(
                    row.natural_hz,
                    verdict::half_bandwidth_hz(row.natural_hz, zeta),
                ),
                cells: cells(&|r, m| {
                    frequency_cell(r, fam, m.natural_frequency_hz, row.natural_hz, zeta)
                }),
                note: note.clone(),
            }
            .explained(&keys),
        );
        out[1].rows.push(
            Row {
                section: "4.2".into(),
                group: None,
                parameter: None,
                place: place.clone(),
                quantity: quantity("f_d (Hz)"),
                thesis: within_text(
                    row.damped_hz,
                    verdict::half_bandwidth_hz(row.damped_hz, zeta),
                ),
                cells: cells(&|r, m| {
                    frequency_cell(r, fam, m.damped_frequency_hz, row.damped_hz, zeta)
                }),
                note: note.clone(),
            }
            .explained(&keys),
        );
        out[2].rows.push(
            Row {
                section: "4.2".into(),
                group: None,
                parameter: None,
                place: place.clone(),
                quantity: quantity("ζ"),
                thesis: format!("{:.3} ± {}", row.damping_ratio, verdict::DAMPING_PRINTED),
                cells: cells(&|r, m| {
                    let basis = mode_basis(
                        fam,
                        ModeQuantity::DampingRatio,
                        r.variant.config.damping.model,
                    );
                    Cell::judged(
                        format!("{:.4}", m.damping_ratio),
                        Judgement::of(basis, || {
                            verdict::damping_ratio(m.damping_ratio, row.damping_ratio)
                        }),
                    )
                }),
                note: note.clone(),
            }
            .explained(&keys),
        );
        if let Some(measured) = row.measured_hz {
            out[3].rows.push(
                Row {
                    section: "4.2".into(),
                    group: Some(RowGroup::MeasuredFrequencies),
                    parameter: None,
                    place,
                    quantity: quantity("f_n vs measured (Hz)"),
                    thesis: format!(
                        "{} (thesis model {})",
                        within_text(measured, verdict::half_bandwidth_hz(measured, zeta)),
                        hz(row.natural_hz)
                    ),
                    cells: cells(&|r, m| {
                        frequency_cell(r, fam, m.natural_frequency_hz, measured, zeta)
                    }),
                    note,
                }
                .explained(&keys),
            );
        }
    }
    Ok(out)
}

pub(super) fn mode_statements(v: &Validation) -> Result<Table, ValidateError> {
    let keys = keys(v);
    let by_frequency = rows_by_frequency(v);
    let mut t = Table::default();
    for (i, s) in v.thesis.mode_statements.iter().enumerate() {
        let fam = family_of(&s.family)?;
        // The resonance's width is the thesis's, of the Table 4.3 row the statement is about
        // (the data file checks the row exists).
        let zeta = by_frequency
            .get(s.table_row - 1)
            .map_or(f64::NAN, |r| r.damping_ratio);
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
                    frequency_cell(r, fam, ours, s.hz, zeta)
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
        let group = match s.source {
            FrequencySource::Measured => Some(RowGroup::MeasuredFrequencies),
            FrequencySource::Model => None,
        };
        t.rows.push(
            Row {
                section: s.section.clone(),
                group,
                parameter: None,
                place: s.section.clone(),
                quantity: format!(
                    "{} (Table 4.3 #{}) {kind}{at} (Hz, {source})",
                    fam.name(),
                    s.table_row
                ),
                thesis: format!(
                    "{} — \"{}\"",
                    within_text(s.hz, verdict::half_bandwidth_hz(s.hz, zeta)),
                    s.wording
                ),
                cells,
                note,
            }
            .explained(&keys),
        );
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
                    Cell::new(
                        hz(ours),
                        verdict::wheel_frequency(ours, w.hz, w.precision_hz),
                    )
                    .with_gap(100.0 * (ours / w.hz - 1.0))
                })
            })
            .collect();
        let radius = w.speed_kmh / crate::units::KMH_PER_M_PER_S / (std::f64::consts::TAU * w.hz);
        t.rows.push(Row {
            section: w.section.clone(),
            group: None,
            parameter: None,
            place: w.section.clone(),
            quantity: format!("f_w at {:.0} km/h (Hz)", w.speed_kmh),
            thesis: format!("{} — \"{}\"", within_text(w.hz, w.precision_hz), w.wording),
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
            verdict::SMALL_PERCENT,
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
                                Cell::new(text, verdict::order(c.claim, &vals, &v.precision))
                            })
                        })
                        .collect();
                    t.rows.push(Row {
                        section: s.section.clone(),
                        group: None,
                        parameter: None,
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
    let (Some([lo, hi]), Some(precision)) = (c.range_m_per_s2, c.range_precision_m_per_s2) else {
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
                Cell::new(
                    format!("{ours:.4}"),
                    verdict::magnitude(ours, thesis, precision),
                )
                .with_gap(100.0 * (ours / thesis - 1.0))
            })
            .collect();
        t.rows.push(Row {
            section: "6.3 bullet 3".into(),
            group: None,
            parameter: None,
            place: source.clone(),
            quantity: format!(
                "{name} weighted vertical rms over 45/60/75 km/h and 0/50/100 % (m/s²)"
            ),
            thesis: format!("{thesis:.2} ± {precision:.3}"),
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
        group: None,
        parameter: None,
        place: source,
        quantity: "comfort (ISO 2631-1 Annex C) of the lowest and highest".into(),
        thesis: labels.join(" to "),
        cells,
        note: String::new(),
    });
    Ok(t)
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
