//! The table of the mode shifts secs. 5.3.7-5.3.15 state: per claim and level, the modes it is
//! about (selected on the nominal modes), how many moved which way under each variant, and the
//! `mode shift` verdict.

use super::super::{ModeInfo, Validation};
use super::tables::{keys, level_text, Cell, Row, Table};
use crate::thesis::{ModeShift, ShiftQuantity};
use crate::verdict::{self, Judgement, ModeChange, DAMPING_PRINTED, FREQUENCY_PRINTED_HZ};

/// The selected modes' changes: nominal mode k against the level's mode k (frequency order).
fn changes(s: &ModeShift, nominal: &[ModeInfo], at_level: &[ModeInfo]) -> Vec<ModeChange> {
    nominal
        .iter()
        .zip(at_level)
        .filter(|(n, _)| s.selects(&n.families, n.natural_frequency_hz))
        .map(|(n, l)| match s.quantity {
            ShiftQuantity::Natural => ModeChange {
                change: l.natural_frequency_hz - n.natural_frequency_hz,
                printed: FREQUENCY_PRINTED_HZ,
                same_within: n.damping_ratio * n.natural_frequency_hz,
            },
            ShiftQuantity::DampingRatio => ModeChange {
                change: l.damping_ratio - n.damping_ratio,
                printed: DAMPING_PRINTED,
                same_within: DAMPING_PRINTED,
            },
        })
        .collect()
}

fn summary(c: &[ModeChange]) -> String {
    let up = c.iter().filter(|m| m.change >= m.printed).count();
    let down = c.iter().filter(|m| m.change <= -m.printed).count();
    let largest = c
        .iter()
        .map(|m| m.change)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(0.0);
    format!(
        "{up} up, {down} down of {} (largest {largest:+.3})",
        c.len()
    )
}

/// Every `mode_shifts` entry at each of its levels.
pub(super) fn mode_shifts(v: &Validation) -> Table {
    let keys = keys(v);
    let mut t = Table::default();
    for (i, s) in v.thesis.mode_shifts.iter().enumerate() {
        for (j, level) in s.levels.iter().enumerate() {
            let cells = v
                .runs
                .iter()
                .map(|r| {
                    let Some(at_level) = r.shift_modes.get(i).and_then(|l| l.get(j)) else {
                        return Cell::missing();
                    };
                    let c = changes(s, &r.modes, at_level);
                    let basis = verdict::shift_basis(s.quantity, r.variant.config.damping.model);
                    Cell::judged(
                        summary(&c),
                        Judgement::of(basis, || verdict::mode_shift(s.claim, &c)),
                    )
                })
                .collect();
            let what = match s.quantity {
                ShiftQuantity::Natural => "f_n (Hz)",
                ShiftQuantity::DampingRatio => "ζ",
            };
            let families = if s.families.is_empty() {
                "all modes".to_string()
            } else {
                s.families.join(", ")
            };
            let band = s
                .band_hz
                .map_or(String::new(), |[lo, hi]| format!(", {lo:.0}-{hi:.0} Hz"));
            t.rows.push(
                Row {
                    section: s.section.clone(),
                    group: None,
                    parameter: Some(s.parameter),
                    place: format!("sec. {}", s.section),
                    quantity: format!(
                        "{what} of {families}{band}, {} at {}",
                        s.parameter.name(),
                        level_text(*level)
                    ),
                    thesis: format!("{} — \"{}\"", s.claim.words(), s.wording),
                    cells,
                    note: s.note.clone().unwrap_or_default(),
                }
                .explained(&keys),
            );
        }
    }
    t
}
