//! Eigenvalues and eigenvectors at a new load from a reference decomposition, without a
//! 46-state QR.
//!
//! A load changes only a few diagonal masses (car body and the bogie-lateral shares), so
//! D(λ) = D₀(λ) + λ²ΔM with ΔM diagonal on a small set L of DOFs. The reference's modal
//! expansion gives D₀(λ)⁻¹ = Σ_r u_r u_rᵀ/(a_r(λ − λ_r)) exactly, hence
//! det D(λ) ∝ Π_r (λ − λ_r) · det S(λ), S(λ) = I + λ²ΔM_L G_LL(λ), G_LL = Σ_r R_r/(λ − λ_r),
//! R_r = u_r,L u_r,Lᵀ/a_r (|L|×|L|). Its log-derivative Σ_r 1/(λ − λ_r) + tr(S⁻¹S') costs one
//! pass over the 46 poles and a |L|×|L| solve, and Aberth's simultaneous iteration on it finds
//! all 23 upper roots from the predictions λ_r/√(1 + ε_r), ε_r = 2λ_r u_r,LᵀΔM u_r,L/a_r
//! (first order in ΔM, exact for a mode that moves only the changed masses).
//!
//! Roots whose predicted shift is below round-off (modes that do not move the loaded DOFs,
//! such as the axle lateral pair) stay at their reference values. The result is accepted only
//! if every root converged, no two coincide, and the first two power sums of the 46 roots
//! match the new state matrix's traces (Σλ = −tr(M⁻¹C), Σλ² = tr((M⁻¹C)²) − 2 tr(M⁻¹K));
//! otherwise the caller falls back to the full decomposition. Each root also gets a
//! candidate eigenvector from the same expansion ([`Secular::shape`]), which the caller
//! takes only if its residual is at round-off's level.

use super::vector_state::cleaned;
use super::N_STATE;
use crate::model::{SystemMatrices, N_DOF};
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};

/// At most this many changed masses (the MR-73 model changes five; the |L|×|L| matrices are
/// fixed-size): more go to the full decomposition.
const MAX_CHANGED: usize = 5;
type Square = nalgebra::SMatrix<c64, MAX_CHANGED, MAX_CHANGED>;
type Column = nalgebra::SVector<c64, MAX_CHANGED>;
/// Pairs (a, b), a ≤ b, of up to [`MAX_CHANGED`] DOFs.
const MAX_PAIRS: usize = MAX_CHANGED * (MAX_CHANGED + 1) / 2;
/// A root has converged when its Aberth step is below this, relative.
const STEP_TOLERANCE: f64 = 4.0 * f64::EPSILON;
/// Sweeps before giving up (the caller then takes the full decomposition).
const MAX_SWEEPS: usize = 40;
/// Reference eigenvalues closer than this (relative) move as a pair.
const PAIR_TOLERANCE: f64 = 1e-3;
/// ... and further apart than this (relative); closer ones are exact doubles in all but
/// round-off, whose roots single steps find.
const PAIR_RESOLUTION: f64 = 1e-9;
/// Two accepted roots must be further apart than this, relative.
const DISTINCT_TOLERANCE: f64 = 1e-12;
/// The power-sum checks' tolerance, relative to Σ|λ| and Σ|λ|² (measured: 1e-16-2e-15). A
/// root found twice in place of a missed one shifts Σλ by their distance: for the closest
/// iterated pair (22.19 Hz, 3.7e-6 apart) about 1e-7 of Σ|λ|.
const TRACE_TOLERANCE: f64 = 1e-11;

/// What the reference decomposition contributes.
#[derive(Debug, Clone)]
pub(super) struct LoadReference {
    eigenvalues: Vec<c64>,
    /// Diagonal masses of the reference load (kg, kg·m²).
    mass: [f64; N_DOF],
    /// Eigenvector rows u_r,i of every DOF (column r of the reference's shapes).
    shapes: Vec<[c64; N_DOF]>,
    modal_masses: Vec<c64>,
}

impl LoadReference {
    pub(super) fn new(
        mx: &SystemMatrices,
        eigenvalues: &[c64],
        shapes: &faer::Mat<c64>,
        modal_masses: &[c64],
    ) -> LoadReference {
        LoadReference {
            eigenvalues: eigenvalues.to_vec(),
            mass: std::array::from_fn(|i| mx.mass[(i, i)]),
            shapes: (0..eigenvalues.len())
                .map(|r| std::array::from_fn(|i| shapes[(i, r)]))
                .collect(),
            modal_masses: modal_masses.to_vec(),
        }
    }

    /// The 46 eigenvalues at the masses of `mx` (same K and C) with candidate eigenvectors,
    /// or None when the update does not apply or does not pass its checks.
    pub(super) fn at(&self, mx: &SystemMatrices) -> Option<Update> {
        let changed: Vec<(usize, f64)> = (0..N_DOF)
            .filter_map(|i| {
                let dm = mx.mass[(i, i)] - self.mass[i];
                (dm != 0.0).then_some((i, dm))
            })
            .collect();
        if changed.is_empty()
            || changed.len() > MAX_CHANGED
            || self.eigenvalues.len() != N_STATE
            || self.eigenvalues.iter().any(|l| l.im == 0.0)
        {
            return None;
        }
        let secular = Secular::new(self, &changed);
        let (roots, sweeps) = secular.aberth(self)?;
        let eigenvalues: Vec<c64> = roots
            .iter()
            .flat_map(|r| [r.value, r.value.conj()])
            .collect();
        if !(eigenvalues.len() == N_STATE && power_sums_match(mx, &eigenvalues)) {
            return None;
        }
        let shapes = roots
            .iter()
            .flat_map(|root| {
                let shape = if root.kept {
                    Some(self.shapes[root.pole])
                } else {
                    secular.shape(self, root.value)
                };
                [shape, None]
            })
            .collect();
        Some(Update {
            eigenvalues,
            shapes,
            sweeps,
        })
    }
}

/// The eigenvalues at the new load, conjugate pairs adjacent, and for each upper one a
/// candidate eigenvector (the conjugates' are the conjugate vectors).
#[derive(Debug, Clone)]
pub(super) struct Update {
    pub(super) eigenvalues: Vec<c64>,
    pub(super) shapes: Vec<Option<[c64; N_DOF]>>,
    /// Aberth sweeps it took (docs/model-notes.md quotes them; a test bounds them).
    #[cfg_attr(
        not(test),
        expect(dead_code, reason = "read by the convergence test only")
    )]
    pub(super) sweeps: usize,
}

/// One root found by [`Secular::aberth`]: its value, the reference eigenvalue it started
/// from, and whether it stayed there.
struct Root {
    value: c64,
    pole: usize,
    kept: bool,
}

/// log det S and its derivative's ingredients for one set of changed masses.
struct Secular {
    /// The reference eigenvalues λ_r, as real and imaginary parts for the vectorised pass.
    poles: Split,
    /// R_r entries for the pairs (a, b), a ≤ b, of the changed DOFs: row e, column r.
    residue: Mat<c64>,
    pairs: Vec<(usize, usize)>,
    /// The changed DOFs and their mass changes (kg, kg·m²).
    dofs: Vec<usize>,
    delta_mass: Vec<f64>,
}

impl Secular {
    fn new(reference: &LoadReference, changed: &[(usize, f64)]) -> Secular {
        let n = changed.len();
        let pairs: Vec<(usize, usize)> = (0..n).flat_map(|a| (a..n).map(move |b| (a, b))).collect();
        let residue = Mat::<c64>::from_fn(pairs.len(), N_STATE, |e, r| {
            let (ia, ib) = (changed[pairs[e].0].0, changed[pairs[e].1].0);
            let u = &reference.shapes[r];
            u[ia] * u[ib] / reference.modal_masses[r]
        });
        Secular {
            poles: Split::from_fn(|r| reference.eigenvalues[r]),
            residue,
            pairs,
            dofs: changed.iter().map(|c| c.0).collect(),
            delta_mass: changed.iter().map(|c| c.1).collect(),
        }
    }

    /// First-order shift of pole r: −λ_r² Σ_i Δm_i R_r,ii.
    fn first_order_shift(&self, r: usize) -> c64 {
        let l = self.poles.at(r);
        let mut s = c64::new(0.0, 0.0);
        for (e, &(a, b)) in self.pairs.iter().enumerate() {
            if a == b {
                s += self.residue[(e, r)] * self.delta_mass[a];
            }
        }
        -(l * l) * s
    }

    /// d/dλ log det D(λ) up to the constant: Σ_r 1/(λ − λ_r) + tr(S⁻¹S'), or None where S is
    /// singular to working precision. Fewer than [`MAX_CHANGED`] masses pad S with identity
    /// and S' with zeros, which changes neither.
    fn log_derivative(&self, lambda: c64) -> Option<c64> {
        let (g, g2) = self.pole_terms(lambda);
        let pole_sum = c64::new(g.re.iter().sum(), g.im.iter().sum());
        let n_pairs = self.pairs.len();
        let sums = self.residue_sums([&g, &g2]);
        let mut s = Square::identity();
        let mut ds = Square::zeros();
        let l2 = lambda * lambda;
        for (e, &(a, b)) in self.pairs.iter().enumerate() {
            let h = sums[e];
            let dh = 2.0 * lambda * h - l2 * sums[n_pairs + e];
            for (i, j) in [(a, b), (b, a)]
                .into_iter()
                .take(if a == b { 1 } else { 2 })
            {
                s[(i, j)] += l2 * self.delta_mass[i] * h;
                ds[(i, j)] += dh * self.delta_mass[i];
            }
        }
        let x = s.lu().solve(&ds)?;
        let value = pole_sum + x.trace();
        (value.re.is_finite() && value.im.is_finite()).then_some(value)
    }

    /// Σ_r R_e,r x_r for every pair e and each of the K ≤ 2 columns x: one small complex
    /// product (faer's kernels; as scalar dot products these took half of each evaluation).
    /// Entry k·pairs + e holds column k's sum for pair e.
    fn residue_sums<const K: usize>(&self, columns: [&Split; K]) -> [c64; 2 * MAX_PAIRS] {
        const { assert!(K <= 2) };
        let mut terms = [c64::new(0.0, 0.0); 2 * N_STATE];
        for (k, x) in columns.iter().enumerate() {
            for r in 0..N_STATE {
                terms[k * N_STATE + r] = x.at(r);
            }
        }
        let n_pairs = self.pairs.len();
        let mut sums = [c64::new(0.0, 0.0); 2 * MAX_PAIRS];
        faer::linalg::matmul::matmul(
            MatMut::from_column_major_slice_mut(&mut sums[..K * n_pairs], n_pairs, K),
            Accum::Replace,
            self.residue.as_ref(),
            MatRef::from_column_major_slice(&terms[..K * N_STATE], N_STATE, K),
            c64::new(1.0, 0.0),
            Par::Seq,
        );
        cleaned(sums)
    }

    /// g_r = 1/(λ − λ_r) and g_r² for every pole.
    fn pole_terms(&self, lambda: c64) -> (Split, Split) {
        let (mut g, mut g2) = (Split::zero(), Split::zero());
        for r in 0..N_STATE {
            let (dr, di) = (lambda.re - self.poles.re[r], lambda.im - self.poles.im[r]);
            let inv = 1.0 / (dr * dr + di * di);
            let (gr, gi) = (dr * inv, -di * inv);
            g.re[r] = gr;
            g.im[r] = gi;
            g2.re[r] = gr * gr - gi * gi;
            g2.im[r] = 2.0 * gr * gi;
        }
        (g, g2)
    }

    /// The eigenvector at root λ from the reference's expansion: D(λ)u = 0 means
    /// u = −λ²D₀(λ)⁻¹ΔM u, so with y = ΔM_L u_L the null vector of S(λ),
    /// u ∝ Σ_r u_r (u_r,Lᵀy)/(a_r(λ − λ_r)). Two inverse-iteration steps on the |L|×|L| S
    /// give y; the caller checks the residual of u.
    fn shape(&self, reference: &LoadReference, lambda: c64) -> Option<[c64; N_DOF]> {
        let (g, _) = self.pole_terms(lambda);
        let sums = self.residue_sums([&g]);
        let mut s = Square::identity();
        let l2 = lambda * lambda;
        for (&h, &(a, b)) in sums.iter().zip(&self.pairs) {
            for (i, j) in [(a, b), (b, a)]
                .into_iter()
                .take(if a == b { 1 } else { 2 })
            {
                s[(i, j)] += l2 * self.delta_mass[i] * h;
            }
        }
        let lu = s.lu();
        let mut y = Column::from_element(c64::new(1.0, 0.0));
        for _ in 0..2 {
            y = lu.solve(&y)?;
            let norm = y.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            y /= c64::new(norm, 0.0);
        }
        let mut u = [c64::new(0.0, 0.0); N_DOF];
        for (r, shape) in reference.shapes.iter().enumerate() {
            let projected: c64 = self
                .dofs
                .iter()
                .zip(y.iter())
                .map(|(&i, y)| shape[i] * y)
                .sum();
            let c = projected * g.at(r) / reference.modal_masses[r];
            for (ui, si) in u.iter_mut().zip(shape) {
                *ui += c * si;
            }
        }
        Some(u)
    }

    /// Aberth's iteration on the upper-half-plane roots (their conjugates enter the
    /// repulsion sums), from the predictions of [`Secular::predictions`]. Roots whose reference
    /// values form a close pair move as a pair ([`Secular::joint_step`]) until each is nearer
    /// its own root than the other: seen from afar a close pair acts as a double root, where
    /// single-root steps converge only linearly (the close axle-lateral pair at 37-41 Hz).
    fn aberth(&self, reference: &LoadReference) -> Option<(Vec<Root>, usize)> {
        let upper: Vec<usize> = (0..N_STATE).filter(|&r| self.poles.im[r] > 0.0).collect();
        let (mut z, kept) = self.predictions(reference, &upper);
        let mut partner = self.partners(&upper, &z, &kept);
        let mut done = kept.clone();
        for sweep in 0..MAX_SWEEPS {
            if done.iter().all(|&d| d) {
                let roots = (0..z.len()).map(|i| Root {
                    value: z[i],
                    pole: upper[i],
                    kept: kept[i],
                });
                return distinct(&z, &kept).then(|| (roots.collect(), sweep));
            }
            for i in 0..z.len() {
                match partner[i] {
                    _ if done[i] => {}
                    Some(k) if k < i => {}
                    Some(k) => {
                        let [ni, nk] = self.joint_step(&z, i, k)?;
                        if (ni - z[i]).norm().max((nk - z[k]).norm()) < 0.1 * (ni - nk).norm() {
                            // Apart: single steps from here.
                            partner[i] = None;
                            partner[k] = None;
                        }
                        z[i] = ni;
                        z[k] = nk;
                    }
                    None => {
                        let (step, nearest) = self.single_step(&z, i)?;
                        z[i] -= step;
                        // Converged when even a Newton step's error, |step|²/(distance to
                        // the nearest other root), is below round-off: this step was the
                        // last needed (Aberth's steps converge faster still, cubically).
                        done[i] = step.norm_sqr() <= STEP_TOLERANCE * z[i].norm() * nearest;
                    }
                }
            }
        }
        None
    }

    /// The starting values λ_r/√(1 + ε_r), ε_r = −2δλ_r/λ_r with δλ_r the first-order shift
    /// (exact for a mode that moves only the changed masses: its frequency scales as
    /// 1/√mass), and whether each root stays at its reference value (shift below round-off).
    fn predictions(&self, reference: &LoadReference, upper: &[usize]) -> (Vec<c64>, Vec<bool>) {
        upper
            .iter()
            .map(|&r| {
                let l = reference.eigenvalues[r];
                let shift = self.first_order_shift(r);
                let start = l / (c64::new(1.0, 0.0) - 2.0 * shift / l).sqrt();
                (start, shift.norm() <= STEP_TOLERANCE * l.norm())
            })
            .unzip()
    }

    /// The close pairs: reference values within [`PAIR_TOLERANCE`] of each other but wider
    /// than [`PAIR_RESOLUTION`] (for the two approximations to tell the roots apart), due to
    /// move further than they are wide, neither kept.
    fn partners(&self, upper: &[usize], z: &[c64], kept: &[bool]) -> Vec<Option<usize>> {
        let mut partner: Vec<Option<usize>> = vec![None; z.len()];
        for i in 0..z.len() {
            for k in i + 1..z.len() {
                let free = !kept[i] && !kept[k] && partner[i].is_none() && partner[k].is_none();
                let (a, b) = (self.poles.at(upper[i]), self.poles.at(upper[k]));
                // Squared moduli first: of the 253 pairs only a few are close.
                let (gap_sq, size_sq) = ((a - b).norm_sqr(), a.norm_sqr());
                let close = (PAIR_RESOLUTION * PAIR_RESOLUTION * size_sq
                    ..PAIR_TOLERANCE * PAIR_TOLERANCE * size_sq)
                    .contains(&gap_sq);
                if free && close && (z[i] - a).norm() + (z[k] - b).norm() > gap_sq.sqrt() {
                    partner[i] = Some(k);
                    partner[k] = Some(i);
                }
            }
        }
        partner
    }

    /// Aberth's step for root i, and its distance to the nearest other root.
    fn single_step(&self, z: &[c64], i: usize) -> Option<(c64, f64)> {
        let newton = self.log_derivative(z[i])?.inv();
        let mut repulsion = (z[i] - z[i].conj()).inv();
        // Squared distances (libm's `hypot` per pair is slow), one square root at the end.
        let mut nearest_sq = 4.0 * z[i].im * z[i].im;
        for (j, &zj) in z.iter().enumerate() {
            if j != i {
                repulsion += (z[i] - zj).inv() + (z[i] - zj.conj()).inv();
                nearest_sq = nearest_sq.min((z[i] - zj).norm_sqr());
            }
        }
        let step = newton / (c64::new(1.0, 0.0) - newton * repulsion);
        (step.re.is_finite() && step.im.is_finite()).then_some((step, nearest_sq.sqrt()))
    }

    /// The new approximations of the pair (i, k): [`pair_step`] on the log-derivative at both,
    /// less the terms of every other root (and of all the conjugates).
    fn joint_step(&self, z: &[c64], i: usize, k: usize) -> Option<[c64; 2]> {
        let others = |x: c64| {
            let mut e = c64::new(0.0, 0.0);
            for (j, &zj) in z.iter().enumerate() {
                e += (x - zj.conj()).inv();
                if j != i && j != k {
                    e += (x - zj).inv();
                }
            }
            e
        };
        let li = self.log_derivative(z[i])? - others(z[i]);
        let lk = self.log_derivative(z[k])? - others(z[k]);
        pair_step([z[i], z[k]], [li, lk])
    }
}

/// Both roots of a close pair from the log-derivative at the pair's two approximations,
/// less the other roots' terms: 1/(z − r₁) + 1/(z − r₂) = (2z − σ)/(z² − σz + π) at two points
/// is linear in σ = r₁ + r₂ and π = r₁r₂. Exact when the other roots are.
fn pair_step(z: [c64; 2], reduced: [c64; 2]) -> Option<[c64; 2]> {
    let one = c64::new(1.0, 0.0);
    // In coordinates about the midpoint, where σ² − 4π loses fewer digits.
    let mid = (z[0] + z[1]) / 2.0;
    // σ(1 − L z) + π L = 2z − L z² at each point.
    let row = |x: c64, l: c64| (one - l * x, l, 2.0 * x - l * x * x);
    let (a0, b0, c0) = row(z[0] - mid, reduced[0]);
    let (a1, b1, c1) = row(z[1] - mid, reduced[1]);
    let det = a0 * b1 - a1 * b0;
    let sigma = (c0 * b1 - c1 * b0) / det;
    let pi = (a0 * c1 - a1 * c0) / det;
    let root = (sigma * sigma - 4.0 * pi).sqrt();
    let (r1, r2) = (mid + (sigma + root) / 2.0, mid + (sigma - root) / 2.0);
    let finite = [r1, r2]
        .iter()
        .all(|r| r.re.is_finite() && r.im.is_finite());
    // Each approximation takes the nearer root.
    let pair = if (r1 - z[0]).norm() + (r2 - z[1]).norm() <= (r2 - z[0]).norm() + (r1 - z[1]).norm()
    {
        [r1, r2]
    } else {
        [r2, r1]
    };
    finite.then_some(pair)
}

/// 46 complex numbers as separate real and imaginary arrays.
#[derive(Debug, Clone)]
struct Split {
    re: [f64; N_STATE],
    im: [f64; N_STATE],
}

impl Split {
    fn zero() -> Split {
        Split {
            re: [0.0; N_STATE],
            im: [0.0; N_STATE],
        }
    }

    fn from_fn(f: impl Fn(usize) -> c64) -> Split {
        let mut s = Split::zero();
        for r in 0..N_STATE {
            let v = f(r);
            s.re[r] = v.re;
            s.im[r] = v.im;
        }
        s
    }

    fn at(&self, r: usize) -> c64 {
        c64::new(self.re[r], self.im[r])
    }
}

/// All roots in the upper half-plane, and no iterated root within [`DISTINCT_TOLERANCE`] of
/// another root: two approximations that converged to one root. Roots kept at their
/// reference values may coincide (exact doubles of decoupled front/rear subsystems).
fn distinct(z: &[c64], kept: &[bool]) -> bool {
    z.iter().enumerate().all(|(i, a)| {
        a.im > 0.0
            && z.iter().enumerate().skip(i + 1).all(|(j, b)| {
                (kept[i] && kept[j])
                    || (a - b).norm_sqr() > DISTINCT_TOLERANCE * DISTINCT_TOLERANCE * a.norm_sqr()
            })
    })
}

/// Σλ = −tr(M⁻¹C) and Σλ² = tr((M⁻¹C)²) − 2 tr(M⁻¹K), the first two power sums of the state
/// matrix [[0, I], [−M⁻¹K, −M⁻¹C]], to round-off.
fn power_sums_match(mx: &SystemMatrices, all: &[c64]) -> bool {
    let m = |i: usize| mx.mass[(i, i)];
    let tr_c: f64 = (0..N_DOF).map(|i| mx.damping[(i, i)] / m(i)).sum();
    let tr_k: f64 = (0..N_DOF).map(|i| mx.stiffness[(i, i)] / m(i)).sum();
    let tr_c2: f64 = (0..N_DOF)
        .flat_map(|i| (0..N_DOF).map(move |j| (i, j)))
        .map(|(i, j)| mx.damping[(i, j)] * mx.damping[(j, i)] / (m(i) * m(j)))
        .sum();
    let s1: c64 = all.iter().sum();
    let s2: c64 = all.iter().map(|l| l * l).sum();
    let scale1: f64 = all.iter().map(|l| l.norm()).sum();
    let scale2: f64 = all.iter().map(|l| l.norm_sqr()).sum();
    (s1.re + tr_c).abs() <= TRACE_TOLERANCE * scale1
        && s1.im.abs() <= TRACE_TOLERANCE * scale1
        && (s2.re - (tr_c2 - 2.0 * tr_k)).abs() <= TRACE_TOLERANCE * scale2
        && s2.im.abs() <= TRACE_TOLERANCE * scale2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::ModalModel;
    use crate::model::Model;
    use crate::params::Config;

    fn nominal() -> (Model, Vec<c64>) {
        let model = Model::new(&Config::mr73(), 1.0).expect("model");
        let modal = ModalModel::new(&model).expect("modal");
        let eigenvalues = modal.eigenvalues().to_vec();
        (model, eigenvalues)
    }

    /// faer's eigenvalues satisfy the trace identities to round-off; replacing one root by a
    /// copy of another (what a root finder that missed one would return) breaks them.
    #[test]
    fn power_sums_catch_a_missed_root() {
        let (model, eigenvalues) = nominal();
        assert!(power_sums_match(&model.matrices, &eigenvalues));
        let upper: Vec<usize> = (0..N_STATE).filter(|&r| eigenvalues[r].im > 0.0).collect();
        // The two car-vertical-and-pitch modes near 6.3 and 6.7 Hz: the closest distinct pair.
        let near = |f: f64| {
            upper
                .iter()
                .copied()
                .min_by(|&a, &b| {
                    let d =
                        |r: usize| (eigenvalues[r].norm() / (2.0 * std::f64::consts::PI) - f).abs();
                    d(a).total_cmp(&d(b))
                })
                .expect("modes")
        };
        let (keep, lose) = (near(6.27), near(6.72));
        let mut wrong = eigenvalues.clone();
        wrong[lose] = eigenvalues[keep];
        let conj = (0..N_STATE)
            .find(|&r| eigenvalues[r] == eigenvalues[lose].conj())
            .expect("conjugate");
        wrong[conj] = eigenvalues[keep].conj();
        assert!(!power_sums_match(&model.matrices, &wrong));
    }

    /// docs/model-notes.md: from the 100 % reference, every load of 0-150 % converges in 3-4
    /// full sweeps (measured: 4 at 0-50 % and 150 %, 3 at 75-125 %).
    #[test]
    fn load_changes_converge_within_four_sweeps() {
        let config = Config::mr73();
        let reference = ModalModel::new(&Model::new(&config, 1.0).expect("model")).expect("modal");
        let mut seen = Vec::new();
        for load in [0.0, 0.25, 0.5, 0.75, 0.9, 1.1, 1.25, 1.5] {
            let other = Model::new(&config, load).expect("model");
            let update = reference
                .reference
                .at(&other.matrices)
                .expect("the update applies");
            seen.push((load, update.sweeps));
        }
        assert!(seen.iter().all(|&(_, n)| (3..=4).contains(&n)), "{seen:?}");
    }

    #[test]
    fn coinciding_iterated_roots_are_refused() {
        let a = c64::new(-1.0, 30.0);
        let b = c64::new(-1.0, 30.0 * (1.0 + 1e-14));
        assert!(!distinct(&[a, b], &[false, false]));
        assert!(!distinct(&[a, b], &[true, false]));
        // Two roots both kept at reference values may be an exact double.
        assert!(distinct(&[a, b], &[true, true]));
        assert!(distinct(&[a, c64::new(-1.0, 31.0)], &[false, false]));
        assert!(!distinct(&[a.conj()], &[false]));
    }

    /// The pair step is exact when the rest of the log-derivative is: two roots, probed from
    /// two points well outside the pair.
    #[test]
    fn pair_step_recovers_a_close_pair() {
        let (r1, r2) = (c64::new(-1.2, 204.8), c64::new(-1.2, 204.8 + 1e-3));
        let ld = |z: c64| (z - r1).inv() + (z - r2).inv();
        let z = [c64::new(-1.0, 200.0), c64::new(-1.1, 199.0)];
        let [a, b] = pair_step(z, [ld(z[0]), ld(z[1])]).expect("step");
        let mut found = [a, b];
        found.sort_by(|x, y| x.im.total_cmp(&y.im));
        assert!((found[0] - r1).norm() <= 1e-9 * r1.norm(), "{}", found[0]);
        assert!((found[1] - r2).norm() <= 1e-9 * r2.norm(), "{}", found[1]);
    }
}
