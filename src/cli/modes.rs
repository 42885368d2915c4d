//! `metro_ride modes`: the damped modes of the model at a load (f_n, f_d in Hz, ζ) beside the
//! thesis's Table 4.3, as a table, JSON or CSV.

use std::fmt::Write as _;

use super::args::{Common, TableFormat};
use super::{evaluator, print, CliError};
use crate::modal::{ModalModel, ThesisMode};

/// Runs `metro_ride modes`.
pub fn run(common: &Common, format: TableFormat) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let response = e.response_model(common.load)?;
    let modal = &response.modal;
    let thesis = modal.thesis_matches();
    let rows: Vec<serde_json::Value> = modal
        .modes
        .iter()
        .zip(&thesis)
        .enumerate()
        .map(|(i, (m, t))| {
            serde_json::json!({
                "mode": i + 1,
                "natural_frequency_hz": m.natural_frequency_hz,
                "damped_frequency_hz": m.damped_frequency_hz,
                "damping_ratio": m.damping_ratio,
                "family": m.family,
                "label": m.label,
                "thesis": t,
                "difference_percent": t.map(|t| 100.0 * (m.natural_frequency_hz / t.natural_frequency_hz - 1.0)),
            })
        })
        .collect();
    let text = match format {
        TableFormat::Json => {
            serde_json::to_string_pretty(&serde_json::json!({
            "load_fraction": common.load, "modes": rows }))?
                + "\n"
        }
        TableFormat::Csv => modes_csv(modal, &thesis),
        TableFormat::Table => modes_table(modal, &thesis, common.load),
    };
    print(&text);
    Ok(())
}

fn modes_table(modal: &ModalModel, thesis: &[Option<ThesisMode>], load: f64) -> String {
    let mut out = format!(
        "Modes of the MR-73 model at load {load:.2} (frequencies in Hz; thesis = Table 4.3)\n\
         {:>3} {:>8} {:>8} {:>7}  {:<62} {:>8} {:>7} {:>7}\n",
        "#", "f_n", "f_d", "zeta", "mode", "thesis", "diff%", "zeta_th"
    );
    for (i, (m, t)) in modal.modes.iter().zip(thesis).enumerate() {
        let (tf, diff, tz) = match t {
            Some(t) => (
                format!("{:.2}", t.natural_frequency_hz),
                format!(
                    "{:+.1}",
                    100.0 * (m.natural_frequency_hz / t.natural_frequency_hz - 1.0)
                ),
                format!("{:.2}", t.damping_ratio),
            ),
            None => ("-".into(), "-".into(), "-".into()),
        };
        let _ = writeln!(
            out,
            "{:>3} {:>8.3} {:>8.3} {:>7.4}  {:<62} {:>8} {:>7} {:>7}",
            i + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            m.label,
            tf,
            diff,
            tz
        );
    }
    out
}

fn modes_csv(modal: &ModalModel, thesis: &[Option<ThesisMode>]) -> String {
    let mut out = String::from(
        "mode,natural_frequency_hz,damped_frequency_hz,damping_ratio,label,thesis_natural_frequency_hz,difference_percent\n",
    );
    for (i, (m, t)) in modal.modes.iter().zip(thesis).enumerate() {
        let (tf, diff) = t.map_or((String::new(), String::new()), |t| {
            (
                t.natural_frequency_hz.to_string(),
                (100.0 * (m.natural_frequency_hz / t.natural_frequency_hz - 1.0)).to_string(),
            )
        });
        let _ = writeln!(
            out,
            "{},{},{},{},\"{}\",{},{}",
            i + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            m.label,
            tf,
            diff
        );
    }
    out
}
