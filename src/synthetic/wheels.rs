//! The wheel lines of a synthetic record, with each wheel's angle drifting as a tyre of its own
//! rolling radius turns.
//!
//! Drift model: wheel j rolls on radius r_j = r·(1 + ε_j), ε_j ~ N(0, σ²) drawn once per record
//! ([`super::SynthSpec::radius_spread`]); its angle is Θ_j(t) = Θ_j0 + ∫ v(t)/r_j dt with
//! Θ_j0 ~ U[0, 2π). Harmonic k of wheel j is Re(c_jk·e^{ikΘ_j(t)}), c_jk its own complex
//! response at k·f_w ([`crate::response::WheelLineTerms`]), so it sits at k·f_w/(1 + ε_j) and
//! two wheels' phases slip by 2π·k·f_w·(ε_l − ε_j) per second (to first order in ε). The
//! mean square of a record of length T is then Σ_j |c_jk|²/2 (the model's independent-angle
//! expectation) plus cross terms Re(c_jk c̄_lk·⟨e^{ik(Θ_j − Θ_l)}⟩) whose time average shrinks
//! as 1/(Δω·T). The response is taken at the nominal k·f_w: the shift, |ε| ≲ 1 %, is well
//! inside the half-power width of the car's modes (ζ ≥ 1 %). With `phases: given` or
//! `aligned` the wheels keep the configured angles and no drift (the model's coherent sum).

use super::track::{is_rate, SynthBand};
use super::{History, SynthError, CHANNELS};
use crate::evaluate::Evaluator;
use crate::model::N_WHEEL;
use crate::params::WheelPhases;
use crate::response::WheelLineTerms;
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

    /// dΘ_j/dt (rad/s) at wheel frequency f_w.
    fn angular_speeds(&self, wheel_frequency_hz: f64) -> [f64; N_WHEEL] {
        self.radius_offset
            .map(|e| 2.0 * PI * wheel_frequency_hz / (1.0 + e))
    }
}

/// One segment's lines per channel, rate channels already divided by iω.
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
    ) -> Result<SegmentLines, SynthError> {
        let lines = evaluator.wheels().lines(speed_m_per_s, band.high_hz);
        let mut channels = evaluator
            .response_model(load_fraction)?
            .wheel_line_terms(&lines, &CHANNELS);
        for (c, terms) in channels.iter_mut().enumerate() {
            if is_rate(c) {
                for t in terms.iter_mut() {
                    let iw = Complex64::new(0.0, 2.0 * PI * t.freq_hz);
                    t.each_wheel = t.each_wheel.map(|x| x / iw);
                }
            }
        }
        let highest_harmonic = lines.iter().map(|l| l.harmonic).max().unwrap_or(0);
        Ok(SegmentLines {
            channels,
            highest_harmonic,
        })
    }

    /// The lines' value on each channel with the wheels at angles whose harmonic powers are
    /// `powers[j][k]` = e^{ikΘ_j}.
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

/// Adds the wheel lines of every segment to `channels`, angles continuous across segments, the
/// line amplitudes blended linearly over the first `fade` samples of each later segment.
#[allow(clippy::too_many_arguments)]
pub(super) fn add_lines(
    evaluator: &mut Evaluator,
    history: &History,
    counts: &[usize],
    rate_hz: f64,
    band: SynthBand,
    drift: &WheelDrift,
    fade: usize,
    channels: &mut [Vec<f64>; 3],
) -> Result<(), SynthError> {
    let dt = 1.0 / rate_hz;
    let mut angle = drift.start_angle_rad;
    let mut start = 0;
    let mut previous: Option<SegmentLines> = None;
    for (segment, &n) in history.segments().iter().zip(counts) {
        let op = segment.operating_point;
        let lines = SegmentLines::at(evaluator, op.speed_m_per_s, op.load_fraction, band)?;
        let speeds = drift.angular_speeds(evaluator.wheels().wheel_frequency_hz(op.speed_m_per_s));
        let top = lines
            .highest_harmonic
            .max(previous.as_ref().map_or(0, |p| p.highest_harmonic));
        let mut powers = vec![[Complex64::new(1.0, 0.0); N_WHEEL]; top + 1];
        for m in 0..n {
            let t = m as f64 * dt;
            for j in 0..N_WHEEL {
                let z = Complex64::from_polar(1.0, angle[j] + speeds[j] * t);
                for k in 1..=top {
                    powers[k][j] = powers[k - 1][j] * z;
                }
            }
            let blend = previous
                .as_ref()
                .filter(|_| m < fade)
                .map(|p| (p, (m as f64 + 0.5) / fade as f64));
            for (c, out) in channels.iter_mut().enumerate() {
                let now = lines.value(c, &powers);
                out[start + m] += match blend {
                    Some((p, u)) => (1.0 - u) * p.value(c, &powers) + u * now,
                    None => now,
                };
            }
        }
        for j in 0..N_WHEEL {
            angle[j] = (angle[j] + speeds[j] * n as f64 * dt).rem_euclid(2.0 * PI);
        }
        start += n;
        previous = Some(lines);
    }
    Ok(())
}
