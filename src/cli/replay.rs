//! `metro_ride replay`: a thin layer over [`crate::replay`] (reading, replaying, writing
//! and checking live in the library); this only prints, shows progress on a terminal and
//! picks the exit status.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use super::args::ModelChoice;
use super::{load_config, CliError};
use crate::evaluate::Evaluator;
use crate::node_config::settings::NodeSettings;
use crate::replay::{check, read_inputs_with_imu, replay_to_bag, Pace};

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
    pub imu_topic: String,
    pub model: ModelChoice,
}

/// Runs `metro_ride replay`.
pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    if let Some(n) = a.speedup {
        crate::limits::REPLAY_SPEEDUP
            .check("--speedup", n)
            .map_err(|e| CliError::Usage(e.to_string()))?;
    }
    crate::limits::CHECK_TOLERANCE
        .check("--tolerance", a.tolerance)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let config = a.model.apply(load_config(a.config.as_deref())?);
    let mut settings = NodeSettings::from_parameters(&BTreeMap::new(), false, |t| t.to_string())
        .map_err(|e| CliError::Usage(e.to_string()))?;
    settings.topics.imu = a.imu_topic.clone();
    // The node's default advice range must suit the model, as at the node's start-up.
    settings
        .check_against_model(config.operation.max_speed_m_per_s)
        .map_err(|e| CliError::Usage(format!("--config: {e}")))?;
    let mut evaluator = Evaluator::new(config)?;
    let log = read_inputs_with_imu(&a.bag, &a.speed_topic, &a.load_topic, &a.imu_topic)?;
    if let Some(s) = log.skipped_summary() {
        eprintln!("replay: {s}");
    }
    if let Some(w) = log.damage_warning() {
        eprintln!("replay: warning: {w}");
    }
    // `--check` checks the recorded comfort and rms messages: say so now when there are none,
    // before any replay.
    let t = &settings.topics;
    let recorded = |topic: &str| log.skipped.get(topic).copied().unwrap_or(0);
    if a.check && recorded(&t.comfort) + recorded(&t.rms) == 0 {
        return Err(CliError::Usage(format!(
            "--check: {} holds no {} or {} message to check (a bag of inputs only: replay it with --out, then check that bag)",
            a.bag.display(),
            t.comfort,
            t.rms
        )));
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
        let b = indicatif::ProgressBar::new((log.samples.len() + log.imu.len()) as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("replay {bar:40} {pos}/{len} inputs {per_sec}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let t0 = Instant::now();
    let progress = |i| {
        if let Some(b) = &bar {
            if i % 64 == 0 || i == log.samples.len() + log.imu.len() {
                b.set_position(i as u64);
            }
        }
    };
    // Streamed: the outputs go to the bag as they come, nothing accumulates.
    let (out, summary) = replay_to_bag(
        &log,
        &mut evaluator,
        &settings,
        pace,
        progress,
        a.out.as_deref(),
    )?;
    let secs = t0.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    println!(
        "replayed {} input messages ({} speed, {} load, {} IMU) in {:.3} s ({:.0} messages/s): {} evaluations ({} computed), {} comfort, {} rms, {} advice, {} exposure, {} modes, {} diagnostics, {} measured messages",
        out.inputs,
        log.count(0),
        log.count(1),
        log.imu.len(),
        secs,
        out.inputs as f64 / secs.max(1e-9),
        out.comfort,
        out.computed,
        out.comfort,
        out.rms,
        out.advice,
        out.exposure,
        out.modes,
        out.diagnostics,
        out.measured
    );
    if out.skipped_ns > 0 {
        eprintln!(
            "replay: {:.3} s of log time in gaps between input messages skipped (the node's timer runs for stale_timeout_s + {} evaluation periods after each input message)",
            out.skipped_ns as f64 * 1e-9,
            crate::replay::GAP_PERIODS_AFTER_STALE
        );
    }
    if let Some(summary) = summary {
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
            "check: {} {} and {} {} messages re-evaluated at their operating points, {} {} messages against the accumulation rule, {} {} messages against a new sweep, {} {} windows against the recorded IMU through the meter; {} fields, tolerance {:e} (relative)",
            r.comfort, t.comfort, r.rms, t.rms, r.exposure, t.exposure, r.advice, t.advice, r.measured, t.measured, r.fields, a.tolerance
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
