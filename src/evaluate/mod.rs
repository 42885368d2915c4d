//! The one evaluation pipeline: operating point (speed, load) → [`RideReport`].
//!
//! The CLI, the ROS node, bag replay and the parametric study all call [`Evaluator::evaluate`].
//! The evaluator owns the configuration, the track spectrum and the wheel defects (built once),
//! and caches the [`ResponseModel`] of the current load: a load change rebuilds model, modes
//! and stored transfer functions; a speed change only recombines excitation and response.

use crate::comfort::{assess, point_vibration_total_value, ComfortAssessment, ComfortError, Parts};
use crate::excitation::track::{TrackError, TrackSpectrum};
use crate::excitation::wheel::WheelExcitation;
use crate::modal::{ModalError, ModalModel, Mode};
use crate::model::{check_load, Dof, Model, ModelError};
use crate::params::Config;
use crate::response::bodies::DofSpectrum;
use crate::response::{MeanSquares, ResponseModel, Spectra};
use serde::Serialize;

/// Where the car is running: speed (m/s) and passenger load (fraction of rated).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct OperatingPoint {
    pub speed_m_per_s: f64,
    pub load_fraction: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum EvaluateError {
    #[error("speed must be finite and within [0, {max}] m/s, got {value}")]
    Speed { value: f64, max: f64 },
    #[error(transparent)]
    Load(#[from] ModelError),
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error("track: {0}")]
    Track(#[from] TrackError),
    #[error("metrics: {0}")]
    Comfort(#[from] ComfortError),
    #[error("internal: the response model was not built")]
    NotBuilt,
}

/// Overall (0.5-20 Hz), weighted (Wk or We) and band (4-8 Hz) rms of one axis, each split
/// into track, wheel and total.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisMetrics {
    pub overall: Parts,
    pub weighted: Parts,
    pub band: Parts,
}

/// A mode as reported downstream.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeSummary {
    pub label: String,
    pub natural_frequency_hz: f64,
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
}

impl From<&Mode> for ModeSummary {
    fn from(m: &Mode) -> Self {
        ModeSummary {
            label: m.label.clone(),
            natural_frequency_hz: m.natural_frequency_hz,
            damped_frequency_hz: m.damped_frequency_hz,
            damping_ratio: m.damping_ratio,
        }
    }
}

/// Everything the pipeline predicts at one operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideReport {
    pub operating_point: OperatingPoint,
    /// f_w = v/(2πr), Hz.
    pub wheel_frequency_hz: f64,
    /// Operator floor point, vertical (m/s²).
    pub vertical: AxisMetrics,
    /// Car-body roll (rad/s²).
    pub roll: AxisMetrics,
    /// Car-body pitch (rad/s²).
    pub pitch: AxisMetrics,
    /// √(a_wz² + (0.63·a_wθ)² + (0.40·a_wφ)²), m/s² (ISO 2631-1 §8.2, comfort factors).
    pub point_vibration_total_value_m_per_s2: f64,
    /// Comfort class of the point vibration total value (ISO 2631-1 Annex C).
    pub comfort: ComfortAssessment,
    /// The point vibration total value from the worst-case weighted totals: no set of wheel
    /// angles gives more (m/s²).
    pub point_vibration_total_value_worst_case_m_per_s2: f64,
    /// Comfort class of the worst-case value.
    pub worst_case_comfort: ComfortAssessment,
    /// The mode nearest in natural frequency to f_w.
    pub nearest_mode: Option<ModeSummary>,
}

/// The pipeline with its caches.
#[derive(Debug, Clone)]
pub struct Evaluator {
    config: Config,
    /// The assembled car (elements, K, C, K_F, C_F); a load change only swaps its M.
    car: Model,
    track: TrackSpectrum,
    wheels: WheelExcitation,
    response: Option<ResponseModel>,
    /// The decomposition of the fully loaded car (the thesis's and the study's design point)
    /// that every other load's eigenvalues are updated from (`ModalModel::at_load`): built on
    /// first use, and the same whatever loads come before, so a load's result does not depend
    /// on the order loads arrive in.
    reference: Option<ModalModel>,
    decompositions: u64,
}

impl Evaluator {
    pub fn new(config: Config) -> Result<Evaluator, EvaluateError> {
        // The matrices are 46×46 and the grids a few thousand points: faer's thread hand-offs
        // cost more than they save (and the study already runs its cases in parallel).
        faer::set_global_parallelism(faer::Par::Seq);
        let track = TrackSpectrum::from_config(&config)?;
        let wheels = WheelExcitation::from_config(&config);
        let car = Model::new(&config, 0.0)?;
        Ok(Evaluator {
            config,
            car,
            track,
            wheels,
            response: None,
            reference: None,
            decompositions: 0,
        })
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// How many times the modal model was (re)built: once per load change.
    pub fn decompositions(&self) -> u64 {
        self.decompositions
    }

    pub fn wheels(&self) -> &WheelExcitation {
        &self.wheels
    }

    /// The track spectrum of the configuration (built once).
    pub fn track(&self) -> &TrackSpectrum {
        &self.track
    }

    /// The speed the track part is evaluated at: v, or 0 with the track switched off.
    pub fn track_speed(&self, speed_m_per_s: f64) -> f64 {
        if self.config.track.enabled {
            speed_m_per_s
        } else {
            0.0
        }
    }

    /// Checks an operating point against the configured limits.
    pub fn check(&self, op: OperatingPoint) -> Result<(), EvaluateError> {
        let max = self.config.operation.max_speed_m_per_s;
        let v = op.speed_m_per_s;
        if !(v.is_finite() && (0.0..=max).contains(&v)) {
            return Err(EvaluateError::Speed { value: v, max });
        }
        check_load(&self.config, op.load_fraction)?;
        Ok(())
    }

    /// The response model of `load_fraction`, rebuilt only when the load changed.
    pub fn response_model(&mut self, load_fraction: f64) -> Result<&ResponseModel, EvaluateError> {
        self.ensure_response(load_fraction)
    }

    /// Rebuilds model, modes and stored transfer functions if the load changed.
    fn ensure_response(&mut self, load_fraction: f64) -> Result<&ResponseModel, EvaluateError> {
        check_load(&self.config, load_fraction)?;
        // Checked in place: the model holds its matrices inline (tens of kB), and moving it out
        // of the Option and back cost two copies per speed-only evaluation.
        let stale = self
            .response
            .as_ref()
            .is_none_or(|r| r.modal.load_fraction != load_fraction);
        if stale {
            self.response = None;
            let model = self.car.at_load(&self.config, load_fraction)?;
            let modal = self
                .reference()?
                .at_load(&model)?
                .with_damping(&self.config.damping);
            self.decompositions += 1;
            self.response = Some(ResponseModel::new(&self.config, modal, &self.wheels)?);
        }
        self.cached_response()
    }

    fn reference(&mut self) -> Result<&ModalModel, EvaluateError> {
        if self.reference.is_none() {
            let load = self.config.load.max_fraction.min(1.0);
            let model = self.car.at_load(&self.config, load)?;
            self.reference = Some(ModalModel::new(&model)?);
        }
        self.reference.as_ref().ok_or(EvaluateError::NotBuilt)
    }

    fn cached_response(&self) -> Result<&ResponseModel, EvaluateError> {
        self.response.as_ref().ok_or(EvaluateError::NotBuilt)
    }

    /// The modes at `load_fraction`.
    pub fn modes(&mut self, load_fraction: f64) -> Result<&[Mode], EvaluateError> {
        Ok(&self.response_model(load_fraction)?.modal.modes)
    }

    /// Acceleration PSDs and wheel lines of the outputs at `op`.
    pub fn spectra(&mut self, op: OperatingPoint) -> Result<Spectra, EvaluateError> {
        self.check(op)?;
        self.ensure_response(op.load_fraction)?;
        let response = self.cached_response()?;
        let lines = self
            .wheels
            .lines(op.speed_m_per_s, response.bands.highest_hz());
        let track_speed = if self.config.track.enabled {
            op.speed_m_per_s
        } else {
            0.0
        };
        Ok(response.spectra(&self.track, track_speed, &lines, self.wheels.phases()))
    }

    /// Track PSDs on `grid_hz` and wheel lines (up to the grid's top) of each DOF in `dofs` at
    /// `op` (`ResponseModel::dof_spectra`).
    pub fn dof_spectra(
        &mut self,
        op: OperatingPoint,
        dofs: &[Dof],
        grid_hz: &[f64],
    ) -> Result<Vec<DofSpectrum>, EvaluateError> {
        self.check(op)?;
        self.ensure_response(op.load_fraction)?;
        let response = self.cached_response()?;
        let top = grid_hz.last().copied().unwrap_or(0.0);
        let lines = self.wheels.lines(op.speed_m_per_s, top);
        let track_speed = self.track_speed(op.speed_m_per_s);
        Ok(response.dof_spectra(
            dofs,
            grid_hz,
            &self.track,
            track_speed,
            &lines,
            self.wheels.phases(),
        ))
    }

    /// The ride report at `op`.
    pub fn evaluate(&mut self, op: OperatingPoint) -> Result<RideReport, EvaluateError> {
        self.check(op)?;
        let v = op.speed_m_per_s;
        let wheel_frequency_hz = self.wheels.wheel_frequency_hz(v);
        self.ensure_response(op.load_fraction)?;
        let response = self.cached_response()?;
        let track_speed = if self.config.track.enabled { v } else { 0.0 };
        let [vertical, roll, pitch] = response
            .evaluate_metrics(&self.track, track_speed, &self.wheels, v)?
            .map(axis_metrics);
        let (vertical, roll, pitch) = (vertical?, roll?, pitch?);
        let pvtv = point_vibration_total_value(
            vertical.weighted.total,
            roll.weighted.total,
            pitch.weighted.total,
        );
        let worst_case = point_vibration_total_value(
            vertical.weighted.total_worst_case,
            roll.weighted.total_worst_case,
            pitch.weighted.total_worst_case,
        );
        let nearest_mode = (v > 0.0)
            .then(|| response.modal.nearest_mode(wheel_frequency_hz))
            .flatten()
            .map(ModeSummary::from);
        Ok(RideReport {
            operating_point: op,
            wheel_frequency_hz,
            vertical,
            roll,
            pitch,
            point_vibration_total_value_m_per_s2: pvtv,
            comfort: assess(pvtv)?,
            point_vibration_total_value_worst_case_m_per_s2: worst_case,
            worst_case_comfort: assess(worst_case)?,
            nearest_mode,
        })
    }
}

/// One axis's rms values from its mean squares.
fn axis_metrics(ms: MeanSquares) -> Result<AxisMetrics, ComfortError> {
    let [overall, weighted, band] = std::array::from_fn(|m| {
        Parts::from_mean_squares(ms.track[m], ms.wheel[m], ms.wheel_worst_case[m])
    });
    Ok(AxisMetrics {
        overall: overall?,
        weighted: weighted?,
        band: band?,
    })
}

#[cfg(test)]
mod tests;
