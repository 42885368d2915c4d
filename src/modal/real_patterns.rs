//! Responses to real load patterns by conjugate pairs: the speed-only path of each wheel's own
//! line (the response stage's wheel projection).
//!
//! A real pattern (each wheel's input at angle 0) has conjugate modal loads on conjugate modes,
//! and the outputs have conjugate weights, so a pair's two terms sum to one with real
//! coefficients: with a = o·s, b = o·d, c = o·t of the upper mode (modal input s + iωd + ω²t),
//! o·L/(iω − λ) + conj(o·L(−ω)/(−iω − λ)) = (X + iωY)·g, g = 1/((iω − λ)(iω − λ̄)),
//! X = −2Re(aλ̄) − ω²(2Re b + 2Re(cλ̄)) and Y = 2Re a − 2Re(bλ̄) + ω²·2Re c. Per line that is
//! one complex reciprocal per pair and a few real products per pattern and output, instead of
//! a complex division and product per mode, pattern and output ([`ModalModel::respond_each`],
//! the reference: test `pair_responses_equal_the_modal_sum`).

use super::{ModalLoads, ModalModel, ModalOutput, N_STATE};
use faer::c64;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Real pair coefficients of every pattern and output, each pattern's made on first use (a
/// load change must not pay for the harmonics no speed asks for).
#[derive(Debug, Clone)]
pub struct PairResponses {
    /// The upper pole λ of each conjugate pair, with the index of its eigenvalue.
    poles: Vec<(usize, c64)>,
    /// The output weights o_r, per output.
    weights: Vec<Vec<c64>>,
    loads: ModalLoads,
    /// Per pattern: [x0, x2, y0, y2] at index pair·outputs + output.
    coefficients: Vec<OnceLock<Vec<[f64; 4]>>>,
}

impl ModalModel {
    /// The pair form of `loads` seen at `outputs`, or None when some eigenvalue is real (an
    /// overdamped mode has no partner to pair with).
    pub fn pair_responses(
        &self,
        outputs: &[&ModalOutput],
        loads: ModalLoads,
    ) -> Option<PairResponses> {
        if self.eigenvalues.iter().any(|l| l.im == 0.0) {
            return None;
        }
        let poles = (0..N_STATE)
            .filter(|&r| self.eigenvalues[r].im > 0.0)
            .map(|r| (r, self.eigenvalues[r]))
            .collect();
        Some(PairResponses {
            poles,
            weights: outputs.iter().map(|o| o.weights.clone()).collect(),
            coefficients: (0..loads.len()).map(|_| OnceLock::new()).collect(),
            loads,
        })
    }
}

impl PairResponses {
    /// The responses of the `N` outputs to patterns `first..first + P` at `f_hz`
    /// (`out[p][o]`), None when they are not all there.
    pub fn respond<const N: usize, const P: usize>(
        &self,
        first: usize,
        f_hz: f64,
    ) -> Option<[[c64; N]; P]> {
        if N != self.weights.len() || first + P > self.coefficients.len() {
            return None;
        }
        let w = 2.0 * PI * f_hz;
        let w2 = w * w;
        // (iω − λ)(iω − λ̄) = A + iB with A = |λ|² − ω², B = −2ω Re λ; g = (A − iB)/(A² + B²).
        let g: Vec<c64> = self
            .poles
            .iter()
            .map(|(_, l)| {
                let (a, b) = (l.norm_sqr() - w2, -2.0 * w * l.re);
                c64::new(a, -b) / (a * a + b * b)
            })
            .collect();
        let mut out = [[c64::new(0.0, 0.0); N]; P];
        for (p, x) in out.iter_mut().enumerate() {
            let coefficients = self.coefficients[first + p].get_or_init(|| self.pattern(first + p));
            for (g, row) in g.iter().zip(coefficients.chunks_exact(N)) {
                for ([x0, x2, y0, y2], xo) in row.iter().zip(x.iter_mut()) {
                    let (re, im) = (x0 + w2 * x2, w * (y0 + w2 * y2));
                    *xo += c64::new(re * g.re - im * g.im, re * g.im + im * g.re);
                }
            }
        }
        Some(out)
    }

    /// Pattern k's coefficients, pair by pair, output by output.
    fn pattern(&self, k: usize) -> Vec<[f64; 4]> {
        let (motion, force) = (
            self.loads.motion.col_as_slice(k),
            self.loads.force.col_as_slice(k),
        );
        let mut out = Vec::with_capacity(self.poles.len() * self.weights.len());
        for &(r, lambda) in &self.poles {
            let lambda_bar = lambda.conj();
            for weights in &self.weights {
                let o = weights[r];
                let (a, b, c) = (o * motion[r], o * motion[N_STATE + r], o * force[r]);
                out.push([
                    -2.0 * (a * lambda_bar).re,
                    -2.0 * b.re - 2.0 * (c * lambda_bar).re,
                    2.0 * a.re - 2.0 * (b * lambda_bar).re,
                    2.0 * c.re,
                ]);
            }
        }
        out
    }
}
