//! Wheel lines from the wheel defects projected on the modes once per load: the speed-only fast
//! path of the wheel part of [`super::ResponseModel`].
//!
//! Line k at speed v is a fixed pattern (tread harmonic displacements and, for k = 1, the
//! unbalance force per ω²; [`crate::excitation::wheel::HarmonicPattern`]) at k·f_w. Its modal
//! input s_r + iω·d_r + ω²·t_r is projected per load ([`ModalModel::modal_loads`]), so a speed
//! change only evaluates one modal denominator per mode and line, shared by the outputs.
//! [`super::ResponseModel::wheel_lines`] (8-wheel FRFs per line) stays the reference.

use crate::comfort::Line;
use crate::excitation::wheel::{HarmonicPattern, WheelExcitation};
use crate::modal::{ModalLoads, ModalModel, ModalOutput};
use crate::model::N_WHEEL;
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The modal input of every harmonic of the wheel defects.
#[derive(Debug, Clone)]
pub struct WheelProjection {
    /// Pattern k − 1: harmonic k.
    loads: ModalLoads,
}

impl WheelProjection {
    pub fn new(modal: &ModalModel, wheels: &WheelExcitation) -> WheelProjection {
        let patterns = wheels.patterns();
        let column = |part: fn(&HarmonicPattern) -> &[Complex64; N_WHEEL]| {
            Mat::<Complex64>::from_fn(N_WHEEL, patterns.len(), |j, k| part(&patterns[k])[j])
        };
        let displacement = column(|p| &p.displacement_m);
        let force = column(|p| &p.force_per_w2);
        WheelProjection {
            loads: modal.modal_loads(displacement.as_ref(), force.as_ref()),
        }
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
        for i in 0..count {
            let freq_hz = (i + 1) as f64 * f_w;
            let w2 = (2.0 * PI * freq_hz).powi(2);
            // The unbalance force scales with the wheel's ω², which is line 1's: harmonics
            // k > 1 carry no force, so scaling by the line's own ω² is the same thing.
            let Some(x) = modal.respond(outputs, &self.loads, i, freq_hz) else {
                break;
            };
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
