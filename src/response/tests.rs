//! The response stage against independent computations: the direct solve with the full 8×8
//! cross-spectral matrix, grid refinement, and the excitation switches.

use super::*;
use crate::excitation::track::wheel_input_cross_spectrum;
use crate::excitation::track::TrackSpectrum;
use crate::excitation::wheel::WheelExcitation;
use crate::modal::direct_frf;
use crate::model::{DofVector, Model};
use crate::units::KMH_PER_M_PER_S;

fn nominal(config: &Config) -> ResponseModel {
    let model = Model::new(config, 1.0).expect("model");
    let wheels = WheelExcitation::from_config(config);
    ResponseModel::new(config, ModalModel::new(&model).expect("modal"), &wheels).expect("response")
}

/// The response model at full load with Table 4.3's damping ratios on the modes (the
/// pipeline's), for the tests of the submodules.
pub(super) fn with_table_damping(config: &Config) -> ResponseModel {
    let model = Model::new(config, 1.0).expect("model");
    let modal = ModalModel::new(&model)
        .expect("modal")
        .with_damping(&config.damping);
    let wheels = WheelExcitation::from_config(config);
    ResponseModel::new(config, modal, &wheels).expect("response")
}

fn output_vectors(config: &Config) -> [DofVector; N_OUTPUT] {
    let op = &config.operator_point;
    [
        car_floor_point(op.x_m, op.y_m),
        dof_output(Dof::CarVertical),
        dof_output(Dof::CarRoll),
        dof_output(Dof::CarPitch),
    ]
}

#[test]
fn track_psd_matches_direct_solve_with_full_cross_spectrum() {
    let config = Config::mr73();
    let response = nominal(&config);
    let track = TrackSpectrum::from_config(&config).expect("track");
    let v = 60.0 / KMH_PER_M_PER_S;
    let psd = response.track_psd(&track, v);
    let outputs = output_vectors(&config);
    for i in (0..response.grid_hz.len()).step_by(37) {
        let f = response.grid_hz[i];
        let (sl, sr) = track.rail_temporal_psds(f, v);
        let s =
            wheel_input_cross_spectrum(sl, sr, config.track.lr_coherence, &config.axle_x_m(), v, f)
                .expect("cross spectrum");
        let w2 = (2.0 * PI * f).powi(2);
        for (o, c) in outputs.iter().enumerate() {
            let a = direct_frf(&response.modal.matrices, c, f).map(|h| -w2 * h);
            let mut direct = Complex64::new(0.0, 0.0);
            // The 64 terms cancel deeply where the axle delays put a notch: round-off is
            // relative to their magnitudes, not to the (tiny) sum.
            let mut scale = 0.0;
            for j in 0..N_WHEEL {
                for k in 0..N_WHEEL {
                    direct += a[j] * s[j][k] * a[k].conj();
                    scale += (a[j] * s[j][k] * a[k].conj()).norm();
                }
            }
            let rel = (psd[o][i] - direct.re).abs() / scale;
            assert!(
                rel < 1e-9,
                "output {o} at {f} Hz: {} vs {}",
                psd[o][i],
                direct.re
            );
        }
    }
}

#[test]
fn wheel_lines_match_direct_solve() {
    let config = Config::mr73();
    let response = nominal(&config);
    let wheels = WheelExcitation::from_config(&config);
    let lines = wheels.lines(50.0 / KMH_PER_M_PER_S, 20.0);
    assert!(lines.len() >= 3);
    let given = response.wheel_lines(&lines, WheelPhases::Given);
    let independent = response.wheel_lines(&lines, WheelPhases::Independent);
    let kt = config.vehicle.tyre.stiffness_n_per_m;
    let mut force_only = response.modal.matrices.clone();
    force_only.input_damping *= 0.0;
    force_only.input_stiffness /= kt;
    for (o, c) in output_vectors(&config).iter().enumerate() {
        for (n, line) in lines.iter().enumerate() {
            let road = direct_frf(&response.modal.matrices, c, line.freq_hz);
            let force = direct_frf(&force_only, c, line.freq_hz);
            let y: [Complex64; N_WHEEL] = std::array::from_fn(|j| {
                road[j] * line.displacement_m[j] + force[j] * line.force_n[j]
            });
            let w2 = (2.0 * PI * line.freq_hz).powi(2);
            let sum = y.iter().sum::<Complex64>().norm();
            let own = y.iter().map(|y| y.norm_sqr()).sum::<f64>().sqrt();
            let bound = y.iter().map(|y| y.norm()).sum::<f64>();
            let cases = [
                ("given", &given.chosen, sum),
                ("independent", &independent.chosen, own),
                ("bound", &given.worst_case, bound),
                ("bound", &independent.worst_case, bound),
            ];
            for (what, got, amplitude) in cases {
                let expected = w2 * amplitude;
                let rel = (got[o][n].amplitude - expected).abs() / expected;
                assert!(
                    rel < 1e-9,
                    "{what}: output {o} line {n}: {} vs {expected}",
                    got[o][n].amplitude
                );
            }
        }
    }
}

#[test]
fn grid_has_the_band_edges_as_nodes_and_resolves_every_mode() {
    let config = Config::mr73();
    let response = nominal(&config);
    let g = &response.grid_hz;
    for edge in [0.5, 4.0, 8.0, 20.0] {
        assert!(g.contains(&edge), "{edge} Hz is not a node");
    }
    assert!(g.windows(2).all(|w| w[1] > w[0]));
    for m in response
        .modal
        .modes
        .iter()
        .filter(|m| m.damped_frequency_hz < 20.0)
    {
        let half_width = m.damping_ratio * m.natural_frequency_hz;
        let i = g
            .partition_point(|&f| f < m.damped_frequency_hz)
            .min(g.len() - 1);
        let local = g[i] - g[i.saturating_sub(1)];
        assert!(
            local <= 0.5 * half_width + 1e-12,
            "{}: step {local} vs half-width {half_width}",
            m.label
        );
    }
}

/// The fast path (delay classes, projected wheel patterns) regroups the same sums as the PSD
/// route (4-output transfer functions, 8-wheel line responses): they agree to round-off, also
/// at creep speeds (0.72 and 1.08 km/h: below 1.4 km/h on this test's 0.01 Hz grid), where
/// both drop the same aliased axle-pair terms.
#[test]
fn fast_metrics_equal_the_psd_and_line_route() {
    let mut config = Config::mr73();
    config.analysis.resolution /= 2.0;
    config.analysis.max_step_hz /= 2.0;
    let response = nominal(&config);
    let track = TrackSpectrum::from_config(&config).expect("track");
    let wheels = WheelExcitation::from_config(&config);
    let b = response.bands;
    for kmh in [0.72, 1.08, 3.0, 20.0, 45.0, 60.0, 75.0, 90.0] {
        let v = kmh / KMH_PER_M_PER_S;
        let fast = response
            .evaluate_metrics(&track, v, &wheels, v)
            .expect("fast");
        let shares = response.axle_pair_shares(v);
        assert_eq!(shares.is_some(), kmh < 2.0, "{kmh} km/h: {shares:?}");
        let psd = response.track_power(&track, v, shares.as_ref());
        let lines = response.wheel_lines(&wheels.lines(v, b.highest_hz()), wheels.phases());
        for (k, o) in Output::EVALUATED.iter().enumerate() {
            let w = response.weights(*o);
            let dot = |u: &[f64]| {
                u.iter()
                    .zip(&psd[o.index()])
                    .map(|(a, s)| a * s)
                    .sum::<f64>()
            };
            let metrics = |l: &[Line]| {
                let ms = |band, weighting| line_mean_square(l, band, weighting).expect("lines");
                [
                    ms(b.overall, None),
                    ms(b.overall, Some(o.weighting(b.weighting))),
                    ms(b.comfort, None),
                ]
            };
            let reference = MeanSquares {
                track: [dot(w.overall), dot(w.weighted), dot(w.band)],
                wheel: metrics(&lines.chosen[o.index()]),
                wheel_worst_case: metrics(&lines.worst_case[o.index()]),
            };
            let parts = [
                (fast[k].track, reference.track),
                (fast[k].wheel, reference.wheel),
                (fast[k].wheel_worst_case, reference.wheel_worst_case),
            ];
            for (got, want) in parts {
                for m in 0..N_METRIC {
                    assert!(
                        (got[m] - want[m]).abs() <= 1e-9 * want[m],
                        "{kmh} km/h {o:?} metric {m}: {} vs {}",
                        got[m],
                        want[m]
                    );
                }
            }
        }
    }
}
