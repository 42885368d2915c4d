//! Wheel lines from the wheel defects projected on the modes once per load: the speed-only fast
//! path of the wheel part of [`super::ResponseModel`].
//!
//! Line k at speed v is a fixed pattern (tread harmonic displacements and, for k = 1, the
//! unbalance force per ω²; [`crate::excitation::wheel::HarmonicPattern`]) at k·f_w. Its modal
//! input s_r + iω·d_r + ω²·t_r is projected per load ([`ModalModel::modal_loads`]), so a speed
//! change only evaluates one modal denominator per mode and line, shared by the outputs and the
//! wheels. Two projections: the 8 wheels together at their given angles, and each wheel alone,
//! whose amplitudes |a_j| give the independent-angle line √(Σ|a_j|²) and the worst-case bound
//! Σ|a_j| ([`crate::params::WheelPhases`]).
//! [`super::ResponseModel::wheel_lines`] (8-wheel FRFs per line) stays the reference.

use crate::comfort::Line;
use crate::excitation::wheel::{HarmonicPattern, WheelExcitation};
use crate::modal::{ModalLoads, ModalModel, ModalOutput};
use crate::model::N_WHEEL;
use crate::params::WheelPhases;
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The modal input of every harmonic of the wheel defects.
#[derive(Debug, Clone)]
pub struct WheelProjection {
    phases: WheelPhases,
    /// Pattern k − 1: harmonic k, the wheels at their angles (not used for independent angles).
    together: ModalLoads,
    /// Pattern (k − 1)·8 + j: harmonic k of wheel j alone.
    each_wheel: ModalLoads,
}

/// Per output, the lines of the chosen angle model and their worst case over all angles.
#[derive(Debug, Clone)]
pub struct WheelLines<const N: usize> {
    pub chosen: [Vec<Line>; N],
    pub worst_case: [Vec<Line>; N],
}

impl WheelProjection {
    pub fn new(modal: &ModalModel, wheels: &WheelExcitation) -> WheelProjection {
        let together = match wheels.phases() {
            WheelPhases::Independent => &[][..],
            WheelPhases::Given | WheelPhases::Aligned => wheels.patterns(),
        };
        WheelProjection {
            phases: wheels.phases(),
            together: project(modal, together),
            each_wheel: project(modal, wheels.wheel_patterns()),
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
    ) -> WheelLines<N> {
        let count = wheels
            .line_count(speed_m_per_s, f_max_hz)
            .min(self.each_wheel.len() / N_WHEEL);
        let f_w = wheels.wheel_frequency_hz(speed_m_per_s);
        let mut out = WheelLines {
            chosen: std::array::from_fn(|_| Vec::with_capacity(count)),
            worst_case: std::array::from_fn(|_| Vec::with_capacity(count)),
        };
        for i in 0..count {
            let freq_hz = (i + 1) as f64 * f_w;
            let w2 = (2.0 * PI * freq_hz).powi(2);
            // The unbalance force scales with the wheel's ω², which is line 1's: harmonics
            // k > 1 carry no force, so scaling by the line's own ω² is the same thing.
            let Some(each) =
                modal.respond_each::<N, N_WHEEL>(outputs, &self.each_wheel, i * N_WHEEL, freq_hz)
            else {
                break;
            };
            let together = match self.phases {
                WheelPhases::Independent => None,
                WheelPhases::Given | WheelPhases::Aligned => {
                    modal.respond(outputs, &self.together, i, freq_hz)
                }
            };
            for o in 0..N {
                let bound: f64 = each.iter().map(|x| x[o].norm()).sum();
                let amplitude = match &together {
                    Some(x) => x[o].norm(),
                    None => each.iter().map(|x| x[o].norm_sqr()).sum::<f64>().sqrt(),
                };
                out.chosen[o].push(Line {
                    freq_hz,
                    amplitude: w2 * amplitude,
                });
                out.worst_case[o].push(Line {
                    freq_hz,
                    amplitude: w2 * bound,
                });
            }
        }
        out
    }
}

/// The patterns' modal loads.
fn project(modal: &ModalModel, patterns: &[HarmonicPattern]) -> ModalLoads {
    let column = |part: fn(&HarmonicPattern) -> &[Complex64; N_WHEEL]| {
        Mat::<Complex64>::from_fn(N_WHEEL, patterns.len(), |j, k| part(&patterns[k])[j])
    };
    let displacement = column(|p| &p.displacement_m);
    let force = column(|p| &p.force_per_w2);
    modal.modal_loads(displacement.as_ref(), force.as_ref())
}
