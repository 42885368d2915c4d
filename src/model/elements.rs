//! The physical elements of the car (tyres, mounts, springs, torsion bars), each as a stiffness,
//! a damping and a deformation vector over the 23 DOFs (eqs. 2.11-2.17).
//!
//! An element's deformation is δ = d·q − u, where u is the road input under it (tyres only). Its
//! force is k·δ + c·δ̇, so it contributes k·d·dᵀ to K, c·d·dᵀ to C and, for a tyre on wheel w,
//! k·d to column w of K_F and c·d to column w of C_F (see `assembly`). Building every matrix
//! from these pieces makes symmetry hold by construction and lets tests check that rigid motions
//! deform nothing. Sign conventions are those of `dof`.

use super::dof::{AxleId, BogieId, Dof, Side, Wheel, N_DOF};
use crate::params::Config;
use nalgebra::SVector;

/// A vector over the 23 DOFs (a deformation vector or a displacement).
pub type DofVector = SVector<f64, N_DOF>;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    TyreVertical,
    TyreLateral,
    RubberMountVertical,
    RubberMountLateral,
    MotorMountVertical,
    MotorMountLateral,
    ElastomericSpring,
    TorsionBar,
}

/// One linear spring-damper of the model.
#[derive(Debug, Clone)]
pub struct Element {
    pub kind: ElementKind,
    /// N/m (N·m/rad for the torsion bar, whose deformation vector is in rad).
    pub stiffness: f64,
    /// N·s/m (N·m·s/rad for the torsion bar).
    pub damping: f64,
    pub deformation: DofVector,
    /// The wheel whose road elevation this element's deformation subtracts (vertical tyres).
    pub road_input: Option<Wheel>,
}

impl Element {
    /// δ = d·q − u for a displacement `q` and road inputs `road` (m).
    pub fn deformation_at(&self, q: &DofVector, road: &[f64; 8]) -> f64 {
        let u = self.road_input.map_or(0.0, |w| road[w.index()]);
        self.deformation.dot(q) - u
    }
}

/// d = Σ coefficient·e_dof.
fn deformation(terms: &[(Dof, f64)]) -> DofVector {
    let mut d = DofVector::zeros();
    for &(dof, coefficient) in terms {
        d[dof.index()] += coefficient;
    }
    d
}

/// All 70 elements of the car.
pub fn all_elements(config: &Config) -> Vec<Element> {
    let mut elements = Vec::with_capacity(70);
    for axle in AxleId::ALL {
        elements.extend(tyres(config, axle));
        elements.extend(rubber_mounts(config, axle));
        elements.extend(motor_mounts(config, axle));
    }
    for bogie in BogieId::ALL {
        elements.extend(secondary_suspension(config, bogie));
    }
    elements
}

/// Vertical tyre forces (eq. 2.11) and lateral tyre forces at the contact, h below the axle
/// c.g. (eq. 2.12).
fn tyres(config: &Config, axle: AxleId) -> Vec<Element> {
    let t = &config.vehicle.tyre;
    let g = &config.geometry;
    let mut out = Vec::with_capacity(4);
    for side in Side::ALL {
        let y = side.y(g.tyre_left_m, g.tyre_right_m);
        out.push(Element {
            kind: ElementKind::TyreVertical,
            stiffness: t.stiffness_n_per_m,
            damping: t.damping_n_s_per_m,
            deformation: deformation(&[(Dof::AxleVertical(axle), 1.0), (Dof::AxleRoll(axle), y)]),
            road_input: Some(Wheel { axle, side }),
        });
        out.push(Element {
            kind: ElementKind::TyreLateral,
            stiffness: t.lateral_stiffness_n_per_m,
            damping: t.lateral_damping_n_s_per_m,
            // The contact is h below the axle c.g.: lateral motion y − (−h)·θ.
            deformation: deformation(&[
                (Dof::AxleLateral(axle), 1.0),
                (Dof::AxleRoll(axle), g.axle_cg_height_m),
            ]),
            road_input: None,
        });
    }
    out
}

/// Vertical deformation of a mount between an axle and its bogie, at lateral offset `y` and
/// longitudinal lever `x` from the bogie c.g. (eqs. 2.13, 2.14): axle side minus bogie side.
fn axle_bogie_vertical(axle: AxleId, y: f64, x: f64) -> DofVector {
    let bogie = axle.bogie();
    deformation(&[
        (Dof::AxleVertical(axle), 1.0),
        (Dof::AxleRoll(axle), y),
        (Dof::BogieVertical(bogie), -1.0),
        (Dof::BogieRoll(bogie), -y),
        (Dof::BogiePitch(bogie), -x),
    ])
}

/// Lateral (shear / radial) deformation of a mount h_1 above the axle c.g. and h_t below the
/// bogie c.g. (eq. 2.15).
fn axle_bogie_lateral(config: &Config, axle: AxleId) -> DofVector {
    let g = &config.geometry;
    let bogie = axle.bogie();
    deformation(&[
        (Dof::AxleLateral(axle), 1.0),
        (Dof::AxleRoll(axle), -g.mount_above_axle_cg_m),
        (Dof::BogieLateral(bogie), -1.0),
        (Dof::BogieRoll(bogie), -g.mount_below_bogie_cg_m),
    ])
}

/// The four rubber mounts of an axle, inner and outer on each side, vertically (k_r, c_r) and
/// radially (k_r', c_r', model-notes "Elements" 1).
fn rubber_mounts(config: &Config, axle: AxleId) -> Vec<Element> {
    let r = &config.vehicle.rubber_mount;
    let g = &config.geometry;
    let s = axle.lever_sign();
    let mut out = Vec::with_capacity(8);
    for side in Side::ALL {
        let y = side.y(g.rubber_mount_left_m, g.rubber_mount_right_m);
        for lever in [g.inner_mount_from_bogie_m, g.outer_mount_from_bogie_m] {
            out.push(Element {
                kind: ElementKind::RubberMountVertical,
                stiffness: r.stiffness_n_per_m,
                damping: r.damping_n_s_per_m,
                deformation: axle_bogie_vertical(axle, y, s * lever),
                road_input: None,
            });
            out.push(Element {
                kind: ElementKind::RubberMountLateral,
                stiffness: r.radial_stiffness_n_per_m,
                damping: r.radial_damping_n_s_per_m,
                deformation: axle_bogie_lateral(config, axle),
                road_input: None,
            });
        }
    }
    out
}

/// The two motor mounts of an axle: vertical (k_m, c_m) and radial acting laterally at the
/// rubber-mount height (k_m', model-notes "Elements" 2).
fn motor_mounts(config: &Config, axle: AxleId) -> Vec<Element> {
    let m = &config.vehicle.motor_mount;
    let g = &config.geometry;
    let x = axle.lever_sign() * g.motor_mount_from_bogie_m;
    let mut out = Vec::with_capacity(4);
    for side in Side::ALL {
        let y = side.y(g.motor_mount_left_m, g.motor_mount_right_m);
        out.push(Element {
            kind: ElementKind::MotorMountVertical,
            stiffness: m.stiffness_n_per_m,
            damping: m.damping_n_s_per_m,
            deformation: axle_bogie_vertical(axle, y, x),
            road_input: None,
        });
        out.push(Element {
            kind: ElementKind::MotorMountLateral,
            stiffness: m.lateral_stiffness_n_per_m,
            damping: m.lateral_damping_n_s_per_m,
            deformation: axle_bogie_lateral(config, axle),
            road_input: None,
        });
    }
    out
}

/// The two elastomeric springs of a bogie (eq. 2.16) and its torsion bar (eq. 2.17).
fn secondary_suspension(config: &Config, bogie: BogieId) -> Vec<Element> {
    let v = &config.vehicle;
    let g = &config.geometry;
    // Spring lever about the car c.g. (front +l_1, rear −l_2) and about the bogie c.g. (+e_j as
    // eq. 2.16 prints it for both bogies).
    let (car_x, bogie_x) = match bogie {
        BogieId::Front => (g.front_spring_x_m, g.front_spring_from_bogie_m),
        BogieId::Rear => (-g.rear_spring_x_m, g.rear_spring_from_bogie_m),
    };
    let mut out = Vec::with_capacity(3);
    for side in Side::ALL {
        let y = side.y(g.spring_left_m, g.spring_right_m);
        out.push(Element {
            kind: ElementKind::ElastomericSpring,
            stiffness: v.elastomeric_spring.stiffness_n_per_m,
            damping: v.elastomeric_spring.damping_n_s_per_m,
            deformation: deformation(&[
                (Dof::BogieVertical(bogie), 1.0),
                (Dof::BogieRoll(bogie), y),
                (Dof::BogiePitch(bogie), bogie_x),
                (Dof::CarVertical, -1.0),
                (Dof::CarRoll, -y),
                (Dof::CarPitch, -car_x),
            ]),
            road_input: None,
        });
    }
    // Twist = (a_l + a_r)(θ_b − θ_c)/l_t (eq. 2.17, model-notes "Elements" 4): a deformation vector in rad.
    let ratio = (g.spring_left_m + g.spring_right_m) / v.torsion_bar.lever_m;
    out.push(Element {
        kind: ElementKind::TorsionBar,
        stiffness: v.torsion_bar.stiffness_n_m_per_rad,
        damping: v.torsion_bar.damping_n_m_s_per_rad,
        deformation: deformation(&[(Dof::BogieRoll(bogie), ratio), (Dof::CarRoll, -ratio)]),
        road_input: None,
    });
    out
}
