//! Mean squares of a weighted signal at chosen frequencies (the wheel's harmonics k·f_w).
//!
//! The hook the defect alarm needs: per requested frequency f, the window's DFT coefficient
//! `X = Σ a_w[n]·e^{−j2πf·t_n}` over the counted samples, by a phasor that turns by e^{−j2πfT}
//! per step (a Goertzel-like cost of a few multiplications per sample) and is re-seeded from
//! the absolute time after a restart, so a gap does not scramble the phase. A sinusoid
//! A·sin(2πft) gives |X| → A·N/2, so the line's mean square is 2|X|²/N² (A²/2), with the
//! rectangular window's leakage from other frequencies (resolution 1/T).

use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// One line's mean square over the window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineMeanSquare {
    pub freq_hz: f64,
    /// (m/s²)² or (rad/s²)².
    pub mean_square: f64,
}

#[derive(Debug, Clone)]
struct Probe {
    freq_hz: f64,
    sum: Complex64,
    phasor: Complex64,
    turn: Complex64,
}

/// The probes of one axis.
#[derive(Debug, Clone, Default)]
pub struct LineProbes {
    probes: Vec<Probe>,
    count: u64,
}

impl LineProbes {
    /// Probes at `freqs_hz` for samples `period_s` apart, phases from `time_s`.
    pub fn new(freqs_hz: &[f64], period_s: f64, time_s: f64) -> LineProbes {
        let probes = freqs_hz
            .iter()
            .map(|&f| Probe {
                freq_hz: f,
                sum: Complex64::new(0.0, 0.0),
                phasor: Complex64::from_polar(1.0, -TAU * f * time_s),
                turn: Complex64::from_polar(1.0, -TAU * f * period_s),
            })
            .collect();
        LineProbes { probes, count: 0 }
    }

    /// New rate or new run: the turn per step and the phase at `time_s` anew, sums kept.
    pub fn reseed(&mut self, period_s: f64, time_s: f64) {
        for p in &mut self.probes {
            p.phasor = Complex64::from_polar(1.0, -TAU * p.freq_hz * time_s);
            p.turn = Complex64::from_polar(1.0, -TAU * p.freq_hz * period_s);
        }
    }

    /// A refined period: the turn per step anew, phases and sums kept.
    pub fn retune(&mut self, period_s: f64) {
        for p in &mut self.probes {
            p.turn = Complex64::from_polar(1.0, -TAU * p.freq_hz * period_s);
        }
    }

    /// A step that is not counted (bridged or seed samples): the phase moves on.
    #[inline]
    pub fn skip(&mut self) {
        for p in &mut self.probes {
            p.phasor *= p.turn;
        }
    }

    /// A counted sample.
    #[inline]
    pub fn push(&mut self, a_w: f64) {
        self.count += 1;
        for p in &mut self.probes {
            p.sum += p.phasor * a_w;
            p.phasor *= p.turn;
        }
    }

    /// The window's line mean squares (empty without samples), and a fresh window.
    pub fn take(&mut self) -> Vec<LineMeanSquare> {
        let n = self.count as f64;
        self.count = 0;
        self.probes
            .iter_mut()
            .filter_map(|p| {
                let sum = std::mem::replace(&mut p.sum, Complex64::new(0.0, 0.0));
                // Rounding shrinks or grows |phasor| slowly; once per window it is set back to 1.
                p.phasor /= p.phasor.norm();
                (n > 0.0).then(|| LineMeanSquare {
                    freq_hz: p.freq_hz,
                    mean_square: 2.0 * sum.norm_sqr() / (n * n),
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two sinusoids over whole periods of both: each probe sees its own line exactly (the
    /// other falls on a zero of the rectangular window's kernel), to rounding.
    #[test]
    fn probes_read_each_line_mean_square() {
        let (rate, t) = (200.0, 10.0);
        let mut probes = LineProbes::new(&[3.0, 7.5, 12.0], 1.0 / rate, 0.0);
        for i in 0..(rate * t) as usize {
            let s = i as f64 / rate;
            probes.push(0.4 * (TAU * 3.0 * s).sin() + 0.1 * (TAU * 7.5 * s + 1.0).cos());
        }
        let lines = probes.take();
        let expected = [0.08, 0.005, 0.0];
        for (line, e) in lines.iter().zip(expected) {
            assert!((line.mean_square - e).abs() < 1e-12, "{line:?} vs {e}");
        }
        assert!(probes.take().is_empty());
    }
}
