//! The chapter-4 figures' quantities in the model and their peaks: for every `figure_peaks`
//! entry of the data file and each body it names, the curve the figure shows (a transmissibility,
//! a PSD due to one excitation or to all of them) computed at the entry's operating point, and the
//! peaks of that curve by `response::peaks`'s rule ([`PeakRule::THESIS_TEXT`]) on the
//! [`SpectrumGrid::THESIS_FIGURES`] grid.
//!
//! Secs. 4.3-4.5 compute at 60 km/h; sec. 4.6 gives no speed for its comparison with the field
//! data and is taken at the same 60 km/h (docs/model-notes.md, "Chapter-4 peaks"). All at the
//! study's design load. The responses are the bodies' c.g. DOFs: sec. 4.6 moves the vertical ones
//! to the measurement points by eq. 4.21 with distances it does not give (roll and pitch are the
//! same anywhere on a rigid body).

use super::ValidateError;
use crate::comfort::Line;
use crate::evaluate::{EvaluateError, Evaluator, OperatingPoint};
use crate::excitation::wheel::WheelLine;
use crate::model::{Body, Dof};
use crate::response::bodies::SpectrumGrid;
use crate::response::peaks::{self, Peak, PeakRule};
use crate::thesis::{FigurePeaks, PeakQuantity, ThesisError};
use num_complex::Complex64;

/// The speed of the chapter-4 figures (m/s): sec. 4.3's "forward speed of 60 km/h".
pub const FIGURE_SPEED_M_PER_S: f64 = 60.0 / crate::units::KMH_PER_M_PER_S;

/// One body's curve of a figure, reduced to what the rows need.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureCurve {
    /// The body (none for the excitation of Fig. 4.11).
    pub body: Option<Body>,
    pub dof: Option<Dof>,
    /// The curve's peaks, in frequency order.
    pub peaks: Vec<Peak>,
    /// Whether the curve is zero everywhere (the model has nothing of that excitation).
    pub zero: bool,
}

/// The wheel lines with only one of their parts: the displacement (radius variation) or the
/// force (unbalance).
fn part(lines: &[WheelLine], keep_displacement: bool) -> Vec<WheelLine> {
    let zero = [Complex64::new(0.0, 0.0); crate::model::N_WHEEL];
    lines
        .iter()
        .map(|l| WheelLine {
            displacement_m: if keep_displacement {
                l.displacement_m
            } else {
                zero
            },
            force_n: if keep_displacement { zero } else { l.force_n },
            ..*l
        })
        .collect()
}

/// The curves of every entry of `entries` at `load_fraction`, entry by entry, body by body
/// (`variant` names the configuration in errors).
pub fn figure_curves(
    evaluator: &mut Evaluator,
    entries: &[FigurePeaks],
    load_fraction: f64,
    variant: &str,
) -> Result<Vec<Vec<FigureCurve>>, ValidateError> {
    let eval_err = |source: EvaluateError| ValidateError::Evaluate {
        variant: variant.to_string(),
        source: Box::new(source),
    };
    let grid_spec = SpectrumGrid::THESIS_FIGURES;
    let grid = grid_spec.nodes();
    let rule = PeakRule::THESIS_TEXT;
    let v = FIGURE_SPEED_M_PER_S;
    evaluator
        .check(OperatingPoint {
            speed_m_per_s: v,
            load_fraction,
        })
        .map_err(eval_err)?;
    let lines = evaluator.wheels().lines(v, grid_spec.to_hz);
    let phases = evaluator.wheels().phases();
    let track = evaluator.track().clone();
    let track_speed = evaluator.track_speed(v);
    let response = evaluator.response_model(load_fraction).map_err(eval_err)?;
    let mut out = Vec::with_capacity(entries.len());
    for entry in entries {
        let mut curves = Vec::new();
        if entry.quantity == PeakQuantity::Excitation {
            // The radius variation's lines, each at its tyres' summed amplitude (m).
            let input: Vec<Line> = lines
                .iter()
                .map(|l| Line {
                    freq_hz: l.freq_hz,
                    amplitude: l.displacement_m.iter().map(|d| d.norm()).sum(),
                })
                .collect();
            let found = peaks::of_lines(&input, grid_spec.from_hz, grid_spec.to_hz, &rule);
            curves.push(FigureCurve {
                body: None,
                dof: None,
                zero: found.is_empty(),
                peaks: found,
            });
            out.push(curves);
            continue;
        }
        for &body in &entry.bodies {
            let Some(dof) = Dof::of(body, entry.axis) else {
                // The data file's check refuses such an entry.
                return Err(ValidateError::Thesis(ThesisError::Invalid(format!(
                    "figure_peaks: {} has no {} DOF",
                    body.key(),
                    entry.axis.key()
                ))));
            };
            let (found, zero) = match entry.quantity {
                PeakQuantity::Transmissibility => {
                    let h = response.transmissibility(dof, &grid);
                    let zero = h.iter().all(|x| *x == 0.0);
                    (peaks::find(&grid, &h, &rule)?, zero)
                }
                PeakQuantity::Track | PeakQuantity::Total => {
                    let with = if entry.quantity == PeakQuantity::Total {
                        lines.as_slice()
                    } else {
                        &[]
                    };
                    let s = response.dof_spectra(&[dof], &grid, &track, track_speed, with, phases);
                    let Some(s) = s.first() else {
                        return Err(eval_err(EvaluateError::NotBuilt));
                    };
                    let found = peaks::with_lines(&grid, &s.track_psd, &s.wheel_lines, &rule)?;
                    let zero = s.track_psd.iter().all(|x| *x == 0.0)
                        && s.wheel_lines.iter().all(|l| l.amplitude == 0.0);
                    (found, zero)
                }
                PeakQuantity::Unbalance | PeakQuantity::NonUniformity => {
                    let only = part(&lines, entry.quantity == PeakQuantity::NonUniformity);
                    let s = response.dof_spectra(&[dof], &grid, &track, 0.0, &only, phases);
                    let Some(s) = s.first() else {
                        return Err(eval_err(EvaluateError::NotBuilt));
                    };
                    let found =
                        peaks::of_lines(&s.wheel_lines, grid_spec.from_hz, grid_spec.to_hz, &rule);
                    (found, s.wheel_lines.iter().all(|l| l.amplitude == 0.0))
                }
                PeakQuantity::Excitation => (Vec::new(), true),
            };
            curves.push(FigureCurve {
                body: Some(body),
                dof: Some(dof),
                peaks: found,
                zero,
            });
        }
        out.push(curves);
    }
    Ok(out)
}
