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
//!   (exact integration, no drift, no constant of integration);
//!
//! with, when asked ([`SynthSpec::bogie_imus`]), the same three channels of an IMU on each
//! bogie ([`crate::response::ImuSite`]: vertical at the bogie's sensor point, bogie roll and
//! pitch rate), driven by the same random draws; and the speed/load samples a bag of the record
//! carries ([`Record::inputs`]), from which the wheel angles are made.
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
use crate::orders::{ImuValues, SpeedSample, SpeedTrace};
use crate::params::Config;
use crate::response::{ImuSite, Output};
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
/// Speed/load sample rates accepted (Hz), at most the record's rate ([`SynthError::InputRate`]).
pub const INPUT_RATE_HZ: Range = Range::above(0.0, RATE_HZ.max, "Hz");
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
    #[error("input_rate_hz = {input}: must be at most rate_hz ({rate})")]
    InputRate { input: f64, rate: f64 },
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
    /// Rate of the speed/load samples ([`Record::inputs`]) the wheel angles follow (Hz).
    pub input_rate_hz: f64,
    /// Also synthesise the bogie IMUs ([`Record::bogies`]).
    pub bogie_imus: bool,
}

impl Default for SynthSpec {
    /// 200 Hz, seed 0, σ(Δr/r) = 0.004 (1.8 mm on the 0.45 m tyre: pressure and wear
    /// differences between rubber tyres are of that order), 1 s cross-fades, speed and load at
    /// 5 Hz (a train's speed feed), the floor IMU only.
    fn default() -> Self {
        SynthSpec {
            rate_hz: 200.0,
            seed: 0,
            radius_spread: 0.004,
            crossfade_s: 1.0,
            input_rate_hz: 5.0,
            bogie_imus: false,
        }
    }
}

impl SynthSpec {
    fn check(&self) -> Result<(), SynthError> {
        RATE_HZ.check("rate_hz", self.rate_hz)?;
        RADIUS_SPREAD.check("radius_spread", self.radius_spread)?;
        CROSSFADE_S.check("crossfade_s", self.crossfade_s)?;
        INPUT_RATE_HZ.check("input_rate_hz", self.input_rate_hz)?;
        if self.input_rate_hz > self.rate_hz {
            return Err(SynthError::InputRate {
                input: self.input_rate_hz,
                rate: self.rate_hz,
            });
        }
        Ok(())
    }

    /// The IMU sites synthesised: the floor, then the bogies when asked.
    fn sites(&self) -> Vec<ImuSite> {
        let bogies = if self.bogie_imus {
            &ImuSite::BOGIES[..]
        } else {
            &[]
        };
        std::iter::once(ImuSite::Floor)
            .chain(bogies.iter().copied())
            .collect()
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

/// One IMU's three series.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuSeries {
    /// Vertical specific force at the sensor point, gravity included (m/s²).
    pub vertical_m_per_s2: Vec<f64>,
    /// Roll rate θ̇ of the IMU's body (rad/s, about +x).
    pub roll_rate_rad_per_s: Vec<f64>,
    /// Pitch rate φ̇ of the IMU's body (rad/s, nose-up positive).
    pub pitch_rate_rad_per_s: Vec<f64>,
}

impl ImuSeries {
    fn new([mut vertical, roll, pitch]: [Vec<f64>; 3]) -> ImuSeries {
        vertical
            .iter_mut()
            .for_each(|a| *a += STANDARD_GRAVITY_M_PER_S2);
        ImuSeries {
            vertical_m_per_s2: vertical,
            roll_rate_rad_per_s: roll,
            pitch_rate_rad_per_s: pitch,
        }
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
    /// The bogie IMUs, front and rear ([`ImuSite::BOGIES`]), when asked.
    pub bogies: Option<[ImuSeries; 2]>,
    /// The speed/load samples at [`SynthSpec::input_rate_hz`] from t = 0 to the last sample
    /// time, each the history's operating point at its time: what a bag of the record carries
    /// and what the wheel angles were made from (module `wheels`).
    pub inputs: Vec<TimedPoint>,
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

    /// The series of a bogie IMU (none for the floor, or when not synthesised).
    pub fn bogie(&self, site: ImuSite) -> Option<&ImuSeries> {
        let b = site.bogie()?;
        self.bogies.as_ref().map(|s| &s[b.index()])
    }

    /// Sample `i` of `site`'s IMU as the order tracker takes it: vertical specific force, roll
    /// rate, pitch rate in the model's axes (`None` for a bogie the record lacks).
    pub fn imu_values(&self, site: ImuSite, i: usize) -> Option<ImuValues> {
        let (vertical, roll, pitch) = match site.bogie() {
            None => (
                &self.vertical_m_per_s2,
                &self.roll_rate_rad_per_s,
                &self.pitch_rate_rad_per_s,
            ),
            Some(_) => {
                let b = self.bogie(site)?;
                (
                    &b.vertical_m_per_s2,
                    &b.roll_rate_rad_per_s,
                    &b.pitch_rate_rad_per_s,
                )
            }
        };
        Some([*vertical.get(i)?, *roll.get(i)?, *pitch.get(i)?])
    }

    /// The distance run as the speed samples give it ([`crate::orders::SpeedTrace`]).
    pub fn speed_trace(&self) -> SpeedTrace {
        speed_trace(&self.inputs)
    }
}

fn speed_trace(inputs: &[TimedPoint]) -> SpeedTrace {
    SpeedTrace::new(inputs.iter().map(|p| SpeedSample {
        time_s: p.time_s,
        speed_m_per_s: p.operating_point.speed_m_per_s,
    }))
}

/// The speed/load samples of `len` record samples at `rate_hz`: at `input_rate_hz` from 0 up
/// to the last sample's time, each the history's operating point then.
fn input_samples(
    history: &History,
    len: usize,
    rate_hz: f64,
    input_rate_hz: f64,
) -> Vec<TimedPoint> {
    let last_s = len.saturating_sub(1) as f64 / rate_hz;
    (0u64..)
        .map(|k| k as f64 / input_rate_hz)
        .take_while(|&t| t <= last_s)
        .map(|time_s| TimedPoint {
            time_s,
            operating_point: history.operating_point_at(time_s),
        })
        .collect()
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
    let sites = spec.sites();
    let mut channels: Vec<[Vec<f64>; 3]> = sites
        .iter()
        .map(|_| std::array::from_fn(|_| vec![0.0; total]))
        .collect();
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
            &sites,
            &mut rng,
        )?;
        track::place(&mut channels, start, &part, previous.as_ref(), fade);
        start += n;
        previous = Some(part);
    }
    let inputs = input_samples(history, total, spec.rate_hz, spec.input_rate_hz);
    let plan = wheels::LinePlan {
        counts: &counts,
        rate_hz: spec.rate_hz,
        band,
        drift: &drift,
        trace: &speed_trace(&inputs),
        fade,
        sites: &sites,
    };
    wheels::add_lines(evaluator, history, &plan, &mut channels)?;
    // `sites` is the floor, then the two bogies when asked.
    let mut series: Vec<ImuSeries> = channels.into_iter().map(ImuSeries::new).collect();
    let bogies = <[ImuSeries; 2]>::try_from(series.split_off(1)).ok();
    let floor = series.swap_remove(0);
    Ok(Record {
        rate_hz: spec.rate_hz,
        vertical_m_per_s2: floor.vertical_m_per_s2,
        roll_rate_rad_per_s: floor.roll_rate_rad_per_s,
        pitch_rate_rad_per_s: floor.pitch_rate_rad_per_s,
        band_high_hz: band.high_hz,
        drift,
        bogies,
        inputs,
    })
}

#[cfg(test)]
mod tests;
