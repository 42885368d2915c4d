//! Synthetic IMU records against the prediction they are made from: the weighted mean squares
//! of a record, computed from the record alone (FFT, the ISO weighting applied per bin), within
//! a sampling tolerance derived from the process's statistics; the wheel lines' mean square of
//! a long record; a defect's line ratio; the record's own consistency (gravity, rates).
//!
//! Tolerances (docs/synthetic.md "Tolerance"): the estimate m̂ of a mean square over a record
//! of length T has, for the Gaussian track part, Var(m̂) = ∫(W²S)² df / T = E²/(B_eff·T) with
//! B_eff = (∫W²S df)²/∫(W²S)² df (each Fourier line's power is exponential, variance = mean²);
//! the track×line cross term adds Σ_l A_l²·W²S(f_l)/T; the lines' own cross terms between
//! wheels add Σ_k Σ_{j<l} |c_jk|²|c_lk|²·sinc²(Δω_jl·T/2)/2 (start angles uniform). The bound is
//! 3σ of their sum: ~99.7 % if m̂ is near normal (it is a sum of thousands of independent
//! terms), and never less than 89 % (Chebyshev) whatever its distribution.

use metro_ride::comfort::Weighting;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::model::Dof;
use metro_ride::model::N_WHEEL;
use metro_ride::params::Config;
use metro_ride::response::bodies::SpectrumGrid;
use metro_ride::response::{ImuAxis, ImuSite, Output};
use metro_ride::synthetic::{
    generate, Defect, History, Record, SynthSpec, CHANNELS, STANDARD_GRAVITY_M_PER_S2,
};
use metro_ride::units::KMH_PER_M_PER_S;
#[path = "common/synthetic_stats.rs"]
mod synthetic_stats;
use synthetic_stats::{expected, expected_unweighted};

use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Record length of the 45/60/75 km/h checks (s): half an hour, so that the wheel pairs' cross
/// terms (which shrink as 1/(Δω·T)) are a few per cent.
const DURATION_S: f64 = 1800.0;
/// Record length of the wheel-line checks (s): the "long record" of the drift model.
const LONG_S: f64 = 3600.0;

fn op(speed_kmh: f64) -> OperatingPoint {
    OperatingPoint {
        speed_m_per_s: speed_kmh / KMH_PER_M_PER_S,
        load_fraction: 1.0,
    }
}

fn record(config: &Config, op: OperatingPoint, duration_s: f64, seed: u64) -> Record {
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let spec = SynthSpec {
        seed,
        ..SynthSpec::default()
    };
    let history = History::constant(op, duration_s).expect("history");
    generate(&mut evaluator, &history, &spec).expect("synthesis")
}

/// A channel's one-sided power per FFT bin, as acceleration ((m/s²)² or (rad/s²)²): the rate
/// channels are differentiated by ×ω² per bin. Bin k (0 < k < N/2) holds 2|Y_k|²/N².
fn bin_powers(record: &Record, c: usize) -> (f64, Vec<f64>) {
    let samples = match c {
        0 => &record.vertical_m_per_s2,
        1 => &record.roll_rate_rad_per_s,
        _ => &record.pitch_rate_rad_per_s,
    };
    bin_powers_of(samples, record.rate_hz, c > 0)
}

/// [`bin_powers`] of any series at `rate_hz`, `rate` when it is a rate channel.
fn bin_powers_of(samples: &[f64], rate_hz: f64, rate: bool) -> (f64, Vec<f64>) {
    let n = samples.len();
    let mut y: Vec<Complex64> = samples.iter().map(|&x| Complex64::new(x, 0.0)).collect();
    FftPlanner::<f64>::new().plan_fft_forward(n).process(&mut y);
    let df = rate_hz / n as f64;
    let powers = (0..n.div_ceil(2))
        .map(|k| {
            let f = k as f64 * df;
            let w2 = if rate { (2.0 * PI * f).powi(2) } else { 1.0 };
            if k == 0 {
                0.0
            } else {
                2.0 * y[k].norm_sqr() / (n * n) as f64 * w2
            }
        })
        .collect();
    (df, powers)
}

/// Σ |W(f_k)|²·P_k over the bins in [lo, hi]: the record's weighted mean square in the band.
fn weighted_mean_square(record: &Record, c: usize, weighting: Weighting, lo: f64, hi: f64) -> f64 {
    let (df, powers) = bin_powers(record, c);
    powers
        .iter()
        .enumerate()
        .filter(|(k, _)| (lo..=hi).contains(&(*k as f64 * df)))
        .map(|(k, p)| weighting.squared(k as f64 * df) * p)
        .sum()
}

fn check_channels(config: &Config, speed_kmh: f64, seed: u64, duration_s: f64) {
    let op = op(speed_kmh);
    let rec = record(config, op, duration_s, seed);
    let (lo, hi) = (config.analysis.band_low_hz, config.analysis.band_high_hz);
    for (c, output) in CHANNELS.iter().enumerate() {
        let weighting = output.weighting(config.analysis.weighting);
        let measured = weighted_mean_square(&rec, c, weighting, lo, hi);
        let e = expected(config, op, &rec, c, duration_s);
        let deviation = (measured - e.mean_square) / e.mean_square;
        let bound = 3.0 * e.sigma / e.mean_square;
        eprintln!(
            "{speed_kmh} km/h {}: measured rms {:.5}, predicted {:.5}, ms deviation {:+.4} (3σ {:.4}, B_eff {:.2} Hz)",
            output.name(),
            measured.sqrt(),
            e.mean_square.sqrt(),
            deviation,
            bound,
            e.b_eff_hz
        );
        assert!(
            deviation.abs() <= bound,
            "{speed_kmh} km/h, {}: mean square {measured} against {} (deviation {deviation:+.4}, 3σ {bound:.4})",
            output.name(),
            e.mean_square
        );
    }
}

#[test]
fn weighted_mean_squares_at_45_60_75_kmh_are_the_predicted_within_3_sigma() {
    let config = Config::mr73();
    for (speed, seed) in [(45.0, 45), (60.0, 60), (75.0, 75)] {
        check_channels(&config, speed, seed, DURATION_S);
    }
}

#[test]
fn wheel_lines_of_a_long_record_have_the_independent_angle_mean_square() {
    let mut config = Config::mr73();
    config.track.enabled = false;
    check_channels(&config, 60.0, 7, LONG_S);
}

/// Mean square of the vertical channel in the bins within `half_width_hz` of `f_hz`.
fn line_power(record: &Record, f_hz: f64, half_width_hz: f64) -> f64 {
    let (df, powers) = bin_powers(record, 0);
    powers
        .iter()
        .enumerate()
        .filter(|(k, _)| (*k as f64 * df - f_hz).abs() <= half_width_hz)
        .map(|(_, p)| p)
        .sum()
}

#[test]
fn a_defect_raises_the_k1_and_k2_lines_by_the_predicted_factor() {
    let mut healthy = Config::mr73();
    healthy.track.enabled = false;
    let defect = Defect {
        wheel: 0,
        oor_factor: 4.0,
    };
    let worn = defect.apply(&healthy).expect("defect");
    let op = op(60.0);
    let f_w = op.speed_m_per_s / (2.0 * PI * healthy.vehicle.tyre.radius_m);
    let (a, b) = (
        record(&healthy, op, LONG_S, 3),
        record(&worn, op, LONG_S, 3),
    );
    let line = |config: &Config, k: usize| {
        let spectra = Evaluator::new(config.clone())
            .expect("evaluator")
            .spectra(op)
            .expect("spectra");
        spectra.wheel_lines[Output::OperatorVertical.index()][k - 1].amplitude
    };
    for k in [1usize, 2] {
        let predicted = (line(&worn, k) / line(&healthy, k)).powi(2);
        // The drifted lines sit within k·f_w·4σ(Δr/r) of k·f_w; ±0.3 Hz holds them and their
        // leakage, and no other harmonic (f_w ≈ 5.9 Hz apart).
        let measured = line_power(&b, k as f64 * f_w, 0.3) / line_power(&a, k as f64 * f_w, 0.3);
        let tolerance = 3.0 * (line_sigma(&healthy, op, &a, k) + line_sigma(&worn, op, &b, k));
        eprintln!("k = {k}: ratio measured {measured:.4}, predicted {predicted:.4}, tolerance {tolerance:.4}");
        assert!(predicted > 2.0, "the defect raises line {k}: {predicted}");
        assert!(
            (measured / predicted - 1.0).abs() <= tolerance,
            "k = {k}: ratio {measured} against {predicted} (tolerance {tolerance})"
        );
    }
}

/// Relative 1σ of line k's mean square in `record` from the wheels' cross terms (module doc).
fn line_sigma(config: &Config, op: OperatingPoint, record: &Record, k: usize) -> f64 {
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let lines = evaluator
        .wheels()
        .lines(op.speed_m_per_s, config.analysis.band_high_hz);
    let terms = evaluator
        .response_model(op.load_fraction)
        .expect("response")
        .wheel_line_terms(&lines, &[Output::OperatorVertical]);
    let term = &terms[0][k - 1];
    let f_w = op.speed_m_per_s / (2.0 * PI * config.vehicle.tyre.radius_m);
    let c2: Vec<f64> = term.each_wheel.iter().map(|x| x.norm_sqr()).collect();
    let mut var = 0.0;
    for j in 0..N_WHEEL {
        for l in j + 1..N_WHEEL {
            let rate = |e: f64| 2.0 * PI * k as f64 * f_w / (1.0 + e);
            let x = 0.5
                * (rate(record.drift.radius_offset[j]) - rate(record.drift.radius_offset[l]))
                * LONG_S;
            let sinc = x.sin() / x;
            var += c2[j] * c2[l] * sinc * sinc / 2.0;
        }
    }
    var.sqrt() / (c2.iter().sum::<f64>() / 2.0)
}

#[test]
fn the_vertical_channel_carries_gravity_and_the_rates_integrate_the_accelerations() {
    let config = Config::mr73();
    let rec = record(&config, op(60.0), 60.0, 1);
    let mean = rec.vertical_m_per_s2.iter().sum::<f64>() / rec.len() as f64;
    // The dynamic part has no DC line (k = 0 is never drawn) and the lines average out to
    // |c|/(ω·T) ≲ 1e-4 m/s² over a minute: the mean is g to that.
    assert!(
        (mean - STANDARD_GRAVITY_M_PER_S2).abs() < 1e-3,
        "mean {mean}"
    );
    let means = [&rec.roll_rate_rad_per_s, &rec.pitch_rate_rad_per_s]
        .map(|x| x.iter().sum::<f64>() / x.len() as f64);
    assert!(means.iter().all(|m| m.abs() < 1e-4), "rate means {means:?}");
}

#[test]
fn bogie_imus_have_the_bogies_predicted_mean_squares_within_3_sigma() {
    // The bogie channels against the bogie DOFs' spectra by `response::bodies` (the track PSD
    // through the shared factorisation, the lines for independent angles), not the generator's
    // gains: unweighted band mean squares (no comfort weighting applies to a bogie), track and
    // lines, with the floor test's sampling statistics.
    let config = Config::mr73();
    let op = op(60.0);
    let mut evaluator = Evaluator::new(config.clone()).expect("evaluator");
    let spec = SynthSpec {
        seed: 62,
        bogie_imus: true,
        ..SynthSpec::default()
    };
    let history = History::constant(op, DURATION_S).expect("history");
    let rec = generate(&mut evaluator, &history, &spec).expect("synthesis");
    let (lo, hi) = (config.analysis.band_low_hz, config.analysis.band_high_hz);
    let f_w = evaluator.wheels().wheel_frequency_hz(op.speed_m_per_s);
    let lines = evaluator.wheels().lines(op.speed_m_per_s, hi);
    let phases = evaluator.wheels().phases();
    let track = evaluator.track().clone();
    let response = evaluator
        .response_model(op.load_fraction)
        .expect("response");
    let grid = SpectrumGrid {
        from_hz: lo,
        to_hz: hi,
        step_hz: 0.002,
    }
    .nodes();
    for site in ImuSite::BOGIES {
        let b = site.bogie().expect("a bogie");
        let series = rec.bogie(site).expect("bogie series");
        let dofs = [Dof::BogieVertical(b), Dof::BogieRoll(b), Dof::BogiePitch(b)];
        let spectra = response.dof_spectra(&dofs, &grid, &track, op.speed_m_per_s, &lines, phases);
        for (channel, spectrum) in site.channels().into_iter().zip(&spectra) {
            let samples = match channel.axis {
                ImuAxis::Vertical => &series.vertical_m_per_s2,
                ImuAxis::Roll => &series.roll_rate_rad_per_s,
                ImuAxis::Pitch => &series.pitch_rate_rad_per_s,
            };
            let (df, powers) = bin_powers_of(samples, rec.rate_hz, channel.is_rate());
            let measured: f64 = powers
                .iter()
                .enumerate()
                .filter(|(k, _)| (lo..=hi).contains(&(*k as f64 * df)))
                .map(|(_, p)| p)
                .sum();
            let line_ms: f64 = spectrum
                .wheel_lines
                .iter()
                .filter(|l| (lo..=hi).contains(&l.freq_hz))
                .map(|l| l.amplitude * l.amplitude / 2.0)
                .sum();
            let terms = response.wheel_line_terms_of(&lines, &[response.imu_output(channel)]);
            let e = expected_unweighted(
                &grid,
                &spectrum.track_psd,
                line_ms,
                &terms[0],
                &rec,
                f_w,
                (lo, hi),
                DURATION_S,
            );
            let deviation = (measured - e.mean_square) / e.mean_square;
            let bound = 3.0 * e.sigma / e.mean_square;
            eprintln!(
                "{}: measured rms {:.5}, predicted {:.5} (lines {:.5}), ms deviation {deviation:+.4} (3σ {bound:.4}, B_eff {:.2} Hz)",
                channel.name(),
                measured.sqrt(),
                e.mean_square.sqrt(),
                line_ms.sqrt(),
                e.b_eff_hz
            );
            assert!(
                deviation.abs() <= bound,
                "{}: mean square {measured} against {} (deviation {deviation:+.4}, 3σ {bound:.4})",
                channel.name(),
                e.mean_square
            );
        }
    }
}
