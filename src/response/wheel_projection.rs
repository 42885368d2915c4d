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
use crate::modal::{ModalLoads, ModalModel, ModalOutput, PairResponses};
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
    /// Each wheel alone, harmonic by harmonic.
    each_wheel: EachWheel,
    harmonics: usize,
}

/// Each wheel's own inputs.
#[derive(Debug, Clone)]
enum EachWheel {
    /// When every mode is a conjugate pair: the evaluated outputs' responses to a unit road
    /// displacement (patterns 0..8) and a unit force per ω² (patterns 8..16) at each tyre, in
    /// the pair form; harmonic k of wheel j is those scaled by its real amplitudes.
    Pairs {
        units: PairResponses,
        /// Per harmonic and wheel: (tread harmonic D_kj in m, unbalance per ω² in N·s²).
        amplitudes: Vec<[(f64, f64); N_WHEEL]>,
    },
    /// Otherwise pattern (k − 1)·8 + j, harmonic k of wheel j alone, as modal loads.
    Modal(ModalLoads),
}

/// Per output, the lines of the chosen angle model and their worst case over all angles.
#[derive(Debug, Clone)]
pub struct WheelLines<const N: usize> {
    pub chosen: [Vec<Line>; N],
    pub worst_case: [Vec<Line>; N],
}

impl WheelProjection {
    /// The projections, with the pair form of each wheel's patterns at `evaluated` (the outputs
    /// [`lines`](Self::lines) will be asked for).
    pub fn new(
        modal: &ModalModel,
        wheels: &WheelExcitation,
        evaluated: &[&ModalOutput],
    ) -> WheelProjection {
        let together = match wheels.phases() {
            WheelPhases::Independent => &[][..],
            WheelPhases::Given | WheelPhases::Aligned => wheels.patterns(),
        };
        let patterns = wheels.wheel_patterns();
        let harmonics = patterns.len() / N_WHEEL;
        let each_wheel = match modal.pair_responses(evaluated, unit_loads(modal)) {
            Some(units) => EachWheel::Pairs {
                units,
                amplitudes: patterns
                    .chunks_exact(N_WHEEL)
                    .map(|k| {
                        std::array::from_fn(|j| {
                            (k[j].displacement_m[j].re, k[j].force_per_w2[j].re)
                        })
                    })
                    .collect(),
            },
            None => EachWheel::Modal(project(modal, patterns)),
        };
        WheelProjection {
            phases: wheels.phases(),
            together: project(modal, together),
            each_wheel,
            harmonics,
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
            .min(self.harmonics);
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
            let each = match &self.each_wheel {
                EachWheel::Pairs { units, amplitudes } => {
                    wheel_by_wheel(units, &amplitudes[i], freq_hz)
                }
                EachWheel::Modal(loads) => {
                    modal.respond_each::<N, N_WHEEL>(outputs, loads, i * N_WHEEL, freq_hz)
                }
            };
            let Some(each) = each else {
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

/// Harmonic k of each wheel from the unit responses: D_kj times the displacement response plus
/// (k = 1) m·e_j times the force response.
fn wheel_by_wheel<const N: usize>(
    units: &PairResponses,
    amplitudes: &[(f64, f64); N_WHEEL],
    freq_hz: f64,
) -> Option<[[Complex64; N]; N_WHEEL]> {
    let mut each = units.respond::<N, N_WHEEL>(0, freq_hz)?;
    for (x, (d, _)) in each.iter_mut().zip(amplitudes) {
        x.iter_mut().for_each(|x| *x *= *d);
    }
    if amplitudes.iter().any(|(_, f)| *f != 0.0) {
        let force = units.respond::<N, N_WHEEL>(N_WHEEL, freq_hz)?;
        for ((x, y), (_, f)) in each.iter_mut().zip(force).zip(amplitudes) {
            for (x, y) in x.iter_mut().zip(y) {
                *x += y * *f;
            }
        }
    }
    Some(each)
}

/// Unit road displacements (patterns 0..8) and unit forces per ω² (patterns 8..16) at each
/// tyre, projected on the modes.
fn unit_loads(modal: &ModalModel) -> ModalLoads {
    let unit = |offset: usize| {
        Mat::<Complex64>::from_fn(N_WHEEL, 2 * N_WHEEL, move |j, k| {
            Complex64::new(if k == j + offset { 1.0 } else { 0.0 }, 0.0)
        })
    };
    modal.modal_loads(unit(0).as_ref(), unit(N_WHEEL).as_ref())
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
