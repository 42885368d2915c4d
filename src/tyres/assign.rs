//! The tyres given to the lines. Each tyre is at one line or at none (its line too weak to be
//! found); each group G at line l explains E(l, G) = Σ_harmonics Σ_pieces U_Gᴴ Γ_GG⁻¹ U_G of
//! the whitened data, U_p the matched sum of tyre p's pattern at the line's offset (k·e at
//! harmonic k) and Γ the patterns' Gram
//! matrix (the same at every offset: both patterns carry the same phase ramp). The assignment
//! maximises Σ_l [E(l, G_l) − τ·(|G_l| − 1)]: a second tyre joins a line only when it
//! explains more than a line of its own would have to, τ the detection threshold. Eight tyres
//! and at most [`super::search::MAX_LINES`] lines: every subset at every line, then a dynamic
//! programme over the lines and the subsets of tyres left.
//!
//! Tyres sharing a line are [`Assignment::separable`] when their patterns, over the channels
//! and the run's speeds, correlate less than [`SEPARABLE_CORRELATION`]: the floor's roll tells
//! left from right, but leading from trailing axle of one bogie only the bogie's pitch can.

use super::rows::Rows;
use super::search::{threshold, Found};
use super::TyreSettings;
use crate::model::N_WHEEL;
use crate::orders::HARMONICS;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Largest |correlation| between two tyres' patterns at which they are still told apart.
pub const SEPARABLE_CORRELATION: f64 = 0.9;

const SUBSETS: usize = 1 << N_WHEEL;

/// Which line each tyre is at.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    pub line_of: [Option<usize>; N_WHEEL],
    /// Per line: the tyres at it are told apart by their patterns.
    pub separable: Vec<bool>,
}

/// The Gram matrix of the harmonic-h patterns over one piece's rows.
pub fn gram(rows: &Rows, piece: usize, h: usize) -> [[Complex64; N_WHEEL]; N_WHEEL] {
    let mut g = [[Complex64::new(0.0, 0.0); N_WHEEL]; N_WHEEL];
    for row in rows.pieces[piece].clone() {
        for c in 0..rows.channels() {
            let x = &rows.pattern[c][h][row];
            for p in 0..N_WHEEL {
                for q in 0..N_WHEEL {
                    g[p][q] += x[p].conj() * x[q];
                }
            }
        }
    }
    g
}

/// Σ_m ḡ_p(m)·e^{−i2π·offset·m}·w(m) of harmonic h over one piece, per tyre.
pub fn matched(rows: &Rows, piece: usize, h: usize, offset: f64) -> [Complex64; N_WHEEL] {
    let mut u = [Complex64::new(0.0, 0.0); N_WHEEL];
    for row in rows.pieces[piece].clone() {
        let turn = Complex64::from_polar(1.0, -2.0 * PI * offset * rows.index[row] as f64);
        for c in 0..rows.channels() {
            let w = rows.data[c][h][row] * turn;
            for (p, g) in rows.pattern[c][h][row].iter().enumerate() {
                u[p] += g.conj() * w;
            }
        }
    }
    u
}

/// U_Gᴴ Γ_GG⁻¹ U_G for the tyres of `mask`.
fn explained(u: &[Complex64; N_WHEEL], g: &[[Complex64; N_WHEEL]; N_WHEEL], mask: usize) -> f64 {
    let members: Vec<usize> = (0..N_WHEEL).filter(|p| mask & (1 << p) != 0).collect();
    let k = members.len();
    let gg = DMatrix::from_fn(k, k, |i, j| g[members[i]][members[j]]);
    let ug = DVector::from_fn(k, |i, _| u[members[i]]);
    match gg.cholesky() {
        Some(ch) => {
            let x = ch.solve(&ug);
            ug.iter()
                .zip(x.iter())
                .map(|(a, b)| (a.conj() * b).re)
                .sum()
        }
        None => 0.0,
    }
}

/// The assignment of the tyres to `found`.
pub fn assign(rows: &Rows, found: &[Found], settings: &TyreSettings) -> Assignment {
    let blocks: Vec<(usize, usize)> = (0..rows.pieces())
        .flat_map(|piece| (0..HARMONICS.len()).map(move |h| (piece, h)))
        .collect();
    let grams: Vec<_> = blocks
        .iter()
        .map(|&(piece, h)| gram(rows, piece, h))
        .collect();
    let energy: Vec<Vec<f64>> = found
        .iter()
        .map(|f| {
            let us: Vec<_> = blocks
                .iter()
                .map(|&(piece, h)| matched(rows, piece, h, HARMONICS[h] as f64 * f.offset))
                .collect();
            (0..SUBSETS)
                .map(|mask| {
                    if mask == 0 {
                        return 0.0;
                    }
                    us.iter()
                        .zip(&grams)
                        .map(|(u, g)| explained(u, g, mask))
                        .sum()
                })
                .collect()
        })
        .collect();
    let revolutions: f64 = rows.len() as f64;
    let tau = threshold(
        2.0 * settings.max_offset * revolutions,
        settings.false_alarm,
    );
    let groups = best_groups(&energy, tau);
    let mut line_of = [None; N_WHEEL];
    for (l, &mask) in groups.iter().enumerate() {
        for (p, slot) in line_of.iter_mut().enumerate() {
            if mask & (1 << p) != 0 {
                *slot = Some(l);
            }
        }
    }
    let separable = groups.iter().map(|&mask| separable(&grams, mask)).collect();
    Assignment { line_of, separable }
}

/// The group at each line maximising the penalised explained energy (dynamic programme over
/// lines × subsets of tyres still free).
fn best_groups(energy: &[Vec<f64>], tau: f64) -> Vec<usize> {
    let lines = energy.len();
    let score = |l: usize, mask: usize| {
        if mask == 0 {
            0.0
        } else {
            energy[l][mask] - tau * (mask.count_ones() as f64 - 1.0)
        }
    };
    // best[l][free]: the most the lines l.. can score with the tyres of `free`.
    let mut best = vec![vec![0.0; SUBSETS]; lines + 1];
    let mut choice = vec![vec![0usize; SUBSETS]; lines];
    for l in (0..lines).rev() {
        for free in 0..SUBSETS {
            let (mut top, mut pick) = (best[l + 1][free], 0);
            let mut g = free;
            while g > 0 {
                let v = score(l, g) + best[l + 1][free & !g];
                if v > top {
                    (top, pick) = (v, g);
                }
                g = (g - 1) & free;
            }
            best[l][free] = top;
            choice[l][free] = pick;
        }
    }
    let mut free = SUBSETS - 1;
    (0..lines)
        .map(|l| {
            let g = choice[l][free];
            free &= !g;
            g
        })
        .collect()
}

fn separable(grams: &[[[Complex64; N_WHEEL]; N_WHEEL]], mask: usize) -> bool {
    let members: Vec<usize> = (0..N_WHEEL).filter(|p| mask & (1 << p) != 0).collect();
    let entry = |p: usize, q: usize| grams.iter().map(|g| g[p][q]).sum::<Complex64>();
    members.iter().enumerate().all(|(i, &p)| {
        members[i + 1..].iter().all(|&q| {
            let norm = (entry(p, p).re * entry(q, q).re).sqrt();
            norm > 0.0 && entry(p, q).norm() / norm < SEPARABLE_CORRELATION
        })
    })
}
