//! Wheel lines from the wheel defects projected on the modes once per load: the speed-only fast
//! path of the wheel part of [`super::ResponseModel`].
//!
//! Line k at speed v is a fixed pattern (tread harmonic displacements and, for k = 1, the
//! unbalance force per ω²; [`crate::excitation::wheel::HarmonicPattern`]) at k·f_w. Its modal
//! input s_r + iω·d_r + ω²·t_r is projected per load ([`ModalModel::modal_load`]), so a speed
//! change only evaluates one modal denominator per mode and line, shared by the outputs.
//! [`super::ResponseModel::wheel_lines`] (8-wheel FRFs per line) stays the reference.

use crate::comfort::Line;
use crate::excitation::wheel::WheelExcitation;
use crate::modal::{ModalLoad, ModalModel, ModalOutput};
use std::f64::consts::PI;

/// The modal input of every harmonic of the wheel defects.
#[derive(Debug, Clone)]
pub struct WheelProjection {
    /// loads[k − 1]: harmonic k.
    loads: Vec<ModalLoad>,
}

impl WheelProjection {
    pub fn new(modal: &ModalModel, wheels: &WheelExcitation) -> WheelProjection {
        let loads = wheels
            .patterns()
            .iter()
            .map(|p| modal.modal_load(&p.displacement_m, &p.force_per_w2))
            .collect();
        WheelProjection { loads }
    }

    /// Acceleration lines (peak amplitude at k·f_w) of `outputs` at speed v, up to `f_max_hz`.
    pub fn lines<const N: usize>(
        &self,
        modal: &ModalModel,
        outputs: &[&ModalOutput; N],
        wheels: &WheelExcitation,
        speed_m_per_s: f64,
        f_max_hz: f64,
    ) -> [Vec<Line>; N] {
        let count = wheels
            .line_count(speed_m_per_s, f_max_hz)
            .min(self.loads.len());
        let f_w = wheels.wheel_frequency_hz(speed_m_per_s);
        let mut out: [Vec<Line>; N] = std::array::from_fn(|_| Vec::with_capacity(count));
        for (i, load) in self.loads.iter().take(count).enumerate() {
            let freq_hz = (i + 1) as f64 * f_w;
            let w2 = (2.0 * PI * freq_hz).powi(2);
            // The unbalance force scales with the wheel's ω², which is line 1's: harmonics
            // k > 1 carry no force, so scaling by the line's own ω² is the same thing.
            let x = modal.respond(outputs, load, freq_hz);
            for (lines, x) in out.iter_mut().zip(x) {
                lines.push(Line {
                    freq_hz,
                    amplitude: w2 * x.norm(),
                });
            }
        }
        out
    }
}
