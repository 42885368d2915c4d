//! Synthetic measured signals: what the car's floor IMU behind the operator would record if
//! the model were exactly right, as time series whose spectrum is the prediction.
//!
//! How it fits: above [`crate::evaluate`] (it takes the evaluator's response model, track
//! spectrum and wheel lines at each operating point); `metro_ride synth` writes a record to a
//! bag as `sensor_msgs/Imu`, so the measured-against-predicted path can be exercised without a
//! train. The method, the drift model and the statistics are in `docs/synthetic.md`.
//!
//! A [`Record`] holds, at `rate_hz`, the three IMU channels the comfort metrics use:
//! * vertical specific force at the operator point (m/s²), +9.80665 m/s² of gravity included
//!   (z up, as an accelerometer at rest reads +g);
//! * roll and pitch angular VELOCITY (rad/s): the model predicts angular accelerations, the
//!   IMU measures rates, so each Fourier component of the acceleration is divided by iω
//!   (exact integration, no drift, no constant of integration).
//!
//! Parts: `track` synthesises the Gaussian track part by inverse FFT of random Fourier
//! coefficients drawn through the model's transfer functions; `wheels` the wheel lines with
//! each wheel's angle drifting by its own rolling radius. A speed/load [`History`] is a list of
//! constant [`Segment`]s, each synthesised at its own operating point and joined by a
//! cross-fade ([`SynthSpec::crossfade_s`]).

mod history;
mod track;
mod wheels;

use crate::evaluate::{EvaluateError, Evaluator};
use crate::limits::{Range, RangeError};
use crate::model::N_WHEEL;
use crate::params::Config;
use crate::response::Output;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use history::{History, Segment, TimedPoint};
pub use wheels::WheelDrift;

/// Standard gravity (m/s², CGPM 1901), which an accelerometer at rest reads on its up axis.
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

/// The outputs a record holds, in the order of [`Record`]'s channels.
pub const CHANNELS: [Output; 3] = Output::EVALUATED;

/// Sample rates accepted (Hz): 10 Hz still resolves the 0.5-20 Hz band's lower part, 10 kHz is
/// above any IMU a car carries.
pub const RATE_HZ: Range = Range::closed(10.0, 10_000.0, "Hz");
/// Segment durations accepted (s).
pub const DURATION_S: Range = Range::above(0.0, 86_400.0, "s");
/// Relative rolling-radius spread σ(Δr/r) accepted.
pub const RADIUS_SPREAD: Range = Range::closed(0.0, 0.05, "");
/// Cross-fade lengths accepted (s).
pub const CROSSFADE_S: Range = Range::closed(0.0, 60.0, "s");
/// Out-of-roundness factors of a defect accepted.
pub const DEFECT_FACTOR: Range = Range::above(0.0, 100.0, "");
/// Most samples a record may hold (three channels of f64, ~240 MB, plus one segment's FFT).
pub const MAX_SAMPLES: usize = 10_000_000;

#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    #[error(transparent)]
    Range(#[from] RangeError),
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    #[error("history: no segment given")]
    EmptyHistory,
    #[error("speed/load series: sample {index} at {time_s} s comes before the one preceding it")]
    SeriesOrder { index: usize, time_s: f64 },
    #[error("defect wheel = {0}: must be a wheel index in [0, 7] (axle 1 left, axle 1 right, …)")]
    DefectWheel(usize),
}

/// How to synthesise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthSpec {
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Seed of the ChaCha8 stream: the same seed gives the same samples.
    pub seed: u64,
    /// σ of each wheel's relative rolling-radius offset Δr/r (normal, drawn once per record);
    /// 0 keeps the wheels' angles locked (their random start angles stay).
    pub radius_spread: f64,
    /// Length of the cross-fade between segments (s), cut to half the shorter segment.
    pub crossfade_s: f64,
}

impl Default for SynthSpec {
    /// 200 Hz, seed 0, σ(Δr/r) = 0.004 (1.8 mm on the 0.45 m tyre: pressure and wear
    /// differences between rubber tyres are of that order), 1 s cross-fades.
    fn default() -> Self {
        SynthSpec {
            rate_hz: 200.0,
            seed: 0,
            radius_spread: 0.004,
            crossfade_s: 1.0,
        }
    }
}

impl SynthSpec {
    fn check(&self) -> Result<(), SynthError> {
        RATE_HZ.check("rate_hz", self.rate_hz)?;
        RADIUS_SPREAD.check("radius_spread", self.radius_spread)?;
        CROSSFADE_S.check("crossfade_s", self.crossfade_s)?;
        Ok(())
    }
}

/// A wheel made worse: its out-of-roundness times `oor_factor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Defect {
    /// Wheel index, 0..8 in the configuration's order (axle 1 left, axle 1 right, …).
    pub wheel: usize,
    pub oor_factor: f64,
}

impl Defect {
    /// The configuration with the defect applied (`wheels.oor_m[wheel]` scaled; with
    /// `eccentricity_source: oor_polynomial` the unbalance follows).
    pub fn apply(&self, config: &Config) -> Result<Config, SynthError> {
        if self.wheel >= N_WHEEL {
            return Err(SynthError::DefectWheel(self.wheel));
        }
        DEFECT_FACTOR.check("defect oor_factor", self.oor_factor)?;
        let mut out = config.clone();
        out.wheels.oor_m[self.wheel] *= self.oor_factor;
        Ok(out)
    }
}

/// A synthetic IMU record.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub rate_hz: f64,
    /// Vertical specific force at the operator point, gravity included (m/s²).
    pub vertical_m_per_s2: Vec<f64>,
    /// Car-body roll rate θ̇ (rad/s, about +x as the model's θ).
    pub roll_rate_rad_per_s: Vec<f64>,
    /// Car-body pitch rate φ̇ (rad/s, nose-up positive as the model's φ).
    pub pitch_rate_rad_per_s: Vec<f64>,
    /// Highest frequency synthesised (Hz): the analysis band's top, or below Nyquist.
    pub band_high_hz: f64,
    /// The wheels' drawn radius offsets and start angles.
    pub drift: WheelDrift,
}

impl Record {
    pub fn len(&self) -> usize {
        self.vertical_m_per_s2.len()
    }

    pub fn is_empty(&self) -> bool {
        self.vertical_m_per_s2.is_empty()
    }

    /// Time of sample `i` (s from the record's start).
    pub fn time_s(&self, i: usize) -> f64 {
        i as f64 / self.rate_hz
    }
}

/// Sample counts of the segments: each ends at the sample nearest its end time.
fn segment_samples(history: &History, rate_hz: f64) -> Result<Vec<usize>, SynthError> {
    let mut end_s = 0.0;
    let mut start = 0usize;
    let mut counts = Vec::with_capacity(history.segments().len());
    for s in history.segments() {
        end_s += s.duration_s;
        let end = (end_s * rate_hz).round() as usize;
        counts.push(end.saturating_sub(start));
        start = end.max(start);
    }
    if !(2..=MAX_SAMPLES).contains(&start) {
        return Err(RangeError::budget(
            "duration × rate (samples)",
            start,
            format!("[2, {MAX_SAMPLES}] samples"),
        )
        .into());
    }
    Ok(counts)
}

/// Synthesises `history` with the evaluator's model (its configuration, defects included).
pub fn generate(
    evaluator: &mut Evaluator,
    history: &History,
    spec: &SynthSpec,
) -> Result<Record, SynthError> {
    spec.check()?;
    for s in history.segments() {
        evaluator.check(s.operating_point)?;
    }
    let counts = segment_samples(history, spec.rate_hz)?;
    let bands = evaluator.response_model(history.segments()[0].operating_point.load_fraction)?;
    let band = track::SynthBand {
        low_hz: bands.bands.overall.lo_hz,
        high_hz: bands.bands.highest_hz().min(0.5 * spec.rate_hz),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let drift = WheelDrift::draw(&mut rng, spec.radius_spread, evaluator.wheels().phases());
    let total: usize = counts.iter().sum();
    let mut channels: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; total]);
    let fade = ((spec.crossfade_s * spec.rate_hz).round() as usize)
        .min(counts.iter().map(|&n| n / 2).min().unwrap_or(0));
    let mut start = 0;
    let mut previous: Option<track::Periodic> = None;
    for (segment, &n) in history.segments().iter().zip(&counts) {
        let part = track::synthesise(
            evaluator,
            segment.operating_point,
            n,
            spec.rate_hz,
            band,
            &mut rng,
        )?;
        track::place(&mut channels, start, &part, previous.as_ref(), fade);
        start += n;
        previous = Some(part);
    }
    wheels::add_lines(
        evaluator,
        history,
        &counts,
        spec.rate_hz,
        band,
        &drift,
        fade,
        &mut channels,
    )?;
    let [mut vertical, roll, pitch] = channels;
    vertical
        .iter_mut()
        .for_each(|a| *a += STANDARD_GRAVITY_M_PER_S2);
    Ok(Record {
        rate_hz: spec.rate_hz,
        vertical_m_per_s2: vertical,
        roll_rate_rad_per_s: roll,
        pitch_rate_rad_per_s: pitch,
        band_high_hz: band.high_hz,
        drift,
    })
}

#[cfg(test)]
mod tests;
