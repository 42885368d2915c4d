//! `metro_ride replay`: a thin layer over [`crate::replay`] (reading, replaying, writing
//! and checking live in the library); this only prints, shows progress on a terminal and
//! picks the exit status.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::args::ModelChoice;
use super::{load_config, CliError};
use crate::evaluate::Evaluator;
use crate::node_config::settings::NodeSettings;
use crate::params::Config;
use crate::replay::{check, open_inputs, replay_stream_to_bag, Pace};

/// The parsed `replay` arguments.
#[derive(Debug)]
pub struct ReplayArgs {
    /// One bag, or several (replayed in parallel, one per core).
    pub bags: Vec<PathBuf>,
    pub config: Option<PathBuf>,
    /// With one bag, the new bag; with several, the directory that receives one new bag per
    /// input, named after it.
    pub out: Option<PathBuf>,
    pub check: bool,
    pub tolerance: f64,
    pub speedup: Option<f64>,
    pub speed_topic: String,
    pub load_topic: String,
    pub imu_topic: String,
    pub model: ModelChoice,
}

/// What one bag's replay printed, and how many inputs it replayed or why it failed.
struct BagReport {
    text: String,
    inputs: Result<usize, CliError>,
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
    let topics = [&a.speed_topic, &a.load_topic, &a.imu_topic];
    if let Some(twice) = topics
        .iter()
        .enumerate()
        .find(|(i, t)| topics[..*i].contains(t))
    {
        return Err(CliError::Usage(format!(
            "--speed-topic, --load-topic and --imu-topic must differ; {} is given twice",
            twice.1
        )));
    }
    let config = a.model.apply(load_config(a.config.as_deref())?);
    let mut settings = NodeSettings::from_parameters(&BTreeMap::new(), false, |t| t.to_string())
        .map_err(|e| CliError::Usage(e.to_string()))?;
    settings.topics.imu = a.imu_topic.clone();
    // The node's default advice range must suit the model, as at the node's start-up.
    settings
        .check_against_model(config.operation.max_speed_m_per_s)
        .map_err(|e| CliError::Usage(format!("--config: {e}")))?;
    match a.bags.as_slice() {
        [bag] => {
            let show_bar = std::io::stderr().is_terminal();
            let report = replay_one(&a, bag, a.out.clone(), &config, &settings, show_bar);
            print!("{}", report.text);
            report.inputs.map(|_| ())
        }
        bags => replay_many(&a, bags, &config, &settings),
    }
}

/// Several bags across the cores (rayon), each with its own evaluator; the reports print in
/// the order of the arguments, then the total rate.
fn replay_many(
    a: &ReplayArgs,
    bags: &[PathBuf],
    config: &Config,
    settings: &NodeSettings,
) -> Result<(), CliError> {
    let outs = bags
        .iter()
        .map(|bag| out_for(a.out.as_deref(), bag))
        .collect::<Result<Vec<_>, _>>()?;
    let mut seen = std::collections::BTreeSet::new();
    if let Some(dup) = outs.iter().flatten().find(|out| !seen.insert(*out)) {
        return Err(CliError::Usage(format!(
            "--out: two bags would both be written to {} (their names are the same)",
            dup.display()
        )));
    }
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|source| CliError::Io {
            path: dir.clone(),
            source,
        })?;
    }
    let t0 = Instant::now();
    let reports: Vec<_> = bags
        .par_iter()
        .zip(outs)
        .map(|(bag, out)| replay_one(a, bag, out, config, settings, false))
        .collect();
    let secs = t0.elapsed().as_secs_f64();
    let mut inputs = 0;
    let mut failed = Vec::new();
    let mut exit_code = 0;
    for (bag, report) in bags.iter().zip(reports) {
        println!("== {}", bag.display());
        print!("{}", report.text);
        match report.inputs {
            Ok(n) => inputs += n,
            Err(e) => {
                println!("replay: {}: {e}", bag.display());
                failed.push(bag.display().to_string());
                exit_code = exit_code.max(e.exit_code());
            }
        }
    }
    println!(
        "replayed {} bags ({} input messages) in {secs:.3} s on {} threads: {:.0} messages/s in total",
        bags.len(),
        inputs,
        rayon::current_num_threads(),
        inputs as f64 / secs.max(1e-9)
    );
    let message = format!(
        "replay failed for {} of {} bags: {}",
        failed.len(),
        bags.len(),
        failed.join(", ")
    );
    // The worst bag's exit status: 1 for deviations only, 2 when a bag could not be replayed.
    match exit_code {
        0 => Ok(()),
        1 => Err(CliError::CheckFailed(message)),
        _ => Err(CliError::Usage(message)),
    }
}

/// The new bag of `bag` inside the `--out` directory of a many-bag replay.
fn out_for(out_dir: Option<&Path>, bag: &Path) -> Result<Option<PathBuf>, CliError> {
    let Some(dir) = out_dir else { return Ok(None) };
    let name = bag.file_stem().ok_or_else(|| {
        CliError::Usage(format!("{}: a bag path needs a file name", bag.display()))
    })?;
    Ok(Some(dir.join(name)))
}

fn replay_one(
    a: &ReplayArgs,
    bag: &Path,
    out_bag: Option<PathBuf>,
    config: &Config,
    settings: &NodeSettings,
    show_bar: bool,
) -> BagReport {
    let mut text = String::new();
    let inputs = replay_into(&mut text, a, bag, out_bag, config, settings, show_bar);
    BagReport { text, inputs }
}

/// Replays one bag, writing what it reports into `text`; the number of inputs replayed.
fn replay_into(
    text: &mut String,
    a: &ReplayArgs,
    bag: &Path,
    out_bag: Option<PathBuf>,
    config: &Config,
    settings: &NodeSettings,
    show_bar: bool,
) -> Result<usize, CliError> {
    let mut evaluator = Evaluator::new(config.clone())?;
    let inputs = open_inputs(bag, &a.speed_topic, &a.load_topic, &a.imu_topic)?;
    let log = &inputs.counts;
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
            bag.display(),
            t.comfort,
            t.rms
        )));
    }
    if log.float_samples() == 0 && a.check && out_bag.is_none() {
        eprintln!(
            "replay: no input messages on {} or {}; checking the recorded outputs only",
            a.speed_topic, a.load_topic
        );
        check_outputs(a, bag, settings, &mut evaluator, text)?;
        return Ok(0);
    }
    let pace = a.speedup.map_or(Pace::AsFastAsPossible, Pace::Speedup);
    let total = usize::try_from(log.total()).unwrap_or(usize::MAX);
    let bar = show_bar.then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("replay {bar:40} {pos}/{len} inputs {per_sec}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let t0 = Instant::now();
    let progress = |i| {
        if let Some(b) = &bar {
            if i % 64 == 0 || i == total {
                b.set_position(i as u64);
            }
        }
    };
    // Streamed: the inputs come from the file and go to the bag with the outputs as they
    // come; nothing accumulates.
    let mut stream = inputs.inputs()?;
    let (out, summary) = replay_stream_to_bag(
        log,
        stream.by_ref(),
        &mut evaluator,
        settings,
        pace,
        progress,
        out_bag.as_deref(),
    )?;
    let secs = t0.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(dropped) = stream.undecodable().summary() {
        eprintln!("replay: warning: {dropped}");
    }
    let _ = writeln!(
        text,
        "replayed {} input messages ({} speed, {} load, {} IMU) in {:.3} s ({:.0} messages/s): {} evaluations ({} computed), {} comfort, {} rms, {} advice, {} exposure, {} modes, {} diagnostics, {} measured messages",
        out.inputs,
        log.samples.first().copied().unwrap_or(0),
        log.samples.get(1).copied().unwrap_or(0),
        log.imu,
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
        let _ = writeln!(text, "wrote {}", summary.mcap_path.display());
    }
    if a.check {
        check_outputs(a, bag, settings, &mut evaluator, text)?;
    }
    Ok(out.inputs)
}

fn check_outputs(
    a: &ReplayArgs,
    bag: &Path,
    settings: &NodeSettings,
    evaluator: &mut Evaluator,
    text: &mut String,
) -> Result<(), CliError> {
    {
        let t = &settings.topics;
        let r = check(bag, evaluator, settings, a.tolerance, 5)?;
        if let Some(d) = &r.damage {
            eprintln!("replay: warning: bag damaged {d}; checked the messages before it");
        }
        let _ = writeln!(
            text,
            "check: {} {} and {} {} messages re-evaluated at their operating points, {} {} messages against the accumulation rule, {} {} messages against a new sweep, {} {} windows against the recorded IMU through the meter, {} {} readings against it through the EN 12299 meter; {} fields, tolerance {:e} (relative)",
            r.comfort, t.comfort, r.rms, t.rms, r.exposure, t.exposure, r.advice, t.advice, r.measured, t.measured, r.en12299, t.en12299, r.fields, a.tolerance
        );
        let _ = writeln!(
            text,
            "worst deviations (field, recorded, replayed, relative):"
        );
        for d in &r.worst {
            let _ = writeln!(
                text,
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
        let _ = writeln!(text, "check passed");
    }
    Ok(())
}
