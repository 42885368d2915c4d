//! EN 12299 ride comfort from the floor IMU's three linear accelerations.
//!
//! Beside the ISO 2631-1 meter ([`super::Meter`]), on its own links ([`super::stream`]'s time
//! base, [`super::channel`]'s bridging and seeding, [`super::filter`]'s ISO 8041-1 biquads):
//! the axes of the REP 103 body frame (x forward, y left, z up), x and y weighted Wd, z weighted
//! Wb, gravity removed by the band-limiting high pass like every weighting's DC zero.
//! Definitions (docs/en12299.md gives the reason for each reading):
//! - the weighted signal is cut, from the run's first sample, into blocks of
//!   [`READING_INTERVAL_S`]; each block closes when a sample's stamp reaches its end;
//! - continuous comfort C_Cx, C_Cy, C_Cz: at the end of every block from the fifth on, the
//!   weighted rms over the last [`RMS_INTERVAL_S`] (five blocks), √(Σ a_w² dt / Σ dt), a reading
//!   every second;
//! - the 5 s values of the mean comfort are the non-overlapping ones, the readings at the end
//!   of blocks 5, 10, 15, …; a zone is [`VALUES_PER_ZONE`] consecutive ones (5 minutes);
//! - a_P95 per axis per zone: the 95th percentile of its 60 values by [`percentile`] (linear
//!   interpolation between order statistics);
//! - N_MV = 6·√(a_XP95² + a_YP95² + a_ZP95²), m/s² in, dimensionless out, with its
//!   [`ComfortScale`] words; only when all three axes have their 60 values. With an axis absent
//!   it is not given (never an absent axis read as zero); 6·√(Σ over the axes present) is given
//!   apart as a lower bound, which is what it is (every missing term is ≥ 0);
//! - a gap, a rate change or the end of the record ends a run: its incomplete block, its 5 s
//!   window and its incomplete zone are not reported (the zone's values are counted in
//!   [`En12299Report::incomplete_zone_values`]).

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::channel::{Channel, Quantity};
use super::stream::{Restart, StreamConfig, TimeBase, Timing};
use super::MeterError;
use crate::comfort::weighting::Weighting;

/// The rms interval of the continuous comfort and of the mean comfort's values, s.
pub const RMS_INTERVAL_S: f64 = 5.0;
/// A continuous-comfort reading every this many seconds (the block length).
pub const READING_INTERVAL_S: f64 = 1.0;
/// Blocks in one rms interval.
const BLOCKS_PER_VALUE: usize = 5;
/// 5 s values in one zone of the mean comfort (5 minutes).
pub const VALUES_PER_ZONE: usize = 60;
/// The percentile of the 5 s values the mean comfort takes.
pub const MEAN_COMFORT_PERCENTILE: f64 = 0.95;
/// The factor of the standard method's N_MV.
pub const N_MV_FACTOR: f64 = 6.0;

/// What can be wrong with a percentile's input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum En12299Error {
    #[error("percentile of no value")]
    NoValues,
    #[error("percentile input value {index} is {value}; need finite")]
    NonFiniteValue { index: usize, value: f64 },
    #[error("percentile fraction p = {p}; need 0 <= p <= 1")]
    InvalidFraction { p: f64 },
}

/// One axis of the car body, REP 103 (x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// x, forward.
    Longitudinal,
    /// y, left.
    Lateral,
    /// z, up.
    Vertical,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::Longitudinal, Axis::Lateral, Axis::Vertical];

    /// EN 12299's weighting of the axis: Wd horizontal, Wb vertical.
    pub fn weighting(self) -> Weighting {
        match self {
            Axis::Longitudinal | Axis::Lateral => Weighting::Wd,
            Axis::Vertical => Weighting::Wb,
        }
    }
}

/// One sample of the floor IMU's linear accelerations, m/s², gravity included (`None`: the
/// axis is absent from the message).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSample {
    pub stamp_s: f64,
    pub longitudinal_m_per_s2: Option<f64>,
    pub lateral_m_per_s2: Option<f64>,
    pub vertical_m_per_s2: Option<f64>,
}

impl LinearSample {
    fn value(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::Longitudinal => self.longitudinal_m_per_s2,
            Axis::Lateral => self.lateral_m_per_s2,
            Axis::Vertical => self.vertical_m_per_s2,
        }
    }
}

/// One value per axis, m/s²; `None` where the axis has none (absent, never zero).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PerAxis {
    pub longitudinal: Option<f64>,
    pub lateral: Option<f64>,
    pub vertical: Option<f64>,
}

impl PerAxis {
    pub fn get(&self, axis: Axis) -> Option<f64> {
        match axis {
            Axis::Longitudinal => self.longitudinal,
            Axis::Lateral => self.lateral,
            Axis::Vertical => self.vertical,
        }
    }

    fn from_fn(mut f: impl FnMut(Axis) -> Option<f64>) -> PerAxis {
        PerAxis {
            longitudinal: f(Axis::Longitudinal),
            lateral: f(Axis::Lateral),
            vertical: f(Axis::Vertical),
        }
    }
}

/// One continuous-comfort reading: C_Cx, C_Cy, C_Cz over the 5 s ending at `end_stamp_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContinuousComfort {
    pub end_stamp_s: f64,
    pub c_c_m_per_s2: PerAxis,
}

/// EN 12299's words for a mean comfort index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ComfortScale {
    /// N < 1.
    VeryComfortable,
    /// 1 ≤ N < 2.
    Comfortable,
    /// 2 ≤ N < 4.
    Medium,
    /// 4 ≤ N < 5.
    Uncomfortable,
    /// N ≥ 5.
    VeryUncomfortable,
}

impl ComfortScale {
    /// The scale of an index N ≥ 0 (a NaN reads as the worst, never as comfortable).
    pub fn of(n: f64) -> ComfortScale {
        if n < 1.0 {
            ComfortScale::VeryComfortable
        } else if n < 2.0 {
            ComfortScale::Comfortable
        } else if n < 4.0 {
            ComfortScale::Medium
        } else if n < 5.0 {
            ComfortScale::Uncomfortable
        } else {
            ComfortScale::VeryUncomfortable
        }
    }

    pub fn words(self) -> &'static str {
        match self {
            ComfortScale::VeryComfortable => "very comfortable",
            ComfortScale::Comfortable => "comfortable",
            ComfortScale::Medium => "medium",
            ComfortScale::Uncomfortable => "uncomfortable",
            ComfortScale::VeryUncomfortable => "very uncomfortable",
        }
    }
}

/// A mean comfort index N_MV and its words.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanComfort {
    pub n_mv: f64,
    pub scale: ComfortScale,
}

impl MeanComfort {
    pub fn of(n_mv: f64) -> MeanComfort {
        MeanComfort {
            n_mv,
            scale: ComfortScale::of(n_mv),
        }
    }
}

/// One 5-minute zone of the mean comfort (standard method).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Zone {
    /// Stamps of the zone's first block's start and last block's end, s.
    pub start_stamp_s: f64,
    pub end_stamp_s: f64,
    /// a_XP95, a_YP95, a_ZP95 (None: the axis lacks a value in the zone).
    pub p95_m_per_s2: PerAxis,
    /// N_MV, when all three axes have their P95.
    pub mean_comfort: Option<MeanComfort>,
    /// 6·√(Σ a_P95²) over the axes present, when some but not all are: N_MV is at least this.
    pub n_mv_lower_bound: Option<f64>,
}

impl Zone {
    fn of(start_stamp_s: f64, end_stamp_s: f64, values: &[PerAxis]) -> Zone {
        let p95 = PerAxis::from_fn(|axis| {
            let v: Option<Vec<f64>> = values.iter().map(|x| x.get(axis)).collect();
            v.and_then(|v| percentile(&v, MEAN_COMFORT_PERCENTILE).ok())
        });
        let present: Vec<f64> = Axis::ALL.iter().filter_map(|&a| p95.get(a)).collect();
        let index = N_MV_FACTOR * present.iter().map(|a| a * a).sum::<f64>().sqrt();
        let (mean_comfort, n_mv_lower_bound) = match present.len() {
            3 => (Some(MeanComfort::of(index)), None),
            0 => (None, None),
            _ => (None, Some(index)),
        };
        Zone {
            start_stamp_s,
            end_stamp_s,
            p95_m_per_s2: p95,
            mean_comfort,
            n_mv_lower_bound,
        }
    }
}

/// The p-quantile of `values` by linear interpolation between order statistics: sorted
/// x₀ ≤ … ≤ x_{n−1}, h = (n − 1)·p, x_⌊h⌋ + (h − ⌊h⌋)·(x_⌊h⌋+1 − x_⌊h⌋) (Hyndman & Fan's
/// definition 7, numpy's and spreadsheets' default). For 60 values and p = 0.95, h = 56.05:
/// the 57th smallest plus 5 % of the step to the 58th.
pub fn percentile(values: &[f64], p: f64) -> Result<f64, En12299Error> {
    if !(0.0..=1.0).contains(&p) {
        return Err(En12299Error::InvalidFraction { p });
    }
    if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(En12299Error::NonFiniteValue { index, value });
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let last = sorted.len().checked_sub(1).ok_or(En12299Error::NoValues)?;
    let h = last as f64 * p;
    let below = (h.floor() as usize).min(last);
    let above = (below + 1).min(last);
    let (lo, hi) = (sorted[below], sorted[above]);
    Ok(lo + (h - below as f64) * (hi - lo))
}

/// One block's ∫ a_w² dt and Σ dt of one axis (None: no counted sample).
#[derive(Debug, Clone, Copy, PartialEq)]
struct BlockEnergy {
    square_time: f64,
    duration_s: f64,
}

/// One closed block, per axis.
#[derive(Debug, Clone, Copy)]
struct Block {
    longitudinal: Option<BlockEnergy>,
    lateral: Option<BlockEnergy>,
    vertical: Option<BlockEnergy>,
}

impl Block {
    fn get(&self, axis: Axis) -> Option<BlockEnergy> {
        match axis {
            Axis::Longitudinal => self.longitudinal,
            Axis::Lateral => self.lateral,
            Axis::Vertical => self.vertical,
        }
    }
}

/// The three weighted channels.
#[derive(Debug, Clone)]
struct Channels {
    longitudinal: Channel,
    lateral: Channel,
    vertical: Channel,
}

impl Channels {
    fn new(period_s: f64, gap_limit_s: f64) -> Result<Channels, MeterError> {
        let channel = |axis: Axis| {
            Channel::new(
                Quantity::Acceleration,
                axis.weighting(),
                false,
                period_s,
                gap_limit_s,
            )
        };
        Ok(Channels {
            longitudinal: channel(Axis::Longitudinal)?,
            lateral: channel(Axis::Lateral)?,
            vertical: channel(Axis::Vertical)?,
        })
    }

    fn get_mut(&mut self, axis: Axis) -> &mut Channel {
        match axis {
            Axis::Longitudinal => &mut self.longitudinal,
            Axis::Lateral => &mut self.lateral,
            Axis::Vertical => &mut self.vertical,
        }
    }

    /// The block's energies; the channels start an empty block.
    fn take_block(&mut self) -> Block {
        let mut energy = |axis: Axis| {
            self.get_mut(axis)
                .take_window()
                .metrics
                .map(|m| BlockEnergy {
                    square_time: m.weighted_rms * m.weighted_rms * m.duration_s,
                    duration_s: m.duration_s,
                })
        };
        Block {
            longitudinal: energy(Axis::Longitudinal),
            lateral: energy(Axis::Lateral),
            vertical: energy(Axis::Vertical),
        }
    }
}

/// One uninterrupted run of the stamps: its blocks and its zone so far.
#[derive(Debug, Clone)]
struct Run {
    start_s: f64,
    /// Blocks closed in the run.
    closed: u64,
    /// The last [`BLOCKS_PER_VALUE`] blocks.
    recent: VecDeque<Block>,
    zone_start_s: f64,
    zone: Vec<PerAxis>,
}

impl Run {
    fn new(start_s: f64) -> Run {
        Run {
            start_s,
            closed: 0,
            recent: VecDeque::with_capacity(BLOCKS_PER_VALUE + 1),
            zone_start_s: start_s,
            zone: Vec::with_capacity(VALUES_PER_ZONE),
        }
    }

    fn block_end_s(&self) -> f64 {
        self.start_s + (self.closed + 1) as f64 * READING_INTERVAL_S
    }
}

/// What the stamps did, over the meter's life.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct En12299Counts {
    pub accepted: u64,
    /// Duplicate, out-of-order or non-finite stamps.
    pub dropped: u64,
    pub gaps: u64,
    pub rate_changes: u64,
}

/// The readings and zones since the last [`En12299Meter::take_report`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct En12299Report {
    /// The filters' rate (None: not learnt, or refused).
    pub rate_hz: Option<f64>,
    /// The stamps' rate when the weightings cannot serve it.
    pub refused_rate_hz: Option<f64>,
    pub continuous: Vec<ContinuousComfort>,
    pub zones: Vec<Zone>,
    /// 5 s values in zones a run ended before they were complete (not reported), and in the
    /// current incomplete zone.
    pub incomplete_zone_values: usize,
    pub counts: En12299Counts,
}

/// The EN 12299 meter: samples in, continuous comfort every second and a mean comfort per zone.
#[derive(Debug, Clone)]
pub struct En12299Meter {
    stream: StreamConfig,
    time: TimeBase,
    buffer: Vec<LinearSample>,
    channels: Option<Channels>,
    rate_hz: Option<f64>,
    refused_rate_hz: Option<f64>,
    run: Option<Run>,
    continuous: Vec<ContinuousComfort>,
    zones: Vec<Zone>,
    zones_closed: u64,
    abandoned_values: usize,
    counts: En12299Counts,
}

impl En12299Meter {
    pub fn new(stream: StreamConfig) -> Result<En12299Meter, MeterError> {
        stream.validate()?;
        Ok(En12299Meter {
            stream,
            time: TimeBase::new(stream),
            buffer: Vec::new(),
            channels: None,
            rate_hz: None,
            refused_rate_hz: None,
            run: None,
            continuous: Vec::new(),
            zones: Vec::new(),
            zones_closed: 0,
            abandoned_values: 0,
            counts: En12299Counts::default(),
        })
    }

    /// A new gap limit, from the next sample on (the ISO 2631-1 meter's rule,
    /// [`super::Meter::set_gap_limit`]).
    pub fn set_gap_limit(&mut self, gap_limit_s: f64) -> Result<(), MeterError> {
        let stream = StreamConfig {
            gap_limit_s,
            ..self.stream
        };
        stream.validate()?;
        self.stream = stream;
        self.time.set_config(stream);
        if let Some(ch) = &mut self.channels {
            for axis in Axis::ALL {
                ch.get_mut(axis).set_gap_limit(gap_limit_s);
            }
        }
        Ok(())
    }

    /// Zones closed since the start (reported or not yet taken).
    pub fn zones_closed(&self) -> u64 {
        self.zones_closed
    }

    /// Takes one sample.
    pub fn push(&mut self, sample: LinearSample) {
        match self.time.check(sample.stamp_s) {
            Timing::Drop { .. } => self.counts.dropped += 1,
            Timing::Learning => self.buffer.push(sample),
            Timing::Learned { period_s } => {
                self.buffer.push(sample);
                self.start(period_s);
            }
            Timing::Advance { steps } => self.take(sample, steps),
            Timing::Retune { steps, period_s } => {
                let gap = self.stream.gap_limit_s;
                if let Some(ch) = &mut self.channels {
                    for axis in Axis::ALL {
                        // A fraction of a percent from a working design: kept if it failed.
                        let _ = ch.get_mut(axis).retune(period_s, gap);
                    }
                    self.rate_hz = Some(1.0 / period_s);
                }
                self.take(sample, steps);
            }
            Timing::Restart(restart) => self.restart(sample, restart),
        }
    }

    /// The rate is learnt: filters designed, the buffered samples replayed.
    fn start(&mut self, period_s: f64) {
        self.design(period_s);
        self.time.rewind();
        for sample in std::mem::take(&mut self.buffer) {
            if let Timing::Advance { steps } | Timing::Retune { steps, .. } =
                self.time.check(sample.stamp_s)
            {
                self.take(sample, steps);
            }
        }
    }

    fn design(&mut self, period_s: f64) {
        match Channels::new(period_s, self.stream.gap_limit_s) {
            Ok(ch) => {
                self.channels = Some(ch);
                self.rate_hz = Some(1.0 / period_s);
                self.refused_rate_hz = None;
            }
            Err(_) => {
                self.channels = None;
                self.rate_hz = None;
                self.refused_rate_hz = Some(1.0 / period_s);
            }
        }
    }

    fn restart(&mut self, sample: LinearSample, restart: Restart) {
        if self.time.period_s().is_none() {
            // A gap while learning: learn from this sample on.
            self.buffer.clear();
            self.buffer.push(sample);
            return;
        }
        self.end_run();
        match restart {
            Restart::Gap { .. } => {
                self.counts.gaps += 1;
                if let Some(ch) = &mut self.channels {
                    for axis in Axis::ALL {
                        ch.get_mut(axis).restart();
                    }
                }
            }
            Restart::RateChange { to_hz, .. } => {
                self.counts.rate_changes += 1;
                self.design(1.0 / to_hz);
            }
        }
        self.take(sample, 1);
    }

    /// The run ends: its incomplete block is dropped, its incomplete zone counted.
    fn end_run(&mut self) {
        if let Some(run) = self.run.take() {
            self.abandoned_values += run.zone.len();
        }
        if let Some(ch) = &mut self.channels {
            ch.take_block();
        }
    }

    fn take(&mut self, sample: LinearSample, steps: u64) {
        let Some(ch) = &mut self.channels else {
            return;
        };
        let t = sample.stamp_s;
        let run = self.run.get_or_insert_with(|| Run::new(t));
        while t >= run.block_end_s() {
            let block = ch.take_block();
            let end_s = run.block_end_s();
            run.closed += 1;
            run.recent.push_back(block);
            if run.recent.len() > BLOCKS_PER_VALUE {
                run.recent.pop_front();
            }
            if run.recent.len() < BLOCKS_PER_VALUE {
                continue;
            }
            let reading = ContinuousComfort {
                end_stamp_s: end_s,
                c_c_m_per_s2: PerAxis::from_fn(|axis| rms_of(&run.recent, axis)),
            };
            self.continuous.push(reading);
            if run.closed % BLOCKS_PER_VALUE as u64 != 0 {
                continue;
            }
            run.zone.push(reading.c_c_m_per_s2);
            if run.zone.len() == VALUES_PER_ZONE {
                self.zones
                    .push(Zone::of(run.zone_start_s, end_s, &run.zone));
                self.zones_closed += 1;
                run.zone.clear();
                run.zone_start_s = end_s;
            }
        }
        for axis in Axis::ALL {
            ch.get_mut(axis).step(steps, sample.value(axis), t);
        }
        self.counts.accepted += 1;
    }

    /// The readings and zones since the last call; the meter goes on.
    pub fn take_report(&mut self) -> En12299Report {
        let current = self.run.as_ref().map_or(0, |r| r.zone.len());
        En12299Report {
            rate_hz: self.rate_hz,
            refused_rate_hz: self.refused_rate_hz,
            continuous: std::mem::take(&mut self.continuous),
            zones: std::mem::take(&mut self.zones),
            incomplete_zone_values: self.abandoned_values + current,
            counts: self.counts,
        }
    }
}

/// √(Σ a_w² dt / Σ dt) of one axis over the blocks; None if any block lacks the axis.
fn rms_of(blocks: &VecDeque<Block>, axis: Axis) -> Option<f64> {
    let (mut square_time, mut duration) = (0.0, 0.0);
    for b in blocks {
        let e = b.get(axis)?;
        square_time += e.square_time;
        duration += e.duration_s;
    }
    (duration > 0.0).then(|| (square_time / duration).sqrt())
}

#[cfg(test)]
mod tests;
