//! The mode list: the modes of a decomposition (eigenvalues with positive imaginary part,
//! sorted by natural frequency, shapes normalised) and their labels, from the share of kinetic
//! energy (M_ii |u_i|²) each body family holds; the families and the thesis's Table 4.3 they
//! are compared with.

use super::{Mode, N_STATE};
use crate::model::{dof::BogieId, Body, Dof, Motion, SystemMatrices, N_DOF};
use faer::{c64, Mat};
use std::f64::consts::PI;
use std::fmt;

/// The body-and-motion families that label modes (and Table 4.3's rows).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    CarRoll,
    CarBogieLateral,
    CarVertical,
    CarPitch,
    BogiePitch,
    BogieVertical,
    BogieRoll,
    AxleRoll,
    AxleVertical,
    AxleLateral,
}

impl Family {
    pub const ALL: [Family; 10] = [
        Family::CarRoll,
        Family::CarBogieLateral,
        Family::CarVertical,
        Family::CarPitch,
        Family::BogiePitch,
        Family::BogieVertical,
        Family::BogieRoll,
        Family::AxleRoll,
        Family::AxleVertical,
        Family::AxleLateral,
    ];

    /// The family a DOF's kinetic energy counts towards. Bogie lateral carries the car's lateral
    /// share (model-notes "Elements" 3), hence "car and bogie lateral".
    pub fn of(dof: Dof) -> Family {
        match (dof.body(), dof.motion()) {
            (Body::Car, Motion::Roll) => Family::CarRoll,
            (Body::Car, Motion::Pitch) => Family::CarPitch,
            (Body::Car, _) => Family::CarVertical,
            (Body::Bogie(_), Motion::Lateral) => Family::CarBogieLateral,
            (Body::Bogie(_), Motion::Pitch) => Family::BogiePitch,
            (Body::Bogie(_), Motion::Vertical) => Family::BogieVertical,
            (Body::Bogie(_), Motion::Roll) => Family::BogieRoll,
            (Body::Axle(_), Motion::Roll) => Family::AxleRoll,
            (Body::Axle(_), Motion::Vertical) => Family::AxleVertical,
            (Body::Axle(_), _) => Family::AxleLateral,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Family::CarRoll => "car roll",
            Family::CarBogieLateral => "car and bogie lateral",
            Family::CarVertical => "car vertical",
            Family::CarPitch => "car pitch",
            Family::BogiePitch => "bogie pitch",
            Family::BogieVertical => "bogie vertical",
            Family::BogieRoll => "bogie roll",
            Family::AxleRoll => "axle roll",
            Family::AxleVertical => "axle vertical",
            Family::AxleLateral => "axle lateral",
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Table 4.3 of the thesis: (family, f_n Hz, f_d Hz, ζ), in the table's order.
pub const THESIS_TABLE_4_3: [(Family, f64, f64, f64); 23] = [
    (Family::CarRoll, 1.05, 1.04, 0.06),
    (Family::CarBogieLateral, 1.55, 1.55, 0.01),
    (Family::CarBogieLateral, 1.55, 1.55, 0.01),
    (Family::CarVertical, 2.33, 2.32, 0.05),
    (Family::CarPitch, 2.93, 2.92, 0.08),
    (Family::BogiePitch, 4.54, 4.53, 0.07),
    (Family::BogiePitch, 4.55, 4.54, 0.07),
    (Family::BogieVertical, 6.27, 6.26, 0.06),
    (Family::BogieVertical, 6.71, 6.68, 0.08),
    (Family::BogieRoll, 9.77, 9.74, 0.07),
    (Family::BogieRoll, 9.79, 9.77, 0.07),
    (Family::AxleRoll, 16.41, 16.39, 0.03),
    (Family::AxleRoll, 16.41, 16.39, 0.03),
    (Family::AxleVertical, 21.93, 21.91, 0.05),
    (Family::AxleVertical, 21.94, 21.91, 0.05),
    (Family::AxleRoll, 25.17, 25.11, 0.07),
    (Family::AxleRoll, 25.17, 25.11, 0.07),
    (Family::AxleVertical, 26.63, 26.59, 0.05),
    (Family::AxleVertical, 26.62, 26.59, 0.05),
    (Family::AxleLateral, 32.52, 32.52, 0.01),
    (Family::AxleLateral, 32.52, 32.52, 0.01),
    (Family::AxleLateral, 37.29, 37.29, 0.01),
    (Family::AxleLateral, 37.29, 37.29, 0.01),
];

pub(super) fn build_modes(
    mx: &SystemMatrices,
    eigenvalues: &[c64],
    shapes: &Mat<c64>,
) -> Vec<Mode> {
    let mut modes: Vec<Mode> = (0..N_STATE)
        .filter(|&r| eigenvalues[r].im > 0.0)
        .map(|r| mode_from(mx, eigenvalues[r], shapes, r))
        .collect();
    // Overdamped pairs (real eigenvalues) have no frequency of oscillation: report each real
    // eigenvalue as a mode with f_d = 0, f_n = |λ|/2π, ζ = 1 (only under absurd damping).
    modes.extend(
        (0..N_STATE)
            .filter(|&r| eigenvalues[r].im == 0.0)
            .map(|r| mode_from(mx, eigenvalues[r], shapes, r)),
    );
    modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    modes
}

pub(super) fn mode_from(mx: &SystemMatrices, lambda: c64, shapes: &Mat<c64>, r: usize) -> Mode {
    let omega_n = lambda.norm();
    let mut shape = [c64::new(0.0, 0.0); N_DOF];
    for (i, s) in shape.iter_mut().enumerate() {
        *s = shapes[(i, r)];
    }
    normalise(&mut shape);
    let energy = energy_shares(mx, &shape);
    let family = energy[0].0;
    let label = label(&energy, &shape, mx);
    Mode {
        eigenvalue: lambda,
        natural_frequency_hz: omega_n / (2.0 * PI),
        damped_frequency_hz: lambda.im / (2.0 * PI),
        damping_ratio: if lambda.im == 0.0 {
            1.0
        } else {
            -lambda.re / omega_n
        },
        shape,
        energy,
        family,
        label,
    }
}

/// Scales the shape so its largest entry is real and 1.
pub(super) fn normalise(shape: &mut [c64; N_DOF]) {
    let largest = shape
        .iter()
        .copied()
        .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
        .unwrap_or(c64::new(1.0, 0.0));
    if largest.norm_sqr() > 0.0 {
        for s in shape.iter_mut() {
            *s /= largest;
        }
    }
}

pub(super) fn kinetic(mx: &SystemMatrices, shape: &[c64; N_DOF], dof: Dof) -> f64 {
    let i = dof.index();
    mx.mass[(i, i)] * shape[i].norm_sqr()
}

/// Families by decreasing share of kinetic energy.
pub(super) fn energy_shares(mx: &SystemMatrices, shape: &[c64; N_DOF]) -> Vec<(Family, f64)> {
    let mut shares: Vec<(Family, f64)> = Family::ALL.iter().map(|&f| (f, 0.0)).collect();
    for dof in Dof::all() {
        let f = Family::of(dof);
        if let Some(entry) = shares.iter_mut().find(|(g, _)| *g == f) {
            entry.1 += kinetic(mx, shape, dof);
        }
    }
    let total: f64 = shares.iter().map(|s| s.1).sum();
    if total > 0.0 {
        for s in shares.iter_mut() {
            s.1 /= total;
        }
    }
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    shares
}

/// A family counts as part of a combination when it holds at least this share of the energy.
pub(super) const COMBINATION_SHARE: f64 = 0.25;
/// One body of a pair is "alone" in a mode when it holds this share of the family's energy.
pub(super) const DOMINANT_BODY_SHARE: f64 = 0.8;

/// E.g. `bogie vertical (in phase)`, `axle lateral (anti-phase, front bogie)`, or
/// `car roll + car and bogie lateral` for a combination.
pub(super) fn label(energy: &[(Family, f64)], shape: &[c64; N_DOF], mx: &SystemMatrices) -> String {
    let describe = |f: Family| {
        let q = qualifier(f, shape, mx);
        if q.is_empty() {
            f.name().to_string()
        } else {
            format!("{} ({q})", f.name())
        }
    };
    let mut text = describe(energy[0].0);
    for &(f, share) in &energy[1..] {
        if share >= COMBINATION_SHARE {
            text.push_str(" + ");
            text.push_str(&describe(f));
        }
    }
    text
}

/// The DOFs of a family on each bogie (the bogie's own DOF, or its two axles').
pub(super) fn family_dofs(f: Family, bogie: BogieId) -> Vec<Dof> {
    let axles = bogie.axles();
    match f {
        Family::CarBogieLateral => vec![Dof::BogieLateral(bogie)],
        Family::BogiePitch => vec![Dof::BogiePitch(bogie)],
        Family::BogieVertical => vec![Dof::BogieVertical(bogie)],
        Family::BogieRoll => vec![Dof::BogieRoll(bogie)],
        Family::AxleRoll => axles.iter().map(|&a| Dof::AxleRoll(a)).collect(),
        Family::AxleVertical => axles.iter().map(|&a| Dof::AxleVertical(a)).collect(),
        Family::AxleLateral => axles.iter().map(|&a| Dof::AxleLateral(a)).collect(),
        Family::CarRoll | Family::CarVertical | Family::CarPitch => vec![],
    }
}

pub(super) fn phase_word(a: c64, b: c64) -> &'static str {
    if (a * b.conj()).re >= 0.0 {
        "in phase"
    } else {
        "anti-phase"
    }
}

/// Which bogie's bodies move, and whether the two move together.
pub(super) fn qualifier(f: Family, shape: &[c64; N_DOF], mx: &SystemMatrices) -> String {
    let front = family_dofs(f, BogieId::Front);
    if front.is_empty() {
        return String::new();
    }
    let rear = family_dofs(f, BogieId::Rear);
    let energy = |dofs: &[Dof]| dofs.iter().map(|&d| kinetic(mx, shape, d)).sum::<f64>();
    let (ef, er) = (energy(&front), energy(&rear));
    let total = ef + er;
    if total <= 0.0 {
        return String::new();
    }
    let one_bogie = if ef / total >= DOMINANT_BODY_SHARE {
        Some((BogieId::Front, front.clone()))
    } else if er / total >= DOMINANT_BODY_SHARE {
        Some((BogieId::Rear, rear.clone()))
    } else {
        None
    };
    match one_bogie {
        Some((bogie, dofs)) => {
            let place = match bogie {
                BogieId::Front => "front bogie",
                BogieId::Rear => "rear bogie",
            };
            if dofs.len() == 2 {
                let [a, b] = [shape[dofs[0].index()], shape[dofs[1].index()]];
                format!("{}, {place}", phase_word(a, b))
            } else {
                place.to_string()
            }
        }
        None => {
            // Both bogies: compare the dominant coordinate of each side.
            let lead = |dofs: &[Dof]| {
                dofs.iter()
                    .map(|&d| shape[d.index()])
                    .max_by(|a, b| a.norm_sqr().total_cmp(&b.norm_sqr()))
                    .unwrap_or(c64::new(0.0, 0.0))
            };
            format!("front/rear {}", phase_word(lead(&front), lead(&rear)))
        }
    }
}
