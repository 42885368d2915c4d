//! The lines of a run: for each tyre p the matched filter of its pattern at both harmonics,
//! T_p(e) = Σ_k Σ_pieces |Σ_m ḡ_pk(m)·w_k(m)·e^{−i2πk·e·m}|² / Σ_m |g_pk(m)|² (g and w
//! whitened, summed over the channels), the GLRT for a tyre turning at 1 + e with an unknown
//! complex amplitude per harmonic and piece; under noise alone each T_p(e) is a sum of two
//! unit exponentials. Harmonic 2 matters: at some speeds a tyre's out-of-roundness and its
//! unbalance cancel at harmonic 1 on a channel, never at harmonic 2 (the tread alone). The largest
//! over the tyres and the offsets is a line when it passes the threshold that keeps the
//! probability of one false line per run at [`TyreSettings::false_alarm`]; the eight tyres'
//! patterns at it are then fitted and subtracted from every channel (CLEAN) and the search
//! repeats, so a strong line's sidelobes
//! are not taken for lines. The offset is refined on a parabola through the peak's three
//! bins, whose curvature also gives its uncertainty: the statistic is the profile
//! log-likelihood, so σ_e² = −1/T''(e).

use super::rows::Rows;
use super::{TyreError, TyreSettings};
use crate::model::N_WHEEL;
use crate::orders::{zoom, HARMONICS, N_HARMONIC};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Most lines searched: one per tyre and a few more, so a spurious one cannot hide a tyre.
pub const MAX_LINES: usize = 12;

/// How much weaker than a line a peak next to it must be to be taken for its residue.
pub const SHADOW_RATIO: f64 = 20.0;

/// A line found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    pub offset: f64,
    pub offset_sigma: f64,
    pub statistic: f64,
    pub best_tyre: usize,
    pub margin: f64,
}

/// The detection threshold: P(max of `cells`·8 sums of two unit exponentials > τ) ≈
/// `false_alarm`, P(T > τ) = (1 + τ)·e^{−τ} solved by a few fixed-point steps.
pub fn threshold(cells: f64, false_alarm: f64) -> f64 {
    let target = (N_WHEEL as f64 * cells.max(1.0) / false_alarm).ln();
    let mut tau = target;
    for _ in 0..20 {
        tau = target + (1.0 + tau).ln();
    }
    tau
}

/// The lines of `rows` at harmonic 1, strongest first.
pub fn lines(rows: &Rows, settings: &TyreSettings) -> Result<Vec<Found>, TyreError> {
    let mut residual: Vec<[Vec<Complex64>; N_HARMONIC]> = rows.data.clone();
    let norms: Vec<[[f64; N_WHEEL]; N_HARMONIC]> = (0..rows.pieces())
        .map(|piece| {
            std::array::from_fn(|h| {
                std::array::from_fn(|p| {
                    rows.pieces[piece]
                        .clone()
                        .map(|row| {
                            (0..rows.channels())
                                .map(|c| rows.pattern[c][h][row][p].norm_sqr())
                                .sum::<f64>()
                        })
                        .sum()
                })
            })
        })
        .collect();
    let revolutions: f64 = rows
        .pieces
        .iter()
        .map(|r| (rows.index[r.end - 1] - rows.index[r.start] + 1) as f64)
        .sum();
    let tau = threshold(
        2.0 * settings.max_offset * revolutions,
        settings.false_alarm,
    );
    let mut found: Vec<Found> = Vec::new();
    for _ in 0..2 * MAX_LINES {
        let stats = statistics(rows, &residual, &norms, settings.max_offset);
        let Some((p, j, peak)) = strongest(&stats) else {
            break;
        };
        if peak < tau || found.len() >= MAX_LINES {
            break;
        }
        let step = 1.0 / rows.fft_len as f64;
        let centre = (stats[p].len() / 2) as f64;
        let (shift, curvature) = parabola(&stats[p], j);
        let offset = (j as f64 - centre + shift) * step;
        let offset_sigma = if curvature < 0.0 {
            (-1.0 / curvature).sqrt() * step
        } else {
            step
        };
        let second = (0..N_WHEEL)
            .filter(|&q| q != p)
            .map(|q| stats[q][j])
            .fold(0.0, f64::max);
        subtract(rows, &mut residual, offset);
        if found
            .iter()
            .any(|f| shadowed(f, offset, peak, rows.resolution()))
        {
            continue;
        }
        found.push(Found {
            offset,
            offset_sigma,
            statistic: peak,
            best_tyre: p,
            margin: peak - second,
        });
    }
    Ok(found)
}

/// T_p on the zoom grid, `[tyre][bin]`.
fn statistics(
    rows: &Rows,
    residual: &[[Vec<Complex64>; N_HARMONIC]],
    norms: &[[[f64; N_WHEEL]; N_HARMONIC]],
    max_offset: f64,
) -> Vec<Vec<f64>> {
    (0..N_WHEEL)
        .map(|p| {
            let mut total: Vec<f64> = Vec::new();
            for (piece, norm) in norms.iter().enumerate() {
                for (h, &k) in HARMONICS.iter().enumerate() {
                    if !(norm[h][p] > 0.0) {
                        continue;
                    }
                    let seq = rows.sequence(piece, |row| {
                        (0..rows.channels())
                            .map(|c| rows.pattern[c][h][row][p].conj() * residual[c][h][row])
                            .sum()
                    });
                    let Some(z) = zoom(&seq, k as f64 * max_offset, rows.fft_len) else {
                        continue;
                    };
                    // Offset e of harmonic 1's grid is k·e on harmonic k's (the same step).
                    let bins = 2 * ((z.values.len() - 1) / (2 * k)) + 1;
                    if total.is_empty() {
                        total = vec![0.0; bins];
                    }
                    let half = (total.len() / 2) as isize;
                    for (j, t) in total.iter_mut().enumerate() {
                        let at = z.centre as isize + k as isize * (j as isize - half);
                        if let Some(v) = usize::try_from(at).ok().and_then(|i| z.values.get(i)) {
                            *t += v.norm_sqr() / norm[h][p];
                        }
                    }
                }
            }
            total
        })
        .collect()
}

/// Whether a peak at `offset` is what subtracting `line` left behind rather than a line of its
/// own: closer than half the resolution, or within two resolutions and [`SHADOW_RATIO`] times
/// weaker (a tyre out of round beyond its configured unbalance leaves such a residue, its
/// harmonic-1 pattern being not quite the configured one).
fn shadowed(line: &Found, offset: f64, peak: f64, resolution: f64) -> bool {
    let distance = (line.offset - offset).abs();
    distance < 0.5 * resolution
        || (distance < 2.0 * resolution && line.statistic > SHADOW_RATIO * peak)
}

fn strongest(stats: &[Vec<f64>]) -> Option<(usize, usize, f64)> {
    stats
        .iter()
        .enumerate()
        .flat_map(|(p, s)| s.iter().enumerate().map(move |(j, &t)| (p, j, t)))
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

/// The vertex's shift from bin `j` (bins) and the curvature (per bin²) of the parabola
/// through bins j − 1, j, j + 1.
fn parabola(s: &[f64], j: usize) -> (f64, f64) {
    if j == 0 || j + 1 >= s.len() {
        return (0.0, 0.0);
    }
    let (a, b, c) = (s[j - 1], s[j], s[j + 1]);
    let curvature = a - 2.0 * b + c;
    if !(curvature < 0.0) {
        return (0.0, curvature);
    }
    ((0.5 * (a - c) / curvature).clamp(-0.5, 0.5), curvature)
}

/// Removes from every channel, piece and harmonic the least-squares part along all eight
/// tyres' patterns at offset e (k·e at harmonic k): whichever tyres share the line, it goes.
fn subtract(rows: &Rows, residual: &mut [[Vec<Complex64>; N_HARMONIC]], offset: f64) {
    for range in &rows.pieces {
        for (h, &k) in HARMONICS.iter().enumerate() {
            let ramp = |row: usize| {
                Complex64::from_polar(1.0, 2.0 * PI * k as f64 * offset * rows.index[row] as f64)
            };
            let mut normal = DMatrix::<Complex64>::zeros(N_WHEEL, N_WHEEL);
            let mut rhs = DVector::<Complex64>::zeros(N_WHEEL);
            for row in range.clone() {
                let turn = ramp(row);
                for (c, res) in residual.iter().enumerate() {
                    let g = &rows.pattern[c][h][row];
                    for p in 0..N_WHEEL {
                        let x = (g[p] * turn).conj();
                        rhs[p] += x * res[h][row];
                        for q in 0..N_WHEEL {
                            normal[(p, q)] += x * g[q] * turn;
                        }
                    }
                }
            }
            let trace: f64 = (0..N_WHEEL).map(|i| normal[(i, i)].re).sum();
            if !(trace > 0.0) {
                continue;
            }
            for i in 0..N_WHEEL {
                normal[(i, i)] += Complex64::new(1e-9 * trace / N_WHEEL as f64, 0.0);
            }
            let Some(a) = normal.lu().solve(&rhs) else {
                continue;
            };
            for row in range.clone() {
                let turn = ramp(row);
                for (c, res) in residual.iter_mut().enumerate() {
                    let g = &rows.pattern[c][h][row];
                    let fitted: Complex64 = (0..N_WHEEL).map(|p| a[p] * g[p]).sum();
                    res[h][row] -= fitted * turn;
                }
            }
        }
    }
}
