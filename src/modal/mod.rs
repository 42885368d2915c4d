//! Modal analysis: the damped 46-state eigenproblem, labelled modes, and transfer functions by
//! modal superposition (with the direct solve of eq. 4.4 as a reference).
//!
//! Eq. 4.1 is the quadratic eigenproblem D(λ)u = (λ²M + λC + K)u = 0 with 46 eigenvalues.
//! faer computes them once per load from the (scaled) 46-state matrix; each eigenvector u_r is
//! then the null vector of the 23×23 D(λ_r), by inverse iteration. M, C and K are symmetric, so
//! left and right eigenvectors coincide and the receptance expands without inverting a 46×46
//! eigenvector matrix: D(s)⁻¹ = Σ_r u_r u_rᵀ/(a_r (s − λ_r)), a_r = u_rᵀ(2λ_rM + C)u_r. Any
//! displacement output c·q responds to road input j at frequency ω as
//! H_cj(ω) = Σ_r (c·u_r) (P_rj + iω Q_rj) / (iω − λ_r), with P_rj = u_rᵀK_F,j/a_r and
//! Q_rj = u_rᵀC_F,j/a_r cached (DESIGN §5). That costs 46 complex terms per output and input,
//! against a 23×23 complex solve for [`direct_frf`].
//!
//! Modes are the eigenvalues with positive imaginary part, sorted by natural frequency, and
//! labelled by the share of kinetic energy (M_ii |u_i|²) each body family holds.
//!
//! A load changes only five masses: [`ModalModel::at_load`] finds the new eigenvalues and most
//! eigenvectors from a reference decomposition by a rank-5 update (`load_update`), checked
//! and with [`ModalModel::new`] as its fallback.

use crate::model::{
    dof::BogieId, Body, Dof, DofVector, ElementKind, Model, Motion, SystemMatrices, N_DOF, N_WHEEL,
};
use crate::vector_width::at_avx2_width;
pub use calibration::moved_pole;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Col, Mat, MatMut, MatRef, Par};
use load_update::LoadReference;
pub use real_patterns::PairResponses;
use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;
use vector_state::cleaned;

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
    /// The eigenvectors u_r of (λ_r²M + λ_rC + K)u = 0 as columns (23×46): the displacement
    /// rows of the state-space eigenvectors.
    displacement_shapes: Mat<c64>,
    /// P = V⁻¹[0; M⁻¹K_F] = u_rᵀK_F/a_r (46×8).
    input_stiffness: Mat<c64>,
    /// Q = V⁻¹[0; M⁻¹C_F] = u_rᵀC_F/a_r (46×8).
    input_damping: Mat<c64>,
    /// u_rᵀD/a_r with D the vertical tyre deformation vectors: unit tyre forces (46×8).
    tyre_force: Mat<c64>,
    /// The decomposition later loads are updated from ([`ModalModel::at_load`]).
    reference: Arc<LoadReference>,
    updated: bool,
}

/// Load patterns projected on the modes ([`ModalModel::modal_loads`]): at ω the modal input
/// of pattern k is s_k + iω·d_k + ω²·t_k, with s_k = `motion[0..46, k]`, d_k =
/// `motion[46..92, k]` and t_k = `force[.., k]`.
#[derive(Debug, Clone)]
pub struct ModalLoads {
    motion: Mat<c64>,
    force: Mat<c64>,
}

impl ModalLoads {
    /// How many patterns.
    pub fn len(&self) -> usize {
        self.motion.ncols()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A displacement output projected on the modes: o_r = c·V_r.
#[derive(Debug, Clone)]
pub struct ModalOutput {
    weights: Vec<c64>,
}

impl ModalModel {
    /// The full decomposition: faer's eigenvalues of the 46-state matrix, then the
    /// eigenvectors. The result is its own reference for [`at_load`](Self::at_load).
    pub fn new(model: &Model) -> Result<ModalModel, ModalError> {
        let eigenvalues = cleaned(state_matrix(&model.matrices)?.eigenvalues())
            .map_err(|e| ModalError::Eigen(format!("{e:?}")))?;
        ModalModel::with_eigenvalues(model, eigenvalues, None, &[])
    }

    /// The modal model of the same car at another load (only the diagonal masses of `model`
    /// may differ from this one's). The eigenvalues come from this model's reference
    /// decomposition by the low-rank update of `load_update`, so the result does not depend
    /// on the loads evaluated in between; if the update does not apply or fails its checks,
    /// this is [`new`](Self::new).
    pub fn at_load(&self, model: &Model) -> Result<ModalModel, ModalError> {
        let (a, b) = (&self.matrices, &model.matrices);
        let same_car = a.stiffness == b.stiffness
            && a.damping == b.damping
            && a.input_stiffness == b.input_stiffness
            && a.input_damping == b.input_damping;
        if same_car && a.mass == b.mass {
            return Ok(ModalModel {
                load_fraction: model.load_fraction,
                ..self.clone()
            });
        }
        if same_car {
            if let Some(update) = self.reference.at(b) {
                return ModalModel::with_eigenvalues(
                    model,
                    update.eigenvalues,
                    Some(self.reference.clone()),
                    &update.shapes,
                );
            }
        }
        ModalModel::new(model)
    }

    /// True when the eigenvalues came from [`at_load`](Self::at_load)'s update rather than
    /// from a decomposition of this load's state matrix.
    pub fn eigenvalues_updated(&self) -> bool {
        self.updated
    }

    /// The model from its eigenvalues: `reference` is the decomposition they were updated
    /// from (None: they are this load's own), `candidates` eigenvectors to try before
    /// inverse iteration (indexed like the eigenvalues).
    fn with_eigenvalues(
        model: &Model,
        eigenvalues: Vec<c64>,
        reference: Option<Arc<LoadReference>>,
        candidates: &[Option<[c64; N_DOF]>],
    ) -> Result<ModalModel, ModalError> {
        let mx = &model.matrices;
        if let Some(l) = eigenvalues.iter().find(|l| !(l.re < 0.0)) {
            return Err(ModalError::Unstable { re: l.re, im: l.im });
        }
        let (displacement_shapes, modal_masses) =
            quadratic_eigenvectors(mx, &eigenvalues, candidates)?;
        let updated = reference.is_some();
        let reference = reference.unwrap_or_else(|| {
            Arc::new(LoadReference::new(
                mx,
                &eigenvalues,
                &displacement_shapes,
                &modal_masses,
            ))
        });
        let tyre_deformations = tyre_deformation_columns(model);
        let [input_stiffness, input_damping, tyre_force] = modal_inputs(
            &displacement_shapes,
            &modal_masses,
            [
                &|i, j| mx.input_stiffness[(i, j)],
                &|i, j| mx.input_damping[(i, j)],
                &|i, j| tyre_deformations[(i, j)],
            ],
        );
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
            reference,
            updated,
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
    /// real matrix product: row i, column o·8 + j holds H_oj(`grid_hz[i]`).
    ///
    /// In partial fractions, (P_rj + iωQ_rj)/(iω − λ_r) = Q_rj + R_rj/(iω − λ_r) with
    /// R_rj = P_rj + λ_r Q_rj, and Σ_r o_r Q_rj = cᵀ(Σ_r u_r u_rᵀ/a_r)C_F,j = 0 (the expansion
    /// identity that `eigenvectors_solve_the_quadratic_problem_and_expand_the_receptance` checks). The system is real, so the modes come in conjugate
    /// pairs with conjugate residues, and a pair sums to (α + iωβ)·g(ω) with real α = −2 Re(R λ̄),
    /// β = 2 Re R and g = 1/((|λ|² − ω²) − 2iω Re λ). H is then 46 real basis terms times real
    /// coefficients (`ModalBasis`): one real GEMM, half the flops of the complex one.
    pub fn road_frf_grid(&self, outputs: &[ModalOutput], grid_hz: &[f64]) -> Mat<c64> {
        let h = self.stacked_road_frf(outputs, grid_hz, |_| 1.0, &EACH_WHEEL);
        let n = grid_hz.len();
        Mat::<c64>::from_fn(n, h.columns, |i, col| {
            let column = h.column(col);
            c64::new(column[i], column[n + i])
        })
    }

    /// Accelerations A_ok(f) = −ω² Σ_j w_kj H_oj(f) of every output o to every wheel
    /// combination w_k (road elevation w_kj at wheel j; [`EACH_WHEEL`] for the wheels
    /// themselves), by [`road_frf_grid`](Self::road_frf_grid)'s product, as real columns
    /// ([`GridFrf`]). The combinations act on the 46×8 coefficients, so they cost nothing per
    /// grid point.
    pub fn road_accel_columns(
        &self,
        outputs: &[ModalOutput],
        grid_hz: &[f64],
        combinations: &[[f64; N_WHEEL]],
    ) -> GridFrf {
        self.stacked_road_frf(outputs, grid_hz, |w| -w * w, combinations)
    }

    /// s(ω)·H·W on the grid as a real 2n × (outputs·combinations) column-major array: rows
    /// 0..n the real parts, rows n..2n the imaginary parts.
    fn stacked_road_frf(
        &self,
        outputs: &[ModalOutput],
        grid_hz: &[f64],
        scale: impl Fn(f64) -> f64,
        combinations: &[[f64; N_WHEEL]],
    ) -> GridFrf {
        let n_comb = combinations.len();
        let n_col = outputs.len() * n_comb;
        let basis = ModalBasis::new(&self.eigenvalues);
        let mut coefficients = Mat::<f64>::zeros(basis.len(), n_col);
        for (g, group) in basis.groups.iter().enumerate() {
            let r = group.mode;
            // R_rk/o_r = Σ_j w_kj (P_rj + λ_r Q_rj): the residue per unit output weight.
            let inputs: Vec<c64> = combinations
                .iter()
                .map(|w| {
                    (0..N_WHEEL)
                        .filter(|&j| w[j] != 0.0)
                        .map(|j| {
                            let input = self.input_stiffness[(r, j)]
                                + self.eigenvalues[r] * self.input_damping[(r, j)];
                            input * w[j]
                        })
                        .sum()
                })
                .collect();
            for (o, out) in outputs.iter().enumerate() {
                for (k, input) in inputs.iter().enumerate() {
                    let [c0, c1] = group.coefficients(out.weights[r] * input);
                    coefficients[(2 * g, o * n_comb + k)] = c0;
                    coefficients[(2 * g + 1, o * n_comb + k)] = c1;
                }
            }
        }
        // The basis functions, column-major: column k holds Re φ_k then Im φ_k.
        let n = grid_hz.len();
        let omega: Vec<f64> = grid_hz.iter().map(|&f| 2.0 * PI * f).collect();
        let scales: Vec<f64> = omega.iter().map(|&w| scale(w)).collect();
        let mut functions = Vec::with_capacity(2 * n * basis.len());
        let mut scratch = Vec::with_capacity(n);
        at_avx2_width(
            #[inline(always)]
            || {
                for group in &basis.groups {
                    group.fill(&omega, &scales, &mut scratch, &mut functions);
                }
            },
        );
        // Written into a plain zeroed buffer: faer's own product output is filled element by
        // element first, which cost a fifth of the product itself.
        let mut stacked = vec![0.0; 2 * n * n_col];
        faer::linalg::matmul::matmul(
            MatMut::from_column_major_slice_mut(&mut stacked, 2 * n, n_col),
            Accum::Replace,
            MatRef::from_column_major_slice(&functions, 2 * n, basis.len()),
            coefficients.as_ref(),
            1.0,
            Par::Seq,
        );
        cleaned(GridFrf {
            stacked,
            points: n,
            columns: n_col,
            combinations: n_comb,
        })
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

    /// Projects fixed load patterns on the modes: column k of `displacement_m` (8×K) holds road
    /// displacements at the tyres (acting through K_F + iωC_F like the track) and column k of
    /// `force_per_w2` (8×K) tyre contact forces that scale with ω² (N·s², e.g. a mass unbalance
    /// m·e). One complex product [P; Q]·X (92×8 by 8×K) for every pattern's motion, and one
    /// product per pattern that has forces; [`respond`](Self::respond) then needs no 8-wheel
    /// sums per frequency.
    pub fn modal_loads(
        &self,
        displacement_m: MatRef<'_, c64>,
        force_per_w2: MatRef<'_, c64>,
    ) -> ModalLoads {
        let inputs = Mat::<c64>::from_fn(2 * N_STATE, N_WHEEL, |r, j| {
            if r < N_STATE {
                self.input_stiffness[(r, j)]
            } else {
                self.input_damping[(r - N_STATE, j)]
            }
        });
        let mut force = Mat::<c64>::zeros(N_STATE, force_per_w2.ncols());
        for k in 0..force_per_w2.ncols() {
            if force_per_w2.col(k).iter().any(|f| *f != c64::new(0.0, 0.0)) {
                let t = cleaned(&self.tyre_force * force_per_w2.col(k));
                force.col_mut(k).copy_from(&t);
            }
        }
        ModalLoads {
            motion: cleaned(&inputs * displacement_m),
            force,
        }
    }

    /// Displacement of each output under pattern `k` of `loads` at `f_hz` (None when there is
    /// no pattern k): Σ_r o_r (s_r + iω·d_r + ω²·t_r) / (iω − λ_r), the denominators shared by
    /// the outputs.
    pub fn respond<const N: usize>(
        &self,
        outputs: &[&ModalOutput; N],
        loads: &ModalLoads,
        k: usize,
        f_hz: f64,
    ) -> Option<[c64; N]> {
        if k >= loads.len() {
            return None;
        }
        let w = 2.0 * PI * f_hz;
        let iw = c64::new(0.0, w);
        let mut out = [c64::new(0.0, 0.0); N];
        let (motion, force) = (loads.motion.col_as_slice(k), loads.force.col_as_slice(k));
        let (stiffness, damping) = motion.split_at(N_STATE);
        for r in 0..N_STATE {
            let u =
                (stiffness[r] + iw * damping[r] + force[r] * (w * w)) / (iw - self.eigenvalues[r]);
            for (o, x) in outputs.iter().zip(out.iter_mut()) {
                *x += o.weights[r] * u;
            }
        }
        Some(out)
    }

    /// [`respond`](Self::respond) for the `P` patterns `first..first + P` of `loads` at once,
    /// each mode's denominator computed once for all of them (None when they are not all
    /// there): `out[p][o]` is output o under pattern first + p.
    pub fn respond_each<const N: usize, const P: usize>(
        &self,
        outputs: &[&ModalOutput; N],
        loads: &ModalLoads,
        first: usize,
        f_hz: f64,
    ) -> Option<[[c64; N]; P]> {
        if first + P > loads.len() {
            return None;
        }
        let w = 2.0 * PI * f_hz;
        let iw = c64::new(0.0, w);
        let columns: [(&[c64], &[c64]); P] = std::array::from_fn(|p| {
            (
                loads.motion.col_as_slice(first + p),
                loads.force.col_as_slice(first + p),
            )
        });
        let mut out = [[c64::new(0.0, 0.0); N]; P];
        for r in 0..N_STATE {
            let pole = c64::new(1.0, 0.0) / (iw - self.eigenvalues[r]);
            for ((motion, force), x) in columns.iter().zip(out.iter_mut()) {
                let u = (motion[r] + iw * motion[N_STATE + r] + force[r] * (w * w)) * pole;
                for (o, xo) in outputs.iter().zip(x.iter_mut()) {
                    *xo += o.weights[r] * u;
                }
            }
        }
        Some(out)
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
    let q = cleaned(dynamic.partial_piv_lu().solve(&rhs));
    let mut h = [c64::new(0.0, 0.0); N_WHEEL];
    for (j, hj) in h.iter_mut().enumerate() {
        *hj = (0..N_DOF).map(|i| q[(i, j)] * c[i]).sum();
    }
    h
}

/// Transfer functions of several outputs to wheel combinations on a grid, stored as the real
/// product gives them: column o·m + k holds Re then Im of output o's response to combination k.
#[derive(Debug, Clone)]
pub struct GridFrf {
    /// Column-major, 2·points rows.
    stacked: Vec<f64>,
    points: usize,
    columns: usize,
    combinations: usize,
}

impl GridFrf {
    fn column(&self, col: usize) -> &[f64] {
        &self.stacked[2 * self.points * col..2 * self.points * (col + 1)]
    }

    /// Re of output `o`'s response to wheel combination `k` at every grid point.
    pub fn re(&self, o: usize, k: usize) -> &[f64] {
        &self.column(o * self.combinations + k)[..self.points]
    }

    /// Im of output `o`'s response to wheel combination `k` at every grid point.
    pub fn im(&self, o: usize, k: usize) -> &[f64] {
        &self.column(o * self.combinations + k)[self.points..]
    }
}

/// The unit road inputs at each wheel: [`ModalModel::road_accel_columns`] with these gives
/// the response to every wheel j as combination j.
pub const EACH_WHEEL: [[f64; N_WHEEL]; N_WHEEL] = unit_wheels();

const fn unit_wheels() -> [[f64; N_WHEEL]; N_WHEEL] {
    let mut out = [[0.0; N_WHEEL]; N_WHEEL];
    let mut j = 0;
    while j < N_WHEEL {
        out[j][j] = 1.0;
        j += 1;
    }
    out
}

/// The modal response written as real-coefficient basis functions: Σ_r R_r/(iω − λ_r) =
/// Σ_k c_k φ_k(ω) with c_k real, two per conjugate pair or real eigenvalue (see
/// [`ModalModel::road_frf_grid`]).
struct ModalBasis {
    groups: Vec<BasisGroup>,
}

#[derive(Debug, Clone, Copy)]
struct BasisGroup {
    /// The eigenvalue whose residue gives the coefficients (of a pair, the one with Im λ > 0).
    mode: usize,
    lambda: c64,
}

impl ModalBasis {
    /// One group per conjugate pair and one per real eigenvalue (only under absurd damping):
    /// 46 functions in all.
    fn new(eigenvalues: &[c64]) -> ModalBasis {
        let groups = eigenvalues
            .iter()
            .enumerate()
            .filter(|(_, l)| l.im >= 0.0)
            .map(|(mode, &lambda)| BasisGroup { mode, lambda })
            .collect();
        ModalBasis { groups }
    }

    fn len(&self) -> usize {
        2 * self.groups.len()
    }
}

impl BasisGroup {
    fn is_pair(&self) -> bool {
        self.lambda.im > 0.0
    }

    /// The two real coefficients of residue R: a pair's α = −2 Re(R λ̄) and β = 2 Re R; a real
    /// eigenvalue's Re R and Im R.
    fn coefficients(&self, residue: c64) -> [f64; 2] {
        if self.is_pair() {
            [-2.0 * (residue * self.lambda.conj()).re, 2.0 * residue.re]
        } else {
            [residue.re, residue.im]
        }
    }

    /// Appends both basis functions on the grid ω_i, times scale_i, to `out` (4n values: Re
    /// and Im of the first, then of the second). The pair case takes branch-free passes the
    /// compiler vectorises, with s_i/|(iω − λ)(iω − λ̄)|² computed once per point in `scratch`.
    #[inline(always)]
    fn fill(&self, omega: &[f64], scales: &[f64], scratch: &mut Vec<f64>, out: &mut Vec<f64>) {
        if !self.is_pair() {
            let values: Vec<[c64; 2]> = omega.iter().map(|&w| self.functions(w)).collect();
            let scaled = |part: fn(&[c64; 2]) -> f64| {
                values.iter().zip(scales).map(move |(v, s)| s * part(v))
            };
            out.extend(scaled(|v| v[0].re));
            out.extend(scaled(|v| v[0].im));
            out.extend(scaled(|v| v[1].re));
            out.extend(scaled(|v| v[1].im));
            return;
        }
        // The same arithmetic as `functions`, with the scale folded into 1/|.|²:
        // (s − λ)(s − λ̄) = a − ib with a = |λ|² − ω², b = 2ω Re λ.
        let (modulus_sq, twice_re) = (self.lambda.norm_sqr(), 2.0 * self.lambda.re);
        let a = move |w: f64| modulus_sq - w * w;
        let b = move |w: f64| twice_re * w;
        scratch.clear();
        scratch.extend(omega.iter().zip(scales).map(|(&w, &s)| {
            let (a, b) = (a(w), b(w));
            s / (a * a + b * b)
        }));
        let terms = || omega.iter().zip(scratch.iter());
        out.extend(terms().map(|(&w, inv)| a(w) * inv));
        out.extend(terms().map(|(&w, inv)| b(w) * inv));
        out.extend(terms().map(|(&w, inv)| -w * (b(w) * inv)));
        out.extend(terms().map(|(&w, inv)| w * (a(w) * inv)));
    }

    /// The two basis functions at ω: a pair's g and iω·g with g = 1/((s − λ)(s − λ̄)),
    /// s = iω; a real eigenvalue's 1/(s − λ) and i/(s − λ). The denominators are nonzero for
    /// stable modes (Re λ < 0).
    fn functions(&self, w: f64) -> [c64; 2] {
        let l = self.lambda;
        if self.is_pair() {
            // (s − λ)(s − λ̄) = a − ib with a = |λ|² − ω², b = 2ω Re λ.
            let (a, b) = (l.norm_sqr() - w * w, 2.0 * w * l.re);
            let inv = 1.0 / (a * a + b * b);
            let g = c64::new(a * inv, b * inv);
            [g, c64::new(-w * g.im, w * g.re)]
        } else {
            let d = c64::new(-l.re, w);
            let g = d.conj() / d.norm_sqr();
            [g, c64::new(-g.im, g.re)]
        }
    }
}

/// P, Q and the tyre forces: u_rᵀF/a_r for each 23×8 force pattern F (the left eigenvectors
/// are the right ones, M, C and K being symmetric). Each pattern column is copied out once,
/// so the 46·24 dot products run over contiguous slices (instead of indexing through closures,
/// which took 5 % of a load change; a faer complex product of these sizes measured slower).
fn modal_inputs(
    shapes: &Mat<c64>,
    modal_masses: &[c64],
    patterns: [&dyn Fn(usize, usize) -> f64; 3],
) -> [Mat<c64>; 3] {
    patterns.map(|pattern| {
        let columns: Vec<[f64; N_DOF]> = (0..N_WHEEL)
            .map(|j| std::array::from_fn(|i| pattern(i, j)))
            .collect();
        let mut out = Mat::<c64>::zeros(N_STATE, N_WHEEL);
        for r in 0..N_STATE {
            let u = shapes.col_as_slice(r);
            for (j, column) in columns.iter().enumerate() {
                let projected: c64 = u.iter().zip(column).map(|(&ui, &fi)| ui * fi).sum();
                out[(r, j)] = projected / modal_masses[r];
            }
        }
        out
    })
}

/// Eigenvalues closer than this (relative) are treated as one cluster: their eigenvectors are
/// made orthogonal in the modal bilinear form.
const CLUSTER_TOLERANCE: f64 = 1e-6;

/// Inverse-iteration steps per eigenvector: from a generic start the null vector of D(λ) is
/// reached in one (λ is exact to round-off); the second cleans the vectors of clusters.
const INVERSE_ITERATIONS: usize = 2;

/// The relative residual below which a candidate eigenvector is taken as is.
const CANDIDATE_RESIDUAL: f64 = 1e-13;

/// The eigenvectors u_r of the quadratic problem D(λ_r)u_r = 0, D(λ) = λ²M + λC + K (23×23)
/// and their modal masses a_r = u_rᵀ(2λ_rM + C)u_r, by inverse iteration at each eigenvalue.
///
/// M, C and K are symmetric, so left and right eigenvectors coincide and the receptance
/// expands as D(s)⁻¹ = Σ_r u_r u_rᵀ/(a_r (s − λ_r)): no 46×46 eigenvector matrix to invert.
/// Eigenvalues that coincide (front/rear symmetric subsystems give exact doubles) share a null
/// space; each vector is kept orthogonal to its cluster's earlier ones in the form
/// u_sᵀ((λ_s + λ)M + C)u, which the exact eigenvectors satisfy, so the expansion holds.
/// Conjugate eigenvalues take conjugate vectors. `candidates[r]` (from the load update), when
/// present for an eigenvalue without cluster siblings, is taken instead of inverse iteration
/// if its residual passes [`accepted_candidate`]'s check.
fn quadratic_eigenvectors(
    mx: &SystemMatrices,
    eigenvalues: &[c64],
    candidates: &[Option<[c64; N_DOF]>],
) -> Result<(Mat<c64>, Vec<c64>), ModalError> {
    let mut shapes = Mat::<c64>::zeros(N_DOF, N_STATE);
    let mut masses = vec![c64::new(0.0, 0.0); N_STATE];
    // Eigenvalues 0..r are done when r is reached.
    for (r, &lambda) in eigenvalues.iter().enumerate() {
        let partner = (0..r).find(|&c| eigenvalues[c] == lambda.conj() && lambda.im != 0.0);
        let (u, a) = match partner {
            Some(c) => (
                Col::<c64>::from_fn(N_DOF, |i| shapes[(i, c)].conj()),
                masses[c].conj(),
            ),
            None => {
                // Squared moduli: libm's `hypot` in this 46² loop was 3 % of a load change.
                let radius_sq = CLUSTER_TOLERANCE * CLUSTER_TOLERANCE * lambda.norm_sqr();
                let siblings: Vec<usize> = (0..r)
                    .filter(|&s| (eigenvalues[s] - lambda).norm_sqr() <= radius_sq)
                    .collect();
                let candidate = candidates.get(r).copied().flatten();
                match candidate.filter(|_| siblings.is_empty()) {
                    Some(u) => accepted_candidate(mx, lambda, &u),
                    None => None,
                }
                .map_or_else(|| null_vector(mx, eigenvalues, &shapes, r, &siblings), Ok)?
            }
        };
        for i in 0..N_DOF {
            shapes[(i, r)] = u[i];
        }
        masses[r] = a;
    }
    Ok((shapes, masses))
}

/// λ²M + λC + K (M diagonal), filled column by column from the column-major matrices.
fn dynamic_matrix(mx: &SystemMatrices, lambda: c64) -> Mat<c64> {
    let mut d = Mat::<c64>::zeros(N_DOF, N_DOF);
    let (c, k) = (mx.damping.as_slice(), mx.stiffness.as_slice());
    for j in 0..N_DOF {
        let column = d.col_as_slice_mut(j);
        for (i, v) in column.iter_mut().enumerate() {
            let at = j * N_DOF + i;
            *v = lambda * c[at] + k[at];
        }
        column[j] += lambda * lambda * mx.mass[(j, j)];
    }
    d
}

/// u_aᵀ((λ_a + λ_b)M + C)u_b (M diagonal).
fn modal_form(mx: &SystemMatrices, u_a: &Col<c64>, lambda_sum: c64, u_b: &Col<c64>) -> c64 {
    let mut sum = c64::new(0.0, 0.0);
    for i in 0..N_DOF {
        let mut row = lambda_sum * mx.mass[(i, i)] * u_b[i];
        for j in 0..N_DOF {
            row += mx.damping[(i, j)] * u_b[j];
        }
        sum += u_a[i] * row;
    }
    sum
}

/// A candidate eigenvector (from the load update) as unit vector and modal mass, if its
/// relative residual ‖D(λ)u‖∞/(‖D(λ)‖∞‖u‖∞) is at round-off's level; None sends the
/// eigenvalue to inverse iteration. The norms take |re| + |im| per entry (within √2 of the
/// modulus, and without libm's slow `hypot` in a 23×23 loop).
fn accepted_candidate(
    mx: &SystemMatrices,
    lambda: c64,
    u: &[c64; N_DOF],
) -> Option<(Col<c64>, c64)> {
    let size = |z: c64| z.re.abs() + z.im.abs();
    let (mut residual, mut scale) = (0.0f64, 0.0f64);
    let l2 = lambda * lambda;
    for i in 0..N_DOF {
        let mut row = l2 * mx.mass[(i, i)] * u[i];
        let mut row_size = size(l2 * mx.mass[(i, i)]);
        for (j, &uj) in u.iter().enumerate() {
            let d = lambda * mx.damping[(i, j)] + mx.stiffness[(i, j)];
            row += d * uj;
            row_size += size(d);
        }
        residual = residual.max(size(row));
        scale = scale.max(row_size);
    }
    let largest = u.iter().map(|&v| size(v)).fold(0.0, f64::max);
    if !(residual <= CANDIDATE_RESIDUAL * scale * largest && largest > 0.0) {
        return None;
    }
    let norm = u.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
    let x = Col::<c64>::from_fn(N_DOF, |i| u[i] / norm);
    let a = modal_form(mx, &x, lambda + lambda, &x);
    (a.norm() > 0.0 && a.re.is_finite() && a.im.is_finite()).then_some((x, a))
}

/// The eigenvector of eigenvalue `r` (unit Euclidean norm) and its modal mass.
fn null_vector(
    mx: &SystemMatrices,
    eigenvalues: &[c64],
    shapes: &Mat<c64>,
    r: usize,
    siblings: &[usize],
) -> Result<(Col<c64>, c64), ModalError> {
    let lambda = eigenvalues[r];
    let no_vector = || {
        ModalError::Eigen(format!(
            "no eigenvector found for eigenvalue {:.4} {:+.4}i",
            lambda.re, lambda.im
        ))
    };
    let finite = |y: &Col<c64>| y.iter().all(|v| v.re.is_finite() && v.im.is_finite());
    // Each sibling u_s with λ_s + λ and u_sᵀ((λ_s + λ)M + C)u_s.
    let sibling_vectors: Vec<(Col<c64>, c64, c64)> = siblings
        .iter()
        .map(|&s| {
            let u = Col::<c64>::from_fn(N_DOF, |i| shapes[(i, s)]);
            let sum = eigenvalues[s] + lambda;
            let own = modal_form(mx, &u, sum, &u);
            (u, sum, own)
        })
        .collect();
    // A start that no eigenvector is orthogonal to, different for each eigenvalue so that the
    // members of a cluster start apart.
    let mut x = Col::<c64>::from_fn(N_DOF, |i| {
        c64::new((0.61 * i as f64 + 0.37 * (r + 1) as f64).sin() + 0.5, 0.0)
    });
    let mut lu = cleaned(dynamic_matrix(mx, lambda).partial_piv_lu());
    for step in 0..INVERSE_ITERATIONS {
        let mut y = cleaned(lu.solve(&x));
        if step == 0 && !finite(&y) {
            // An exactly singular pivot: step off the eigenvalue by round-off's order.
            lu = cleaned(
                dynamic_matrix(mx, lambda + c64::new(1e-13, 1e-13) * lambda.norm())
                    .partial_piv_lu(),
            );
            y = cleaned(lu.solve(&x));
        }
        for (u_s, sum, own) in &sibling_vectors {
            let gamma = modal_form(mx, u_s, *sum, &y) / own;
            for i in 0..N_DOF {
                y[i] -= gamma * u_s[i];
            }
        }
        let norm = y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(no_vector());
        }
        x = Col::<c64>::from_fn(N_DOF, |i| y[i] / norm);
    }
    let a = modal_form(mx, &x, lambda + lambda, &x);
    if !(a.norm() > 0.0 && a.re.is_finite() && a.im.is_finite()) {
        return Err(ModalError::Eigen(format!(
            "eigenvalue {:.4} {:+.4}i is defective (zero modal mass)",
            lambda.re, lambda.im
        )));
    }
    Ok((x, a))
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
/// those of eq. 4.1; the scaling balances the matrix (entries of similar size) so that the
/// Schur iteration meets every eigenvalue with the same relative accuracy.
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
        .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
        .unwrap_or(c64::new(1.0, 0.0));
    if largest.norm_sqr() > 0.0 {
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
                    .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
                    .unwrap_or(c64::new(0.0, 0.0))
            };
            format!("front/rear {}", phase_word(lead(&front), lead(&rear)))
        }
    }
}

mod calibration;
mod load_update;
mod real_patterns;
mod vector_state;

#[cfg(test)]
mod tests;
