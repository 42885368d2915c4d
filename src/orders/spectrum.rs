//! Zoom order spectra: a sequence of one value per revolution (a channel's y_ckm, or the
//! tyre estimator's matched sums) transformed to the order offsets δ around its harmonic.
//!
//! Z(δ) = Σ_m z_m·e^{−i2πδ(m − m₀)} over the revolutions of one piece, missing revolutions
//! zero, evaluated by one zero-padded FFT on the grid δ_j = j/N (N ≥ `oversample` × the
//! piece's length, a power of two) and cut to |δ| ≤ `max_offset`. A line z_m = a·e^{i2πδ₀m}
//! gives |Z(δ₀)| = M·|a| over M revolutions, its main lobe 2/M wide.

use num_complex::Complex64;
use rustfft::FftPlanner;

/// Longest piece transformed (revolutions): 2²⁰ × the oversampling bounds the FFT's scratch.
pub const MAX_REVOLUTIONS: u64 = 1 << 20;

/// A spectrum on the offsets `offset(j)` = (j − centre)·step, j = 0..len.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoomSpectrum {
    /// Grid step in order (1/N).
    pub step: f64,
    /// Index of δ = 0 in `values`.
    pub centre: usize,
    /// m₀, the revolution the phases refer to.
    pub first_index: u64,
    pub values: Vec<Complex64>,
}

impl ZoomSpectrum {
    /// δ of bin `j`.
    pub fn offset(&self, j: usize) -> f64 {
        (j as f64 - self.centre as f64) * self.step
    }

    /// The bin nearest `offset`, if on the grid.
    pub fn bin(&self, offset: f64) -> Option<usize> {
        let j = (offset / self.step).round() + self.centre as f64;
        (j >= 0.0 && (j as usize) < self.values.len()).then_some(j as usize)
    }
}

/// The FFT length for pieces of up to `revolutions` at `oversample`, or `None` beyond
/// [`MAX_REVOLUTIONS`].
pub fn fft_length(revolutions: u64, oversample: usize) -> Option<usize> {
    (revolutions <= MAX_REVOLUTIONS)
        .then(|| ((revolutions.max(1) as usize) * oversample.max(1)).next_power_of_two())
}

/// The zoom spectrum of `(m, z_m)` pairs (m increasing) on an `n`-point grid, or `None` when
/// empty or longer than `n`.
pub fn zoom(sequence: &[(u64, Complex64)], max_offset: f64, n: usize) -> Option<ZoomSpectrum> {
    let (&(first, _), &(last, _)) = (sequence.first()?, sequence.last()?);
    let length = last.checked_sub(first)? + 1;
    if length as usize > n || n < 4 {
        return None;
    }
    let mut buffer = vec![Complex64::new(0.0, 0.0); n];
    for &(m, z) in sequence {
        buffer[(m - first) as usize] += z;
    }
    FftPlanner::<f64>::new()
        .plan_fft_forward(n)
        .process(&mut buffer);
    let half = ((max_offset * n as f64).floor() as usize).min(n / 2 - 1);
    let values = (0..=2 * half).map(|j| buffer[(j + n - half) % n]).collect();
    Some(ZoomSpectrum {
        step: 1.0 / n as f64,
        centre: half,
        first_index: first,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_line_peaks_at_its_offset_with_m_times_its_amplitude() {
        let (delta, a) = (0.0123, Complex64::from_polar(0.7, 0.4));
        let seq: Vec<_> = (100..1100u64)
            .map(|m| {
                (
                    m,
                    a * Complex64::from_polar(1.0, 2.0 * PI * delta * m as f64),
                )
            })
            .collect();
        let z = zoom(&seq, 0.03, fft_length(1000, 8).expect("length")).expect("spectrum");
        let (j, peak) = z
            .values
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.norm().total_cmp(&y.1.norm()))
            .expect("bins");
        assert!(
            (z.offset(j) - delta).abs() <= 0.5 * z.step,
            "{}",
            z.offset(j)
        );
        // Within half a bin of an 8× oversampled grid the main lobe is down < 0.7 %.
        assert!(
            (peak.norm() / (1000.0 * 0.7) - 1.0).abs() < 0.007,
            "{}",
            peak.norm()
        );
        assert!(z.offset(0) >= -0.03 && z.offset(z.values.len() - 1) <= 0.03);
    }
}
