//! The wheel lines of a synthetic record, with each wheel's angle drifting as a tyre of its own
//! rolling radius turns.
//!
//! Drift model: wheel j rolls on radius r_j = r·(1 + ε_j), ε_j ~ N(0, σ²) drawn once per record
//! ([`super::SynthSpec::radius_spread`]), r the nominal radius of f_w = v/(2πr); its angle is
//! Θ_j(t) = Θ_j0 + D(t)/r_j with Θ_j0 ~ U[0, 2π) and D(t) the distance run as the order tracker
//! reads it from the record's own speed samples ([`super::Record::inputs`], at
//! [`super::SynthSpec::input_rate_hz`]): [`crate::orders::SpeedTrace`], straight lines between
//! samples integrated exactly. Within a segment the samples are constant and D grows as v·t;
//! across a speed step the line between the last old and the first new sample is what the bag's
//! reader sees, and so what the angles follow. Harmonic k of wheel j is Re(c_jk·e^{ikΘ_j(t)}),
//! c_jk its own complex response at the segment's k·f_w ([`crate::response::WheelLineTerms`]),
//! so it sits at k·f_w/(1 + ε_j) and two wheels' phases slip by 2π·k·f_w·(ε_l − ε_j) per second
//! (to first order in ε). The mean square of a record of length T is then Σ_j |c_jk|²/2 (the
//! model's independent-angle expectation) plus cross terms Re(c_jk c̄_lk·⟨e^{ik(Θ_j − Θ_l)}⟩)
//! whose time average shrinks as 1/(Δω·T). The response is taken at the nominal k·f_w: the
//! shift, |ε| ≲ 1 %, is well inside the half-power width of the car's modes (ζ ≥ 1 %). With
//! `phases: given` or `aligned` the wheels keep the configured angles and no drift (the
//! model's coherent sum). Every IMU channel asked (floor, bogies) sees the same angles.

use super::track::SynthBand;
use super::{History, SynthError};
use crate::evaluate::Evaluator;
use crate::model::N_WHEEL;
use crate::orders::SpeedTrace;
use crate::params::WheelPhases;
use crate::response::{ImuChannel, ImuSite, WheelLineTerms};
use num_complex::Complex64;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::f64::consts::PI;

/// The wheels' drawn radius offsets and start angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelDrift {
    /// ε_j = Δr_j/r of each wheel.
    pub radius_offset: [f64; N_WHEEL],
    /// Θ_j0 (rad).
    pub start_angle_rad: [f64; N_WHEEL],
}

impl WheelDrift {
    /// Draws ε_j ~ N(0, spread²) and Θ_j0 ~ U[0, 2π) for independent angles; zeros for given
    /// or aligned ones.
    pub(super) fn draw(rng: &mut ChaCha8Rng, spread: f64, phases: WheelPhases) -> WheelDrift {
        let radius_offset = std::array::from_fn(|_| spread * rng.sample::<f64, _>(StandardNormal));
        let start_angle_rad = std::array::from_fn(|_| 2.0 * PI * rng.random::<f64>());
        match phases {
            WheelPhases::Independent => WheelDrift {
                radius_offset,
                start_angle_rad,
            },
            WheelPhases::Given | WheelPhases::Aligned => WheelDrift {
                radius_offset: [0.0; N_WHEEL],
                start_angle_rad: [0.0; N_WHEEL],
            },
        }
    }

    /// Θ_j after a distance `distance_m` on nominal radius `radius_m` (rad).
    fn angles(&self, distance_m: f64, radius_m: f64) -> [f64; N_WHEEL] {
        std::array::from_fn(|j| {
            self.start_angle_rad[j] + distance_m / (radius_m * (1.0 + self.radius_offset[j]))
        })
    }
}

/// One segment's lines per channel (the sites' channels in order), rate channels already
/// divided by iω.
struct SegmentLines {
    channels: Vec<Vec<WheelLineTerms>>,
    highest_harmonic: usize,
}

impl SegmentLines {
    fn at(
        evaluator: &mut Evaluator,
        speed_m_per_s: f64,
        load_fraction: f64,
        band: SynthBand,
        sites: &[ImuSite],
    ) -> Result<SegmentLines, SynthError> {
        let lines = evaluator.wheels().lines(speed_m_per_s, band.high_hz);
        let response = evaluator.response_model(load_fraction)?;
        let channels: Vec<ImuChannel> = sites.iter().flat_map(|s| s.channels()).collect();
        let mut terms = response.wheel_line_terms_of(&lines, &response.imu_outputs(&channels));
        for (channel, terms) in channels.iter().zip(terms.iter_mut()) {
            for t in terms.iter_mut() {
                t.each_wheel = t.each_wheel.map(|x| channel.measured(x, t.freq_hz));
            }
        }
        let highest_harmonic = lines.iter().map(|l| l.harmonic).max().unwrap_or(0);
        Ok(SegmentLines {
            channels: terms,
            highest_harmonic,
        })
    }

    /// The lines' value on channel `c` with the wheels at angles whose harmonic powers are
    /// `powers[k][j]` = e^{ikΘ_j}.
    fn value(&self, c: usize, powers: &[[Complex64; N_WHEEL]]) -> f64 {
        self.channels[c]
            .iter()
            .map(|t| {
                let p = &powers[t.harmonic];
                (0..N_WHEEL)
                    .map(|j| (t.each_wheel[j] * p[j]).re)
                    .sum::<f64>()
            })
            .sum()
    }
}

/// How the lines are laid down: the record's timing, the angles' inputs, the sites.
pub(super) struct LinePlan<'a> {
    pub counts: &'a [usize],
    pub rate_hz: f64,
    pub band: SynthBand,
    pub drift: &'a WheelDrift,
    /// The distance run, from the record's speed samples.
    pub trace: &'a SpeedTrace,
    pub fade: usize,
    pub sites: &'a [ImuSite],
}

/// Adds the wheel lines of every segment to each site's channels, the angles from the distance
/// run, the line amplitudes blended linearly over the first `fade` samples of each later
/// segment.
pub(super) fn add_lines(
    evaluator: &mut Evaluator,
    history: &History,
    plan: &LinePlan<'_>,
    sites: &mut [[Vec<f64>; 3]],
) -> Result<(), SynthError> {
    let radius_m = evaluator.wheels().radius_m();
    let mut start = 0;
    let mut previous: Option<SegmentLines> = None;
    for (segment, &n) in history.segments().iter().zip(plan.counts) {
        let op = segment.operating_point;
        let lines = SegmentLines::at(
            evaluator,
            op.speed_m_per_s,
            op.load_fraction,
            plan.band,
            plan.sites,
        )?;
        let top = lines
            .highest_harmonic
            .max(previous.as_ref().map_or(0, |p| p.highest_harmonic));
        let mut powers = vec![[Complex64::new(1.0, 0.0); N_WHEEL]; top + 1];
        for m in 0..n {
            let t = (start + m) as f64 / plan.rate_hz;
            let angle = plan.drift.angles(plan.trace.distance_m(t), radius_m);
            for j in 0..N_WHEEL {
                let z = Complex64::from_polar(1.0, angle[j]);
                for k in 1..=top {
                    powers[k][j] = powers[k - 1][j] * z;
                }
            }
            let blend = previous
                .as_ref()
                .filter(|_| m < plan.fade)
                .map(|p| (p, (m as f64 + 0.5) / plan.fade as f64));
            let channels = sites.iter_mut().flat_map(|s| s.iter_mut());
            for (c, out) in channels.enumerate() {
                let now = lines.value(c, &powers);
                out[start + m] += match blend {
                    Some((p, u)) => (1.0 - u) * p.value(c, &powers) + u * now,
                    None => now,
                };
            }
        }
        start += n;
        previous = Some(lines);
    }
    Ok(())
}
