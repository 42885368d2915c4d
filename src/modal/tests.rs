//! Checks of the modal stage: stability, the undamped limit, Table 4.3, and the modal
//! superposition against the direct solve.

use super::eigen::dynamic_matrix;
use super::*;
use crate::model::{car_floor_point, dof::BogieId, dof_output, AxleId, Dof, Model};
use crate::params::Config;
use faer::Col;

fn nominal() -> (Model, ModalModel) {
    let model = Model::new(&Config::mr73(), 1.0).expect("model");
    let modal = ModalModel::new(&model).expect("modal");
    (model, modal)
}

#[test]
fn twenty_three_stable_modes() {
    let (_, modal) = nominal();
    assert_eq!(modal.modes.len(), 23);
    assert_eq!(modal.eigenvalues.len(), 46);
    for l in &modal.eigenvalues {
        assert!(l.re < 0.0, "eigenvalue {l}");
    }
    for pair in modal.modes.windows(2) {
        assert!(pair[0].natural_frequency_hz <= pair[1].natural_frequency_hz);
    }
}

/// √eig(M^-1/2 K M^-1/2)/2π, the undamped natural frequencies.
fn undamped_frequencies(model: &Model) -> Vec<f64> {
    let mx = &model.matrices;
    let s = mx.mass.map_diagonal(|m| 1.0 / m.sqrt());
    let scaled = nalgebra::SMatrix::<f64, 23, 23>::from_diagonal(&s)
        * mx.stiffness
        * nalgebra::SMatrix::<f64, 23, 23>::from_diagonal(&s);
    let mut f: Vec<f64> = scaled
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|l| l.sqrt() / (2.0 * PI))
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

#[test]
fn light_damping_limit_matches_undamped_eigenvalues() {
    let mut model = Model::new(&Config::mr73(), 1.0).expect("model");
    model.matrices.damping *= 1e-6;
    model.matrices.input_damping *= 1e-6;
    let modal = ModalModel::new(&model).expect("modal");
    let undamped = undamped_frequencies(&model);
    for (mode, f0) in modal.modes.iter().zip(&undamped) {
        let rel = (mode.natural_frequency_hz - f0).abs() / f0;
        // ζ ~ 1e-7 here, so f_n matches to round-off and f_d = f_n √(1-ζ²) to ~1e-14.
        assert!(
            rel < 1e-9,
            "f_n {} vs undamped {f0}",
            mode.natural_frequency_hz
        );
        assert!(mode.damping_ratio > 0.0 && mode.damping_ratio < 1e-5);
        let rel_d = (mode.damped_frequency_hz - f0).abs() / f0;
        assert!(rel_d < 1e-9);
    }
}

#[test]
fn damping_ratio_is_consistent_with_frequencies() {
    let (_, modal) = nominal();
    for m in &modal.modes {
        let fd = m.natural_frequency_hz * (1.0 - m.damping_ratio.powi(2)).sqrt();
        assert!((fd - m.damped_frequency_hz).abs() < 1e-9 * fd);
    }
}

#[test]
fn every_thesis_family_within_five_percent_of_table_4_3() {
    let (_, modal) = nominal();
    let matches = modal.thesis_matches();
    // Every row of Table 4.3 finds a mode of its family, and the frequencies agree.
    assert_eq!(
        matches.iter().flatten().count(),
        23,
        "unmatched rows: {matches:?}"
    );
    for (mode, thesis) in modal.modes.iter().zip(&matches) {
        let t = thesis.expect("matched");
        let rel = mode.natural_frequency_hz / t.natural_frequency_hz - 1.0;
        assert!(
            rel.abs() < 0.05,
            "{}: {:.3} Hz vs thesis {} {} Hz",
            mode.label,
            mode.natural_frequency_hz,
            t.family,
            t.natural_frequency_hz
        );
    }
    for family in Family::ALL {
        assert!(
            matches.iter().flatten().any(|t| t.family == family),
            "{family} missing"
        );
    }
}

#[test]
fn modal_superposition_matches_direct_solve() {
    let (model, modal) = nominal();
    let outputs = [
        dof_output(Dof::CarVertical),
        dof_output(Dof::CarRoll),
        dof_output(Dof::BogiePitch(BogieId::Rear)),
        dof_output(Dof::AxleLateral(AxleId::A3)),
        car_floor_point(5.38, 0.3),
    ];
    for c in &outputs {
        let out = modal.output(c);
        for f in [0.3, 1.04, 2.3, 6.27, 12.0, 21.9, 40.0] {
            let a = modal.road_frf(&out, f);
            let b = direct_frf(&model.matrices, c, f);
            let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for j in 0..8 {
                let err = (a[j] - b[j]).norm();
                assert!(err <= 1e-9 * scale, "f {f}: {} vs {}", a[j], b[j]);
            }
        }
    }
}

/// The grid route (conjugate pairs as real basis functions, one real GEMM) against the direct
/// solve, at points that include every damped natural frequency, where a pair's two terms are
/// least alike.
#[test]
fn grid_frf_by_pairs_matches_direct_solve() {
    let (model, modal) = nominal();
    let cs = [car_floor_point(5.38, 0.3), dof_output(Dof::CarPitch)];
    let outputs: Vec<ModalOutput> = cs.iter().map(|c| modal.output(c)).collect();
    let mut grid: Vec<f64> = modal.modes.iter().map(|m| m.damped_frequency_hz).collect();
    grid.extend([0.5, 3.7, 19.9]);
    let h = modal.road_frf_grid(&outputs, &grid);
    for (o, c) in cs.iter().enumerate() {
        for (i, &f) in grid.iter().enumerate() {
            let b = direct_frf(&model.matrices, c, f);
            let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for j in 0..8 {
                let a = h[(i, o * 8 + j)];
                assert!((a - b[j]).norm() <= 1e-9 * scale, "f {f}: {a} vs {}", b[j]);
            }
        }
    }
}

#[test]
fn tyre_force_response_is_road_response_over_tyre_stiffness() {
    // A road input u at a tyre acts as a contact force k_t u (plus c_t u̇): with the damping
    // part removed the two transfer functions are proportional.
    let (model, modal) = nominal();
    let kt = Config::mr73().vehicle.tyre.stiffness_n_per_m;
    let mut mx = model.matrices.clone();
    mx.input_damping *= 0.0;
    let c = dof_output(Dof::AxleVertical(AxleId::A1));
    let out = modal.output(&c);
    for f in [1.0, 5.9, 17.0] {
        let g = modal.tyre_force_frf(&out, f);
        let h = direct_frf(&mx, &c, f);
        for j in 0..8 {
            assert!((g[j] * kt - h[j]).norm() <= 1e-9 * h[j].norm().max(1e-300));
        }
    }
}

fn identical_input_magnitude(modal: &ModalModel, dof: Dof, f: f64) -> f64 {
    let out = modal.output(&dof_output(dof));
    modal.road_frf(&out, f).iter().sum::<c64>().norm()
}

fn peak_in(modal: &ModalModel, dof: Dof, lo: f64, hi: f64) -> (f64, f64) {
    let mut best = (lo, 0.0);
    let mut f = lo;
    while f <= hi {
        let m = identical_input_magnitude(modal, dof, f);
        if m > best.1 {
            best = (f, m);
        }
        f += 0.005;
    }
    best
}

#[test]
fn car_vertical_frf_peaks_like_fig_4_1() {
    let (_, modal) = nominal();
    let (f_car, m_car) = peak_in(&modal, Dof::CarVertical, 0.5, 4.0);
    assert!((f_car - 2.3).abs() < 0.15, "car peak at {f_car} Hz");
    assert!(m_car > 1.5, "car resonance amplification {m_car}");
    // The bogie-vertical peak of z_c sits at 6.2-6.3 Hz (thesis 6.25-6.27 Hz).
    let (f_bogie, _) = peak_in(&modal, Dof::BogieVertical(BogieId::Front), 5.0, 8.0);
    assert!(
        (6.1..=6.45).contains(&f_bogie),
        "bogie peak at {f_bogie} Hz"
    );
    let local = identical_input_magnitude(&modal, Dof::CarVertical, f_bogie);
    let below = identical_input_magnitude(&modal, Dof::CarVertical, f_bogie - 0.8);
    assert!(local > below, "z_c shows no bogie-vertical peak");
    // At the bogie-vertical resonance bogie and axle move almost alike (sec. 4.2.1).
    let zb = identical_input_magnitude(&modal, Dof::BogieVertical(BogieId::Front), f_bogie);
    let za = identical_input_magnitude(&modal, Dof::AxleVertical(AxleId::A1), f_bogie);
    assert!((zb / za - 1.0).abs() < 0.1, "z_bF {zb} vs z_a1 {za}");
}

/// The eigenvectors solve (λ²M + λC + K)u = 0 to round-off, and with their modal masses they
/// satisfy the expansion identities of a symmetric quadratic problem: Σ_r u_r u_rᵀ/a_r = 0 and
/// Σ_r λ_r u_r u_rᵀ/a_r = M⁻¹ (D(s)⁻¹ → M⁻¹/s² at large s). The identities fail when a
/// cluster's vectors are not made orthogonal in the modal form (the exact double eigenvalues
/// of the front/rear symmetric axle subsystems).
#[test]
fn eigenvectors_solve_the_quadratic_problem_and_expand_the_receptance() {
    let config = Config::mr73();
    for load in [0.0, 0.5, 1.0] {
        let model = Model::new(&config, load).expect("model");
        let mx = &model.matrices;
        let modal = ModalModel::new(&model).expect("modal");
        let (u, a) = quadratic_eigenvectors(mx, modal.eigenvalues(), &[]).expect("vectors");
        for (r, &lambda) in modal.eigenvalues().iter().enumerate() {
            let d = dynamic_matrix(mx, lambda);
            let col = Col::<c64>::from_fn(N_DOF, |i| u[(i, r)]);
            let residual = (&d * &col).norm_l2() / (d.norm_l2() * col.norm_l2());
            assert!(
                residual < 1e-13,
                "load {load}, λ {lambda}: residual {residual:e}"
            );
        }
        let inverse_mass_scale = (0..N_DOF)
            .map(|i| 1.0 / mx.mass[(i, i)])
            .fold(0.0, f64::max);
        for i in 0..N_DOF {
            for j in 0..N_DOF {
                let mut zero = c64::new(0.0, 0.0);
                let mut m_inv = c64::new(0.0, 0.0);
                for (r, &lambda) in modal.eigenvalues().iter().enumerate() {
                    let term = u[(i, r)] * u[(j, r)] / a[r];
                    zero += term;
                    m_inv += lambda * term;
                }
                let expected = if i == j { 1.0 / mx.mass[(i, i)] } else { 0.0 };
                assert!(
                    (m_inv - expected).norm() <= 1e-9 * inverse_mass_scale,
                    "load {load}: Σλuuᵀ/a [{i},{j}] = {m_inv}, M⁻¹ {expected}"
                );
                let terms: f64 = (0..N_STATE)
                    .map(|r| (u[(i, r)] * u[(j, r)] / a[r]).norm())
                    .sum();
                assert!(
                    zero.norm() <= 1e-9 * terms,
                    "load {load}: Σuuᵀ/a [{i},{j}] = {zero}"
                );
            }
        }
    }
}

/// Under absurd damping some modes are overdamped (real eigenvalues, no conjugate partner):
/// their eigenvectors, modal masses and real-eigenvalue basis functions must still reproduce the
/// direct solve.
#[test]
fn overdamped_modes_still_match_the_direct_solve() {
    let mut model = Model::new(&Config::mr73(), 1.0).expect("model");
    model.matrices.damping *= 300.0;
    model.matrices.input_damping *= 300.0;
    let modal = ModalModel::new(&model).expect("modal");
    let real = modal.eigenvalues().iter().filter(|l| l.im == 0.0).count();
    assert!(
        real >= 2,
        "only {real} real eigenvalues: not overdamped enough for the test"
    );
    let c = car_floor_point(5.38, 0.3);
    let outputs = [modal.output(&c)];
    let grid = [0.5, 1.3, 4.0, 9.5, 19.0];
    let h = modal.road_frf_grid(&outputs, &grid);
    for (i, &f) in grid.iter().enumerate() {
        let b = direct_frf(&model.matrices, &c, f);
        let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let a = modal.road_frf(&outputs[0], f);
        for j in 0..8 {
            assert!((h[(i, j)] - b[j]).norm() <= 1e-9 * scale, "grid, f {f}");
            assert!((a[j] - b[j]).norm() <= 1e-9 * scale, "point, f {f}");
        }
    }
}

/// The car at load `to`, updated from the decomposition at `from`, and the full decomposition.
fn updated_and_full(from: f64, to: f64) -> (Model, ModalModel, ModalModel) {
    let config = Config::mr73();
    let car = Model::new(&config, from).expect("model");
    let reference = ModalModel::new(&car).expect("modal");
    let model = car.at_load(&config, to).expect("load");
    let updated = reference.at_load(&model).expect("update");
    let full = ModalModel::new(&model).expect("full");
    (model, updated, full)
}

/// Eigenvalues by the low-rank update agree with faer's QR of the new state matrix over the
/// whole load range, from the reference the evaluator uses (full load) and from the empty car.
/// faer's own values are backward stable, so agreement to 1e-12 relative (measured: up to
/// 5e-14) says the update found every root, the weakly coupled doubles included.
#[test]
fn load_update_matches_the_full_decomposition() {
    for (from, to) in [
        (1.0, 0.0),
        (1.0, 0.05),
        (1.0, 0.45),
        (1.0, 0.9),
        (1.0, 1.2),
        (1.0, 1.5),
        (0.0, 1.2),
    ] {
        let (_, updated, full) = updated_and_full(from, to);
        assert!(updated.eigenvalues_updated(), "{from} -> {to} fell back");
        assert!(!full.eigenvalues_updated());
        assert_eq!(updated.modes.len(), full.modes.len());
        for (a, b) in updated.modes.iter().zip(&full.modes) {
            let err = (a.eigenvalue - b.eigenvalue).norm() / b.eigenvalue.norm();
            assert!(
                err <= 1e-12,
                "{from} -> {to}: {} vs {}",
                a.eigenvalue,
                b.eigenvalue
            );
            assert_eq!(a.family, b.family);
        }
    }
}

/// The updated model's modal superposition against the direct solve at the new load, at
/// every damped natural frequency (where an eigenvalue error shows most).
#[test]
fn load_update_superposition_matches_direct_solve() {
    let (model, updated, _) = updated_and_full(1.0, 0.0);
    for c in [
        car_floor_point(5.38, 0.0),
        dof_output(Dof::CarRoll),
        dof_output(Dof::CarPitch),
    ] {
        let out = updated.output(&c);
        for f in updated
            .modes
            .iter()
            .map(|m| m.damped_frequency_hz)
            .chain([0.7, 5.9])
        {
            let a = updated.road_frf(&out, f);
            let b = direct_frf(&model.matrices, &c, f);
            let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for j in 0..8 {
                assert!(
                    (a[j] - b[j]).norm() <= 1e-9 * scale,
                    "f {f}: {} vs {}",
                    a[j],
                    b[j]
                );
            }
        }
    }
}

/// A different car (here a stiffer tyre) is not a load change: `at_load` decomposes it in full.
#[test]
fn load_update_falls_back_for_another_car() {
    let config = Config::mr73();
    let reference = ModalModel::new(&Model::new(&config, 1.0).expect("model")).expect("modal");
    let mut stiffer = config.clone();
    stiffer.vehicle.tyre.stiffness_n_per_m *= 1.1;
    let other = Model::new(&stiffer, 1.0).expect("model");
    let modal = reference.at_load(&other).expect("modal");
    assert!(!modal.eigenvalues_updated());
    let full = ModalModel::new(&other).expect("full");
    assert_eq!(modal.eigenvalues(), full.eigenvalues());
}

/// The basis functions filled by the AVX2 build are the baseline build's bits (lane-wise IEEE
/// operations, divisions included; no FMA). The wide side is checked to have run that build.
#[test]
fn basis_fill_is_the_same_bits_at_any_vector_width() {
    let group = BasisGroup {
        mode: 0,
        lambda: c64::new(-0.9, 2.0 * PI * 1.3),
    };
    let omega: Vec<f64> = (0..37)
        .map(|i| 2.0 * PI * (0.5 + 0.13 * i as f64))
        .collect();
    let scales: Vec<f64> = omega.iter().map(|w| -w * w).collect();
    #[inline(always)]
    fn fill(group: &BasisGroup, omega: &[f64], scales: &[f64]) -> Vec<f64> {
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        group.fill(omega, scales, &mut scratch, &mut out);
        out
    }
    let baseline = fill(&group, &omega, &scales);
    let (wide, wide_ran) = crate::vector_width::tests::took_avx2_path(|| {
        at_avx2_width(
            #[inline(always)]
            || fill(&group, &omega, &scales),
        )
    });
    assert!(wide_ran, "the AVX2 build must run (this CPU has no AVX2?)");
    assert_eq!(baseline.len(), 4 * omega.len());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&baseline), bits(&wide));
    // Against the one-point formula.
    let [g, iwg] = group.functions(omega[5]);
    let n = omega.len();
    assert!((baseline[5] - scales[5] * g.re).abs() <= 1e-15 * (scales[5] * g.re).abs());
    assert!((baseline[3 * n + 5] - scales[5] * iwg.im).abs() <= 1e-15 * (scales[5] * iwg.im).abs());
}
