//! The 23 degrees of freedom, the bodies they belong to, and the 8 wheels (road inputs).
//!
//! Indices into M, C, K and mode shapes come only from [`Dof::index`], in the thesis's order of
//! {q} (sec. 4.2): z_a1..4, θ_a1..4, y_a1..4, z_bF, z_bR, y_bF, y_bR, θ_bF, θ_bR, φ_bF, φ_bR,
//! z_c, θ_c, φ_c. Road inputs use [`Wheel::index`]: axle 1 left, axle 1 right, …, axle 4 right
//! (the column order of the thesis's K_F, eq. 4.14, and of Table 4.4).
//!
//! Axes: x forward, y left, z up. Roll θ is about +x, so a point at lateral offset y moves
//! vertically by y·θ and a point at height η above a c.g. moves laterally by −η·θ. Pitch φ is
//! nose-up: a point at x moves vertically by x·φ.

use std::fmt;

/// Number of degrees of freedom of the model.
pub const N_DOF: usize = 23;
/// Number of road (tyre) inputs.
pub const N_WHEEL: usize = 8;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AxleId {
    A1,
    A2,
    A3,
    A4,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BogieId {
    Front,
    Rear,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Left,
    Right,
}

impl AxleId {
    pub const ALL: [AxleId; 4] = [AxleId::A1, AxleId::A2, AxleId::A3, AxleId::A4];

    pub const fn index(self) -> usize {
        self as usize
    }

    /// Axles 1, 2 ride on the front bogie, 3, 4 on the rear.
    pub fn bogie(self) -> BogieId {
        match self {
            AxleId::A1 | AxleId::A2 => BogieId::Front,
            AxleId::A3 | AxleId::A4 => BogieId::Rear,
        }
    }

    /// +1 for the leading axle of its bogie (1 and 3), −1 for the trailing one: the sign of its
    /// longitudinal levers (b_1, b_2, b_m) about the bogie c.g.
    pub fn lever_sign(self) -> f64 {
        match self {
            AxleId::A1 | AxleId::A3 => 1.0,
            AxleId::A2 | AxleId::A4 => -1.0,
        }
    }
}

impl BogieId {
    pub const ALL: [BogieId; 2] = [BogieId::Front, BogieId::Rear];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn axles(self) -> [AxleId; 2] {
        match self {
            BogieId::Front => [AxleId::A1, AxleId::A2],
            BogieId::Rear => [AxleId::A3, AxleId::A4],
        }
    }
}

impl Side {
    pub const ALL: [Side; 2] = [Side::Left, Side::Right];

    /// Lateral coordinate of something at `left` (on the left) or `right` (on the right) distance
    /// from the centre line.
    pub fn y(self, left: f64, right: f64) -> f64 {
        match self {
            Side::Left => left,
            Side::Right => -right,
        }
    }
}

/// One of the 8 tyres, i.e. one road input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Wheel {
    pub axle: AxleId,
    pub side: Side,
}

impl Wheel {
    /// All wheels in input order.
    pub fn all() -> [Wheel; N_WHEEL] {
        let mut out = [Wheel {
            axle: AxleId::A1,
            side: Side::Left,
        }; N_WHEEL];
        for axle in AxleId::ALL {
            for side in Side::ALL {
                let w = Wheel { axle, side };
                out[w.index()] = w;
            }
        }
        out
    }

    pub const fn index(self) -> usize {
        2 * self.axle.index()
            + match self.side {
                Side::Left => 0,
                Side::Right => 1,
            }
    }
}

impl fmt::Display for Wheel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let side = match self.side {
            Side::Left => "left",
            Side::Right => "right",
        };
        write!(f, "axle {} {side}", self.axle.index() + 1)
    }
}

/// A rigid body of the model (named by [`Body::key`] in data files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Body {
    Axle(AxleId),
    Bogie(BogieId),
    Car,
}

impl Body {
    /// Every body: the car, the bogies front to rear, the axles 1 to 4.
    pub const ALL: [Body; 7] = [
        Body::Car,
        Body::Bogie(BogieId::Front),
        Body::Bogie(BogieId::Rear),
        Body::Axle(AxleId::A1),
        Body::Axle(AxleId::A2),
        Body::Axle(AxleId::A3),
        Body::Axle(AxleId::A4),
    ];

    /// The name at the human edges (`metro_ride psd --body`, the thesis data file).
    pub fn key(self) -> &'static str {
        match self {
            Body::Car => "car",
            Body::Bogie(BogieId::Front) => "front-bogie",
            Body::Bogie(BogieId::Rear) => "rear-bogie",
            Body::Axle(AxleId::A1) => "axle1",
            Body::Axle(AxleId::A2) => "axle2",
            Body::Axle(AxleId::A3) => "axle3",
            Body::Axle(AxleId::A4) => "axle4",
        }
    }

    /// Parses [`key`](Self::key), with `_` accepted for `-`.
    pub fn from_key(s: &str) -> Option<Body> {
        let s = s.trim().replace('_', "-");
        Body::ALL
            .into_iter()
            .find(|b| b.key().eq_ignore_ascii_case(&s))
    }
}

/// A body's motion (named by [`Motion::key`] in data files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Motion {
    Vertical,
    Lateral,
    Roll,
    Pitch,
}

impl Motion {
    pub const ALL: [Motion; 4] = [
        Motion::Vertical,
        Motion::Pitch,
        Motion::Roll,
        Motion::Lateral,
    ];

    pub fn key(self) -> &'static str {
        match self {
            Motion::Vertical => "vertical",
            Motion::Lateral => "lateral",
            Motion::Roll => "roll",
            Motion::Pitch => "pitch",
        }
    }

    pub fn from_key(s: &str) -> Option<Motion> {
        Motion::ALL
            .into_iter()
            .find(|m| m.key().eq_ignore_ascii_case(s.trim()))
    }
}

impl TryFrom<String> for Body {
    type Error = String;
    fn try_from(s: String) -> Result<Body, String> {
        Body::from_key(&s).ok_or_else(|| format!("unknown body {s:?}"))
    }
}

impl From<Body> for String {
    fn from(b: Body) -> String {
        b.key().into()
    }
}

impl TryFrom<String> for Motion {
    type Error = String;
    fn try_from(s: String) -> Result<Motion, String> {
        Motion::from_key(&s).ok_or_else(|| format!("unknown motion {s:?}"))
    }
}

impl From<Motion> for String {
    fn from(m: Motion) -> String {
        m.key().into()
    }
}

/// A degree of freedom: a body and a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dof {
    AxleVertical(AxleId),
    AxleRoll(AxleId),
    AxleLateral(AxleId),
    BogieVertical(BogieId),
    BogieLateral(BogieId),
    BogieRoll(BogieId),
    BogiePitch(BogieId),
    CarVertical,
    CarRoll,
    CarPitch,
}

impl Dof {
    /// The DOF of `body` in `motion`, if the model has it: the car has no lateral DOF (its
    /// lateral motion is not in the 23), an axle no pitch (about
    /// its own axis an axle spins, which the model does not carry).
    pub fn of(body: Body, motion: Motion) -> Option<Dof> {
        match (body, motion) {
            (Body::Axle(a), Motion::Vertical) => Some(Dof::AxleVertical(a)),
            (Body::Axle(a), Motion::Roll) => Some(Dof::AxleRoll(a)),
            (Body::Axle(a), Motion::Lateral) => Some(Dof::AxleLateral(a)),
            (Body::Axle(_), Motion::Pitch) => None,
            (Body::Bogie(b), Motion::Vertical) => Some(Dof::BogieVertical(b)),
            (Body::Bogie(b), Motion::Lateral) => Some(Dof::BogieLateral(b)),
            (Body::Bogie(b), Motion::Roll) => Some(Dof::BogieRoll(b)),
            (Body::Bogie(b), Motion::Pitch) => Some(Dof::BogiePitch(b)),
            (Body::Car, Motion::Vertical) => Some(Dof::CarVertical),
            (Body::Car, Motion::Roll) => Some(Dof::CarRoll),
            (Body::Car, Motion::Pitch) => Some(Dof::CarPitch),
            (Body::Car, Motion::Lateral) => None,
        }
    }

    /// Position in {q}.
    pub fn index(self) -> usize {
        match self {
            Dof::AxleVertical(a) => a.index(),
            Dof::AxleRoll(a) => 4 + a.index(),
            Dof::AxleLateral(a) => 8 + a.index(),
            Dof::BogieVertical(b) => 12 + b.index(),
            Dof::BogieLateral(b) => 14 + b.index(),
            Dof::BogieRoll(b) => 16 + b.index(),
            Dof::BogiePitch(b) => 18 + b.index(),
            Dof::CarVertical => 20,
            Dof::CarRoll => 21,
            Dof::CarPitch => 22,
        }
    }

    /// All DOFs in {q} order.
    pub fn all() -> [Dof; N_DOF] {
        let mut out = [Dof::CarVertical; N_DOF];
        for a in AxleId::ALL {
            for d in [Dof::AxleVertical(a), Dof::AxleRoll(a), Dof::AxleLateral(a)] {
                out[d.index()] = d;
            }
        }
        for b in BogieId::ALL {
            for d in [
                Dof::BogieVertical(b),
                Dof::BogieLateral(b),
                Dof::BogieRoll(b),
                Dof::BogiePitch(b),
            ] {
                out[d.index()] = d;
            }
        }
        for d in [Dof::CarVertical, Dof::CarRoll, Dof::CarPitch] {
            out[d.index()] = d;
        }
        out
    }

    pub fn body(self) -> Body {
        match self {
            Dof::AxleVertical(a) | Dof::AxleRoll(a) | Dof::AxleLateral(a) => Body::Axle(a),
            Dof::BogieVertical(b)
            | Dof::BogieLateral(b)
            | Dof::BogieRoll(b)
            | Dof::BogiePitch(b) => Body::Bogie(b),
            Dof::CarVertical | Dof::CarRoll | Dof::CarPitch => Body::Car,
        }
    }

    pub fn motion(self) -> Motion {
        match self {
            Dof::AxleVertical(_) | Dof::BogieVertical(_) | Dof::CarVertical => Motion::Vertical,
            Dof::AxleLateral(_) | Dof::BogieLateral(_) => Motion::Lateral,
            Dof::AxleRoll(_) | Dof::BogieRoll(_) | Dof::CarRoll => Motion::Roll,
            Dof::BogiePitch(_) | Dof::CarPitch => Motion::Pitch,
        }
    }

    /// Whether the coordinate is an angle (rad) rather than a displacement (m).
    pub fn is_rotation(self) -> bool {
        matches!(self.motion(), Motion::Roll | Motion::Pitch)
    }

    /// The thesis symbol, e.g. `z_a1`, `theta_bF`, `phi_c`.
    pub fn symbol(self) -> String {
        let axle = |a: AxleId| (a.index() + 1).to_string();
        let bogie = |b: BogieId| match b {
            BogieId::Front => "F",
            BogieId::Rear => "R",
        };
        match self {
            Dof::AxleVertical(a) => format!("z_a{}", axle(a)),
            Dof::AxleRoll(a) => format!("theta_a{}", axle(a)),
            Dof::AxleLateral(a) => format!("y_a{}", axle(a)),
            Dof::BogieVertical(b) => format!("z_b{}", bogie(b)),
            Dof::BogieLateral(b) => format!("y_b{}", bogie(b)),
            Dof::BogieRoll(b) => format!("theta_b{}", bogie(b)),
            Dof::BogiePitch(b) => format!("phi_b{}", bogie(b)),
            Dof::CarVertical => "z_c".into(),
            Dof::CarRoll => "theta_c".into(),
            Dof::CarPitch => "phi_c".into(),
        }
    }

    /// Parses a thesis symbol; accepts `θ`/`φ` and `th`/`ph` spellings too.
    pub fn from_symbol(s: &str) -> Option<Dof> {
        let norm = s
            .trim()
            .replace('θ', "theta_")
            .replace('φ', "phi_")
            .replace("__", "_");
        Dof::all().into_iter().find(|d| {
            let sym = d.symbol();
            sym.eq_ignore_ascii_case(&norm)
                || sym.replace("theta", "th").eq_ignore_ascii_case(&norm)
                || sym.replace("phi", "ph").eq_ignore_ascii_case(&norm)
        })
    }
}

impl fmt::Display for Dof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.symbol())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_are_a_permutation_in_thesis_order() {
        let all = Dof::all();
        for (i, d) in all.iter().enumerate() {
            assert_eq!(d.index(), i);
        }
        let symbols: Vec<String> = all.iter().map(|d| d.symbol()).collect();
        assert_eq!(symbols[0], "z_a1");
        assert_eq!(symbols[4], "theta_a1");
        assert_eq!(symbols[8], "y_a1");
        assert_eq!(symbols[12], "z_bF");
        assert_eq!(symbols[19], "phi_bR");
        assert_eq!(symbols[22], "phi_c");
    }

    #[test]
    fn symbols_round_trip() {
        for d in Dof::all() {
            assert_eq!(Dof::from_symbol(&d.symbol()), Some(d));
        }
        assert_eq!(Dof::from_symbol("θ_c"), Some(Dof::CarRoll));
        assert_eq!(Dof::from_symbol("z_q"), None);
    }

    #[test]
    fn body_and_motion_name_every_dof_once() {
        let mut named: Vec<Dof> = Body::ALL
            .into_iter()
            .flat_map(|b| Motion::ALL.into_iter().filter_map(move |m| Dof::of(b, m)))
            .collect();
        for d in &named {
            assert_eq!(Dof::of(d.body(), d.motion()), Some(*d));
        }
        named.sort_by_key(|d| d.index());
        named.dedup();
        assert_eq!(named.len(), N_DOF);
        for b in Body::ALL {
            assert_eq!(Body::from_key(b.key()), Some(b));
        }
        assert_eq!(
            Body::from_key("front_bogie"),
            Some(Body::Bogie(BogieId::Front))
        );
        assert_eq!(Body::from_key("axle5"), None);
        assert_eq!(Motion::from_key("Pitch"), Some(Motion::Pitch));
    }

    #[test]
    fn wheel_order_is_left_then_right_per_axle() {
        let w = Wheel::all();
        assert_eq!(
            w[0],
            Wheel {
                axle: AxleId::A1,
                side: Side::Left
            }
        );
        assert_eq!(
            w[1],
            Wheel {
                axle: AxleId::A1,
                side: Side::Right
            }
        );
        assert_eq!(
            w[7],
            Wheel {
                axle: AxleId::A4,
                side: Side::Right
            }
        );
    }
}
