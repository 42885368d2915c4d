//! The track part of the metrics by axle-delay class: the speed-only fast path of
//! [`super::ResponseModel`].
//!
//! For equal rails under the power law the PSD of an output is
//! S(f) = ℓ(v)·f^-w·Σ_r |Σ_a e_a c_ra(f)|², with ℓ(v) = S0 (v n0)^w / v, the axle phasors
//! e_a = e^{iωx_a/v} and c_ra the output's acceleration response to rail factor r at axle a.
//! Expanding the square, Σ_r |Σ_a e_a c_ra|² = Q_0(f) + 2·Re Σ_c Q_c(f)·e^{iωΔ_c/v}, where the
//! Δ_c are the distinct axle spacings x_a − x_b > 0 and Q_c = Σ_r Σ_{(a,b) in c} c_ra·c̄_rb
//! depend on the load only. Every metric is a fixed-weight sum over the grid (the grid's
//! quadrature weights times |W(f)|² times f^-w, `u_i`), so
//!
//!   ms(v) = ℓ(v)·[Σ_i u_i Q_0(f_i) + 2·Σ_c Σ_i u_i Re(Q_c(f_i)·e^{iω_iΔ_c/v})].
//!
//! This is the same quadrature sum as integrating [`super::ResponseModel::track_psd`], regrouped,
//! not a new quadrature: the numbers agree to round-off (at creep speeds with the PSD route's
//! axle pairs weighted by the same shares, below). Per speed it costs one complex rotation
//! per class and grid point (away from the modes the grid is uniform, so e^{iω_iΔ/v} follows by
//! recurrence with one sin/cos pair per run; the points of the mapped windows at the lightly
//! damped modes take one sin/cos each) and a few real products per point.
//!
//! At creep speeds the longest spacings' phasors turn by more than the grid can sample (two
//! points per period or fewer): those classes' sums would be aliasing, not the integral, which
//! is nearly zero there. Each class is kept by [`resolved_share`] of its phase step per grid
//! step: whole (and the same bits) when resolved, not at all when aliased.

use crate::vector_width::at_avx2_width;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The three metrics of an axis, in [`super::MetricWeights`] order: overall, weighted, band.
pub const N_METRIC: usize = 3;

/// The outputs summed: the report's three ([`super::Output::EVALUATED`]).
pub const N_OUT: usize = 3;

/// Consecutive grid points with one step: f_{start+k} = f0 + k·step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    start: usize,
    len: usize,
    f0_hz: f64,
    step_hz: f64,
}

/// Splits a grid into uniform runs (steps equal to 1e-9 relative).
fn uniform_runs(grid_hz: &[f64]) -> Vec<Run> {
    let mut runs = Vec::new();
    let mut i = 0;
    while i < grid_hz.len() {
        let mut end = i;
        if i + 1 < grid_hz.len() {
            let step = grid_hz[i + 1] - grid_hz[i];
            end = i + 1;
            while end + 1 < grid_hz.len()
                && ((grid_hz[end + 1] - grid_hz[end]) - step).abs() <= 1e-9 * step
            {
                end += 1;
            }
        }
        let len = end - i + 1;
        let step_hz = if len > 1 {
            (grid_hz[end] - grid_hz[i]) / (len - 1) as f64
        } else {
            0.0
        };
        runs.push(Run {
            start: i,
            len,
            f0_hz: grid_hz[i],
            step_hz,
        });
        i = end + 1;
    }
    runs
}

/// The load-dependent parts of the track mean squares of the report's outputs.
#[derive(Debug, Clone)]
pub struct DelayClassSums {
    runs: Vec<Run>,
    /// The largest step of the uniform runs, Hz: it decides which classes alias at a speed.
    uniform_step_hz: f64,
    /// Δ_c, m.
    spacings_m: Vec<f64>,
    /// For a class whose spacing is the sum of two earlier ones (L = (L − 2d) + 2d, …), those
    /// two: its phasors are their product, which saves the sin/cos.
    sums_of_classes: Vec<Option<(usize, usize)>>,
    /// Σ_i u_m,i Q_0(f_i) per output and metric.
    constant: [[f64; N_METRIC]; N_OUT],
    /// u_m,i (quadrature weight × |W|² × f^-w) per point: [overall, band, weighted of each
    /// output] (overall and band are the same for every output; 5 loads per point, not 9).
    weights: Vec<PointWeights>,
    /// Q_c(f_i), laid out [point][output][class]: what one grid point needs is contiguous.
    q: Vec<Complex64>,
}

/// Metric weights of one grid point, f^-w included: [overall, band, weighted of output 0..3].
type PointWeights = [f64; 2 + N_OUT];

/// Indices of the metrics in a [`DelayClassSums::mean_squares`] row (the order of
/// [`super::MetricWeights`]).
const OVERALL: usize = 0;
const WEIGHTED: usize = 1;
const BAND: usize = 2;

/// What [`DelayClassSums::new`] needs for one output.
pub struct OutputInput<'a> {
    /// Re and Im of c_ra(f_i) on the grid, [r][a]: the acceleration per unit rail factor r
    /// (`rail_cholesky_factors(1, 1, ρ)`) under axle a.
    pub rail_re: [[&'a [f64]; 4]; 2],
    pub rail_im: [[&'a [f64]; 4]; 2],
    /// The weights of the output's ISO-weighted rms on the grid, without f^-w.
    pub weighted: &'a [f64],
}

/// What the outputs share on the grid: f_i^-w and the overall and band metric weights.
pub struct SharedWeights<'a> {
    pub power_law: &'a [f64],
    pub overall: &'a [f64],
    pub band: &'a [f64],
}

impl DelayClassSums {
    pub fn new(
        grid_hz: &[f64],
        axle_x_m: [f64; 4],
        shared: SharedWeights<'_>,
        outputs: &[OutputInput<'_>; N_OUT],
    ) -> DelayClassSums {
        let classes = delay_classes(axle_x_m);
        let n_class = classes.len();
        let pairs = class_pairs(&classes);
        let n = grid_hz.len();
        let weights: Vec<PointWeights> = (0..n)
            .map(|i| {
                let p = shared.power_law[i];
                let mut u = [shared.overall[i] * p, shared.band[i] * p, 0.0, 0.0, 0.0];
                for (o, input) in outputs.iter().enumerate() {
                    u[2 + o] = input.weighted[i] * p;
                }
                u
            })
            .collect();
        let products: [ClassProducts; N_OUT] = std::array::from_fn(|o| {
            at_avx2_width(
                #[inline(always)]
                || ClassProducts::new(&outputs[o], &pairs, n_class, n),
            )
        });
        let mut constant = [[0.0; N_METRIC]; N_OUT];
        for (o, products) in products.iter().enumerate() {
            for (i, u) in weights.iter().enumerate() {
                let q0 = products.q0[i];
                constant[o][OVERALL] += u[0] * q0;
                constant[o][WEIGHTED] += u[2 + o] * q0;
                constant[o][BAND] += u[1] * q0;
            }
        }
        // Into the layout the speed-only path reads, [point][output][class], written in order
        // (no zero fill, no strided stores).
        let mut q = Vec::with_capacity(n * N_OUT * n_class);
        for i in 0..n {
            for products in &products {
                for (re, im) in products.re.iter().zip(&products.im) {
                    q.push(Complex64::new(re[i], im[i]));
                }
            }
        }
        let runs = uniform_runs(grid_hz);
        DelayClassSums {
            uniform_step_hz: runs.iter().map(|r| r.step_hz).fold(0.0, f64::max),
            runs,
            spacings_m: classes.iter().map(|c| c.spacing_m).collect(),
            sums_of_classes: sums_of_earlier(&classes),
            constant,
            weights,
            q,
        }
    }

    /// Track mean squares [output][metric] at speed v > 0 for the level ℓ(v) = S0 (v n0)^w / v.
    pub fn mean_squares(&self, level: f64, speed_m_per_s: f64) -> [[f64; N_METRIC]; N_OUT] {
        // Fixed arrays (4 axles make at most 6 classes): no allocation per evaluation.
        let n_class = self.spacings_m.len().min(MAX_CLASSES);
        let (mut alpha_of, mut share_of) = ([0.0; MAX_CLASSES], [0.0; MAX_CLASSES]);
        for (c, d) in self.spacings_m.iter().take(n_class).enumerate() {
            alpha_of[c] = 2.0 * PI * d / speed_m_per_s;
            share_of[c] = resolved_share(alpha_of[c] * self.uniform_step_hz);
        }
        let (alphas, shares) = (&alpha_of[..n_class], &share_of[..n_class]);
        let oscillating = at_avx2_width(
            #[inline(always)]
            || match n_class {
                1 => self.oscillating_sums::<1>(alphas, shares),
                2 => self.oscillating_sums::<2>(alphas, shares),
                3 => self.oscillating_sums::<3>(alphas, shares),
                4 => self.oscillating_sums::<4>(alphas, shares),
                5 => self.oscillating_sums::<5>(alphas, shares),
                6 => self.oscillating_sums::<6>(alphas, shares),
                // No two axles apart: nothing oscillates.
                _ => [[0.0; N_METRIC]; N_OUT],
            },
        );
        // Round-off can leave −1e-30 where the response is nil.
        std::array::from_fn(|o| {
            std::array::from_fn(|m| {
                (level * (self.constant[o][m] + 2.0 * oscillating[o][m])).max(0.0)
            })
        })
    }

    /// The [`resolved_share`] of a class of axle spacing `spacing_m` at speed v > 0.
    pub fn share_of_spacing(&self, spacing_m: f64, speed_m_per_s: f64) -> f64 {
        resolved_share(2.0 * PI * spacing_m / speed_m_per_s * self.uniform_step_hz)
    }

    /// Σ_i u_m,i·Re Σ_c s_c·Q_c(f_i)·e^{iα_c f_i} per output and metric, for `C` classes (a
    /// compile-time count keeps the phasors and accumulators in registers), s_c the class's
    /// [`resolved_share`]. e^{iα_c f_i} follows by recurrence within each uniform run: one
    /// sin/cos pair per run and base class.
    #[inline(always)]
    fn oscillating_sums<const C: usize>(
        &self,
        alphas: &[f64],
        shares: &[f64],
    ) -> [[f64; N_METRIC]; N_OUT] {
        const N: usize = N_OUT;
        let mut sums = [[0.0; N_METRIC]; N];
        let share: [f64; C] = std::array::from_fn(|c| shares[c]);
        let aliasing = share.iter().any(|&s| s != 1.0);
        for run in &self.runs {
            let mut z: [Complex64; C] = self.unit_phasors(alphas, run.f0_hz);
            // An aliased class enters with its phasors scaled down (creep speeds only).
            if aliasing {
                for c in 0..C {
                    z[c] *= share[c];
                }
            }
            // A single point (in a mapped window near a mode) needs no rotation.
            let rotation: [Complex64; C] = match run.len {
                1 => [Complex64::new(1.0, 0.0); C],
                _ => self.unit_phasors(alphas, run.step_hz),
            };
            let points = run.start..run.start + run.len;
            let q = self.q[points.start * N * C..points.end * N * C].chunks_exact(N * C);
            let u = &self.weights[points.clone()];
            for (q, u) in q.zip(u) {
                for o in 0..N {
                    let mut p = 0.0;
                    for c in 0..C {
                        let q = q[o * C + c];
                        p += q.re * z[c].re - q.im * z[c].im;
                    }
                    sums[o][OVERALL] += u[0] * p;
                    sums[o][WEIGHTED] += u[2 + o] * p;
                    sums[o][BAND] += u[1] * p;
                }
                for c in 0..C {
                    z[c] *= rotation[c];
                }
            }
        }
        sums
    }

    /// e^{iα_c x} for every class, as products where a class's spacing is a sum of two others.
    fn unit_phasors<const C: usize>(&self, alphas: &[f64], x: f64) -> [Complex64; C] {
        let mut z = [Complex64::new(1.0, 0.0); C];
        for c in 0..C {
            z[c] = match self.sums_of_classes[c] {
                Some((a, b)) => z[a] * z[b],
                None => Complex64::from_polar(1.0, alphas[c] * x),
            };
        }
        z
    }
}

/// The share of a class's oscillating sum that is kept, from its phase step θ = α·h per
/// uniform grid step. Resolved (θ ≤ [`RESOLVED_BELOW`], three or more points per period): all
/// of it, exactly. Aliased (θ ≥ [`ALIASED_ABOVE`], about two points per period or fewer):
/// none. The grid then samples g(f)·e^{iαf} below its period and the trapezoid sum is that of
/// a false, slow oscillation (percent-level errors at creep speeds), while the integral itself
/// is of order |g|/α at the band edges plus e^{−αγ} at each resonance of half-width γ: a few
/// 1e-4 of the non-oscillating part there (docs/model-notes.md, "Creep speeds"). In between,
/// a cosine taper; the thresholds were chosen against a grid that resolves every class.
fn resolved_share(theta: f64) -> f64 {
    if theta <= RESOLVED_BELOW {
        1.0
    } else if theta >= ALIASED_ABOVE {
        0.0
    } else {
        let x = (theta - RESOLVED_BELOW) / (ALIASED_ABOVE - RESOLVED_BELOW);
        0.5 * (1.0 + (PI * x).cos())
    }
}

/// Phase step per grid step (rad) up to which a class's oscillating sum is kept whole.
const RESOLVED_BELOW: f64 = 2.0;
/// Phase step per grid step (rad) from which it is dropped.
const ALIASED_ABOVE: f64 = 3.0;

/// For each class (in increasing spacing), two earlier classes whose spacings add up to its own.
fn sums_of_earlier(classes: &[DelayClass]) -> Vec<Option<(usize, usize)>> {
    (0..classes.len())
        .map(|c| {
            let target = classes[c].spacing_m;
            (0..c)
                .flat_map(|a| (a..c).map(move |b| (a, b)))
                .find(|&(a, b)| {
                    let sum = classes[a].spacing_m + classes[b].spacing_m;
                    (sum - target).abs() <= 1e-12 * target
                })
        })
        .collect()
}

/// Q_0 = Σ_r Σ_a |c_ra|² and Q_c = Σ_r Σ_{(a,b) in c} c_ra·c̄_rb of one output on the whole
/// grid, as real columns: each product is one pass over contiguous arrays, which vectorises.
struct ClassProducts {
    q0: Vec<f64>,
    /// re[c][i], im[c][i]: Q_c(f_i).
    re: Vec<Vec<f64>>,
    im: Vec<Vec<f64>>,
}

impl ClassProducts {
    /// `pairs`: (class, a, b) for every axle pair.
    #[inline(always)]
    fn new(
        input: &OutputInput<'_>,
        pairs: &[(usize, usize, usize)],
        n_class: usize,
        n: usize,
    ) -> ClassProducts {
        let mut q0 = vec![0.0; n];
        let mut re = vec![vec![0.0; n]; n_class];
        let mut im = vec![vec![0.0; n]; n_class];
        for r in 0..2 {
            let (c_re, c_im) = (&input.rail_re[r], &input.rail_im[r]);
            for a in 0..4 {
                let (x, y) = (&c_re[a][..n], &c_im[a][..n]);
                for i in 0..n {
                    q0[i] += x[i] * x[i] + y[i] * y[i];
                }
            }
            for &(class, a, b) in pairs {
                let (ar, ai) = (&c_re[a][..n], &c_im[a][..n]);
                let (br, bi) = (&c_re[b][..n], &c_im[b][..n]);
                let (re, im) = (&mut re[class][..n], &mut im[class][..n]);
                for i in 0..n {
                    // c_a·c̄_b
                    re[i] += ar[i] * br[i] + ai[i] * bi[i];
                    im[i] += ai[i] * br[i] - ar[i] * bi[i];
                }
            }
        }
        ClassProducts { q0, re, im }
    }
}

/// The pairs of axles (a, b) with x_a − x_b = Δ > 0, grouped by Δ.
#[derive(Debug, Clone, PartialEq)]
struct DelayClass {
    spacing_m: f64,
    pairs: Vec<(usize, usize)>,
}

/// At most this many classes: the pairs of 4 axles.
const MAX_CLASSES: usize = 6;

/// (class, a, b) for every axle pair of every class.
fn class_pairs(classes: &[DelayClass]) -> Vec<(usize, usize, usize)> {
    classes
        .iter()
        .enumerate()
        .flat_map(|(c, class)| class.pairs.iter().map(move |&(a, b)| (c, a, b)))
        .collect()
}

fn delay_classes(axle_x_m: [f64; 4]) -> Vec<DelayClass> {
    let mut classes: Vec<DelayClass> = Vec::new();
    for a in 0..4 {
        for b in 0..4 {
            let spacing = axle_x_m[a] - axle_x_m[b];
            if !(spacing > 0.0) {
                continue;
            }
            let same = |c: &&mut DelayClass| (c.spacing_m - spacing).abs() <= 1e-9 * spacing;
            match classes.iter_mut().find(|c| same(c)) {
                Some(c) => c.pairs.push((a, b)),
                None => classes.push(DelayClass {
                    spacing_m: spacing,
                    pairs: vec![(a, b)],
                }),
            }
        }
    }
    classes.sort_by(|a, b| a.spacing_m.total_cmp(&b.spacing_m));
    classes
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 build of the products gives the baseline build's bits (lane-wise IEEE
    /// operations, no FMA), so a report does not depend on the CPU. Odd length: the tail
    /// lanes too. The wide side is checked to have run the AVX2 build.
    #[test]
    fn class_products_are_the_same_bits_at_any_vector_width() {
        use crate::excitation::track::synthetic::SplitMix64;
        let n = 37;
        let mut rng = SplitMix64::new(7);
        let mut column = || -> Vec<f64> { (0..n).map(|_| rng.next_f64() - 0.5).collect() };
        let re: Vec<Vec<f64>> = (0..8).map(|_| column()).collect();
        let im: Vec<Vec<f64>> = (0..8).map(|_| column()).collect();
        let weighted = vec![1.0; n];
        let input = OutputInput {
            rail_re: std::array::from_fn(|r| std::array::from_fn(|a| &re[4 * r + a][..])),
            rail_im: std::array::from_fn(|r| std::array::from_fn(|a| &im[4 * r + a][..])),
            weighted: &weighted,
        };
        let classes = delay_classes([6.199, 4.561, -4.561, -6.199]);
        let pairs = class_pairs(&classes);
        let baseline = ClassProducts::new(&input, &pairs, classes.len(), n);
        let (wide, wide_ran) = crate::vector_width::tests::took_avx2_path(|| {
            at_avx2_width(
                #[inline(always)]
                || ClassProducts::new(&input, &pairs, classes.len(), n),
            )
        });
        assert!(wide_ran, "the AVX2 build must run (this CPU has no AVX2?)");
        let bits = |p: &ClassProducts| -> Vec<u64> {
            let columns = std::iter::once(&p.q0).chain(&p.re).chain(&p.im);
            columns.flatten().map(|x| x.to_bits()).collect()
        };
        assert_eq!(bits(&baseline), bits(&wide));
        assert!(baseline.q0.iter().all(|&q| q > 0.0));
    }

    #[test]
    fn runs_cover_the_grid_once_with_their_steps() {
        let grid = [0.5, 0.51, 0.52, 0.53, 0.535, 0.54, 0.545, 0.6, 0.7];
        let runs = uniform_runs(&grid);
        assert_eq!(runs.iter().map(|r| r.len).sum::<usize>(), grid.len());
        for r in &runs {
            for k in 0..r.len {
                let f = r.f0_hz + k as f64 * r.step_hz;
                assert!((f - grid[r.start + k]).abs() < 1e-12, "{r:?}");
            }
        }
        assert_eq!(runs[0].len, 4);
    }

    #[test]
    fn mr73_axles_have_four_spacings() {
        // Bogie centres ±5.38 m, axles ±0.819 m about them: 2d, L − 2d, L, L + 2d.
        let x = [6.199, 4.561, -4.561, -6.199];
        let classes = delay_classes(x);
        let mut spacings: Vec<f64> = classes.iter().map(|c| c.spacing_m).collect();
        spacings.sort_by(f64::total_cmp);
        let expected = [1.638, 9.122, 10.76, 12.398];
        assert_eq!(spacings.len(), 4);
        for (s, e) in spacings.iter().zip(expected) {
            assert!((s - e).abs() < 1e-12, "{s} vs {e}");
        }
        assert_eq!(classes.iter().map(|c| c.pairs.len()).sum::<usize>(), 6);
        // L = (L − 2d) + 2d and L + 2d = L + 2d: two of the four need no sin/cos.
        assert_eq!(
            sums_of_earlier(&classes),
            [None, None, Some((0, 1)), Some((0, 2))]
        );
    }
}
