//! Every assigned tyre's amplitude at harmonics 1 and 2, in units of its configured line: one
//! least-squares fit per piece and harmonic of all the tyres together, tyre p's regressor its
//! whitened pattern with the phase ramp e^{i2πk·e_p·m} of its line (k the harmonic), so lines
//! close to each other share out their energy correctly. With unit white noise the estimate's
//! covariance is the normal matrix's inverse; each piece has its own phase (its own complex
//! amplitude) and the pieces' magnitudes are averaged with inverse-variance weights.
//! Harmonic 1 carries the tyre's unbalance too (its configured value scaled with the
//! out-of-roundness, docs/tyres.md); harmonic 2 is the tread's shape alone.

use super::assign::Assignment;
use super::rows::Rows;
use super::search::Found;
use crate::model::N_WHEEL;
use crate::orders::{HARMONICS, N_HARMONIC};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Ratios and their 1σ, `[harmonic][tyre]`, for the tyres at a line.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    pub ratio: [[Option<f64>; N_WHEEL]; N_HARMONIC],
    pub sigma: [[Option<f64>; N_WHEEL]; N_HARMONIC],
}

/// Fits every tyre `assignment` puts at a line.
pub fn fit(rows: &Rows, found: &[Found], assignment: &Assignment) -> Fitted {
    let tyres: Vec<(usize, f64)> = (0..N_WHEEL)
        .filter_map(|p| assignment.line_of[p].map(|l| (p, found[l].offset)))
        .collect();
    let mut out = Fitted {
        ratio: [[None; N_WHEEL]; N_HARMONIC],
        sigma: [[None; N_WHEEL]; N_HARMONIC],
    };
    if tyres.is_empty() {
        return out;
    }
    for h in 0..N_HARMONIC {
        let mut sums = vec![(0.0, 0.0); tyres.len()];
        for piece in 0..rows.pieces() {
            let Some((a, var)) = solve(rows, piece, h, &tyres) else {
                continue;
            };
            for (i, s) in sums.iter_mut().enumerate() {
                if var[i] > 0.0 {
                    s.0 += a[i].norm() / var[i];
                    s.1 += 1.0 / var[i];
                }
            }
        }
        for (i, &(p, _)) in tyres.iter().enumerate() {
            let (weighted, information) = sums[i];
            if information > 0.0 {
                out.ratio[h][p] = Some(weighted / information);
                out.sigma[h][p] = Some((0.5 / information).sqrt());
            }
        }
    }
    out
}

/// One piece's estimates and their variances E|â − a|².
fn solve(
    rows: &Rows,
    piece: usize,
    h: usize,
    tyres: &[(usize, f64)],
) -> Option<(Vec<Complex64>, Vec<f64>)> {
    let k = tyres.len();
    let order = HARMONICS[h] as f64;
    let mut normal = DMatrix::<Complex64>::zeros(k, k);
    let mut rhs = DVector::<Complex64>::zeros(k);
    let mut x = vec![Complex64::new(0.0, 0.0); k];
    for row in rows.pieces[piece].clone() {
        let m = rows.index[row] as f64;
        let ramps: Vec<Complex64> = tyres
            .iter()
            .map(|&(_, e)| Complex64::from_polar(1.0, 2.0 * PI * order * e * m))
            .collect();
        for c in 0..rows.channels() {
            let g = &rows.pattern[c][h][row];
            for (i, &(p, _)) in tyres.iter().enumerate() {
                x[i] = g[p] * ramps[i];
            }
            let w = rows.data[c][h][row];
            for i in 0..k {
                rhs[i] += x[i].conj() * w;
                for j in 0..k {
                    normal[(i, j)] += x[i].conj() * x[j];
                }
            }
        }
    }
    let trace: f64 = (0..k).map(|i| normal[(i, i)].re).sum();
    if !(trace > 0.0) {
        return None;
    }
    // A ridge of 10⁻⁹ of the mean diagonal keeps a group the patterns cannot split solvable;
    // its members' variances then say so.
    for i in 0..k {
        normal[(i, i)] += Complex64::new(1e-9 * trace / k as f64, 0.0);
    }
    let inverse = normal.try_inverse()?;
    let a = &inverse * &rhs;
    let var = (0..k).map(|i| inverse[(i, i)].re).collect();
    Some((a.iter().copied().collect(), var))
}
