//! The verdict rules of the validation report, one function per kind of thesis result, each
//! with its tolerance as a named constant (the report prints them).
//!
//! A verdict is [`Verdict::Agrees`], [`Verdict::SignOnly`] (the direction is right, the size is
//! not), [`Verdict::Differs`], or [`Verdict::NotAvailable`] (the model has no counterpart).

use crate::thesis::{ChangeClaim, OrderClaim};

/// A frequency agrees within this relative difference.
pub const FREQUENCY_TOLERANCE: f64 = 0.05;
/// A damping ratio agrees within this absolute difference (Table 4.3 prints ζ to 0.01) ...
pub const DAMPING_ABSOLUTE: f64 = 0.005;
/// ... or this relative one, whichever is larger.
pub const DAMPING_RELATIVE: f64 = 0.2;
/// An rms magnitude agrees within this relative difference.
pub const MAGNITUDE_TOLERANCE: f64 = 0.10;
/// A stated percentage agrees when ours has its sign and is within this many percentage
/// points ...
pub const PERCENT_POINTS: f64 = 2.5;
/// ... or this fraction of the stated value, whichever is larger.
pub const PERCENT_RELATIVE: f64 = 0.25;
/// A change below this (%) is no change: it cannot confirm a stated direction (the study's
/// insensitivity threshold).
pub const NEGLIGIBLE_PERCENT: f64 = 1.0;
/// "Little", "no", "very small" or "minimal" change: below this (%).
pub const SMALL_PERCENT: f64 = 5.0;

/// The outcome of one comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Verdict {
    Agrees,
    SignOnly,
    Differs,
    NotAvailable,
}

impl Verdict {
    pub const ALL: [Verdict; 4] = [
        Verdict::Agrees,
        Verdict::SignOnly,
        Verdict::Differs,
        Verdict::NotAvailable,
    ];

    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::SignOnly => "sign only",
            Verdict::Differs => "differs",
            Verdict::NotAvailable => "n/a",
        }
    }
}

fn relative(ours: f64, thesis: f64) -> f64 {
    ours / thesis - 1.0
}

/// Two frequencies (Hz).
pub fn frequency(ours: f64, thesis: f64) -> Verdict {
    if relative(ours, thesis).abs() <= FREQUENCY_TOLERANCE {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// Two damping ratios.
pub fn damping_ratio(ours: f64, thesis: f64) -> Verdict {
    let tolerance = DAMPING_ABSOLUTE.max(DAMPING_RELATIVE * thesis.abs());
    if (ours - thesis).abs() <= tolerance {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// Two rms magnitudes.
pub fn magnitude(ours: f64, thesis: f64) -> Verdict {
    if relative(ours, thesis).abs() <= MAGNITUDE_TOLERANCE {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// The size tolerance around a stated percentage.
pub fn percent_tolerance(stated: f64) -> f64 {
    PERCENT_POINTS.max(PERCENT_RELATIVE * stated.abs())
}

/// Whether `ours` (%) is a change in the direction of `stated`'s sign (and not negligible).
fn same_direction(ours: f64, stated: f64) -> bool {
    ours.abs() >= NEGLIGIBLE_PERCENT && ours.signum() == stated.signum()
}

/// A stated signed change (%) against ours.
pub fn percent(ours: f64, stated: f64) -> Verdict {
    if !same_direction(ours, stated) {
        Verdict::Differs
    } else if (ours - stated).abs() <= percent_tolerance(stated) {
        Verdict::Agrees
    } else {
        Verdict::SignOnly
    }
}

/// A change claim of secs. 5.3.3-5.3.16 against our change `ours` (%); `other` is the change the
/// claim compares with (for [`ChangeClaim::LargerThan`]).
pub fn change(claim: ChangeClaim, value: Option<f64>, ours: f64, other: Option<f64>) -> Verdict {
    let stated = value.unwrap_or(f64::NAN);
    match claim {
        ChangeClaim::Percent => percent(ours, stated),
        ChangeClaim::UpTo => {
            if !same_direction(ours, stated) {
                Verdict::Differs
            } else if ours.abs() <= stated.abs() + percent_tolerance(stated) {
                Verdict::Agrees
            } else {
                Verdict::SignOnly
            }
        }
        ChangeClaim::MoreThan => {
            if !same_direction(ours, stated) {
                Verdict::Differs
            } else if ours.abs() >= stated.abs() - percent_tolerance(stated) {
                Verdict::Agrees
            } else {
                Verdict::SignOnly
            }
        }
        ChangeClaim::Increase => direction(ours, 1.0),
        ChangeClaim::Decrease => direction(ours, -1.0),
        ChangeClaim::Small => {
            if ours.abs() < SMALL_PERCENT {
                Verdict::Agrees
            } else {
                Verdict::Differs
            }
        }
        ChangeClaim::LargerThan => match other {
            Some(o) if ours.abs() > o.abs() => Verdict::Agrees,
            Some(_) => Verdict::Differs,
            None => Verdict::NotAvailable,
        },
    }
}

fn direction(ours: f64, sign: f64) -> Verdict {
    if same_direction(ours, sign) {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

/// An ordering claim of secs. 5.3.1-5.3.2 over the rms values at its levels, in the claim's
/// order: a step counts only when it exceeds [`NEGLIGIBLE_PERCENT`].
pub fn order(claim: OrderClaim, values: &[f64]) -> Verdict {
    let step = |a: f64, b: f64| 100.0 * (b / a - 1.0);
    let steps: Vec<f64> = values.windows(2).map(|w| step(w[0], w[1])).collect();
    let ok = match claim {
        // Higher: the first exceeds the second, i.e. the step from first to second is a fall.
        OrderClaim::Higher | OrderClaim::Decreasing => {
            steps.iter().all(|s| *s <= -NEGLIGIBLE_PERCENT)
        }
        OrderClaim::Increasing => steps.iter().all(|s| *s >= NEGLIGIBLE_PERCENT),
        OrderClaim::Small => match values.last() {
            Some(&last) => values.iter().all(|v| step(last, *v).abs() < SMALL_PERCENT),
            None => false,
        },
    };
    if values.len() < 2 {
        Verdict::NotAvailable
    } else if ok {
        Verdict::Agrees
    } else {
        Verdict::Differs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_rule_separates_size_sign_and_direction() {
        assert_eq!(percent(30.0, 37.0), Verdict::Agrees); // within 25 % of 37
        assert_eq!(percent(20.0, 37.0), Verdict::SignOnly);
        assert_eq!(percent(-5.0, 37.0), Verdict::Differs);
        assert_eq!(percent(-9.0, -11.0), Verdict::Agrees); // within 2.75 pp
        assert_eq!(percent(-0.5, -2.0), Verdict::Differs); // negligible
        assert_eq!(percent(-3.5, -2.0), Verdict::Agrees); // within 2.5 pp
    }

    #[test]
    fn bounds_and_directions() {
        use ChangeClaim::*;
        assert_eq!(change(UpTo, Some(5.0), 4.0, None), Verdict::Agrees);
        assert_eq!(change(UpTo, Some(5.0), 9.0, None), Verdict::SignOnly);
        assert_eq!(change(UpTo, Some(5.0), -4.0, None), Verdict::Differs);
        assert_eq!(change(MoreThan, Some(-10.0), -12.0, None), Verdict::Agrees);
        assert_eq!(change(MoreThan, Some(-10.0), -3.0, None), Verdict::SignOnly);
        assert_eq!(change(Increase, None, 0.5, None), Verdict::Differs);
        assert_eq!(change(Decrease, None, -1.5, None), Verdict::Agrees);
        assert_eq!(change(Small, None, -4.9, None), Verdict::Agrees);
        assert_eq!(change(Small, None, 5.1, None), Verdict::Differs);
        assert_eq!(change(LargerThan, None, -8.0, Some(3.0)), Verdict::Agrees);
        assert_eq!(change(LargerThan, None, 1.0, Some(-3.0)), Verdict::Differs);
    }

    #[test]
    fn orders() {
        assert_eq!(order(OrderClaim::Higher, &[1.1, 1.0]), Verdict::Agrees);
        assert_eq!(order(OrderClaim::Higher, &[1.005, 1.0]), Verdict::Differs);
        assert_eq!(
            order(OrderClaim::Decreasing, &[3.0, 2.0, 1.0]),
            Verdict::Agrees
        );
        assert_eq!(
            order(OrderClaim::Increasing, &[1.0, 2.0, 1.5]),
            Verdict::Differs
        );
        assert_eq!(
            order(OrderClaim::Small, &[1.04, 0.97, 1.0]),
            Verdict::Agrees
        );
        assert_eq!(order(OrderClaim::Small, &[1.06, 1.0]), Verdict::Differs);
    }

    #[test]
    fn frequencies_damping_and_magnitudes() {
        assert_eq!(frequency(1.015, 1.05), Verdict::Agrees);
        assert_eq!(frequency(0.93, 1.05), Verdict::Differs);
        assert_eq!(damping_ratio(0.017, 0.05), Verdict::Differs);
        assert_eq!(damping_ratio(0.012, 0.01), Verdict::Agrees);
        assert_eq!(damping_ratio(0.06, 0.07), Verdict::Agrees);
        assert_eq!(magnitude(0.40, 0.38), Verdict::Agrees);
        assert_eq!(magnitude(0.34, 0.38), Verdict::Differs);
    }
}
