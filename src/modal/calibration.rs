//! Calibrated modal damping ([`DampingModel::Modal`]): each mode's poles moved to a given
//! damping ratio at the same natural frequency, its shape kept — the usual way a model is
//! calibrated to a modal test (docs/model-notes.md, "Damping").
//!
//! A pair λ, λ̄ = ω_n(−ζ ± i√(1 − ζ²)) becomes λ' = ω_n(−ζ' ± i√(1 − ζ'²)). The residues
//! u uᵀ/a keep their shapes u; the modal mass a scales by ω_d'/ω_d. That makes the move exact
//! for a classically damped system, where u uᵀ/a = φφᵀ/(2iω_d) and the pair then sums to
//! φφᵀ/(s² + 2ζ'ω_n s + ω_n²). Which ratio a mode takes comes from its Table 4.3 row
//! ([`ModalModel::thesis_matches`]) or, without one, its dominant family, counted in frequency
//! order within the family. Real eigenvalues (overdamped, only under absurd damping) stay.

use super::{Family, ModalModel, N_STATE};
use crate::params::{Damping, DampingModel, ModalRatios};
use faer::c64;

impl ModalModel {
    /// This model under `damping`: itself for element damping, the calibrated poles for modal.
    pub fn with_damping(self, damping: &Damping) -> ModalModel {
        match damping.model {
            DampingModel::Elements => self,
            DampingModel::Modal => {
                let ratios = self.target_ratios(&damping.modal_ratios);
                self.with_mode_ratios(&ratios)
            }
        }
    }

    /// The ratio each mode (in [`ModalModel::modes`] order) is calibrated to.
    pub fn target_ratios(&self, ratios: &ModalRatios) -> Vec<f64> {
        let mut counts = [0usize; Family::ALL.len()];
        self.modes
            .iter()
            .zip(self.thesis_matches())
            .map(|(mode, row)| {
                let family = row.map_or(mode.family, |r| r.family);
                let list = family_ratios(ratios, family);
                let slot = &mut counts[family as usize];
                let ratio = list.get((*slot).min(list.len().saturating_sub(1)));
                *slot += 1;
                ratio.copied().unwrap_or(mode.damping_ratio)
            })
            .collect()
    }

    /// Moves mode i's poles to `ratios[i]` (modes without a pair of complex poles keep theirs).
    pub fn with_mode_ratios(mut self, ratios: &[f64]) -> ModalModel {
        let pairs = self.mode_pole_indices();
        for ((mode, &zeta), poles) in self.modes.iter_mut().zip(ratios).zip(pairs) {
            let Some((r, r_conj)) = poles else {
                continue;
            };
            let lambda = self.eigenvalues[r];
            let moved = moved_pole(lambda, zeta);
            let scale = residue_scale(lambda, moved);
            for (index, value) in [(r, moved), (r_conj, moved.conj())] {
                self.eigenvalues[index] = value;
                for j in 0..self.input_stiffness.ncols() {
                    // The road input enters as its residue P + λ'Q with Q = 0: the constant
                    // Σ_r o_r Q_r that (P + iωQ)/(iω − λ) = Q + (P + λQ)/(iω − λ) carries is
                    // zero only for the exact expansion, and the stored grid transfer
                    // functions (the residue form) drop it.
                    let residue =
                        self.input_stiffness[(index, j)] + value * self.input_damping[(index, j)];
                    self.input_stiffness[(index, j)] = residue * scale;
                    self.input_damping[(index, j)] = c64::new(0.0, 0.0);
                }
                for j in 0..self.tyre_force.ncols() {
                    self.tyre_force[(index, j)] *= scale;
                }
            }
            mode.eigenvalue = moved;
            mode.damped_frequency_hz = moved.im / (2.0 * std::f64::consts::PI);
            mode.damping_ratio = -moved.re / moved.norm();
        }
        self
    }

    /// For each mode, the indices of its eigenvalue (Im λ > 0) and of its conjugate. The modes
    /// were built from the eigenvalues with Im λ > 0 in index order, sorted stably by natural
    /// frequency; the conjugate is the one whose eigenvector is the conjugate vector (exact
    /// double eigenvalues have two conjugates to choose from).
    fn mode_pole_indices(&self) -> Vec<Option<(usize, usize)>> {
        let mut upper: Vec<usize> = (0..N_STATE)
            .filter(|&r| self.eigenvalues[r].im > 0.0)
            .collect();
        upper.sort_by(|&a, &b| {
            self.eigenvalues[a]
                .norm()
                .total_cmp(&self.eigenvalues[b].norm())
        });
        let mut used = [false; N_STATE];
        let mut out: Vec<Option<(usize, usize)>> = upper
            .iter()
            .map(|&r| {
                let partner = self.conjugate_of(r, &used)?;
                used[partner] = true;
                Some((r, partner))
            })
            .collect();
        out.resize(self.modes.len(), None);
        out
    }

    fn conjugate_of(&self, r: usize, used: &[bool; N_STATE]) -> Option<usize> {
        let target = self.eigenvalues[r].conj();
        let u = self.displacement_shapes.col_as_slice(r);
        let distance = |s: usize| -> f64 {
            let v = self.displacement_shapes.col_as_slice(s);
            u.iter()
                .zip(v)
                .map(|(a, b)| (a.conj() - b).norm_sqr())
                .sum()
        };
        (0..N_STATE)
            .filter(|&s| !used[s] && self.eigenvalues[s] == target)
            .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
    }
}

/// λ' = ω_n(−ζ' + i√(1 − ζ'²)) with ω_n = |λ| (the upper pole of the pair).
pub fn moved_pole(lambda: c64, zeta: f64) -> c64 {
    let omega_n = lambda.norm();
    c64::new(-zeta * omega_n, omega_n * (1.0 - zeta * zeta).sqrt())
}

/// a'/a = ω_d'/ω_d: the residues u uᵀ/a' of the moved pole λ' (exact for classical damping).
pub fn residue_scale(lambda: c64, moved: c64) -> f64 {
    lambda.im / moved.im
}

/// The configured ratios of a family.
fn family_ratios(ratios: &ModalRatios, family: Family) -> &[f64] {
    match family {
        Family::CarRoll => &ratios.car_roll,
        Family::CarBogieLateral => &ratios.car_bogie_lateral,
        Family::CarVertical => &ratios.car_vertical,
        Family::CarPitch => &ratios.car_pitch,
        Family::BogiePitch => &ratios.bogie_pitch,
        Family::BogieVertical => &ratios.bogie_vertical,
        Family::BogieRoll => &ratios.bogie_roll,
        Family::AxleRoll => &ratios.axle_roll,
        Family::AxleVertical => &ratios.axle_vertical,
        Family::AxleLateral => &ratios.axle_lateral,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One degree of freedom, m z̈ + c ż + k z = F: its pole pair moved to ζ' with the residue
    /// 1/(a'(s − λ')), a = 2λm + c scaled by [`residue_scale`], is the closed-form receptance
    /// 1/(ms² + 2ζ'√(km)s + k).
    #[test]
    fn a_single_mode_moved_to_a_new_ratio_is_the_closed_form() {
        let (m, k, c): (f64, f64, f64) = (1200.0, 3.0e5, 900.0);
        let omega_n = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let lambda = c64::new(-zeta * omega_n, omega_n * (1.0 - zeta * zeta).sqrt());
        let a = 2.0 * lambda * m + c;
        for target in [0.01, 0.05, 0.3] {
            let moved = moved_pole(lambda, target);
            assert!((moved.norm() - omega_n).abs() < 1e-12 * omega_n);
            let a_moved = a / residue_scale(lambda, moved);
            for w in [0.1, 0.9 * omega_n, omega_n, 1.1 * omega_n, 7.0 * omega_n] {
                let s = c64::new(0.0, w);
                let modal =
                    1.0 / (a_moved * (s - moved)) + 1.0 / (a_moved.conj() * (s - moved.conj()));
                let exact = 1.0 / (m * s * s + 2.0 * target * (k * m).sqrt() * s + k);
                assert!(
                    (modal - exact).norm() <= 1e-12 * exact.norm(),
                    "ζ' {target}, ω {w}"
                );
            }
        }
    }
}
