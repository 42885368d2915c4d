//! The accuracy of tyre identification (issue 32, item 4): synthetic 10-minute runs on the
//! demo's station-to-station profile (config/demo_profile.csv, looped), one tyre out of round
//! at 2-6× its configured out-of-roundness, each of the 8 tyres in turn, loads 0.2-1.0, the
//! car's radius spread σ(Δr/r) drawn per run in 0.1-1.5 %, every run seeded. Each record is
//! estimated twice: with the floor and both bogie IMUs, and with the floor IMU alone. Prints
//! the confusion matrices, the share of right answers against the targets, and the
//! distributions of the out-of-roundness and relative-radius errors.
//!
//! Then HEALTHY_RUNS healthy cars (seeds from FIRST_SEED + 100000) and how many runs flag a
//! tyre.
//!
//! Run: `cargo run --release --example tyre_accuracy [RUNS] [FIRST_SEED] [HEALTHY_RUNS]`
//! (default 48 runs from seed 1000, each tyre six times, and 50 healthy ones). The figures in
//! docs/tyres.md come from it.

use metro_ride::dds::demo::Profile;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::model::{Wheel, N_WHEEL};
use metro_ride::params::Config;
use metro_ride::response::ImuSite;
use metro_ride::synthetic::{generate, Defect, History, Record, SynthSpec, TimedPoint};
use metro_ride::tyres::{
    estimate, track_record, TyreReport, TyreSettings, DEFAULT_MIN_SPEED_M_PER_S, DEFAULT_SPAN_S,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::process::ExitCode;

const RUN_S: f64 = 600.0;
const FACTORS: [f64; 5] = [2.0, 3.0, 4.0, 5.0, 6.0];
const LOADS: [f64; 5] = [0.2, 0.4, 0.6, 0.8, 1.0];

/// One run's answers.
struct Outcome {
    wheel: usize,
    factor: f64,
    named_all: Option<usize>,
    named_floor: Option<usize>,
    /// Harmonic-2 ratio of the planted tyre over the planted factor, minus 1 (all IMUs).
    oor_error: Option<f64>,
    /// Each tyre's relative-radius error (m, all IMUs), and whether the tyre was alone on its
    /// line and that line's best match.
    radius_errors: Vec<(f64, bool)>,
}

fn history(profile: &Profile, load: f64) -> Result<History, String> {
    let length = profile.duration_s();
    let points: Vec<TimedPoint> = (0..=(RUN_S * 2.0) as usize)
        .map(|i| {
            let t = i as f64 * 0.5;
            TimedPoint {
                time_s: t,
                operating_point: OperatingPoint {
                    speed_m_per_s: profile.sample(t % length).0,
                    load_fraction: load,
                },
            }
        })
        .collect();
    History::from_series(&points, RUN_S, 5.0).map_err(|e| e.to_string())
}

/// The record tracked on `sites` and estimated against the configuration without the defect.
fn tyres(record: &Record, sites: &[ImuSite], load: f64) -> Result<TyreReport, String> {
    let mut evaluator = Evaluator::new(Config::mr73()).map_err(|e| e.to_string())?;
    let settings = TyreSettings::for_model(&evaluator);
    let config = settings.tracker(DEFAULT_SPAN_S, DEFAULT_MIN_SPEED_M_PER_S);
    let revolutions = track_record(record, sites, config);
    estimate(&revolutions, &|_| load, &mut evaluator, &settings).map_err(|e| e.to_string())
}

/// One seeded car on the profile: its load and radius spread drawn from the seed.
struct Car {
    record: Record,
    load: f64,
    spread: f64,
}

/// The car of `seed` with `defect` applied.
fn car(profile: &Profile, seed: u64, defect: Option<Defect>) -> Result<Car, String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let load = LOADS[rng.random_range(0..LOADS.len())];
    let spread = 0.001 + 0.014 * rng.random::<f64>();
    let config = match defect {
        Some(d) => d.apply(&Config::mr73()).map_err(|e| e.to_string())?,
        None => Config::mr73(),
    };
    let mut evaluator = Evaluator::new(config).map_err(|e| e.to_string())?;
    let spec = SynthSpec {
        seed,
        radius_spread: spread,
        bogie_imus: true,
        ..SynthSpec::default()
    };
    let record =
        generate(&mut evaluator, &history(profile, load)?, &spec).map_err(|e| e.to_string())?;
    Ok(Car {
        record,
        load,
        spread,
    })
}

fn run(profile: &Profile, index: usize, seed: u64) -> Result<Outcome, String> {
    let wheel = index % N_WHEEL;
    let factor = FACTORS[(index / N_WHEEL) % FACTORS.len()];
    let defect = Defect {
        wheel,
        oor_factor: factor,
    };
    let Car {
        record,
        load,
        spread,
    } = car(profile, seed, Some(defect))?;
    let all = tyres(&record, &ImuSite::ALL, load)?;
    let floor = tyres(&record, &[ImuSite::Floor], load)?;
    let oor_error = all.tyres[wheel].ratio[1].map(|r| r / factor - 1.0);
    let r0 = 0.45;
    let seen: Vec<usize> = (0..N_WHEEL)
        .filter(|&p| all.tyres[p].line.is_some())
        .collect();
    let reference = &all.radius_reference;
    let mean = reference
        .iter()
        .map(|&p| r0 * (1.0 + record.drift.radius_offset[p]))
        .sum::<f64>()
        / reference.len().max(1) as f64;
    let radius_errors = seen
        .iter()
        .filter_map(|&p| {
            let line = &all.lines[all.tyres[p].line?];
            let sure = line.tyres.len() == 1 && line.best_tyre == p;
            all.tyres[p].relative_radius_m.map(|r| {
                (
                    r - (r0 * (1.0 + record.drift.radius_offset[p]) - mean),
                    sure,
                )
            })
        })
        .collect();
    eprintln!(
        "run {index:>3} seed {seed}: tyre {wheel} × {factor}, load {load}, σ {:.2} %: all → {:?}, floor → {:?}",
        100.0 * spread,
        all.worst_tyre,
        floor.worst_tyre
    );
    Ok(Outcome {
        wheel,
        factor,
        named_all: all.worst_tyre,
        named_floor: floor.worst_tyre,
        oor_error,
        radius_errors,
    })
}

/// A healthy car's run: how many tyres each estimate flags (all IMUs, floor alone).
fn healthy(profile: &Profile, seed: u64) -> Result<(usize, usize), String> {
    let Car { record, load, .. } = car(profile, seed, None)?;
    let flags = |r: &TyreReport| r.tyres.iter().filter(|t| t.flagged).count();
    let all = tyres(&record, &ImuSite::ALL, load)?;
    let floor = tyres(&record, &[ImuSite::Floor], load)?;
    Ok((flags(&all), flags(&floor)))
}

fn percentiles(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    format!(
        "median {:.4}, 90 % {:.4}, 95 % {:.4}, max {:.4} (n = {})",
        at(0.5),
        at(0.9),
        at(0.95),
        at(1.0),
        v.len()
    )
}

fn bogie_side(p: usize) -> usize {
    let w = Wheel::all()[p];
    2 * w.axle.bogie() as usize + w.side as usize
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(48);
    let first_seed: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1000);
    let healthy_runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(50);
    let profile = match Profile::bundled() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("demo profile: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut outcomes = Vec::new();
    for i in 0..runs {
        match run(&profile, i, first_seed + i as u64) {
            Ok(o) => outcomes.push(o),
            Err(e) => {
                eprintln!("run {i}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let n = outcomes.len() as f64;
    let mut confusion = [[0usize; N_WHEEL + 1]; N_WHEEL];
    let mut floor_confusion = [[0usize; 5]; 4];
    for o in &outcomes {
        confusion[o.wheel][o.named_all.unwrap_or(N_WHEEL)] += 1;
        floor_confusion[bogie_side(o.wheel)][o.named_floor.map_or(4, bogie_side)] += 1;
    }
    let right_all = outcomes
        .iter()
        .filter(|o| o.named_all == Some(o.wheel))
        .count() as f64;
    let right_floor = outcomes
        .iter()
        .filter(|o| o.named_floor.map(bogie_side) == Some(bogie_side(o.wheel)))
        .count() as f64;
    let oor: Vec<f64> = outcomes
        .iter()
        .filter_map(|o| o.oor_error.map(f64::abs))
        .collect();
    let within_oor = oor.iter().filter(|e| **e < 0.25).count() as f64;
    let radius: Vec<f64> = outcomes
        .iter()
        .flat_map(|o| o.radius_errors.iter().map(|e| e.0.abs()))
        .collect();
    let within_radius = radius.iter().filter(|e| **e < 0.5e-3).count() as f64;
    let sure: Vec<f64> = outcomes
        .iter()
        .flat_map(|o| o.radius_errors.iter().filter(|e| e.1).map(|e| e.0.abs()))
        .collect();
    let within_sure = sure.iter().filter(|e| **e < 0.5e-3).count() as f64;
    println!(
        "{} runs from seed {first_seed}, factors {FACTORS:?}, loads {LOADS:?}, σ 0.1-1.5 %\n",
        outcomes.len()
    );
    println!(
        "right tyre, floor + bogie IMUs: {:.1} % (target ≥ 95 %)",
        100.0 * right_all / n
    );
    println!(
        "right bogie and side, floor IMU alone: {:.1} % (target ≥ 90 %)",
        100.0 * right_floor / n
    );
    println!(
        "out-of-roundness within 25 %: {:.1} % of runs (|ratio/factor − 1|: {})",
        100.0 * within_oor / n,
        percentiles(oor)
    );
    println!(
        "relative radius within 0.5 mm: {:.1} % of tyres (|error| m: {})\n",
        100.0 * within_radius / radius.len().max(1) as f64,
        percentiles(radius.clone())
    );
    println!(
        "  of them alone on their line and its best match: {:.1} % of the tyres, {:.1} % of those within 0.5 mm ({})\n",
        100.0 * sure.len() as f64 / radius.len().max(1) as f64,
        100.0 * within_sure / sure.len().max(1) as f64,
        percentiles(sure)
    );
    println!("confusion, floor + bogie IMUs (rows planted, columns named, last column none):");
    for (p, row) in confusion.iter().enumerate() {
        let cells: Vec<String> = row.iter().map(|c| format!("{c:>3}")).collect();
        println!("  {:<13} {}", Wheel::all()[p].to_string(), cells.join(" "));
    }
    println!("\nconfusion, floor IMU alone, bogie and side (front left, front right, rear left, rear right, none):");
    for (g, row) in floor_confusion.iter().enumerate() {
        let cells: Vec<String> = row.iter().map(|c| format!("{c:>3}")).collect();
        println!("  {g} {}", cells.join(" "));
    }
    let (mut flagged_all, mut flagged_floor) = (0, 0);
    for k in 0..healthy_runs {
        match healthy(&profile, first_seed + 100_000 + k as u64) {
            Ok((a, f)) => {
                flagged_all += usize::from(a > 0);
                flagged_floor += usize::from(f > 0);
            }
            Err(e) => {
                eprintln!("healthy run {k}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    println!(
        "healthy cars (seeds from {}): {flagged_all} of {healthy_runs} runs flag a tyre with floor + bogie IMUs, {flagged_floor} with the floor alone\n",
        first_seed + 100_000
    );
    println!("\nright tyre by planted factor, floor + bogie IMUs / floor alone (bogie and side):");
    for f in FACTORS {
        let of: Vec<&Outcome> = outcomes.iter().filter(|o| o.factor == f).collect();
        let all = of.iter().filter(|o| o.named_all == Some(o.wheel)).count();
        let floor = of
            .iter()
            .filter(|o| o.named_floor.map(bogie_side) == Some(bogie_side(o.wheel)))
            .count();
        println!("  {f}×: {all}/{} and {floor}/{}", of.len(), of.len());
    }
    ExitCode::SUCCESS
}
