//! Physics checks of the assembled model: symmetry, definiteness, rigid-body motions that
//! deform nothing, and static equilibrium under gravity.

use super::*;
use crate::params::Config;

fn model() -> Model {
    Model::new(&Config::mr73(), 1.0).expect("nominal model")
}

fn min_max_eigen(m: &assembly::DofMatrix) -> (f64, f64) {
    let eig = m.symmetric_eigen();
    let min = eig
        .eigenvalues
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let max = eig
        .eigenvalues
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    (min, max)
}

#[test]
fn mass_is_symmetric_positive_definite() {
    let m = &model().matrices.mass;
    assert_eq!(m, &m.transpose());
    let (min, _) = min_max_eigen(m);
    assert!(min > 0.0, "smallest mass eigenvalue {min}");
}

#[test]
fn stiffness_and_damping_are_symmetric_positive_semidefinite() {
    let mx = model().matrices;
    for (name, m) in [("K", &mx.stiffness), ("C", &mx.damping)] {
        let asym = (m - m.transpose()).abs().max();
        assert!(asym <= 1e-12 * m.abs().max(), "{name} asymmetry {asym}");
        let (min, max) = min_max_eigen(m);
        // Round-off of an eigen-solve is ~1e-15 of the largest eigenvalue.
        assert!(
            min >= -1e-12 * max,
            "{name} has eigenvalue {min} (max {max})"
        );
    }
}

#[test]
fn seventy_elements_of_the_right_kinds() {
    let m = model();
    let count = |k: ElementKind| m.elements.iter().filter(|e| e.kind == k).count();
    assert_eq!(m.elements.len(), 70);
    assert_eq!(count(ElementKind::TyreVertical), 8);
    assert_eq!(count(ElementKind::TyreLateral), 8);
    assert_eq!(count(ElementKind::RubberMountVertical), 16);
    assert_eq!(count(ElementKind::RubberMountLateral), 16);
    assert_eq!(count(ElementKind::MotorMountVertical), 8);
    assert_eq!(count(ElementKind::MotorMountLateral), 8);
    assert_eq!(count(ElementKind::ElastomericSpring), 4);
    assert_eq!(count(ElementKind::TorsionBar), 2);
}

#[test]
fn rigid_vertical_translation_deforms_nothing() {
    let m = model();
    let mut q = DofVector::zeros();
    for d in Dof::all() {
        if d.motion() == Motion::Vertical {
            q[d.index()] = 0.01;
        }
    }
    let road = [0.01; 8];
    for e in &m.elements {
        let delta = e.deformation_at(&q, &road);
        assert!(delta.abs() < 1e-15, "{:?} deforms by {delta}", e.kind);
    }
}

#[test]
fn rigid_roll_about_the_track_deforms_nothing() {
    let c = Config::mr73();
    let g = &c.geometry;
    let m = model();
    let angle = 0.002;
    // Heights above the track datum of each body's c.g. (the car has no lateral DOF).
    let axle_h = g.axle_cg_height_m;
    let bogie_h = axle_h + g.mount_above_axle_cg_m + g.mount_below_bogie_cg_m;
    let mut q = DofVector::zeros();
    for d in Dof::all() {
        match d {
            Dof::AxleRoll(_) | Dof::BogieRoll(_) | Dof::CarRoll => q[d.index()] = angle,
            Dof::AxleLateral(_) => q[d.index()] = -axle_h * angle,
            Dof::BogieLateral(_) => q[d.index()] = -bogie_h * angle,
            _ => {}
        }
    }
    let mut road = [0.0; 8];
    for w in Wheel::all() {
        road[w.index()] = w.side.y(g.tyre_left_m, g.tyre_right_m) * angle;
    }
    for e in &m.elements {
        let delta = e.deformation_at(&q, &road);
        assert!(delta.abs() < 1e-15, "{:?} deforms by {delta}", e.kind);
    }
}

#[test]
fn static_deflection_carries_the_whole_weight_on_the_tyres() {
    const G: f64 = 9.81;
    let c = Config::mr73();
    let m = model();
    let mx = &m.matrices;
    let mut weight = DofVector::zeros();
    let mut total = 0.0;
    for d in Dof::all() {
        // Gravity acts on the vertical DOFs only; the car's lateral share is not extra mass.
        if d.motion() == Motion::Vertical {
            let mass = mx.mass[(d.index(), d.index())];
            weight[d.index()] = -mass * G;
            total += mass * G;
        }
    }
    let q = mx.stiffness.lu().solve(&weight).expect("K is regular");
    let tyre_force: f64 = m
        .elements
        .iter()
        .filter(|e| e.kind == ElementKind::TyreVertical)
        .map(|e| e.stiffness * e.deformation_at(&q, &[0.0; 8]))
        .sum();
    let expected =
        (c.vehicle.car_body.mass_kg + 2.0 * c.vehicle.bogie.mass_kg + 4.0 * c.vehicle.axle.mass_kg)
            * G;
    assert!((total - expected).abs() < 1e-9 * expected);
    // Compression is negative deformation: the tyres push up with the total weight.
    assert!(
        (tyre_force + expected).abs() < 1e-9 * expected,
        "{tyre_force} vs {expected}"
    );
}

#[test]
fn road_input_matrices_match_eq_4_14() {
    let c = Config::mr73();
    let mx = model().matrices;
    let kt = c.vehicle.tyre.stiffness_n_per_m;
    let w = Wheel {
        axle: AxleId::A2,
        side: Side::Right,
    };
    let col = mx.input_stiffness.column(w.index());
    assert_eq!(col[Dof::AxleVertical(AxleId::A2).index()], kt);
    assert_eq!(
        col[Dof::AxleRoll(AxleId::A2).index()],
        -c.geometry.tyre_right_m * kt
    );
    assert_eq!(col.iter().filter(|v| **v != 0.0).count(), 2);
}

#[test]
fn load_outside_range_is_rejected() {
    let c = Config::mr73();
    for bad in [f64::NAN, -0.1, 1.6, f64::INFINITY] {
        assert!(Model::new(&c, bad).is_err(), "load {bad} accepted");
    }
    assert!(Model::new(&c, 0.0).is_ok());
}

#[test]
fn a_load_change_only_rebuilds_the_mass_matrix() {
    let c = Config::mr73();
    let base = Model::new(&c, 0.0).expect("model");
    for load in [0.3, 1.0, 1.5] {
        let moved = base.at_load(&c, load).expect("at load");
        let fresh = Model::new(&c, load).expect("model");
        assert_eq!(moved.load_fraction, load);
        assert_eq!(moved.matrices.mass, fresh.matrices.mass);
        assert_eq!(moved.matrices.stiffness, fresh.matrices.stiffness);
        assert_eq!(moved.matrices.damping, fresh.matrices.damping);
        assert_eq!(
            moved.matrices.input_stiffness,
            fresh.matrices.input_stiffness
        );
        assert_eq!(moved.matrices.input_damping, fresh.matrices.input_damping);
    }
    assert!(base.at_load(&c, -0.1).is_err());
    assert!(base.at_load(&c, f64::NAN).is_err());
}
