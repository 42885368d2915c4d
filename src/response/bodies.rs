//! Responses of any body of the model (the car, each bogie, each axle) in any of its motions:
//! the acceleration PSD of the track part and the wheel lines at any operating point, on any
//! frequency list, and the displacement transmissibility to one road input under every wheel
//! (the thesis's Figs. 4.1-4.3).
//!
//! The formulas are the operator point's (`super`): the track part Σ_r |Σ_j A_j a_rj|² with the
//! rail factors and axle delays, the lines −ω²(H·Δr + H_F·F) per wheel combined by the angle
//! model. Only the outputs differ: one DOF each, at its body's mass centre, which is where the
//! thesis's secs. 4.2-4.5 compute them (sec. 4.6 moves to the measurement points by eq. 4.21,
//! with distances it does not give). The integration grid of the metrics stops at the top of the
//! comfort band, so these take their own frequencies ([`SpectrumGrid`]): the thesis's figures
//! reach the axle modes near 26 Hz.

use super::{combined_line, ResponseModel};
use crate::comfort::Line;
use crate::excitation::track::TrackSpectrum;
use crate::excitation::wheel::WheelLine;
use crate::modal::EACH_WHEEL;
use crate::model::{dof_output, Dof};
use crate::params::WheelPhases;
use num_complex::Complex64;

/// A uniform frequency list for the bodies' spectra (Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumGrid {
    pub from_hz: f64,
    pub to_hz: f64,
    pub step_hz: f64,
}

impl SpectrumGrid {
    /// 0.1-40 Hz in 0.01 Hz: past the highest mode the thesis's chapter 4 names (axle vertical,
    /// 26.6 Hz), and a step a sixth of the narrowest half-power half-width among the modes it
    /// names peaks of (car roll, ζ·f ≈ 0.06 Hz), so such a peak is resolved, not just hit.
    pub const THESIS_FIGURES: SpectrumGrid = SpectrumGrid {
        from_hz: 0.1,
        to_hz: 40.0,
        step_hz: 0.01,
    };

    /// The nodes from `from_hz` to `to_hz` (both included when the step divides the range).
    pub fn nodes(&self) -> Vec<f64> {
        if !(self.step_hz > 0.0 && self.to_hz >= self.from_hz) {
            return Vec::new();
        }
        let n = ((self.to_hz - self.from_hz) / self.step_hz + 1e-9).floor() as usize;
        (0..=n)
            .map(|i| self.from_hz + i as f64 * self.step_hz)
            .collect()
    }
}

/// The spectra of one DOF at one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct DofSpectrum {
    pub dof: Dof,
    pub grid_hz: Vec<f64>,
    /// One-sided acceleration PSD of the track part on `grid_hz`, (m/s²)²/Hz or (rad/s²)²/Hz.
    pub track_psd: Vec<f64>,
    /// Wheel lines (peak acceleration at k·f_w, m/s² or rad/s²), combined by the angle model.
    pub wheel_lines: Vec<Line>,
    /// The lines' bound over all wheel angles.
    pub wheel_lines_worst_case: Vec<Line>,
}

impl ResponseModel {
    /// Track PSDs on `grid_hz` at speed v (zero when standing) and the acceleration of each wheel
    /// line in `lines`, of every DOF in `dofs`.
    pub fn dof_spectra(
        &self,
        dofs: &[Dof],
        grid_hz: &[f64],
        track: &TrackSpectrum,
        speed_m_per_s: f64,
        lines: &[WheelLine],
        phases: WheelPhases,
    ) -> Vec<DofSpectrum> {
        let outputs: Vec<_> = dofs
            .iter()
            .map(|d| self.modal.output(&dof_output(*d)))
            .collect();
        let columns = self
            .modal
            .road_accel_columns(&outputs, grid_hz, &EACH_WHEEL);
        let mut psd = vec![vec![0.0; grid_hz.len()]; dofs.len()];
        self.fill_track_power(
            grid_hz,
            |i, o| {
                std::array::from_fn(|j| Complex64::new(columns.re(o, j)[i], columns.im(o, j)[i]))
            },
            &mut psd,
            track,
            speed_m_per_s,
            None,
        );
        dofs.iter()
            .zip(outputs.iter().zip(psd))
            .map(|(dof, (out, track_psd))| {
                let (wheel_lines, wheel_lines_worst_case) = lines
                    .iter()
                    .map(|l| combined_line(l.freq_hz, &self.line_response_of(out, l), phases))
                    .unzip();
                DofSpectrum {
                    dof: *dof,
                    grid_hz: grid_hz.to_vec(),
                    track_psd,
                    wheel_lines,
                    wheel_lines_worst_case,
                }
            })
            .collect()
    }

    /// |q_dof / z_o| on `grid_hz`: the displacement (m/m or rad/m) per unit road elevation under
    /// all eight wheels at once, in phase (the thesis's transfer functions, sec. 4.2.1: "identical
    /// vertical inputs at all the car wheels").
    pub fn transmissibility(&self, dof: Dof, grid_hz: &[f64]) -> Vec<f64> {
        let out = self.modal.output(&dof_output(dof));
        grid_hz
            .iter()
            .map(|&f| {
                self.modal
                    .road_frf(&out, f)
                    .iter()
                    .sum::<Complex64>()
                    .norm()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::peaks::{find, PeakRule};
    use super::*;
    use crate::excitation::wheel::WheelExcitation;
    use crate::modal::{Family, Mode};
    use crate::model::{AxleId, BogieId};
    use crate::params::Config;
    use crate::response::Output;
    use crate::units::KMH_PER_M_PER_S;

    fn response(config: &Config) -> ResponseModel {
        super::super::tests::with_table_damping(config)
    }

    fn track(config: &Config) -> TrackSpectrum {
        TrackSpectrum::from_config(config).expect("track")
    }

    /// The modes of `family` (dominant, or holding a quarter of the kinetic energy).
    fn modes_of(r: &ResponseModel, family: Family) -> Vec<&Mode> {
        r.modal
            .modes
            .iter()
            .filter(|m| m.families().contains(&family))
            .collect()
    }

    /// Whether `hz` lies within a mode's half-power half-width ζ·f_n of its peak frequency
    /// (the damped one): the tolerance of one resonance.
    fn at_mode(hz: f64, m: &Mode) -> bool {
        (hz - m.damped_frequency_hz).abs() <= m.damping_ratio * m.natural_frequency_hz
    }

    /// Highest peak of `psd` on `grid` between `lo` and `hi` Hz.
    fn highest_peak(grid: &[f64], psd: &[f64], lo: f64, hi: f64) -> f64 {
        find(grid, psd, &PeakRule::THESIS_TEXT)
            .expect("peaks")
            .into_iter()
            .filter(|p| (lo..=hi).contains(&p.freq_hz))
            .max_by(|a, b| a.value.total_cmp(&b.value))
            .map_or(f64::NAN, |p| p.freq_hz)
    }

    #[test]
    fn car_dofs_equal_the_operator_stage_outputs() {
        // The same DOFs through the general route and the pipeline's own: same PSD and lines.
        let config = Config::mr73();
        let r = response(&config);
        let t = track(&config);
        let v = 60.0 / KMH_PER_M_PER_S;
        let wheels = WheelExcitation::from_config(&config);
        let lines = wheels.lines(v, 40.0);
        let phases = wheels.phases();
        let dofs = [Dof::CarVertical, Dof::CarRoll, Dof::CarPitch];
        let ours = r.dof_spectra(&dofs, &r.grid_hz, &t, v, &lines, phases);
        let theirs = r.track_psd(&t, v);
        let their_lines = r.wheel_lines(&lines, phases);
        for (s, o) in ours
            .iter()
            .zip([Output::CarVertical, Output::CarRoll, Output::CarPitch])
        {
            let top = theirs[o.index()].iter().fold(0.0f64, |m, x| m.max(*x));
            for (a, b) in s.track_psd.iter().zip(&theirs[o.index()]) {
                assert!((a - b).abs() <= 1e-9 * top, "{}: {a} vs {b}", s.dof);
            }
            for (a, b) in s.wheel_lines.iter().zip(&their_lines.chosen[o.index()]) {
                assert!((a.amplitude - b.amplitude).abs() <= 1e-12 * b.amplitude.max(1e-30));
            }
        }
    }

    #[test]
    fn car_vertical_psd_peaks_at_the_car_bounce_mode() {
        // At v = L·f_bounce (L the bogie spacing) the two bogies' inputs are in phase at the
        // bounce frequency, so the track's delays do not notch it: the PSD must peak within the
        // bounce resonance's half-width.
        let config = Config::mr73();
        let r = response(&config);
        let bounce = modes_of(&r, Family::CarVertical)[0];
        let x = config.axle_x_m();
        let spacing = (x[0] + x[1]) / 2.0 - (x[2] + x[3]) / 2.0;
        let v = spacing * bounce.damped_frequency_hz;
        let grid = SpectrumGrid::THESIS_FIGURES.nodes();
        let s = &r.dof_spectra(
            &[Dof::CarVertical],
            &grid,
            &track(&config),
            v,
            &[],
            WheelPhases::Independent,
        )[0];
        let peak = highest_peak(&grid, &s.track_psd, 0.5, 5.0);
        assert!(
            at_mode(peak, bounce),
            "peak {peak} Hz, bounce {} Hz",
            bounce.damped_frequency_hz
        );
        // And the transmissibility (no delays at all) peaks there too.
        let h = r.transmissibility(Dof::CarVertical, &grid);
        let peak = highest_peak(&grid, &h, 0.5, 5.0);
        assert!(at_mode(peak, bounce), "|z_c/z_o| peak {peak} Hz");
    }

    #[test]
    fn axle_vertical_psd_is_highest_at_an_axle_hop_mode() {
        // Above the bogie modes an axle's vertical acceleration is its hop on the tyre.
        let config = Config::mr73();
        let r = response(&config);
        let grid = SpectrumGrid::THESIS_FIGURES.nodes();
        let v = 60.0 / KMH_PER_M_PER_S;
        let s = &r.dof_spectra(
            &[Dof::AxleVertical(AxleId::A1)],
            &grid,
            &track(&config),
            v,
            &[],
            WheelPhases::Independent,
        )[0];
        let peak = highest_peak(&grid, &s.track_psd, 10.0, 40.0);
        let hops = modes_of(&r, Family::AxleVertical);
        assert!(hops.iter().any(|m| at_mode(peak, m)), "peak {peak} Hz");
    }

    #[test]
    fn bogie_pitch_psd_is_highest_at_the_bogie_pitch_mode() {
        // Sec. 4.3: "Bogie pitch acceleration response reveals single large peak at 4.5 Hz".
        let config = Config::mr73();
        let r = response(&config);
        let grid = SpectrumGrid::THESIS_FIGURES.nodes();
        let v = 60.0 / KMH_PER_M_PER_S;
        let s = &r.dof_spectra(
            &[Dof::BogiePitch(BogieId::Front)],
            &grid,
            &track(&config),
            v,
            &[],
            WheelPhases::Independent,
        )[0];
        let peak = highest_peak(&grid, &s.track_psd, 0.5, 40.0);
        let pitch = modes_of(&r, Family::BogiePitch);
        assert!(pitch.iter().any(|m| at_mode(peak, m)), "peak {peak} Hz");
    }

    #[test]
    fn a_standing_car_has_no_track_part() {
        let config = Config::mr73();
        let r = response(&config);
        let grid = SpectrumGrid::THESIS_FIGURES.nodes();
        assert_eq!(grid.len(), 3991);
        let s = &r.dof_spectra(
            &[Dof::BogieRoll(BogieId::Rear)],
            &grid,
            &track(&config),
            0.0,
            &[],
            WheelPhases::Independent,
        )[0];
        assert!(s.track_psd.iter().all(|x| *x == 0.0));
    }
}
