//! Calibrated modal damping against what it promises: the requested ratios at the same
//! natural frequencies and shapes, resonance peaks that scale as 1/ζ, and the element model
//! back when the ratios are the element model's own.

use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::modal::ModalModel;
use metro_ride::model::{dof_output, Dof, N_WHEEL};
use metro_ride::params::{Config, DampingModel};

fn modal(config: &Config, load: f64) -> ModalModel {
    Evaluator::new(config.clone())
        .expect("evaluator")
        .response_model(load)
        .expect("response")
        .modal
        .clone()
}

fn elements_config() -> Config {
    let mut c = Config::mr73();
    c.damping.model = DampingModel::Elements;
    c
}

#[test]
fn every_mode_carries_its_requested_ratio_at_the_same_natural_frequency_and_shape() {
    for load in [0.0, 0.6, 1.0, 1.5] {
        let elements = modal(&elements_config(), load);
        let calibrated = modal(&Config::mr73(), load);
        let wanted = elements.target_ratios(&Config::mr73().damping.modal_ratios);
        assert_eq!(calibrated.modes.len(), 23);
        for ((e, c), zeta) in elements.modes.iter().zip(&calibrated.modes).zip(&wanted) {
            assert!(
                (c.damping_ratio - zeta).abs() < 1e-12,
                "{}: {}",
                c.label,
                c.damping_ratio
            );
            let omega_n = c.eigenvalue.norm() / (2.0 * std::f64::consts::PI);
            assert!((omega_n - e.natural_frequency_hz).abs() < 1e-12 * omega_n);
            assert!((-c.eigenvalue.re / c.eigenvalue.norm() - zeta).abs() < 1e-12);
            assert_eq!(c.shape, e.shape);
            assert_eq!(c.label, e.label);
        }
    }
    // At full load every mode takes its own Table 4.3 row's ratio.
    let full = modal(&Config::mr73(), 1.0);
    for (mode, row) in full.modes.iter().zip(full.thesis_matches()) {
        let row = row.expect("every mode matches its Table 4.3 row at full load");
        assert!(
            (mode.damping_ratio - row.damping_ratio).abs() < 1e-12,
            "{}",
            mode.label
        );
    }
}

/// |H| of the car-body bounce to an identical road input at all wheels, scanned near `f_hz`.
fn peak(modal: &ModalModel, f_hz: f64) -> f64 {
    let out = modal.output(&dof_output(Dof::CarVertical));
    (0..=400)
        .map(|i| f_hz * (0.9 + 0.2 * i as f64 / 400.0))
        .map(|f| {
            let h = modal.road_frf(&out, f);
            (0..N_WHEEL)
                .map(|j| h[j])
                .sum::<num_complex::Complex64>()
                .norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_resonance_peak_of_a_changed_mode_scales_as_one_over_its_ratio() {
    let base = Config::mr73();
    let mut doubled = base.clone();
    doubled.damping.modal_ratios.car_vertical = vec![0.10];
    let (a, b) = (modal(&base, 1.0), modal(&doubled, 1.0));
    let mode = a
        .modes
        .iter()
        .find(|m| m.label.starts_with("car vertical"))
        .expect("car vertical mode");
    let ratio = peak(&a, mode.natural_frequency_hz) / peak(&b, mode.natural_frequency_hz);
    assert!((ratio - 2.0).abs() <= 0.05 * 2.0, "peak ratio {ratio}");
}

#[test]
fn modal_damping_at_the_element_ratios_is_the_element_model() {
    let config = elements_config();
    let mut e = Evaluator::new(config.clone()).expect("evaluator");
    let elements = e.response_model(1.0).expect("response").modal.clone();
    let own: Vec<f64> = elements.modes.iter().map(|m| m.damping_ratio).collect();
    let calibrated = elements.clone().with_mode_ratios(&own);
    let out = elements.output(&dof_output(Dof::CarVertical));
    for f in [0.7, 1.55, 2.3, 2.9, 4.5, 6.3, 9.8, 16.4, 21.9, 26.6, 37.3] {
        let (x, y) = (elements.road_frf(&out, f), calibrated.road_frf(&out, f));
        for j in 0..N_WHEEL {
            assert!(
                (x[j] - y[j]).norm() <= 1e-9 * x[j].norm(),
                "{f} Hz wheel {j}"
            );
        }
    }
    // The same through the whole pipeline: every family's ratios set to the element model's.
    let mut modal_config = Config::mr73();
    let ratios = &mut modal_config.damping.modal_ratios;
    let wanted = elements.target_ratios(ratios);
    for (list, family) in [
        (&mut ratios.car_roll, "car roll"),
        (&mut ratios.car_bogie_lateral, "car and bogie lateral"),
        (&mut ratios.car_vertical, "car vertical"),
        (&mut ratios.car_pitch, "car pitch"),
        (&mut ratios.bogie_pitch, "bogie pitch"),
        (&mut ratios.bogie_vertical, "bogie vertical"),
        (&mut ratios.bogie_roll, "bogie roll"),
        (&mut ratios.axle_roll, "axle roll"),
        (&mut ratios.axle_vertical, "axle vertical"),
        (&mut ratios.axle_lateral, "axle lateral"),
    ] {
        *list = elements
            .modes
            .iter()
            .zip(elements.thesis_matches())
            .filter(|(m, row)| row.map_or(m.family, |r| r.family).name() == family)
            .map(|(m, _)| m.damping_ratio)
            .collect();
    }
    assert_eq!(elements.target_ratios(ratios), own);
    assert_ne!(wanted, own);
    let op = OperatingPoint {
        speed_m_per_s: 60.0 / 3.6,
        load_fraction: 1.0,
    };
    let a = Evaluator::new(config)
        .expect("e")
        .evaluate(op)
        .expect("elements");
    let b = Evaluator::new(modal_config)
        .expect("m")
        .evaluate(op)
        .expect("modal");
    for (x, y) in [
        (a.vertical.weighted.total, b.vertical.weighted.total),
        (a.roll.overall.total, b.roll.overall.total),
        (a.pitch.band.total, b.pitch.band.total),
        (
            a.point_vibration_total_value_m_per_s2,
            b.point_vibration_total_value_m_per_s2,
        ),
    ] {
        assert!((x - y).abs() <= 1e-9 * x, "{x} vs {y}");
    }
}

/// The stored grid transfer functions (residue form) and the pointwise modal sum agree under
/// the calibrated damping too.
#[test]
fn grid_and_pointwise_transfer_functions_agree_under_modal_damping() {
    let m = modal(&Config::mr73(), 1.0);
    let outputs = [
        m.output(&dof_output(Dof::CarVertical)),
        m.output(&dof_output(Dof::CarPitch)),
        m.output(&dof_output(Dof::CarRoll)),
    ];
    let grid = [0.5, 1.04, 2.33, 2.93, 4.54, 6.27, 9.8, 16.4, 20.0];
    let h = m.road_frf_grid(&outputs, &grid);
    for (o, out) in outputs.iter().enumerate() {
        for (i, &f) in grid.iter().enumerate() {
            let point = m.road_frf(out, f);
            let scale = point.iter().map(|x| x.norm()).fold(0.0, f64::max);
            for (j, p) in point.iter().enumerate() {
                let g = h[(i, o * N_WHEEL + j)];
                let d = (num_complex::Complex64::new(g.re, g.im) - p).norm();
                assert!(
                    d <= 1e-9 * scale,
                    "output {o} {f} Hz wheel {j}: {g:?} vs {p}"
                );
            }
        }
    }
}
