//! The track part of a synthetic record: a stationary Gaussian process per segment, made by
//! one inverse FFT of random Fourier coefficients (filtered white noise in the frequency
//! domain).
//!
//! A segment of N samples at rate f_s is one period T = N/f_s; its Fourier lines sit at
//! f_k = k/T. Per line in the synthesised band two independent unit complex normals ξ_1, ξ_2
//! (E|ξ|² = 1) drive the model's two rail-factor gains ([`crate::response::TrackGains`]):
//! X_ok = √(2Δf)·(G_o1 ξ_1 + G_o2 ξ_2), so E|X_ok|²/2 = S_o(f_k)·Δf and the record's mean
//! square is the PSD's integral on the 1/T grid; all channels (the floor's three and the bogie
//! IMUs' when asked) share the ξ, so their cross-spectra are the model's too. |X| is then Rayleigh and its phase uniform: the
//! "random-phase sum of cosines", evaluated for all N samples by one FFT instead of N·K
//! cosines. Exact transfer functions at every f_k (not an interpolation of the prediction's
//! grid), so the synthesised spectrum is the model's at that resolution. Roll and pitch are
//! rates: X/(iω). Each site's gains are their own product, so a site's samples do not depend
//! on which other sites are synthesised.

use super::SynthError;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::response::ImuSite;
use num_complex::Complex64;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// The frequencies synthesised (Hz): the analysis band, its top cut below Nyquist.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SynthBand {
    pub low_hz: f64,
    pub high_hz: f64,
}

/// One segment's track part: one period of each site's three channels, in the order of the
/// sites asked.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Periodic {
    pub sites: Vec<[Vec<f64>; 3]>,
}

/// The Fourier line indices k of an N-sample period inside `band` (k = 0 and Nyquist left out:
/// a mean, and a line whose mean square is not |X|²/2).
fn line_indices(n: usize, rate_hz: f64, band: SynthBand) -> std::ops::Range<usize> {
    let df = rate_hz / n as f64;
    let first = ((band.low_hz / df).ceil() as usize).max(1);
    let last = ((band.high_hz / df).floor() as usize).min(n.saturating_sub(1) / 2);
    first..(last + 1).max(first)
}

/// A unit complex normal, E|ξ|² = 1.
fn unit_complex_normal(rng: &mut ChaCha8Rng) -> Complex64 {
    let re: f64 = rng.sample(StandardNormal);
    let im: f64 = rng.sample(StandardNormal);
    Complex64::new(re, im) * std::f64::consts::FRAC_1_SQRT_2
}

/// The track part of N samples at `op` for each of `sites`.
pub(super) fn synthesise(
    evaluator: &mut Evaluator,
    op: OperatingPoint,
    n: usize,
    rate_hz: f64,
    band: SynthBand,
    sites: &[ImuSite],
    rng: &mut ChaCha8Rng,
) -> Result<Periodic, SynthError> {
    let lines = line_indices(n, rate_hz, band);
    let df = rate_hz / n as f64;
    let freqs: Vec<f64> = lines.clone().map(|k| k as f64 * df).collect();
    let track = evaluator.track().clone();
    let speed = evaluator.track_speed(op.speed_m_per_s);
    let response = evaluator.response_model(op.load_fraction)?;
    // One product per site: a batch of another width could round differently.
    let gains: Vec<_> = sites
        .iter()
        .map(|site| {
            let outputs = response.imu_outputs(&site.channels());
            response.track_gains_of(&track, speed, &freqs, &outputs)
        })
        .collect();
    let zero = Complex64::new(0.0, 0.0);
    let mut spectra: Vec<[Vec<Complex64>; 3]> = sites
        .iter()
        .map(|_| std::array::from_fn(|_| vec![zero; n]))
        .collect();
    let scale = (2.0 * df).sqrt();
    for (i, k) in lines.enumerate() {
        let (xi1, xi2) = (unit_complex_normal(rng), unit_complex_normal(rng));
        for ((site, gains), spectra) in sites.iter().zip(&gains).zip(spectra.iter_mut()) {
            for ((channel, gains), spectrum) in site.channels().iter().zip(gains).zip(spectra) {
                let g = gains[i];
                let x = (g.first * xi1 + g.second * xi2) * scale;
                spectrum[k] = channel.measured(x, freqs[i]);
            }
        }
    }
    let mut planner = FftPlanner::<f64>::new();
    let sites = spectra
        .into_iter()
        .map(|site| {
            site.map(|mut spectrum| {
                if n > 0 {
                    planner.plan_fft_inverse(n).process(&mut spectrum);
                }
                spectrum.into_iter().map(|x| x.re).collect()
            })
        })
        .collect();
    Ok(Periodic { sites })
}

/// Writes `part` at `start`; over the first `fade` samples it takes over from the previous
/// segment's continuation (its period repeated) with power-complementary weights cos and sin
/// of πu/2, so that two independent processes of equal variance keep that variance across the
/// join.
pub(super) fn place(
    sites: &mut [[Vec<f64>; 3]],
    start: usize,
    part: &Periodic,
    previous: Option<&Periodic>,
    fade: usize,
) {
    for (s, channels) in sites.iter_mut().enumerate() {
        for (c, out) in channels.iter_mut().enumerate() {
            let samples = &part.sites[s][c];
            out[start..start + samples.len()].copy_from_slice(samples);
            let Some(previous) = previous.map(|p| &p.sites[s][c]) else {
                continue;
            };
            if previous.is_empty() {
                continue;
            }
            for m in 0..fade.min(samples.len()) {
                let u = (m as f64 + 0.5) / fade as f64;
                let (w_old, w_new) = ((0.5 * PI * u).cos(), (0.5 * PI * u).sin());
                out[start + m] = w_old * previous[m % previous.len()] + w_new * samples[m];
            }
        }
    }
}
