//! The `metro_ride` command line: argument types ([`args`]), one file per command, and what
//! the commands share (here): the error type [`CliError`] with its exit status, loading the
//! configuration, the speed at the human edge (km/h or m/s in, m/s inside), and writing
//! output.
//!
//! Each command is a thin layer over the library's one evaluation pipeline
//! ([`crate::evaluate`]) or the library module named after it: clap has parsed the arguments,
//! the command calls the library and formats the result (tables for people, JSON/CSV for
//! programs). The command files depend on this module, [`args`] and the library, never on
//! each other; [`run`] dispatches to them. The binary `src/bin/metro_ride.rs` only calls
//! [`run`] and prints the error.

pub mod advise;
pub mod args;
pub mod bag;
pub mod fleet;
pub mod frf;
pub mod measure;
pub mod meter_csv;
pub mod modes;
pub mod psd;
pub mod replay;
pub mod rms;
pub mod study;
pub mod sweep;
pub mod synth;
pub mod tyres;
pub mod validate;

use std::io::Write as _;
use std::path::{Path, PathBuf};

use self::args::{Cli, Command, Common, Speed};
use crate::advice::{AdviceError, AdviceSettings};
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::params::{Config, ConfigError};
use crate::plot::PlotError;
use crate::study::StudyError;
use crate::study_report::ReportError;
use crate::units::KMH_PER_M_PER_S;

/// Why a command failed; the binary prints it as one line.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{0}")]
    Usage(String),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot format output: {0}")]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Study(#[from] StudyError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Advice(#[from] AdviceError),
    #[error(transparent)]
    Validate(#[from] Box<crate::validate::ValidateError>),
    #[error(transparent)]
    Replay(#[from] crate::replay::ReplayError),
    #[error(transparent)]
    Bag(#[from] crate::bag::BagError),
    #[error(transparent)]
    Synth(#[from] crate::synthetic::SynthError),
    #[error(transparent)]
    Meter(#[from] crate::meter::MeterError),
    #[error(transparent)]
    Engine(#[from] crate::engine::EngineError),
    #[error(transparent)]
    Fleet(#[from] crate::fleet::centre::CentreError),
    /// `replay --check` found deviations (already printed).
    #[error("{0}")]
    CheckFailed(String),
    /// `bag recover` could not recover its input; the message names it.
    #[error("{0}")]
    RecoverFailed(String),
}

impl CliError {
    /// The exit status `metro_ride` ends with: 1 when `replay --check` found deviations or
    /// `bag recover` failed (as `--help` says), 2 for every other error (bad arguments, files,
    /// models).
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::CheckFailed(_) | CliError::RecoverFailed(_) => 1,
            _ => 2,
        }
    }
}

/// A refused argument.
fn usage(message: impl Into<String>) -> CliError {
    CliError::Usage(message.into())
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Modes { common, format } => modes::run(&common, format),
        Command::Replay {
            bags,
            config,
            out,
            check,
            tolerance,
            speedup,
            as_fast_as_possible: _,
            speed_topic,
            load_topic,
            imu_topic,
            model,
        } => replay::run(replay::ReplayArgs {
            bags,
            config,
            out,
            check,
            tolerance,
            speedup,
            speed_topic,
            load_topic,
            imu_topic,
            model,
        }),
        Command::Frf {
            common,
            dof,
            point,
            input,
            from,
            to,
            step,
            format,
            plot,
        } => {
            let outputs = frf::outputs(&dof, &point)?;
            let request = frf::FrfRequest {
                from,
                to,
                step,
                input: frf::parse_input(&input)?,
            };
            frf::run(&common, &outputs, &request, format, plot.as_deref())
        }
        Command::Rms {
            common,
            speed,
            format,
        } => rms::run(&common, &speed, format),
        Command::Psd {
            common,
            speed,
            csv,
            plot,
            body,
            axis,
        } => match psd::body_request(body, axis) {
            Some(dof) => psd::run_body(&common, &speed, dof?, csv.as_deref(), plot.as_deref()),
            None => psd::run(&common, &speed, csv.as_deref(), plot.as_deref()),
        },
        Command::Sweep {
            common,
            speed_kmh,
            plot,
            csv,
        } => sweep::run(&common, &speed_kmh, plot.as_deref(), csv.as_deref()),
        Command::Study {
            config,
            out,
            objective,
            max_evaluations,
            model,
        } => study::run(config.as_deref(), model, &out, objective, max_evaluations),
        Command::Validate { config, out } => validate::run(config.as_deref(), &out),
        Command::Advise {
            common,
            from_kmh,
            to_kmh,
            step_kmh,
            speed_kmh,
            margin,
            harmonics,
            tolerance,
            format,
        } => {
            let settings = AdviceSettings {
                from_m_per_s: from_kmh / KMH_PER_M_PER_S,
                to_m_per_s: to_kmh / KMH_PER_M_PER_S,
                step_m_per_s: step_kmh / KMH_PER_M_PER_S,
                band_tolerance: tolerance,
                resonance_margin: margin,
                harmonics,
                ..AdviceSettings::default()
            };
            advise::run(&common, &settings, speed_kmh, format)
        }
        Command::Synth(args) => synth::run(&args),
        Command::Fleet(args) => fleet::run(args),
        Command::Measure {
            bag,
            config,
            imu_topic,
            speed_topic,
            load_topic,
            window,
            json,
            svg,
            en12299,
        } => measure::run(&measure::MeasureArgs {
            bag: &bag,
            config: config.as_deref(),
            imu_topic: &imu_topic,
            speed_topic: &speed_topic,
            load_topic: &load_topic,
            window_s: window,
            json,
            svg: svg.as_deref(),
            en12299,
        }),
        Command::Tyres {
            bag,
            config,
            imu_topics,
            speed_topic,
            load_topic,
            span,
            min_speed_kmh,
            json,
            plot,
        } => tyres::run(&tyres::TyresArgs {
            bag: &bag,
            config: config.as_deref(),
            imu_topics: &imu_topics,
            speed_topic: &speed_topic,
            load_topic: &load_topic,
            span_s: span,
            min_speed_kmh,
            json,
            plot: plot.as_deref(),
        }),
        Command::Bag {
            command: args::BagCommand::Recover { damaged, out_dir },
        } => bag::recover(&damaged, &out_dir),
        Command::MeterCsv {
            csv,
            settle_s,
            lines_hz,
            en12299: false,
        } => meter_csv::run(&csv, settle_s, &lines_hz),
        Command::MeterCsv {
            csv, en12299: true, ..
        } => meter_csv::run_en12299(&csv),
    }
}

/// The configuration named by `--config`, or the built-in MR-73 one.
pub fn load_config(path: Option<&Path>) -> Result<Config, CliError> {
    Ok(match path {
        Some(p) => Config::load(p)?,
        None => Config::mr73(),
    })
}

/// The evaluator of the configuration and model choices every evaluating command takes.
fn evaluator(common: &Common) -> Result<Evaluator, CliError> {
    let config = common.model.apply(load_config(common.config.as_deref())?);
    Ok(Evaluator::new(config)?)
}

/// The speed given in km/h or m/s, in m/s.
fn speed_m_per_s(speed: &Speed) -> Result<f64, CliError> {
    match (speed.speed_kmh, speed.speed_m_per_s) {
        (Some(kmh), None) => Ok(kmh / KMH_PER_M_PER_S),
        (None, Some(v)) => Ok(v),
        _ => Err(usage("give the speed with --speed-kmh or --speed-m-per-s")),
    }
}

/// The operating point of `--speed-kmh`/`--speed-m-per-s` and `--load`.
fn operating_point(common: &Common, speed: &Speed) -> Result<OperatingPoint, CliError> {
    Ok(OperatingPoint {
        speed_m_per_s: speed_m_per_s(speed)?,
        load_fraction: common.load,
    })
}

fn write_file(path: &Path, text: &str) -> Result<(), CliError> {
    crate::limits::write::replace(path, text.as_bytes()).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn print(text: &str) {
    // A closed pipe (e.g. `| head`) is not an error worth a message.
    let _ = std::io::stdout().write_all(text.as_bytes());
}

/// A CSV table: the column `x_name` of `x`, then one column per name in `names`.
fn columns_csv(x_name: &str, x: &[f64], names: &[&str], columns: &[Vec<f64>]) -> String {
    let mut out = format!("{x_name},{}\n", names.join(","));
    for (i, xi) in x.iter().enumerate() {
        out.push_str(&xi.to_string());
        for c in columns {
            out.push(',');
            out.push_str(&c[i].to_string());
        }
        out.push('\n');
    }
    out
}
