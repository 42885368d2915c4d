//! `metro_ride replay`: a thin layer over [`crate::bag::replay`] (reading, replaying, writing
//! and checking live in the library); this only prints, shows progress on a terminal and
//! picks the exit status.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use super::args::ModelChoice;
use super::commands::{load_config, CliError};
use crate::bag::replay::{check, read_inputs, replay, write_outputs, Pace};
use crate::evaluate::Evaluator;
use crate::ros::settings::NodeSettings;

/// The parsed `replay` arguments.
#[derive(Debug)]
pub struct ReplayArgs {
    pub bag: PathBuf,
    pub config: Option<PathBuf>,
    pub out: Option<PathBuf>,
    pub check: bool,
    pub tolerance: f64,
    pub speedup: Option<f64>,
    pub speed_topic: String,
    pub load_topic: String,
    pub model: ModelChoice,
}

/// Runs `metro_ride replay`.
pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    if let Some(n) = a.speedup {
        if !(n.is_finite() && n > 0.0) {
            return Err(CliError::Usage(format!(
                "--speedup {n}: must be a positive number"
            )));
        }
    }
    if !(a.tolerance >= 0.0) {
        return Err(CliError::Usage(format!(
            "--tolerance {}: must be >= 0",
            a.tolerance
        )));
    }
    let config = a.model.apply(load_config(a.config.as_deref())?);
    let settings = NodeSettings::from_parameters(&BTreeMap::new(), false, |t| t.to_string())
        .map_err(|e| CliError::Usage(e.to_string()))?;
    // The node's default advice range must suit the model, as at the node's start-up.
    settings
        .check_against_model(config.operation.max_speed_m_per_s)
        .map_err(|e| CliError::Usage(format!("--config: {e}")))?;
    let mut evaluator = Evaluator::new(config)?;
    let log = read_inputs(&a.bag, &a.speed_topic, &a.load_topic)?;
    if let Some(s) = log.skipped_summary() {
        eprintln!("replay: {s}");
    }
    if let Some(w) = log.damage_warning() {
        eprintln!("replay: warning: {w}");
    }
    if log.samples.is_empty() && a.check && a.out.is_none() {
        eprintln!(
            "replay: no input messages on {} or {}; checking the recorded outputs only",
            a.speed_topic, a.load_topic
        );
        return check_outputs(&a, &settings, &mut evaluator);
    }
    let pace = a.speedup.map_or(Pace::AsFastAsPossible, Pace::Speedup);
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(log.samples.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("replay {bar:40} {pos}/{len} inputs {per_sec}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let t0 = Instant::now();
    let out = replay(&log, &mut evaluator, &settings, pace, |i| {
        if let Some(b) = &bar {
            if i % 64 == 0 || i == log.samples.len() {
                b.set_position(i as u64);
            }
        }
    })?;
    let secs = t0.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    println!(
        "replayed {} input messages ({} speed, {} load) in {:.3} s ({:.0} messages/s): {} evaluations ({} computed), {} comfort, {} rms, {} advice, {} exposure, {} modes, {} diagnostics messages",
        out.inputs,
        log.count(0),
        log.count(1),
        secs,
        out.inputs as f64 / secs.max(1e-9),
        out.evaluations,
        out.computed,
        out.comfort.len(),
        out.rms.len(),
        out.advice.len(),
        out.exposure.len(),
        out.modes.len(),
        out.diagnostics.len()
    );
    if let Some(dir) = &a.out {
        let summary = write_outputs(&out, &log, dir, &settings)?;
        println!("wrote {}", summary.mcap_path.display());
    }
    if a.check {
        check_outputs(&a, &settings, &mut evaluator)?;
    }
    Ok(())
}

fn check_outputs(
    a: &ReplayArgs,
    settings: &NodeSettings,
    evaluator: &mut Evaluator,
) -> Result<(), CliError> {
    {
        let t = &settings.topics;
        let r = check(&a.bag, evaluator, settings, a.tolerance, 5)?;
        if let Some(d) = &r.damage {
            eprintln!("replay: warning: bag damaged {d}; checked the messages before it");
        }
        println!(
            "check: {} {} and {} {} messages re-evaluated at their operating points, {} {} messages against the accumulation rule, {} {} messages against a new sweep; {} fields, tolerance {:e} (relative)",
            r.comfort, t.comfort, r.rms, t.rms, r.exposure, t.exposure, r.advice, t.advice, r.fields, a.tolerance
        );
        println!("worst deviations (field, recorded, replayed, relative):");
        for d in &r.worst {
            println!(
                "  {}  {}  {}  {:e}",
                d.field, d.recorded, d.replayed, d.relative
            );
        }
        if !r.passed() {
            return Err(CliError::CheckFailed(format!(
                "check failed: {} of {} fields deviate by more than {:e}",
                r.failures, r.fields, a.tolerance
            )));
        }
        println!("check passed");
    }
    Ok(())
}
