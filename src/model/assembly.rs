//! Assembly of M, C, K (23×23) and the road-input matrices K_F, C_F (23×8) from the elements.
//!
//! K = Σ k·d·dᵀ and C = Σ c·d·dᵀ over the elements of `elements`; a tyre on wheel w adds k·d to
//! column w of K_F and c·d to column w of C_F, so that M q̈ + C q̇ + K q = K_F u + C_F u̇
//! (eq. 4.1) with u the 8 road elevations in `Wheel::index` order. M is diagonal: each DOF is a
//! body's c.g. coordinate; the car's lateral inertia rides on the bogies (model-notes "Elements" 3).

use super::dof::{AxleId, BogieId, Dof, N_DOF, N_WHEEL};
use super::elements::{all_elements, DofVector, Element};
use crate::params::Config;
use nalgebra::SMatrix;

pub type DofMatrix = SMatrix<f64, N_DOF, N_DOF>;
pub type InputMatrix = SMatrix<f64, N_DOF, N_WHEEL>;

/// The matrices of eq. 4.1.
#[derive(Debug, Clone)]
pub struct SystemMatrices {
    pub mass: DofMatrix,
    pub damping: DofMatrix,
    pub stiffness: DofMatrix,
    /// K_F: road elevation → generalised force, through the tyre stiffness.
    pub input_stiffness: InputMatrix,
    /// C_F: road elevation rate → generalised force, through the tyre damping.
    pub input_damping: InputMatrix,
}

/// An operating load that the model cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("load fraction must be finite and within [0, {max}], got {value}")]
    Load { value: f64, max: f64 },
}

/// The 23-DOF model of the car at one passenger load.
#[derive(Debug, Clone)]
pub struct Model {
    pub load_fraction: f64,
    pub elements: Vec<Element>,
    pub matrices: SystemMatrices,
}

impl Model {
    /// Builds the model at load fraction `load_fraction` (1.0 = rated passenger load).
    pub fn new(config: &Config, load_fraction: f64) -> Result<Model, ModelError> {
        check_load(config, load_fraction)?;
        let elements = all_elements(config);
        let (stiffness, damping, input_stiffness, input_damping) = assemble(&elements);
        let matrices = SystemMatrices {
            mass: mass_matrix(config, load_fraction),
            damping,
            stiffness,
            input_stiffness,
            input_damping,
        };
        Ok(Model {
            load_fraction,
            elements,
            matrices,
        })
    }

    /// The same car at another load: only M depends on the load (the car body's mass and
    /// inertias, and its lateral share on the bogies), so the elements, K, C, K_F and C_F are
    /// kept and only the mass matrix is rebuilt.
    pub fn at_load(&self, config: &Config, load_fraction: f64) -> Result<Model, ModelError> {
        check_load(config, load_fraction)?;
        let mut model = self.clone();
        model.matrices.mass = mass_matrix(config, load_fraction);
        model.load_fraction = load_fraction;
        Ok(model)
    }
}

/// The load range the model accepts: [0, load.max_fraction].
pub fn check_load(config: &Config, load_fraction: f64) -> Result<(), ModelError> {
    let max = config.load.max_fraction;
    if load_fraction.is_finite() && (0.0..=max).contains(&load_fraction) {
        Ok(())
    } else {
        Err(ModelError::Load {
            value: load_fraction,
            max,
        })
    }
}

fn assemble(elements: &[Element]) -> (DofMatrix, DofMatrix, InputMatrix, InputMatrix) {
    let mut k = DofMatrix::zeros();
    let mut c = DofMatrix::zeros();
    let mut kf = InputMatrix::zeros();
    let mut cf = InputMatrix::zeros();
    for e in elements {
        let ddt = e.deformation * e.deformation.transpose();
        k += e.stiffness * ddt;
        c += e.damping * ddt;
        if let Some(wheel) = e.road_input {
            let col = wheel.index();
            kf.column_mut(col).axpy(e.stiffness, &e.deformation, 1.0);
            cf.column_mut(col).axpy(e.damping, &e.deformation, 1.0);
        }
    }
    (k, c, kf, cf)
}

/// Diagonal mass matrix at the given load (model-notes "Elements" 3 for the car's lateral share).
pub fn mass_matrix(config: &Config, load_fraction: f64) -> DofMatrix {
    let v = &config.vehicle;
    let car = config.car_body_at_load(load_fraction);
    let mut m = DofVector::zeros();
    for a in AxleId::ALL {
        m[Dof::AxleVertical(a).index()] = v.axle.mass_kg;
        m[Dof::AxleLateral(a).index()] = v.axle.mass_kg;
        m[Dof::AxleRoll(a).index()] = v.axle.roll_inertia_kg_m2;
    }
    for b in BogieId::ALL {
        m[Dof::BogieVertical(b).index()] = v.bogie.mass_kg;
        m[Dof::BogieLateral(b).index()] =
            v.bogie.mass_kg + v.car_body.lateral_share_per_bogie * car.mass_kg;
        m[Dof::BogieRoll(b).index()] = v.bogie.roll_inertia_kg_m2;
        m[Dof::BogiePitch(b).index()] = v.bogie.pitch_inertia_kg_m2;
    }
    m[Dof::CarVertical.index()] = car.mass_kg;
    m[Dof::CarRoll.index()] = car.roll_inertia_kg_m2;
    m[Dof::CarPitch.index()] = car.pitch_inertia_kg_m2;
    DofMatrix::from_diagonal(&m)
}

/// Output vector of the vertical displacement of the car-body floor at (x, y) from the c.g.:
/// z_c + x·φ_c + y·θ_c.
pub fn car_floor_point(x_m: f64, y_m: f64) -> DofVector {
    let mut c = DofVector::zeros();
    c[Dof::CarVertical.index()] = 1.0;
    c[Dof::CarPitch.index()] = x_m;
    c[Dof::CarRoll.index()] = y_m;
    c
}

/// Output vector of the vertical displacement of bogie `bogie` at (x, y) from its c.g.:
/// z_b + x·φ_b + y·θ_b (eq. 4.21's second row, l_2 and a_2).
pub fn bogie_point(bogie: BogieId, x_m: f64, y_m: f64) -> DofVector {
    let mut c = DofVector::zeros();
    c[Dof::BogieVertical(bogie).index()] = 1.0;
    c[Dof::BogiePitch(bogie).index()] = x_m;
    c[Dof::BogieRoll(bogie).index()] = y_m;
    c
}

/// Output vector selecting one DOF.
pub fn dof_output(dof: Dof) -> DofVector {
    let mut c = DofVector::zeros();
    c[dof.index()] = 1.0;
    c
}
