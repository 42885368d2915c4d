//! The integration grid of the response: frequency nodes and their quadrature weights, fixed
//! per load from the modes.
//!
//! The band edges split the range into intervals, and so do windows of [`WINDOW_STEPS`]·h on
//! either side of each mode too lightly damped for the uniform step h (half-width
//! γ_m = ζ_m·f_n,m < [`REFINED_BELOW`]·h; f_m the damped frequency). Outside the windows the
//! nodes are uniform, steps of at most h = `analysis.max_step_hz`: the speed-only path rotates
//! its phasors along those runs. Inside a window the nodes are the image of a uniform t under
//! t(f) = f/h + Σ_m atan((f − f_m)/γ_m)/res (res = `analysis.resolution`), whose density
//! t'(f) = 1/h + Σ_m γ_m/(res·((f − f_m)² + γ_m²)) is h⁻¹ plus a Lorentzian per refined mode,
//! the shape of the resonance itself: the step is about res·γ_m at the peak. The sum runs over
//! the refined modes within 2·[`WINDOW_STEPS`]·h of the mapped interval (`Density::near`).
//!
//! The metrics integrate G(t) = g(f(t))·f'(t) with Gregory's rule in t (the trapezoid with
//! end corrections 3/8, 7/6, 23/24, exact for cubics). G is analytic, so the trapezoid part is
//! spectrally accurate inside an interval and the end corrections take the O(Δt²) terms at its
//! ends; the map sends a refined mode's pole f_m + iγ_m to t = +i∞, so no peak limits the rule
//! either, and the window keeps the poles ≥ 12h from the uniform intervals. A uniform grid gets the same accuracy only at a step below the lightest
//! damped mode's half-width, and a grading that is merely continuous (steps clipped to a cap)
//! loses the cancellation at every kink (docs/model-notes.md, "Response and metrics").

use crate::comfort::{Band, ComfortError, Weighting};
use crate::modal::Mode;
use crate::params::Analysis;

/// A mode is refined when its half-width γ is below this many uniform steps h: a Lorentzian on
/// a uniform grid has a trapezoid error of about 2·e^{−2πγ/h}, 3e-11 at γ = 4h.
pub const REFINED_BELOW: f64 = 4.0;

/// A refined mode's mapped window reaches this many uniform steps h to either side, so that
/// the uniform intervals next to it see the resonance's poles at least this far away.
pub const WINDOW_STEPS: f64 = 12.0;

/// Fewest steps per interval, so that Gregory's end corrections do not overlap.
const MIN_STEPS: usize = 6;

/// Gregory's end weights (in units of Δt), from each end inwards; 1 elsewhere.
const END_WEIGHTS: [f64; 3] = [3.0 / 8.0, 7.0 / 6.0, 23.0 / 24.0];

/// The nodes and the quadrature rule.
#[derive(Debug, Clone)]
pub struct FrequencyGrid {
    pub nodes_hz: Vec<f64>,
    /// A node at an interval's end belongs to both neighbours, with one spacing in each.
    intervals: Vec<Interval>,
}

/// Nodes first..=last, uniform in f or in the window's t.
#[derive(Debug, Clone)]
struct Interval {
    first: usize,
    last: usize,
    /// f'(t)·Δt at each node of the interval (Hz).
    spacing_hz: Vec<f64>,
}

/// A resonance peak |1/(iω − λ)|²: centre (damped frequency) and half-power half-width ζ·f_n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonance {
    pub frequency_hz: f64,
    pub half_width_hz: f64,
}

/// The node density t'(f) (per Hz) and its integral t(f).
struct Density {
    uniform_step_hz: f64,
    resolution: f64,
    /// (f_m, γ_m) of the refined modes, Hz.
    refined: Vec<(f64, f64)>,
}

impl Density {
    fn new(analysis: &Analysis, resonances: &[Resonance]) -> Density {
        let h = analysis.max_step_hz;
        let refined = resonances
            .iter()
            .map(|r| (r.frequency_hz, r.half_width_hz))
            .filter(|&(_, gamma)| gamma > 0.0 && gamma < REFINED_BELOW * h)
            .collect();
        Density {
            uniform_step_hz: h,
            resolution: analysis.resolution,
            refined,
        }
    }

    /// The density of the refined modes within `margin` of [a, b] only, for the nodes of a
    /// mapped interval there. A mode further away only tilts the density a little, and its pole
    /// stays as far from the interval as from a uniform one (over 2·[`WINDOW_STEPS`] steps for
    /// the margin used: a trapezoid error of about e^{−2π·24}), so leaving it out costs no
    /// accuracy and most of the atans (each t(f) summed all refined modes).
    fn near(&self, a: f64, b: f64, margin: f64) -> Density {
        Density {
            refined: self
                .refined
                .iter()
                .copied()
                .filter(|&(fm, _)| fm >= a - margin && fm <= b + margin)
                .collect(),
            ..*self
        }
    }

    fn t(&self, f: f64) -> f64 {
        f / self.uniform_step_hz
            + self
                .refined
                .iter()
                .map(|&(fm, g)| ((f - fm) / g).atan())
                .sum::<f64>()
                / self.resolution
    }

    fn dt_df(&self, f: f64) -> f64 {
        1.0 / self.uniform_step_hz
            + self
                .refined
                .iter()
                .map(|&(fm, g)| g / ((f - fm) * (f - fm) + g * g))
                .sum::<f64>()
                / self.resolution
    }

    /// Appends the nodes of a mapped interval (a excluded, b included) and returns f'(t)·Δt at
    /// every node of the interval.
    fn mapped_nodes(&self, a: f64, b: f64, nodes_hz: &mut Vec<f64>) -> Vec<f64> {
        let (ta, tb) = (self.t(a), self.t(b));
        let steps = ((tb - ta).ceil() as usize).max(MIN_STEPS);
        let dt = (tb - ta) / steps as f64;
        let mut f = a;
        for k in 1..steps {
            // Second-order start along df/dt = 1/t'(f), then Newton.
            let s = 1.0 / self.dt_df(f);
            let guess = f + dt * s - 0.5 * dt * dt * s * s * s * self.d2t_df2(f);
            f = self.invert(ta + k as f64 * dt, guess, f, b);
            nodes_hz.push(f);
        }
        nodes_hz.push(b);
        let first = nodes_hz.len() - 1 - steps;
        nodes_hz[first..]
            .iter()
            .map(|&f| dt / self.dt_df(f))
            .collect()
    }

    fn d2t_df2(&self, f: f64) -> f64 {
        -self
            .refined
            .iter()
            .map(|&(fm, g)| {
                let d = (f - fm) * (f - fm) + g * g;
                2.0 * g * (f - fm) / (d * d)
            })
            .sum::<f64>()
            / self.resolution
    }

    /// The f in (lo, hi) with t(f) = target, by Newton's method kept inside the bracket (t is
    /// increasing, so the bracket shrinks around the root).
    fn invert(&self, target: f64, guess: f64, mut lo: f64, mut hi: f64) -> f64 {
        let mut f = guess;
        for _ in 0..60 {
            if !(f > lo && f < hi) {
                f = 0.5 * (lo + hi);
            }
            let r = self.t(f) - target;
            if r > 0.0 {
                hi = f;
            } else {
                lo = f;
            }
            let next = f - r / self.dt_df(f);
            if (next - f).abs() <= 1e-14 * f.abs().max(1.0) {
                return next.clamp(lo, hi);
            }
            f = next;
        }
        f
    }
}

impl FrequencyGrid {
    /// Nodes at every band edge of `analysis`; uniform steps of about h, mapped intervals
    /// around the refined modes (the module doc).
    pub fn new(analysis: &Analysis, modes: &[Mode]) -> FrequencyGrid {
        let resonances: Vec<Resonance> = modes
            .iter()
            .map(|m| Resonance {
                frequency_hz: m.damped_frequency_hz,
                half_width_hz: m.damping_ratio * m.natural_frequency_hz,
            })
            .collect();
        FrequencyGrid::from_resonances(analysis, &resonances)
    }

    /// [`new`](Self::new) from the resonances alone.
    pub fn from_resonances(analysis: &Analysis, resonances: &[Resonance]) -> FrequencyGrid {
        let density = Density::new(analysis, resonances);
        let pieces = pieces(analysis, &density);
        let mut nodes_hz = vec![pieces[0].0];
        let mut intervals = Vec::with_capacity(pieces.len());
        for &(a, b, mapped) in &pieces {
            let first = nodes_hz.len() - 1;
            let spacing_hz = if mapped {
                let margin = 2.0 * WINDOW_STEPS * density.uniform_step_hz;
                density.near(a, b, margin).mapped_nodes(a, b, &mut nodes_hz)
            } else {
                uniform_nodes(a, b, density.uniform_step_hz, &mut nodes_hz)
            };
            intervals.push(Interval {
                first,
                last: nodes_hz.len() - 1,
                spacing_hz,
            });
        }
        FrequencyGrid {
            nodes_hz,
            intervals,
        }
    }

    /// Weights w_i with Σ w_i S(f_i) ≈ ∫_band |W(f)|² S(f) df (unweighted when `weighting` is
    /// `None`). The band's edges must be band edges of the grid.
    pub fn band_weights(
        &self,
        band: Band,
        weighting: Option<Weighting>,
    ) -> Result<Vec<f64>, ComfortError> {
        band.validate()?;
        let inside: Vec<&Interval> = self
            .intervals
            .iter()
            .filter(|i| self.nodes_hz[i.first] >= band.lo_hz && self.nodes_hz[i.last] <= band.hi_hz)
            .collect();
        let covers = |edge: f64, pick: fn(&Interval) -> usize| {
            inside.iter().any(|i| self.nodes_hz[pick(i)] == edge)
        };
        if !(covers(band.lo_hz, |i| i.first) && covers(band.hi_hz, |i| i.last)) {
            return Err(ComfortError::BandNotCovered {
                lo_hz: band.lo_hz,
                hi_hz: band.hi_hz,
                grid_lo_hz: self.nodes_hz[0],
                grid_hi_hz: self.nodes_hz[self.nodes_hz.len() - 1],
            });
        }
        let sections = weighting.map(Weighting::sections);
        let mut weights = vec![0.0; self.nodes_hz.len()];
        for interval in inside {
            let n = interval.last - interval.first;
            for (k, spacing) in interval.spacing_hz.iter().enumerate() {
                let end = k.min(n - k);
                let gregory = END_WEIGHTS.get(end).copied().unwrap_or(1.0);
                weights[interval.first + k] += gregory * spacing;
            }
        }
        if let Some(s) = sections {
            for (w, &f) in weights.iter_mut().zip(&self.nodes_hz) {
                if *w != 0.0 {
                    *w *= s.squared(f);
                }
            }
        }
        Ok(weights)
    }
}

/// The grid's intervals (a, b, mapped): the band edges split the range, and so do the edges
/// of a window of [`WINDOW_STEPS`]·h on either side of each refined mode (overlapping or
/// nearly touching windows merged). Intervals inside a window are mapped, the others uniform.
fn pieces(analysis: &Analysis, density: &Density) -> Vec<(f64, f64, bool)> {
    let mut edges = vec![
        analysis.band_low_hz,
        analysis.comfort_band_low_hz,
        analysis.comfort_band_high_hz,
        analysis.band_high_hz,
    ];
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let (lo, hi) = (edges[0], edges[edges.len() - 1]);
    let h = density.uniform_step_hz;
    let reach = WINDOW_STEPS * h;
    // A window end within a step of a band edge moves onto it: no sliver interval whose
    // MIN_STEPS nodes would crowd below the spacing f64 can hold.
    let snap = |x: f64| {
        edges
            .iter()
            .copied()
            .find(|e| (x - e).abs() < h)
            .unwrap_or(x)
    };
    let mut windows: Vec<(f64, f64)> = Vec::new();
    let mut centres: Vec<f64> = density.refined.iter().map(|m| m.0).collect();
    centres.sort_by(f64::total_cmp);
    for c in centres {
        let (a, b) = (snap((c - reach).max(lo)), snap((c + reach).min(hi)));
        // A window that only grazes the range (its mode a dozen steps outside) is left out.
        if b - a < h {
            continue;
        }
        match windows.last_mut() {
            Some(w) if a - w.1 < MIN_STEPS as f64 * h => w.1 = w.1.max(b),
            _ => windows.push((a, b)),
        }
    }
    for &(a, b) in &windows {
        edges.extend([a, b]);
    }
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    edges
        .windows(2)
        .map(|p| {
            let mid = 0.5 * (p[0] + p[1]);
            let mapped = windows.iter().any(|&(a, b)| a <= mid && mid <= b);
            (p[0], p[1], mapped)
        })
        .collect()
}

/// Appends the nodes of a uniform interval (a excluded, b included) and returns the spacing
/// of every node of the interval.
fn uniform_nodes(a: f64, b: f64, step_hz: f64, nodes_hz: &mut Vec<f64>) -> Vec<f64> {
    let steps = (((b - a) / step_hz).ceil() as usize).max(MIN_STEPS);
    let step = (b - a) / steps as f64;
    nodes_hz.extend((1..steps).map(|k| a + k as f64 * step));
    nodes_hz.push(b);
    vec![step; steps + 1]
}

#[cfg(test)]
mod tests;
