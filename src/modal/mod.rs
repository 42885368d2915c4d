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
//! Q_rj = u_rᵀC_F,j/a_r cached (model-notes "Response and metrics"). That costs 46 complex terms per output and input,
//! against a 23×23 complex solve for [`direct_frf`].
//!
//! Modes are the eigenvalues with positive imaginary part, sorted by natural frequency, and
//! labelled by the share of kinetic energy (M_ii |u_i|²) each body family holds.
//!
//! A load changes only five masses: [`ModalModel::at_load`] finds the new eigenvalues and most
//! eigenvectors from a reference decomposition by a rank-5 update (`load_update`), checked
//! and with [`ModalModel::new`] as its fallback.

use crate::model::{DofVector, Model, SystemMatrices, N_DOF, N_WHEEL};
use crate::vector_width::at_avx2_width;
pub use calibration::moved_pole;
use eigen::{quadratic_eigenvectors, state_matrix, tyre_deformation_columns};
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};
use labels::{build_modes, COMBINATION_SHARE};
pub use labels::{Family, THESIS_TABLE_4_3};
use load_update::LoadReference;
pub use real_patterns::PairResponses;
use std::f64::consts::PI;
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
    /// coupled mode after one of its bodies, model-notes "Modes and their labels"); `None` otherwise.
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
/// so the 46·24 dot products run over contiguous slices (indexing through closures, or a faer
/// complex product of these sizes, is slower: see the load-change benchmark).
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

mod calibration;
mod eigen;
mod labels;
mod load_update;
mod real_patterns;
mod vector_state;

#[cfg(test)]
mod tests;
