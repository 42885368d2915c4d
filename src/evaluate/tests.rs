//! The stages below checked through the whole pipeline, which alone sets up an operating
//! point: the response grid's refinement at creep speeds and under halving, and the modal
//! stage's per-wheel pair responses against the modal sum.

use super::{Evaluator, OperatingPoint};
use crate::excitation::wheel::WheelExcitation;
use crate::model::{car_floor_point, dof_output, Dof, N_WHEEL};
use crate::params::{Config, DampingModel};
use crate::units::KMH_PER_M_PER_S;
use faer::Mat;

fn all_rms(e: &mut Evaluator, kmh: f64) -> Vec<f64> {
    let r = e
        .evaluate(OperatingPoint {
            speed_m_per_s: kmh / KMH_PER_M_PER_S,
            load_fraction: 1.0,
        })
        .expect("evaluate");
    [r.vertical, r.roll, r.pitch]
        .iter()
        .flat_map(|a| [a.overall.track, a.weighted.track, a.band.track])
        .collect()
}

/// At creep speeds (a station stop: 0.1-0.3 m/s) the longest axle spacing's phasor turns by
/// 5-16 rad per 0.02 Hz step. Against a grid 40 times finer, which resolves them (16 or more
/// points per period), the default grid's track rms agree within 1.5e-3 (measured: ≤ 5.3e-4)
/// because the aliased classes are dropped; summed as they were, they gave 3e-3 to 9e-2.
#[test]
fn creep_speed_track_rms_match_a_grid_that_resolves_the_axle_delays() {
    let mut fine_config = Config::mr73();
    fine_config.analysis.max_step_hz = 0.0005;
    fine_config.analysis.resolution = 1.0 / 64.0;
    let mut default = Evaluator::new(Config::mr73()).expect("evaluator");
    let mut fine = Evaluator::new(fine_config).expect("evaluator");
    for v in [0.1, 0.2, 0.3] {
        let kmh = v * KMH_PER_M_PER_S;
        let (a, b) = (all_rms(&mut default, kmh), all_rms(&mut fine, kmh));
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x - y).abs() <= 1.5e-3 * y,
                "{v} m/s: {x} vs {y} (resolved)"
            );
        }
    }
}

/// Halving the grid's step (and the step at the resonances) changes no track rms at 100 % load
/// by more than 1e-4 relative, at 20-90 km/h (model-notes "Excitation").
fn assert_halving_holds(coarse_config: Config) {
    let mut fine_config = coarse_config.clone();
    fine_config.analysis.resolution /= 2.0;
    fine_config.analysis.max_step_hz /= 2.0;
    let mut coarse = Evaluator::new(coarse_config).expect("evaluator");
    let mut fine = Evaluator::new(fine_config).expect("evaluator");
    for kmh in [20.0, 45.0, 60.0, 75.0, 90.0] {
        let (a, b) = (all_rms(&mut coarse, kmh), all_rms(&mut fine, kmh));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-4 * y, "{kmh} km/h: {x} vs {y} (finer)");
        }
    }
}

#[test]
fn halving_the_frequency_step_changes_no_rms_by_more_than_1e_4() {
    assert_halving_holds(Config::mr73());
}

/// With a tenth of every damper's coefficient the lightest mode has ζ < 1e-3 (a half-width
/// far below the uniform step): the refined windows must still resolve it.
#[test]
fn halving_holds_with_a_tenth_of_the_damping() {
    let mut config = Config::mr73();
    config.damping.model = crate::params::DampingModel::Elements;
    let v = &mut config.vehicle;
    for c in [
        &mut v.elastomeric_spring.damping_n_s_per_m,
        &mut v.rubber_mount.damping_n_s_per_m,
        &mut v.rubber_mount.radial_damping_n_s_per_m,
        &mut v.motor_mount.damping_n_s_per_m,
        &mut v.tyre.damping_n_s_per_m,
        &mut v.tyre.lateral_damping_n_s_per_m,
        &mut v.torsion_bar.damping_n_m_s_per_rad,
    ] {
        *c *= 0.1;
    }
    let lightest = Evaluator::new(config.clone())
        .expect("evaluator")
        .modes(1.0)
        .expect("modes")
        .iter()
        .map(|m| m.damping_ratio)
        .fold(1.0, f64::min);
    assert!(lightest < 1e-3, "lightest ζ {lightest}");
    assert_halving_holds(config);
}

#[test]
fn pair_responses_equal_the_modal_sum() {
    for damping in [DampingModel::Modal, DampingModel::Elements] {
        let mut config = Config::mr73();
        config.damping.model = damping;
        let wheels = WheelExcitation::from_config(&config);
        let mut e = Evaluator::new(config).expect("evaluator");
        let modal = &e.response_model(0.7).expect("response").modal;
        let patterns = wheels.wheel_patterns();
        let column = |f: &dyn Fn(usize, usize) -> num_complex::Complex64| {
            Mat::from_fn(N_WHEEL, patterns.len(), f)
        };
        let loads = modal.modal_loads(
            column(&|j, k| patterns[k].displacement_m[j]).as_ref(),
            column(&|j, k| patterns[k].force_per_w2[j]).as_ref(),
        );
        let outputs = [
            modal.output(&car_floor_point(5.38, 0.0)),
            modal.output(&dof_output(Dof::CarRoll)),
            modal.output(&dof_output(Dof::CarPitch)),
        ];
        let refs = [&outputs[0], &outputs[1], &outputs[2]];
        let pairs = modal
            .pair_responses(&refs, loads.clone())
            .expect("all pairs");
        for (k, f_hz) in [(0, 1.2), (0, 5.9), (1, 2.93), (3, 9.8), (5, 19.0)] {
            let fast = pairs
                .respond::<3, N_WHEEL>(k * N_WHEEL, f_hz)
                .expect("fast");
            let slow = modal
                .respond_each::<3, N_WHEEL>(&refs, &loads, k * N_WHEEL, f_hz)
                .expect("slow");
            for (a, b) in fast.iter().flatten().zip(slow.iter().flatten()) {
                assert!((a - b).norm() <= 1e-10 * b.norm().max(1e-12), "{a} vs {b}");
            }
        }
    }
}
