//! The response in the form a time-domain synthesis needs: the track part as the gains of two
//! independent unit processes at any frequencies, and each wheel's own complex response per
//! wheel line, before an angle model combines the wheels.
//!
//! Same factorisation as [`ResponseModel::track_psd`]: the 8 wheel inputs are the two rail
//! factors b_r (`rail_cholesky_factors`) delayed per axle, so the output's spectrum is
//! S_o(f) = Σ_r |G_or(f)|² with G_or = Σ_j A_oj(f)·b_r[side j]·e^{iωx_j/v}. Driving G_o1 and
//! G_o2 with two independent unit complex Gaussians per frequency gives every output its PSD
//! and the outputs among themselves the model's cross-spectra.
//!
//! Both take any displacement outputs (`..._of`: an IMU's channels, [`super::ImuChannel`]);
//! the [`Output`] forms are those with the report's outputs.

use super::{axle_terms, AxleDelays, Output, ResponseModel};
use crate::excitation::track::{rail_cholesky_factors, TrackSpectrum};
use crate::excitation::wheel::WheelLine;
use crate::modal::{ModalOutput, EACH_WHEEL};
use crate::model::N_WHEEL;
use num_complex::Complex64;

/// Frequencies per transfer-function product: bounds the product's scratch to a few MB
/// whatever the record length.
const CHUNK: usize = 4096;

/// One output's gains at one frequency from the two unit rail processes, (m/s² or rad/s²)
/// per √Hz of unit white input: S_o(f) = |first|² + |second|².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackGains {
    /// Gain of rail factor 1 (both rails, the coherent part).
    pub first: Complex64,
    /// Gain of rail factor 2 (left rail only, the incoherent part).
    pub second: Complex64,
}

impl TrackGains {
    /// The one-sided PSD these gains give, |first|² + |second|².
    pub fn psd(&self) -> f64 {
        self.first.norm_sqr() + self.second.norm_sqr()
    }
}

/// One wheel line's complex acceleration amplitude at an output from each wheel alone, with
/// the wheel at angle 0 (its defect's own phase included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelLineTerms {
    pub harmonic: usize,
    pub freq_hz: f64,
    /// Complex peak acceleration of each wheel's part (m/s² or rad/s²).
    pub each_wheel: [Complex64; N_WHEEL],
}

impl ResponseModel {
    /// Track gains `[output][frequency]` of `outputs` at `freqs_hz` and speed v (all zero when
    /// standing), for the track spectrum `track`.
    pub fn track_gains(
        &self,
        track: &TrackSpectrum,
        speed_m_per_s: f64,
        freqs_hz: &[f64],
        outputs: &[Output],
    ) -> Vec<Vec<TrackGains>> {
        let modal_outputs: Vec<ModalOutput> = outputs
            .iter()
            .map(|o| self.outputs[o.index()].clone())
            .collect();
        self.track_gains_of(track, speed_m_per_s, freqs_hz, &modal_outputs)
    }

    /// [`track_gains`](Self::track_gains) of any displacement outputs (an IMU's channels:
    /// [`ResponseModel::imu_outputs`]), accelerations per √Hz of unit white input.
    pub fn track_gains_of(
        &self,
        track: &TrackSpectrum,
        speed_m_per_s: f64,
        freqs_hz: &[f64],
        outputs: &[ModalOutput],
    ) -> Vec<Vec<TrackGains>> {
        let zero = TrackGains {
            first: Complex64::new(0.0, 0.0),
            second: Complex64::new(0.0, 0.0),
        };
        let mut out: Vec<Vec<TrackGains>> = outputs
            .iter()
            .map(|_| Vec::with_capacity(freqs_hz.len()))
            .collect();
        if !(speed_m_per_s > 0.0) {
            out.iter_mut().for_each(|g| g.resize(freqs_hz.len(), zero));
            return out;
        }
        for chunk in freqs_hz.chunks(CHUNK) {
            let frf = self.modal.road_accel_columns(outputs, chunk, &EACH_WHEEL);
            for (i, &f) in chunk.iter().enumerate() {
                let factors = {
                    let (s_left, s_right) = track.rail_temporal_psds(f, speed_m_per_s);
                    rail_cholesky_factors(s_left, s_right, self.coherence)
                };
                let phasors = AxleDelays::phasors(&self.delays, f, speed_m_per_s);
                for (k, gains) in out.iter_mut().enumerate() {
                    let a: [Complex64; N_WHEEL] =
                        std::array::from_fn(|j| Complex64::new(frf.re(k, j)[i], frf.im(k, j)[i]));
                    let (first, left, b2_left) = axle_terms(&a, &factors, &phasors);
                    gains.push(TrackGains {
                        first: first.iter().sum(),
                        second: left.iter().sum::<Complex64>() * b2_left,
                    });
                }
            }
        }
        out
    }

    /// Each wheel's own response `[output][line]` to the wheel lines `lines` (their angles as
    /// given in the lines), the terms [`ResponseModel::wheel_lines`] combines.
    pub fn wheel_line_terms(
        &self,
        lines: &[WheelLine],
        outputs: &[Output],
    ) -> Vec<Vec<WheelLineTerms>> {
        let modal_outputs: Vec<ModalOutput> = outputs
            .iter()
            .map(|o| self.outputs[o.index()].clone())
            .collect();
        self.wheel_line_terms_of(lines, &modal_outputs)
    }

    /// [`wheel_line_terms`](Self::wheel_line_terms) of any displacement outputs (an IMU's
    /// channels: [`ResponseModel::imu_outputs`]), complex accelerations per wheel.
    pub fn wheel_line_terms_of(
        &self,
        lines: &[WheelLine],
        outputs: &[ModalOutput],
    ) -> Vec<Vec<WheelLineTerms>> {
        outputs
            .iter()
            .map(|out| {
                lines
                    .iter()
                    .map(|line| WheelLineTerms {
                        harmonic: line.harmonic,
                        freq_hz: line.freq_hz,
                        each_wheel: self.line_response_of(out, line),
                    })
                    .collect()
            })
            .collect()
    }

    /// −ω²·(road FRF·displacement + tyre-force FRF·force) of each wheel at `line`'s frequency.
    pub(super) fn line_response(&self, o: Output, line: &WheelLine) -> [Complex64; N_WHEEL] {
        self.line_response_of(&self.outputs[o.index()], line)
    }

    /// [`line_response`](Self::line_response) of any displacement output.
    pub(super) fn line_response_of(
        &self,
        out: &ModalOutput,
        line: &WheelLine,
    ) -> [Complex64; N_WHEEL] {
        let w2 = (2.0 * std::f64::consts::PI * line.freq_hz).powi(2);
        let road = self.modal.road_frf(out, line.freq_hz);
        let force = self.modal.tyre_force_frf(out, line.freq_hz);
        std::array::from_fn(|j| {
            -w2 * (road[j] * line.displacement_m[j] + force[j] * line.force_n[j])
        })
    }
}
