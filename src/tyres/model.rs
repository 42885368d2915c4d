//! The model's side of the estimate: each IMU channel's response to each tyre's configured
//! defect (out-of-roundness and unbalance, the wheel at angle 0) at harmonics 1 and 2, from the
//! evaluator's response model at the revolution's load, in the channel's measured unit (roll
//! and pitch as rates).

use super::{ChannelLines, LineModel, TyreError};
use crate::evaluate::Evaluator;
use crate::model::N_WHEEL;
use crate::orders::{HARMONICS, N_HARMONIC};
use crate::response::ImuChannel;
use num_complex::Complex64;

/// The configured radius-deviation amplitude of each tyre's harmonics 1 and 2 (m).
pub fn nominal_harmonics(evaluator: &Evaluator) -> [[f64; N_WHEEL]; N_HARMONIC] {
    let patterns = evaluator.wheels().wheel_patterns();
    std::array::from_fn(|h| {
        std::array::from_fn(|j| {
            patterns
                .get((HARMONICS[h] - 1) * N_WHEEL + j)
                .map_or(0.0, |p| p.displacement_m[j].norm())
        })
    })
}

/// [`LineModel`] of a list of IMU channels (the sites' channels in the order they are joined).
pub struct ImuLines<'a> {
    pub evaluator: &'a mut Evaluator,
    pub channels: Vec<ImuChannel>,
}

impl LineModel for ImuLines<'_> {
    fn channel_lines(
        &mut self,
        speed_m_per_s: f64,
        load_fraction: f64,
    ) -> Result<Vec<ChannelLines>, TyreError> {
        let f_w = self.evaluator.wheels().wheel_frequency_hz(speed_m_per_s);
        let top = (HARMONICS[N_HARMONIC - 1] as f64 + 0.5) * f_w;
        let lines = self.evaluator.wheels().lines(speed_m_per_s, top);
        let response = self
            .evaluator
            .response_model(load_fraction)
            .map_err(|e| TyreError::Model(e.to_string()))?;
        let outputs = response.imu_outputs(&self.channels);
        let terms = response.wheel_line_terms_of(&lines, &outputs);
        let zero = [Complex64::new(0.0, 0.0); N_WHEEL];
        Ok(self
            .channels
            .iter()
            .zip(&terms)
            .map(|(channel, terms)| {
                std::array::from_fn(|h| {
                    terms
                        .iter()
                        .find(|t| t.harmonic == HARMONICS[h])
                        .map_or(zero, |t| {
                            t.each_wheel.map(|x| channel.measured(x, t.freq_hz))
                        })
                })
            })
            .collect())
    }
}
