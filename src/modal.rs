//! Modal analysis: the damped 46-state eigenproblem, labelled modes, and transfer functions by
//! modal superposition (with the direct solve of eq. 4.4 as a reference).
//!
//! With x = [q; q̇], eq. 4.1 reads ẋ = A x + [0; M⁻¹(K_F u + C_F u̇)], A = [[0, I], [−M⁻¹K, −M⁻¹C]].
//! faer decomposes A = V Λ V⁻¹ once per load; then any displacement output c·q responds to road
//! input j at frequency ω as H_cj(ω) = Σ_r (c·V_r) (P_rj + iω Q_rj) / (iω − λ_r), where
//! P = V⁻¹[0; M⁻¹K_F] and Q = V⁻¹[0; M⁻¹C_F] are cached (DESIGN §5). That costs 46 complex
//! terms per output and input, against a 23×23 complex solve for [`direct_frf`].
//!
//! Modes are the eigenvalues with positive imaginary part, sorted by natural frequency, and
//! labelled by the share of kinetic energy (M_ii |u_i|²) each body family holds.

use crate::model::{
    dof::BogieId, Body, Dof, DofVector, ElementKind, Model, Motion, SystemMatrices, N_DOF, N_WHEEL,
};
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};
use std::f64::consts::PI;
use std::fmt;

const N_STATE: usize = 2 * N_DOF;

#[derive(Debug, Clone, thiserror::Error)]
pub enum ModalError {
    #[error("eigen-decomposition of the state matrix failed: {0}")]
    Eigen(String),
    #[error("the model is unstable: eigenvalue {re:.4} {im:+.4}i has a non-negative real part")]
    Unstable { re: f64, im: f64 },
    #[error("non-finite value in the state matrix (check the configuration)")]
    NonFinite,
}

/// The body-and-motion families that label modes (and Table 4.3's rows).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    CarRoll,
    CarBogieLateral,
    CarVertical,
    CarPitch,
    BogiePitch,
    BogieVertical,
    BogieRoll,
    AxleRoll,
    AxleVertical,
    AxleLateral,
}

impl Family {
    pub const ALL: [Family; 10] = [
        Family::CarRoll,
        Family::CarBogieLateral,
        Family::CarVertical,
        Family::CarPitch,
        Family::BogiePitch,
        Family::BogieVertical,
        Family::BogieRoll,
        Family::AxleRoll,
        Family::AxleVertical,
        Family::AxleLateral,
    ];

    /// The family a DOF's kinetic energy counts towards. Bogie lateral carries the car's lateral
    /// share (DESIGN §2.3), hence "car and bogie lateral".
    pub fn of(dof: Dof) -> Family {
        match (dof.body(), dof.motion()) {
            (Body::Car, Motion::Roll) => Family::CarRoll,
            (Body::Car, Motion::Pitch) => Family::CarPitch,
            (Body::Car, _) => Family::CarVertical,
            (Body::Bogie(_), Motion::Lateral) => Family::CarBogieLateral,
            (Body::Bogie(_), Motion::Pitch) => Family::BogiePitch,
            (Body::Bogie(_), Motion::Vertical) => Family::BogieVertical,
            (Body::Bogie(_), Motion::Roll) => Family::BogieRoll,
            (Body::Axle(_), Motion::Roll) => Family::AxleRoll,
            (Body::Axle(_), Motion::Vertical) => Family::AxleVertical,
            (Body::Axle(_), _) => Family::AxleLateral,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Family::CarRoll => "car roll",
            Family::CarBogieLateral => "car and bogie lateral",
            Family::CarVertical => "car vertical",
            Family::CarPitch => "car pitch",
            Family::BogiePitch => "bogie pitch",
            Family::BogieVertical => "bogie vertical",
            Family::BogieRoll => "bogie roll",
            Family::AxleRoll => "axle roll",
            Family::AxleVertical => "axle vertical",
            Family::AxleLateral => "axle lateral",
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Table 4.3 of the thesis: (family, f_n Hz, f_d Hz, ζ), in the table's order.
pub const THESIS_TABLE_4_3: [(Family, f64, f64, f64); 23] = [
    (Family::CarRoll, 1.05, 1.04, 0.06),
    (Family::CarBogieLateral, 1.55, 1.55, 0.01),
    (Family::CarBogieLateral, 1.55, 1.55, 0.01),
    (Family::CarVertical, 2.33, 2.32, 0.05),
    (Family::CarPitch, 2.93, 2.92, 0.08),
    (Family::BogiePitch, 4.54, 4.53, 0.07),
    (Family::BogiePitch, 4.55, 4.54, 0.07),
    (Family::BogieVertical, 6.27, 6.26, 0.06),
    (Family::BogieVertical, 6.71, 6.68, 0.08),
    (Family::BogieRoll, 9.77, 9.74, 0.07),
    (Family::BogieRoll, 9.79, 9.77, 0.07),
    (Family::AxleRoll, 16.41, 16.39, 0.03),
    (Family::AxleRoll, 16.41, 16.39, 0.03),
    (Family::AxleVertical, 21.93, 21.91, 0.05),
    (Family::AxleVertical, 21.94, 21.91, 0.05),
    (Family::AxleRoll, 25.17, 25.11, 0.07),
    (Family::AxleRoll, 25.17, 25.11, 0.07),
    (Family::AxleVertical, 26.63, 26.59, 0.05),
    (Family::AxleVertical, 26.62, 26.59, 0.05),
    (Family::AxleLateral, 32.52, 32.52, 0.01),
    (Family::AxleLateral, 32.52, 32.52, 0.01),
    (Family::AxleLateral, 37.29, 37.29, 0.01),
    (Family::AxleLateral, 37.29, 37.29, 0.01),
];

/// One damped mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// λ = −ζω_n + iω_d (rad/s).
    pub eigenvalue: c64,
    pub natural_frequency_hz: f64,
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
    /// Displacement part of the eigenvector, scaled so its largest entry is 1 (real).
    pub shape: [c64; N_DOF],
    /// Kinetic-energy share of each family (sums to 1).
    pub energy: Vec<(Family, f64)>,
    pub family: Family,
    pub label: String,
}

impl Mode {
    /// The families this mode combines: the dominant one first, then every other holding at
    /// least a quarter of the kinetic energy.
    pub fn families(&self) -> Vec<Family> {
        let mut out = vec![self.family];
        out.extend(
            self.energy[1..]
                .iter()
                .filter(|(_, share)| *share >= COMBINATION_SHARE)
                .map(|(f, _)| *f),
        );
        out
    }
}

/// A row of Table 4.3.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ThesisMode {
    pub family: Family,
    pub natural_frequency_hz: f64,
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
}

/// The modal model of one load: modes and the cached modal input matrices.
#[derive(Debug, Clone)]
pub struct ModalModel {
    pub load_fraction: f64,
    pub modes: Vec<Mode>,
    pub matrices: SystemMatrices,
    eigenvalues: Vec<c64>,
    /// Displacement rows (first 23) of V.
    displacement_shapes: Mat<c64>,
    /// P = V⁻¹[0; M⁻¹K_F] (46×8).
    input_stiffness: Mat<c64>,
    /// Q = V⁻¹[0; M⁻¹C_F] (46×8).
    input_damping: Mat<c64>,
    /// V⁻¹[0; M⁻¹D] with D the vertical tyre deformation vectors: unit tyre forces (46×8).
    tyre_force: Mat<c64>,
}

/// A load pattern projected on the modes ([`ModalModel::modal_load`]): at ω the modal input
/// is stiffness + iω·damping + ω²·force.
#[derive(Debug, Clone)]
pub struct ModalLoad {
    stiffness: Vec<c64>,
    damping: Vec<c64>,
    force: Vec<c64>,
}

/// A displacement output projected on the modes: o_r = c·V_r.
#[derive(Debug, Clone)]
pub struct ModalOutput {
    weights: Vec<c64>,
}

impl ModalModel {
    pub fn new(model: &Model) -> Result<ModalModel, ModalError> {
        let mx = &model.matrices;
        let state = state_matrix(mx)?;
        let eigen = state
            .eigen()
            .map_err(|e| ModalError::Eigen(format!("{e:?}")))?;
        let eigenvalues: Vec<c64> = eigen.S().column_vector().iter().copied().collect();
        if let Some(l) = eigenvalues.iter().find(|l| !(l.re < 0.0)) {
            return Err(ModalError::Unstable { re: l.re, im: l.im });
        }
        let mut vectors = eigen.U().to_owned();
        refine_eigenvectors(&state, &eigenvalues, &mut vectors);
        let inverse = vectors.partial_piv_lu().inverse();
        let tyre_deformations = tyre_deformation_columns(model);
        let modal_input = |forces: &Mat<f64>| -> Mat<c64> {
            let lifted = lift_forces(mx, forces);
            &inverse * lifted
        };
        let input_stiffness = modal_input(&to_faer(&mx.input_stiffness));
        let input_damping = modal_input(&to_faer(&mx.input_damping));
        let tyre_force = modal_input(&tyre_deformations);
        let s = sqrt_mass(mx);
        let displacement_shapes =
            Mat::<c64>::from_fn(N_DOF, N_STATE, |i, r| vectors[(i, r)] / s[i]);
        let modes = build_modes(mx, &eigenvalues, &displacement_shapes);
        Ok(ModalModel {
            load_fraction: model.load_fraction,
            modes,
            matrices: mx.clone(),
            eigenvalues,
            displacement_shapes,
            input_stiffness,
            input_damping,
            tyre_force,
        })
    }

    /// All 46 eigenvalues of the state matrix (rad/s), conjugate pairs included.
    pub fn eigenvalues(&self) -> &[c64] {
        &self.eigenvalues
    }

    /// The largest real part among the eigenvalues (1/s): negative for a stable model
    /// ([`ModalModel::new`] already refuses a non-negative one).
    pub fn max_real_part(&self) -> f64 {
        self.eigenvalues
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Projects a displacement output c·q on the modes.
    pub fn output(&self, c: &DofVector) -> ModalOutput {
        let weights = (0..N_STATE)
            .map(|r| {
                (0..N_DOF)
                    .map(|i| self.displacement_shapes[(i, r)] * c[i])
                    .sum()
            })
            .collect();
        ModalOutput { weights }
    }

    /// Displacement of output `out` per unit road elevation at each wheel, at `f_hz`.
    pub fn road_frf(&self, out: &ModalOutput, f_hz: f64) -> [c64; N_WHEEL] {
        let iw = c64::new(0.0, 2.0 * PI * f_hz);
        let mut h = [c64::new(0.0, 0.0); N_WHEEL];
        for r in 0..N_STATE {
            let g = out.weights[r] / (iw - self.eigenvalues[r]);
            for (j, hj) in h.iter_mut().enumerate() {
                *hj += g * (self.input_stiffness[(r, j)] + iw * self.input_damping[(r, j)]);
            }
        }
        h
    }

    /// [`road_frf`](Self::road_frf) of several outputs on a whole frequency grid at once, as one
    /// complex matrix product: row i, column o·8 + j holds H_oj(grid_hz[i]).
    ///
    /// In partial fractions, (P_rj + iωQ_rj)/(iω − λ_r) = Q_rj + (P_rj + λ_rQ_rj)/(iω − λ_r), and
    /// Σ_r o_r Q_rj = c·(V V⁻¹[0; M⁻¹C_F])_top = 0 exactly (the top half of the lifted input is
    /// zero), so H = G·R with G_ir = 1/(iω_i − λ_r) and R_rj = o_r (P_rj + λ_r Q_rj): faer's GEMM
    /// does the 46-term sums for all points together.
    pub fn road_frf_grid(&self, outputs: &[ModalOutput], grid_hz: &[f64]) -> Mat<c64> {
        let n_out = outputs.len() * N_WHEEL;
        let residues = Mat::<c64>::from_fn(N_STATE, n_out, |r, col| {
            let (o, j) = (col / N_WHEEL, col % N_WHEEL);
            let input =
                self.input_stiffness[(r, j)] + self.eigenvalues[r] * self.input_damping[(r, j)];
            outputs[o].weights[r] * input
        });
        // 1/(iω − λ) = conj(d)/|d|², d = iω − λ; |d| ≥ −Re λ > 0 (stable modes).
        let poles = Mat::<c64>::from_fn(grid_hz.len(), N_STATE, |i, r| {
            let d = c64::new(0.0, 2.0 * PI * grid_hz[i]) - self.eigenvalues[r];
            d.conj() / d.norm_sqr()
        });
        poles * residues
    }

    /// Displacement of output `out` per unit vertical force (N) at each tyre contact, at `f_hz`.
    pub fn tyre_force_frf(&self, out: &ModalOutput, f_hz: f64) -> [c64; N_WHEEL] {
        let iw = c64::new(0.0, 2.0 * PI * f_hz);
        let mut h = [c64::new(0.0, 0.0); N_WHEEL];
        for r in 0..N_STATE {
            let g = out.weights[r] / (iw - self.eigenvalues[r]);
            for (j, hj) in h.iter_mut().enumerate() {
                *hj += g * self.tyre_force[(r, j)];
            }
        }
        h
    }

    /// Projects a fixed load pattern on the modes: road displacements `displacement_m` at the
    /// tyres (acting through K_F + iωC_F like the track) and tyre contact forces that scale with
    /// ω², `force_per_w2` (N·s², e.g. a mass unbalance m·e). [`respond`](Self::respond) then
    /// needs no 8-wheel sums per frequency.
    pub fn modal_load(
        &self,
        displacement_m: &[c64; N_WHEEL],
        force_per_w2: &[c64; N_WHEEL],
    ) -> ModalLoad {
        let project = |m: &Mat<c64>, x: &[c64; N_WHEEL]| -> Vec<c64> {
            (0..N_STATE)
                .map(|r| (0..N_WHEEL).map(|j| m[(r, j)] * x[j]).sum())
                .collect()
        };
        ModalLoad {
            stiffness: project(&self.input_stiffness, displacement_m),
            damping: project(&self.input_damping, displacement_m),
            force: project(&self.tyre_force, force_per_w2),
        }
    }

    /// Displacement of each output under `load` at `f_hz`:
    /// Σ_r o_r (s_r + iω·d_r + ω²·t_r) / (iω − λ_r), the denominators shared by the outputs.
    pub fn respond<const N: usize>(
        &self,
        outputs: &[&ModalOutput; N],
        load: &ModalLoad,
        f_hz: f64,
    ) -> [c64; N] {
        let w = 2.0 * PI * f_hz;
        let iw = c64::new(0.0, w);
        let mut out = [c64::new(0.0, 0.0); N];
        for r in 0..N_STATE {
            let u = (load.stiffness[r] + iw * load.damping[r] + load.force[r] * (w * w))
                / (iw - self.eigenvalues[r]);
            for (o, x) in outputs.iter().zip(out.iter_mut()) {
                *x += o.weights[r] * u;
            }
        }
        out
    }

    /// The mode nearest to `f_hz` in natural frequency.
    pub fn nearest_mode(&self, f_hz: f64) -> Option<&Mode> {
        self.modes.iter().min_by(|a, b| {
            let da = (a.natural_frequency_hz - f_hz).abs();
            let db = (b.natural_frequency_hz - f_hz).abs();
            da.total_cmp(&db)
        })
    }

    /// Table 4.3's row for each mode: the thesis row of the same rank in frequency order,
    /// when that row's family is one of the families the mode combines (the thesis names a
    /// coupled mode after one of its bodies, DESIGN §2.6); `None` otherwise.
    pub fn thesis_matches(&self) -> Vec<Option<ThesisMode>> {
        let mut rows = THESIS_TABLE_4_3;
        rows.sort_by(|a, b| a.1.total_cmp(&b.1));
        self.modes
            .iter()
            .zip(rows.iter().map(Some).chain(std::iter::repeat(None)))
            .map(|(m, row)| {
                row.filter(|r| m.families().contains(&r.0)).map(
                    |&(family, natural_frequency_hz, damped_frequency_hz, damping_ratio)| {
                        ThesisMode {
                            family,
                            natural_frequency_hz,
                            damped_frequency_hz,
                            damping_ratio,
                        }
                    },
                )
            })
            .collect()
    }
}

/// H(iω) = (−ω²M + iωC + K)⁻¹(K_F + iωC_F) projected on output `c` (eq. 4.4), by a complex LU
/// solve: the reference for the modal superposition.
pub fn direct_frf(mx: &SystemMatrices, c: &DofVector, f_hz: f64) -> [c64; N_WHEEL] {
    let w = 2.0 * PI * f_hz;
    let dynamic = Mat::<c64>::from_fn(N_DOF, N_DOF, |i, j| {
        c64::new(
            mx.stiffness[(i, j)] - w * w * mx.mass[(i, j)],
            w * mx.damping[(i, j)],
        )
    });
    let rhs = Mat::<c64>::from_fn(N_DOF, N_WHEEL, |i, j| {
        c64::new(mx.input_stiffness[(i, j)], w * mx.input_damping[(i, j)])
    });
    let q = dynamic.partial_piv_lu().solve(&rhs);
    let mut h = [c64::new(0.0, 0.0); N_WHEEL];
    for (j, hj) in h.iter_mut().enumerate() {
        *hj = (0..N_DOF).map(|i| q[(i, j)] * c[i]).sum();
    }
    h
}

fn to_faer<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Mat<f64> {
    Mat::from_fn(R, C, |i, j| m[(i, j)])
}

/// Relative residual ‖A v − λ v‖/‖v‖ above which an eigenvector is refined.
const EIGENVECTOR_TOLERANCE: f64 = 1e-11;

/// Repairs inaccurate eigenvectors by inverse iteration.
///
/// The car is symmetric front/rear in its lateral and axle subsystems, so some eigenvalues are
/// exactly double (e.g. the anti-phase axle-lateral modes of the two bogies). For those the
/// Schur-based eigenvectors come back with residuals up to 1e-2. Two steps of shifted inverse
/// iteration, orthogonalised against the already good vectors of the same eigenvalue, restore
/// them to round-off; conjugate partners are set to the conjugate.
fn refine_eigenvectors(state: &Mat<f64>, eigenvalues: &[c64], vectors: &mut Mat<c64>) {
    let a = Mat::<c64>::from_fn(N_STATE, N_STATE, |i, j| c64::new(state[(i, j)], 0.0));
    let column = |v: &Mat<c64>, r: usize| Mat::<c64>::from_fn(N_STATE, 1, |i, _| v[(i, r)]);
    let residual = |v: &Mat<c64>, r: usize| {
        let x = column(v, r);
        let ax = &a * &x;
        let res: f64 = (0..N_STATE)
            .map(|i| (ax[(i, 0)] - x[(i, 0)] * eigenvalues[r]).norm_sqr())
            .sum();
        let norm: f64 = (0..N_STATE).map(|i| x[(i, 0)].norm_sqr()).sum();
        (res / norm).sqrt()
    };
    for r in 0..N_STATE {
        let lambda = eigenvalues[r];
        if lambda.im < 0.0 || residual(vectors, r) <= EIGENVECTOR_TOLERANCE {
            continue;
        }
        let shift = lambda + c64::new(1e-9, 1e-9) * lambda.norm();
        let lu = Mat::<c64>::from_fn(N_STATE, N_STATE, |i, j| {
            a[(i, j)] - if i == j { shift } else { c64::new(0.0, 0.0) }
        })
        .partial_piv_lu();
        let siblings: Vec<usize> = (0..N_STATE)
            .filter(|&s| s != r && (eigenvalues[s] - lambda).norm() < 1e-6 * lambda.norm())
            .filter(|&s| residual(vectors, s) <= EIGENVECTOR_TOLERANCE)
            .collect();
        let mut x = column(vectors, r);
        for _ in 0..2 {
            x = lu.solve(&x);
            for &s in &siblings {
                let v = column(vectors, s);
                let dot: c64 = (0..N_STATE).map(|i| v[(i, 0)].conj() * x[(i, 0)]).sum();
                let vv: f64 = (0..N_STATE).map(|i| v[(i, 0)].norm_sqr()).sum();
                for i in 0..N_STATE {
                    x[(i, 0)] -= v[(i, 0)] * (dot / vv);
                }
            }
            let norm: f64 = (0..N_STATE)
                .map(|i| x[(i, 0)].norm_sqr())
                .sum::<f64>()
                .sqrt();
            for i in 0..N_STATE {
                x[(i, 0)] /= norm;
            }
        }
        for i in 0..N_STATE {
            vectors[(i, r)] = x[(i, 0)];
        }
        // The conjugate eigenvalue takes the conjugate vector.
        if let Some(c) =
            (0..N_STATE).find(|&c| c != r && (eigenvalues[c] - lambda.conj()).norm() == 0.0)
        {
            for i in 0..N_STATE {
                vectors[(i, c)] = x[(i, 0)].conj();
            }
        }
    }
}

/// Velocity scale of the state (rad/s): keeps the two halves of the state vector of similar size.
const VELOCITY_SCALE: f64 = 2.0 * PI * 10.0;

/// √m_i of the diagonal of M (M is diagonal by construction).
fn sqrt_mass(mx: &SystemMatrices) -> [f64; N_DOF] {
    let mut s = [0.0; N_DOF];
    for (i, v) in s.iter_mut().enumerate() {
        *v = mx.mass[(i, i)].sqrt();
    }
    s
}

/// The state matrix in mass-normalised coordinates p = M^½ q with state z = [p; ṗ/ω_s]:
/// ż = [[0, ω_s I], [−K̃/ω_s, −C̃]] z, K̃ = M^-½ K M^-½, C̃ = M^-½ C M^-½. The eigenvalues are
/// those of eq. 4.1; the scaling only makes V better conditioned, so V⁻¹ is accurate.
fn state_matrix(mx: &SystemMatrices) -> Result<Mat<f64>, ModalError> {
    let s = sqrt_mass(mx);
    let a = Mat::<f64>::from_fn(N_STATE, N_STATE, |i, j| match (i < N_DOF, j < N_DOF) {
        (true, true) => 0.0,
        (true, false) => {
            if j == i + N_DOF {
                VELOCITY_SCALE
            } else {
                0.0
            }
        }
        (false, true) => {
            let r = i - N_DOF;
            -mx.stiffness[(r, j)] / (s[r] * s[j] * VELOCITY_SCALE)
        }
        (false, false) => {
            let (r, c) = (i - N_DOF, j - N_DOF);
            -mx.damping[(r, c)] / (s[r] * s[c])
        }
    });
    let finite = (0..N_STATE).all(|i| (0..N_STATE).all(|j| a[(i, j)].is_finite()));
    if finite {
        Ok(a)
    } else {
        Err(ModalError::NonFinite)
    }
}

/// [0; M^-½ F / ω_s]: generalised forces F (23×k) as inputs of the scaled state.
fn lift_forces(mx: &SystemMatrices, forces: &Mat<f64>) -> Mat<c64> {
    let s = sqrt_mass(mx);
    Mat::<c64>::from_fn(N_STATE, forces.ncols(), |i, j| {
        if i < N_DOF {
            c64::new(0.0, 0.0)
        } else {
            let r = i - N_DOF;
            c64::new(forces[(r, j)] / (s[r] * VELOCITY_SCALE), 0.0)
        }
    })
}

/// Columns d_w of the vertical tyre of each wheel: a unit contact force gives generalised force d_w.
fn tyre_deformation_columns(model: &Model) -> Mat<f64> {
    let mut d = Mat::<f64>::zeros(N_DOF, N_WHEEL);
    for e in &model.elements {
        if let (ElementKind::TyreVertical, Some(w)) = (e.kind, e.road_input) {
            for i in 0..N_DOF {
                d[(i, w.index())] = e.deformation[i];
            }
        }
    }
    d
}

fn build_modes(mx: &SystemMatrices, eigenvalues: &[c64], shapes: &Mat<c64>) -> Vec<Mode> {
    let mut modes: Vec<Mode> = (0..N_STATE)
        .filter(|&r| eigenvalues[r].im > 0.0)
        .map(|r| mode_from(mx, eigenvalues[r], shapes, r))
        .collect();
    // Overdamped pairs (real eigenvalues) have no frequency of oscillation: report each real
    // eigenvalue as a mode with f_d = 0, f_n = |λ|/2π, ζ = 1 (only under absurd damping).
    modes.extend(
        (0..N_STATE)
            .filter(|&r| eigenvalues[r].im == 0.0)
            .map(|r| mode_from(mx, eigenvalues[r], shapes, r)),
    );
    modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    modes
}

fn mode_from(mx: &SystemMatrices, lambda: c64, shapes: &Mat<c64>, r: usize) -> Mode {
    let omega_n = lambda.norm();
    let mut shape = [c64::new(0.0, 0.0); N_DOF];
    for (i, s) in shape.iter_mut().enumerate() {
        *s = shapes[(i, r)];
    }
    normalise(&mut shape);
    let energy = energy_shares(mx, &shape);
    let family = energy[0].0;
    let label = label(&energy, &shape, mx);
    Mode {
        eigenvalue: lambda,
        natural_frequency_hz: omega_n / (2.0 * PI),
        damped_frequency_hz: lambda.im / (2.0 * PI),
        damping_ratio: if lambda.im == 0.0 {
            1.0
        } else {
            -lambda.re / omega_n
        },
        shape,
        energy,
        family,
        label,
    }
}

/// Scales the shape so its largest entry is real and 1.
fn normalise(shape: &mut [c64; N_DOF]) {
    let largest = shape
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(c64::new(1.0, 0.0));
    if largest.norm() > 0.0 {
        for s in shape.iter_mut() {
            *s /= largest;
        }
    }
}

fn kinetic(mx: &SystemMatrices, shape: &[c64; N_DOF], dof: Dof) -> f64 {
    let i = dof.index();
    mx.mass[(i, i)] * shape[i].norm_sqr()
}

/// Families by decreasing share of kinetic energy.
fn energy_shares(mx: &SystemMatrices, shape: &[c64; N_DOF]) -> Vec<(Family, f64)> {
    let mut shares: Vec<(Family, f64)> = Family::ALL.iter().map(|&f| (f, 0.0)).collect();
    for dof in Dof::all() {
        let f = Family::of(dof);
        if let Some(entry) = shares.iter_mut().find(|(g, _)| *g == f) {
            entry.1 += kinetic(mx, shape, dof);
        }
    }
    let total: f64 = shares.iter().map(|s| s.1).sum();
    if total > 0.0 {
        for s in shares.iter_mut() {
            s.1 /= total;
        }
    }
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    shares
}

/// A family counts as part of a combination when it holds at least this share of the energy.
const COMBINATION_SHARE: f64 = 0.25;
/// One body of a pair is "alone" in a mode when it holds this share of the family's energy.
const DOMINANT_BODY_SHARE: f64 = 0.8;

/// E.g. `bogie vertical (in phase)`, `axle lateral (anti-phase, front bogie)`, or
/// `car roll + car and bogie lateral` for a combination.
fn label(energy: &[(Family, f64)], shape: &[c64; N_DOF], mx: &SystemMatrices) -> String {
    let describe = |f: Family| {
        let q = qualifier(f, shape, mx);
        if q.is_empty() {
            f.name().to_string()
        } else {
            format!("{} ({q})", f.name())
        }
    };
    let mut text = describe(energy[0].0);
    for &(f, share) in &energy[1..] {
        if share >= COMBINATION_SHARE {
            text.push_str(" + ");
            text.push_str(&describe(f));
        }
    }
    text
}

/// The DOFs of a family on each bogie (the bogie's own DOF, or its two axles').
fn family_dofs(f: Family, bogie: BogieId) -> Vec<Dof> {
    let axles = bogie.axles();
    match f {
        Family::CarBogieLateral => vec![Dof::BogieLateral(bogie)],
        Family::BogiePitch => vec![Dof::BogiePitch(bogie)],
        Family::BogieVertical => vec![Dof::BogieVertical(bogie)],
        Family::BogieRoll => vec![Dof::BogieRoll(bogie)],
        Family::AxleRoll => axles.iter().map(|&a| Dof::AxleRoll(a)).collect(),
        Family::AxleVertical => axles.iter().map(|&a| Dof::AxleVertical(a)).collect(),
        Family::AxleLateral => axles.iter().map(|&a| Dof::AxleLateral(a)).collect(),
        Family::CarRoll | Family::CarVertical | Family::CarPitch => vec![],
    }
}

fn phase_word(a: c64, b: c64) -> &'static str {
    if (a * b.conj()).re >= 0.0 {
        "in phase"
    } else {
        "anti-phase"
    }
}

/// Which bogie's bodies move, and whether the two move together.
fn qualifier(f: Family, shape: &[c64; N_DOF], mx: &SystemMatrices) -> String {
    let front = family_dofs(f, BogieId::Front);
    if front.is_empty() {
        return String::new();
    }
    let rear = family_dofs(f, BogieId::Rear);
    let energy = |dofs: &[Dof]| dofs.iter().map(|&d| kinetic(mx, shape, d)).sum::<f64>();
    let (ef, er) = (energy(&front), energy(&rear));
    let total = ef + er;
    if total <= 0.0 {
        return String::new();
    }
    let one_bogie = if ef / total >= DOMINANT_BODY_SHARE {
        Some((BogieId::Front, front.clone()))
    } else if er / total >= DOMINANT_BODY_SHARE {
        Some((BogieId::Rear, rear.clone()))
    } else {
        None
    };
    match one_bogie {
        Some((bogie, dofs)) => {
            let place = match bogie {
                BogieId::Front => "front bogie",
                BogieId::Rear => "rear bogie",
            };
            if dofs.len() == 2 {
                let [a, b] = [shape[dofs[0].index()], shape[dofs[1].index()]];
                format!("{}, {place}", phase_word(a, b))
            } else {
                place.to_string()
            }
        }
        None => {
            // Both bogies: compare the dominant coordinate of each side.
            let lead = |dofs: &[Dof]| {
                dofs.iter()
                    .map(|&d| shape[d.index()])
                    .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                    .unwrap_or(c64::new(0.0, 0.0))
            };
            format!("front/rear {}", phase_word(lead(&front), lead(&rear)))
        }
    }
}

#[cfg(test)]
mod tests;
