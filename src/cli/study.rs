//! `metro_ride study`: the parametric sensitivity study of the thesis's chapter 5
//! ([`crate::study`]), its output files ([`crate::study_report`]) and a summary of the nominal
//! and optimal objectives on stdout; a progress bar on a terminal.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::Path;

use super::args::{ModelChoice, ObjectiveArg};
use super::{load_config, print, usage, CliError};
use crate::study::{Objective, StudySettings};

/// Runs `metro_ride study`.
pub fn run(
    config: Option<&Path>,
    model: ModelChoice,
    out: &Path,
    objective: ObjectiveArg,
    max_evaluations: usize,
) -> Result<(), CliError> {
    crate::limits::STUDY_EVALUATIONS
        .check("--max-evaluations", max_evaluations as f64)
        .map_err(|e| usage(e.to_string()))?;
    let nominal = model.apply(load_config(config)?);
    let mut settings = StudySettings {
        objective: match objective {
            ObjectiveArg::WeightedSum => Objective::WeightedSum,
            ObjectiveArg::PointVibrationTotalValue => Objective::PointVibrationTotalValue,
            ObjectiveArg::WeightedVertical => Objective::WeightedVertical,
        },
        ..StudySettings::default()
    };
    settings.optimiser.max_evaluations = max_evaluations;
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:<18} [{bar:30}] {pos}/{len} evaluations ({elapsed})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    let result = crate::study::run(&nominal, &settings, &bar)?;
    bar.finish_and_clear();
    let files = crate::study_report::write_all(&result, out)?;
    let total = start.elapsed().as_secs_f64();
    let mut text = format!(
        "Parametric study: {} cases, {} evaluations, {:.2} s computing, {:.2} s with the outputs ({} threads)\n",
        result.cases.len(),
        result.timing.evaluations,
        result.timing.total_s,
        total,
        result.timing.threads
    );
    let _ = writeln!(text, "objective: {}", result.objective_description);
    for (name, o) in [
        ("nominal", None),
        ("discrete optimum", Some(&result.discrete)),
        ("continuous optimum", Some(&result.continuous)),
    ] {
        let (j, red, stable) = match o {
            None => (result.nominal_objective, 0.0, true),
            Some(o) => (o.objective, o.objective_reduction_percent, o.stable),
        };
        let _ = writeln!(
            text,
            "  {name:<20} J = {j:.4} m/s² ({red:+.1} % below nominal){}",
            if stable { "" } else { "  UNSTABLE" }
        );
    }
    let _ = writeln!(text, "wrote {} files into {}", files.len(), out.display());
    print(&text);
    Ok(())
}
