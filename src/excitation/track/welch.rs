//! Welch estimation of a measured profile's spectra: each rail's PSD and the left-right
//! coherency, on the profile resampled to the configured step ([`MeasuredTrack`]).

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::profile::check_finite;
use super::{Profile, Result, TabulatedPsd, TrackError};
use crate::params::{WelchOptions, Window};

impl Window {
    /// The `len` window coefficients `w[i]`, `i = 0..len` (periodic: `cos(2πi/len)`).
    pub fn coefficients(self, len: usize) -> Vec<f64> {
        let phase = |i: usize| (2.0 * std::f64::consts::PI * i as f64 / len as f64).cos();
        (0..len)
            .map(|i| match self {
                Window::Hann => 0.5 - 0.5 * phase(i),
                Window::Hamming => 0.54 - 0.46 * phase(i),
                Window::Rectangular => 1.0,
            })
            .collect()
    }
}

impl WelchOptions {
    /// Checks `dx_m > 0`, `nfft ≥ 2`, `overlap ∈ [0, 1)`.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: f64, requirement| {
            Err(TrackError::InvalidParameter {
                name: name.into(),
                value,
                requirement,
            })
        };
        if !(self.dx_m > 0.0 && self.dx_m.is_finite()) {
            return bad("track.welch.dx_m", self.dx_m, "finite and > 0");
        }
        if self.nfft < 2 {
            return bad("track.welch.nfft", self.nfft as f64, "at least 2");
        }
        if !(0.0..1.0).contains(&self.overlap) {
            return bad("track.welch.overlap", self.overlap, "in [0, 1)");
        }
        Ok(())
    }

    /// Samples between segment starts: `round(nfft·(1 − overlap))`, at least 1.
    pub fn hop(&self) -> usize {
        ((self.nfft as f64 * (1.0 - self.overlap)).round() as usize).max(1)
    }
}

/// Segment bookkeeping and FFT plan of one Welch estimate.
struct WelchPlan {
    nfft: usize,
    hop: usize,
    detrend: bool,
    window: Vec<f64>,
    window_power: f64,
    fft: Arc<dyn Fft<f64>>,
}

impl WelchPlan {
    fn new(opts: &WelchOptions) -> Result<Self> {
        opts.validate()?;
        let window = opts.window.coefficients(opts.nfft);
        let window_power = window.iter().map(|w| w * w).sum();
        let fft = FftPlanner::new().plan_fft_forward(opts.nfft);
        Ok(WelchPlan {
            nfft: opts.nfft,
            hop: opts.hop(),
            detrend: opts.detrend,
            window,
            window_power,
            fft,
        })
    }

    fn segment_starts(&self, len: usize) -> impl Iterator<Item = usize> + '_ {
        (0..len)
            .step_by(self.hop)
            .take_while(move |start| start + self.nfft <= len)
    }

    /// Windowed (and optionally mean-removed) FFT of one segment.
    fn spectrum(&self, segment: &[f64]) -> Vec<Complex64> {
        let mean = if self.detrend {
            segment.iter().sum::<f64>() / segment.len() as f64
        } else {
            0.0
        };
        let mut buffer: Vec<Complex64> = segment
            .iter()
            .zip(&self.window)
            .map(|(x, w)| Complex64::new((x - mean) * w, 0.0))
            .collect();
        self.fft.process(&mut buffer);
        buffer
    }

    /// Positive-frequency bins kept: `k = 1..=nfft/2` (DC dropped).
    fn bins(&self) -> std::ops::RangeInclusive<usize> {
        1..=self.nfft / 2
    }

    /// One-sided density scale `c·Δx/Σw²` (c = 2, or 1 at the Nyquist bin): then `∫ S dn = variance`.
    fn density_scale(&self, k: usize, dx_m: f64) -> f64 {
        let one_sided = if 2 * k == self.nfft { 1.0 } else { 2.0 };
        one_sided * dx_m / self.window_power
    }

    fn frequencies(&self, dx_m: f64) -> Vec<f64> {
        self.bins()
            .map(|k| k as f64 / (self.nfft as f64 * dx_m))
            .collect()
    }

    /// Segment-averaged one-sided cross-spectral density `⟨X_k Y_k*⟩·scale` for the kept bins.
    fn averaged_cross_density(&self, x: &[f64], y: &[f64], dx_m: f64) -> Vec<Complex64> {
        let mut sum = vec![Complex64::new(0.0, 0.0); self.nfft / 2];
        let mut segments = 0usize;
        for start in self.segment_starts(x.len()) {
            let range = start..start + self.nfft;
            let (sx, sy) = (self.spectrum(&x[range.clone()]), self.spectrum(&y[range]));
            for (acc, k) in sum.iter_mut().zip(self.bins()) {
                *acc += sx[k] * sy[k].conj();
            }
            segments += 1;
        }
        let count = segments.max(1) as f64;
        sum.iter()
            .zip(self.bins())
            .map(|(s, k)| s * (self.density_scale(k, dx_m) / count))
            .collect()
    }
}

fn check_welch_input(samples: &[f64], nfft: usize) -> Result<()> {
    check_finite("samples", samples)?;
    if samples.len() < nfft {
        return Err(TrackError::TooShortForWelch {
            samples: samples.len(),
            nfft,
        });
    }
    Ok(())
}

/// One-sided spatial PSD (m³) of uniformly spaced `samples` (spacing `dx_m`) by Welch's method.
///
/// Segments of `opts.nfft` samples, hop `opts.hop()`, mean removed if `opts.detrend`, windowed;
/// `S(n_k) = 2Δx·⟨|X_k|²⟩/Σw²` at `n_k = k/(nfft·Δx)`, `k = 1..=nfft/2` (factor 1 at Nyquist),
/// so that `Σ S Δn` equals the variance. The DC bin is dropped. `opts.dx_m` is not used here
/// (it is the resampling step of [`MeasuredTrack::from_profile`]); `dx_m` is the samples' spacing.
pub fn welch_psd(samples: &[f64], dx_m: f64, opts: &WelchOptions) -> Result<TabulatedPsd> {
    let opts_here = WelchOptions { dx_m, ..*opts };
    let plan = WelchPlan::new(&opts_here)?;
    check_welch_input(samples, plan.nfft)?;
    let density = plan.averaged_cross_density(samples, samples, dx_m);
    let s_m3 = density.iter().map(|c| c.re.max(0.0)).collect();
    TabulatedPsd::new(plan.frequencies(dx_m), s_m3, opts.extrapolation)
}

/// Measured complex coherency `S_lr/√(S_l S_r)` of the two rails (informational: the model uses
/// the configured ρ; its real part is the estimate of ρ).
#[derive(Debug, Clone, PartialEq)]
pub struct Coherency {
    pub n_cyc_per_m: Vec<f64>,
    pub value: Vec<Complex64>,
}

impl Coherency {
    /// Mean real part over the bins in `[n_lo, n_hi]`; `None` if the band holds no bin.
    pub fn mean_real_in_band(&self, n_lo: f64, n_hi: f64) -> Option<f64> {
        let in_band: Vec<f64> = self
            .n_cyc_per_m
            .iter()
            .zip(&self.value)
            .filter(|(n, _)| (n_lo..=n_hi).contains(*n))
            .map(|(_, c)| c.re)
            .collect();
        (!in_band.is_empty()).then(|| in_band.iter().sum::<f64>() / in_band.len() as f64)
    }
}

/// Left and right rail spectra estimated from a measured profile.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredTrack {
    pub left: TabulatedPsd,
    pub right: TabulatedPsd,
    /// Left/right coherency per Welch bin (always filled by [`MeasuredTrack::from_profile`]).
    pub coherence: Option<Coherency>,
}

impl MeasuredTrack {
    /// Resamples the profile to `opts.dx_m`, then Welch-estimates each rail and their coherency.
    pub fn from_profile(profile: &Profile, opts: &WelchOptions) -> Result<Self> {
        let plan = WelchPlan::new(opts)?;
        let uniform = profile.resample(opts.dx_m)?;
        check_welch_input(&uniform.left_m, plan.nfft)?;
        let left = welch_psd(&uniform.left_m, opts.dx_m, opts)?;
        let right = welch_psd(&uniform.right_m, opts.dx_m, opts)?;
        let cross = plan.averaged_cross_density(&uniform.left_m, &uniform.right_m, opts.dx_m);
        let coherence = Some(coherency(&left, &right, &cross));
        Ok(MeasuredTrack {
            left,
            right,
            coherence,
        })
    }
}

fn coherency(left: &TabulatedPsd, right: &TabulatedPsd, cross: &[Complex64]) -> Coherency {
    let value = cross
        .iter()
        .zip(left.s_m3().iter().zip(right.s_m3()))
        .map(|(c, (l, r))| {
            let norm = (l * r).sqrt();
            if norm > 0.0 {
                c / norm
            } else {
                Complex64::new(0.0, 0.0)
            }
        })
        .collect();
    Coherency {
        n_cyc_per_m: left.n_cyc_per_m().to_vec(),
        value,
    }
}
