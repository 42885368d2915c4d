//! The table of the chapter-4 figures' peaks: a row per peak frequency the text states (per body
//! when it says each body shows it), the model's nearest peak of the same curve under every
//! variant with the `peak frequency` verdict, and the model's mode nearest to the stated
//! frequency in the note.

use super::super::figures::FigureCurve;
use super::super::Validation;
use super::tables::{keys, Cell, Row, Table};
use crate::response::peaks::{nearest, Peak};
use crate::thesis::{FigurePeaks, FrequencySource, PeakQuantity, PeakReading, PrintedHz};
use crate::verdict::{self, Basis, Judgement, PEAK_GRID_STEP_HZ};

fn quantity_words(q: PeakQuantity) -> &'static str {
    match q {
        PeakQuantity::Transmissibility => "transmissibility to identical inputs",
        PeakQuantity::Track => "PSD, track alone",
        PeakQuantity::Unbalance => "PSD, mass unbalance alone",
        PeakQuantity::NonUniformity => "PSD, tyre non-uniformity alone",
        PeakQuantity::Excitation => "tyre radius variation as input",
        PeakQuantity::Total => "PSD, track and wheel defects",
    }
}

/// The curves a row reads: one body's, or all the entry's for an `any` reading.
fn cell(entry: &FigurePeaks, curves: &[&FigureCurve], stated: PrintedHz) -> Cell {
    let why = entry
        .untestable
        .clone()
        .map(Basis::NotTestable)
        .or_else(|| {
            curves.iter().all(|c| c.zero).then(|| {
                Basis::NotTestable(format!(
                    "the model's {} is zero here: it has no such excitation in this configuration",
                    quantity_words(entry.quantity)
                ))
            })
        });
    let basis = why.unwrap_or(Basis::Independent);
    // The nearest peak over the curves read, with the body it belongs to.
    let best: Option<(&Peak, &FigureCurve)> = curves
        .iter()
        .filter_map(|c| nearest(&c.peaks, stated.hz).map(|p| (p, *c)))
        .min_by(|a, b| {
            (a.0.freq_hz - stated.hz)
                .abs()
                .total_cmp(&(b.0.freq_hz - stated.hz).abs())
        });
    let text = match best {
        Some((p, c)) if curves.len() > 1 => format!(
            "{:.2} ({})",
            p.freq_hz,
            c.dof.map_or(String::new(), |d| d.symbol())
        ),
        Some((p, _)) => format!("{:.2}", p.freq_hz),
        None => "no peak".into(),
    };
    Cell::judged(
        text,
        Judgement::of(basis, || {
            verdict::peak_frequency(
                best.map(|(p, _)| p.freq_hz),
                stated.hz,
                stated.precision_hz(),
            )
        }),
    )
}

/// Every stated peak of every `figure_peaks` entry.
pub(super) fn figure_peaks(v: &Validation) -> Table {
    let keys = keys(v);
    let mut t = Table::default();
    for (i, entry) in v.thesis.figure_peaks.iter().enumerate() {
        // Which curves each row reads: per body, or all of them together.
        let groups: Vec<Vec<usize>> = match (entry.reading, entry.bodies.len()) {
            (_, 0) => vec![vec![0]],
            (PeakReading::Each, n) => (0..n).map(|b| vec![b]).collect(),
            (PeakReading::Any, n) => vec![(0..n).collect()],
        };
        for group in &groups {
            let names: Vec<&str> = group
                .iter()
                .filter_map(|b| entry.bodies.get(*b).map(|x| x.key()))
                .collect();
            let what = if names.is_empty() {
                "tyres".to_string()
            } else {
                names.join(" / ")
            };
            for stated in &entry.hz {
                let cells = v
                    .runs
                    .iter()
                    .map(|r| {
                        let curves: Vec<&FigureCurve> = r
                            .figure_curves
                            .get(i)
                            .map(|c| group.iter().filter_map(|b| c.get(*b)).collect())
                            .unwrap_or_default();
                        if curves.is_empty() {
                            Cell::missing()
                        } else {
                            cell(entry, &curves, *stated)
                        }
                    })
                    .collect();
                let source = match entry.source {
                    FrequencySource::Model => "",
                    FrequencySource::Measured => "measured ",
                };
                let near_mode = v.runs.first().and_then(|r| {
                    r.modes.iter().min_by(|a, b| {
                        (a.damped_frequency_hz - stated.hz)
                            .abs()
                            .total_cmp(&(b.damped_frequency_hz - stated.hz).abs())
                    })
                });
                let mode_note = near_mode.map(|m| {
                    format!(
                        "our nearest mode: {} at f_d {:.2} Hz",
                        m.label, m.damped_frequency_hz
                    )
                });
                let note = [entry.note.clone(), mode_note]
                    .into_iter()
                    .flatten()
                    .collect::<Vec<_>>()
                    .join("; ");
                t.rows.push(
                    Row {
                        section: entry.section.clone(),
                        group: None,
                        parameter: None,
                        place: format!("Fig. {} (sec. {})", entry.figure, entry.section),
                        quantity: format!(
                            "{what} {}, {}: peak (Hz)",
                            entry.axis.key(),
                            quantity_words(entry.quantity)
                        ),
                        thesis: format!(
                            "{source}{} ± {:.3}",
                            String::from(*stated),
                            stated.precision_hz() + 0.5 * PEAK_GRID_STEP_HZ
                        ),
                        cells,
                        note,
                    }
                    .explained(&keys),
                );
            }
        }
    }
    t
}
