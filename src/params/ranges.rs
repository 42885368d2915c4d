//! The stated range of every number of the model configuration, and the integration-grid
//! budget its analysis settings imply.
//!
//! The ranges are physical: they hold every metro or light-rail car on rubber tyres or steel
//! wheels with margin (the MR-73's values sit well inside), and refuse what no car has (an
//! axle of 10^12 kg, a roughness of 10^300 m³) before it turns into a prediction of 10^152
//! m/s². [`check`] runs inside [`Config::validate`], after the sign checks, so the CLI, the
//! node and replay refuse the same files with the same words.

use super::Config;
use crate::limits::{Range, RangeError};

/// Masses of the rigid bodies, kg.
const CAR_BODY_MASS: Range = Range::closed(1_000.0, 200_000.0, "kg");
const BOGIE_MASS: Range = Range::closed(100.0, 50_000.0, "kg");
const AXLE_MASS: Range = Range::closed(10.0, 20_000.0, "kg");
/// Roll and pitch inertias, kg·m².
const CAR_BODY_INERTIA: Range = Range::closed(100.0, 1e8, "kg m^2");
const BOGIE_INERTIA: Range = Range::closed(1.0, 1e6, "kg m^2");
const AXLE_INERTIA: Range = Range::closed(1.0, 1e6, "kg m^2");
/// Linear stiffness, N/m, and damping, N·s/m, of springs, mounts and tyres.
const STIFFNESS: Range = Range::closed(1e3, 1e10, "N/m");
const DAMPING: Range = Range::closed(1.0, 1e8, "N s/m");
const DAMPING_OR_ZERO: Range = Range::closed(0.0, 1e8, "N s/m");
/// Torsion bar, N·m/rad and N·m·s/rad.
const TORSION_STIFFNESS: Range = Range::closed(1e2, 1e10, "N m/rad");
const TORSION_DAMPING: Range = Range::closed(1.0, 1e8, "N m s/rad");
/// Rolling radius, m.
const TYRE_RADIUS: Range = Range::closed(0.1, 1.5, "m");
/// Lever arms and offsets from a body's c.g., m.
const LEVER: Range = Range::closed(0.01, 5.0, "m");
const LONGITUDINAL: Range = Range::closed(0.1, 15.0, "m");
const OFFSET: Range = Range::closed(-5.0, 5.0, "m");
const LATERAL: Range = Range::above(0.0, 2.5, "m");
const HEIGHT: Range = Range::above(0.0, 3.0, "m");
/// Load fractions of the rated passenger load.
const LOAD_FRACTION: Range = Range::closed(0.0, 3.0, "");
const MAX_LOAD_FRACTION: Range = Range::above(0.0, 3.0, "");
const PASSENGER_MASS: Range = Range::above(0.0, 100_000.0, "kg");
/// Highest operating speed, m/s (360 km/h).
const MAX_SPEED: Range = Range::above(0.0, 100.0, "m/s");
/// Track roughness: ISO 8608's roughest class H is below 6.6e-2 m³ at 0.1 cycle/m.
const S0: Range = Range::above(0.0, 0.1, "m^3");
const N0: Range = Range::closed(0.001, 10.0, "cycle/m");
const WAVINESS: Range = Range::closed(0.5, 5.0, "");
/// Welch estimation of a measured profile.
const WELCH_DX: Range = Range::closed(0.001, 10.0, "m");
const WELCH_NFFT: Range = Range::closed(8.0, 1_048_576.0, "samples");
const WELCH_OVERLAP: Range = Range::closed(0.0, 0.95, "");
/// Wheel defects: out-of-roundness is also below 10 % of the radius (checked with it).
const WHEEL_DEFECT: Range = Range::closed(0.0, 0.05, "m");
const PHASE: Range = Range::closed(-100.0, 100.0, "rad");
/// Analysis band edges, Hz (the model's bodies are rigid: its modes lie below 40 Hz).
const BAND_EDGE: Range = Range::closed(0.01, 200.0, "Hz");
const MAX_STEP: Range = Range::closed(1e-4, 1.0, "Hz");
const RESOLUTION: Range = Range::closed(1e-3, 1.0, "");

/// Most nodes the integration grid may have (the MR-73's has 1,062). Each node holds the
/// transfer functions of every output, about 1 KB, and costs time at every load change.
pub const MAX_GRID_POINTS: f64 = 200_000.0;
/// Modes of the model (each may add a refined window to the grid).
const MODES: f64 = 23.0;
/// Steps of a refined window outside its Lorentzian part, and the fewest per interval
/// (`response::grid`'s `WINDOW_STEPS` on both sides and its `MIN_STEPS` per interval).
const WINDOW_OVERHEAD_STEPS: f64 = 2.0 * 12.0 + 3.0 * 6.0;

/// An upper bound of the integration grid's node count: the uniform part (band over step),
/// plus per mode the nodes its refined window may add (the Lorentzian's integral π/res, and the
/// window's own uniform steps).
pub fn grid_points_bound(band_low_hz: f64, band_high_hz: f64, step_hz: f64, res: f64) -> f64 {
    (band_high_hz - band_low_hz) / step_hz
        + MODES * (std::f64::consts::PI / res + WINDOW_OVERHEAD_STEPS)
}

/// Checks every number of `c` against its stated range, and the grid budget.
pub fn check(c: &Config) -> Result<(), RangeError> {
    let v = &c.vehicle;
    let g = &c.geometry;
    let t = &c.track;
    let a = &c.analysis;
    let checks: [(&str, f64, Range); 63] = [
        (
            "vehicle.car_body.mass_kg",
            v.car_body.mass_kg,
            CAR_BODY_MASS,
        ),
        (
            "vehicle.car_body.roll_inertia_kg_m2",
            v.car_body.roll_inertia_kg_m2,
            CAR_BODY_INERTIA,
        ),
        (
            "vehicle.car_body.pitch_inertia_kg_m2",
            v.car_body.pitch_inertia_kg_m2,
            CAR_BODY_INERTIA,
        ),
        (
            "vehicle.car_body.lateral_share_per_bogie",
            v.car_body.lateral_share_per_bogie,
            Range::closed(0.0, 1.0, ""),
        ),
        ("vehicle.bogie.mass_kg", v.bogie.mass_kg, BOGIE_MASS),
        (
            "vehicle.bogie.roll_inertia_kg_m2",
            v.bogie.roll_inertia_kg_m2,
            BOGIE_INERTIA,
        ),
        (
            "vehicle.bogie.pitch_inertia_kg_m2",
            v.bogie.pitch_inertia_kg_m2,
            BOGIE_INERTIA,
        ),
        ("vehicle.axle.mass_kg", v.axle.mass_kg, AXLE_MASS),
        (
            "vehicle.axle.roll_inertia_kg_m2",
            v.axle.roll_inertia_kg_m2,
            AXLE_INERTIA,
        ),
        (
            "vehicle.elastomeric_spring.stiffness_n_per_m",
            v.elastomeric_spring.stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.elastomeric_spring.damping_n_s_per_m",
            v.elastomeric_spring.damping_n_s_per_m,
            DAMPING,
        ),
        (
            "vehicle.rubber_mount.stiffness_n_per_m",
            v.rubber_mount.stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.rubber_mount.damping_n_s_per_m",
            v.rubber_mount.damping_n_s_per_m,
            DAMPING,
        ),
        (
            "vehicle.rubber_mount.radial_stiffness_n_per_m",
            v.rubber_mount.radial_stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.rubber_mount.radial_damping_n_s_per_m",
            v.rubber_mount.radial_damping_n_s_per_m,
            DAMPING,
        ),
        (
            "vehicle.motor_mount.stiffness_n_per_m",
            v.motor_mount.stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.motor_mount.damping_n_s_per_m",
            v.motor_mount.damping_n_s_per_m,
            DAMPING,
        ),
        (
            "vehicle.motor_mount.lateral_stiffness_n_per_m",
            v.motor_mount.lateral_stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.motor_mount.lateral_damping_n_s_per_m",
            v.motor_mount.lateral_damping_n_s_per_m,
            DAMPING_OR_ZERO,
        ),
        (
            "vehicle.tyre.stiffness_n_per_m",
            v.tyre.stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.tyre.damping_n_s_per_m",
            v.tyre.damping_n_s_per_m,
            DAMPING,
        ),
        (
            "vehicle.tyre.lateral_stiffness_n_per_m",
            v.tyre.lateral_stiffness_n_per_m,
            STIFFNESS,
        ),
        (
            "vehicle.tyre.lateral_damping_n_s_per_m",
            v.tyre.lateral_damping_n_s_per_m,
            DAMPING,
        ),
        ("vehicle.tyre.radius_m", v.tyre.radius_m, TYRE_RADIUS),
        (
            "vehicle.torsion_bar.stiffness_n_m_per_rad",
            v.torsion_bar.stiffness_n_m_per_rad,
            TORSION_STIFFNESS,
        ),
        (
            "vehicle.torsion_bar.damping_n_m_s_per_rad",
            v.torsion_bar.damping_n_m_s_per_rad,
            TORSION_DAMPING,
        ),
        ("vehicle.torsion_bar.lever_m", v.torsion_bar.lever_m, LEVER),
        (
            "geometry.front_spring_x_m",
            g.front_spring_x_m,
            LONGITUDINAL,
        ),
        ("geometry.rear_spring_x_m", g.rear_spring_x_m, LONGITUDINAL),
        (
            "geometry.front_spring_from_bogie_m",
            g.front_spring_from_bogie_m,
            OFFSET,
        ),
        (
            "geometry.rear_spring_from_bogie_m",
            g.rear_spring_from_bogie_m,
            OFFSET,
        ),
        ("geometry.spring_left_m", g.spring_left_m, LATERAL),
        ("geometry.spring_right_m", g.spring_right_m, LATERAL),
        ("geometry.motor_mount_left_m", g.motor_mount_left_m, LATERAL),
        (
            "geometry.motor_mount_right_m",
            g.motor_mount_right_m,
            LATERAL,
        ),
        (
            "geometry.rubber_mount_left_m",
            g.rubber_mount_left_m,
            LATERAL,
        ),
        (
            "geometry.rubber_mount_right_m",
            g.rubber_mount_right_m,
            LATERAL,
        ),
        ("geometry.tyre_left_m", g.tyre_left_m, LATERAL),
        ("geometry.tyre_right_m", g.tyre_right_m, LATERAL),
        (
            "geometry.mount_below_bogie_cg_m",
            g.mount_below_bogie_cg_m,
            HEIGHT,
        ),
        (
            "geometry.mount_above_axle_cg_m",
            g.mount_above_axle_cg_m,
            HEIGHT,
        ),
        ("geometry.axle_cg_height_m", g.axle_cg_height_m, HEIGHT),
        (
            "geometry.inner_mount_from_bogie_m",
            g.inner_mount_from_bogie_m,
            LEVER,
        ),
        (
            "geometry.outer_mount_from_bogie_m",
            g.outer_mount_from_bogie_m,
            LEVER,
        ),
        (
            "geometry.motor_mount_from_bogie_m",
            g.motor_mount_from_bogie_m,
            LEVER,
        ),
        ("geometry.axle_from_bogie_m", g.axle_from_bogie_m, LEVER),
        (
            "load.reference_fraction",
            c.load.reference_fraction,
            LOAD_FRACTION,
        ),
        (
            "load.rated_passenger_mass_kg",
            c.load.rated_passenger_mass_kg,
            PASSENGER_MASS,
        ),
        ("load.max_fraction", c.load.max_fraction, MAX_LOAD_FRACTION),
        (
            "operation.max_speed_m_per_s",
            c.operation.max_speed_m_per_s,
            MAX_SPEED,
        ),
        ("track.s0_m3", t.s0_m3, S0),
        ("track.n0_cycle_per_m", t.n0_cycle_per_m, N0),
        ("track.waviness", t.waviness, WAVINESS),
        (
            "track.lr_coherence",
            t.lr_coherence,
            Range::closed(0.0, 1.0, ""),
        ),
        ("track.welch.dx_m", t.welch.dx_m, WELCH_DX),
        ("track.welch.nfft", t.welch.nfft as f64, WELCH_NFFT),
        ("track.welch.overlap", t.welch.overlap, WELCH_OVERLAP),
        (
            "operator_point.x_m",
            c.operator_point.x_m,
            crate::limits::FLOOR_X_M,
        ),
        (
            "operator_point.y_m",
            c.operator_point.y_m,
            crate::limits::FLOOR_Y_M,
        ),
        ("analysis.band_low_hz", a.band_low_hz, BAND_EDGE),
        ("analysis.band_high_hz", a.band_high_hz, BAND_EDGE),
        ("analysis.max_step_hz", a.max_step_hz, MAX_STEP),
        ("analysis.resolution", a.resolution, RESOLUTION),
    ];
    for (field, value, range) in checks {
        range.check(field, value)?;
    }
    for (field, values) in [
        ("wheels.oor_m", &c.wheels.oor_m),
        ("wheels.eccentricity_m", &c.wheels.eccentricity_m),
    ] {
        for (i, &x) in values.iter().enumerate() {
            WHEEL_DEFECT.check(&format!("{field}[{i}]"), x)?;
        }
    }
    for (i, &x) in c.wheels.phase_rad.iter().enumerate() {
        PHASE.check(&format!("wheels.phase_rad[{i}]"), x)?;
    }
    let points = grid_points_bound(a.band_low_hz, a.band_high_hz, a.max_step_hz, a.resolution);
    if points > MAX_GRID_POINTS {
        return Err(RangeError::budget(
            "analysis.max_step_hz, analysis.resolution",
            format!(
                "{} Hz, {} (band {}-{} Hz: up to {points:.0} grid points)",
                crate::limits::show_number(a.max_step_hz),
                crate::limits::show_number(a.resolution),
                a.band_low_hz,
                a.band_high_hz
            ),
            format!("a grid of at most {MAX_GRID_POINTS:.0} points"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mr73_configuration_is_well_inside_its_ranges() {
        let c = Config::mr73();
        assert_eq!(check(&c), Ok(()));
        let a = &c.analysis;
        let bound = grid_points_bound(a.band_low_hz, a.band_high_hz, a.max_step_hz, a.resolution);
        // The actual grid has 1,062 nodes; the bound is above it and far below the budget.
        assert!((1_062.0..20_000.0).contains(&bound), "{bound}");
    }
}
