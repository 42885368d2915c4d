//! The eigenvectors of the quadratic eigenproblem D(λ)u = (λ²M + λC + K)u = 0: faer's
//! eigenvalues of the scaled 46-state matrix, then each eigenvector as the null vector of the
//! 23×23 D(λ_r) by inverse iteration, kept orthogonal within clusters of equal eigenvalues.

use super::vector_state::cleaned;
use super::{ModalError, N_STATE};
use crate::model::{ElementKind, Model, SystemMatrices, N_DOF, N_WHEEL};
use faer::linalg::solvers::Solve;
use faer::{c64, Col, Mat};
use std::f64::consts::PI;

/// Eigenvalues closer than this (relative) are treated as one cluster: their eigenvectors are
/// made orthogonal in the modal bilinear form.
pub(super) const CLUSTER_TOLERANCE: f64 = 1e-6;

/// Inverse-iteration steps per eigenvector: from a generic start the null vector of D(λ) is
/// reached in one (λ is exact to round-off); the second cleans the vectors of clusters.
pub(super) const INVERSE_ITERATIONS: usize = 2;

/// The relative residual below which a candidate eigenvector is taken as is.
pub(super) const CANDIDATE_RESIDUAL: f64 = 1e-13;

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
pub(super) fn quadratic_eigenvectors(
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
                // Squared moduli: no square root (`hypot`) per pair in this 46² loop.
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
pub(super) fn dynamic_matrix(mx: &SystemMatrices, lambda: c64) -> Mat<c64> {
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
pub(super) fn modal_form(
    mx: &SystemMatrices,
    u_a: &Col<c64>,
    lambda_sum: c64,
    u_b: &Col<c64>,
) -> c64 {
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
pub(super) fn accepted_candidate(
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
pub(super) fn null_vector(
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
pub(super) const VELOCITY_SCALE: f64 = 2.0 * PI * 10.0;

/// √m_i of the diagonal of M (M is diagonal by construction).
pub(super) fn sqrt_mass(mx: &SystemMatrices) -> [f64; N_DOF] {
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
pub(super) fn state_matrix(mx: &SystemMatrices) -> Result<Mat<f64>, ModalError> {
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
pub(super) fn tyre_deformation_columns(model: &Model) -> Mat<f64> {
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
