//! The stated range type, the resource budgets of every input size, the bounded file reads and
//! the output files written beside and renamed into place: the ground every checking layer
//! stands on.
//!
//! How it fits: the model configuration checks each of its values against its own range table
//! (`params::ranges`), the node each parameter against its table, and the CLI its own numbers
//! (frequency ranges, floor points, speed-ups) against the ranges here; every file the crate
//! reads goes through [`read`] (regular files only, a size cap, a YAML nesting cap) and every
//! file it writes through [`write`] (a failed write keeps the previous copy). Each
//! refusal is a [`RangeError`] naming the field, the value and the range:
//! `vehicle.axle.mass_kg = 1e12: must be within [10, 20000] kg`. `docs/node.md` ("Ranges and
//! limits") lists them all.

pub mod read;
pub mod write;

use std::fmt;

/// A closed range `[min, max]` (or `(min, max]` when `min_open`), in `unit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lowest value.
    pub min: f64,
    /// Whether `min` itself is refused.
    pub min_open: bool,
    /// Highest value (included).
    pub max: f64,
    /// Unit for messages (empty when none).
    pub unit: &'static str,
}

impl Range {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Range {
        Range {
            min,
            min_open: false,
            max,
            unit,
        }
    }

    /// `(min, max]`: above `min`, at most `max`.
    pub const fn above(min: f64, max: f64, unit: &'static str) -> Range {
        Range {
            min,
            min_open: true,
            max,
            unit,
        }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        let low = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        v.is_finite() && low && v <= self.max
    }

    /// `v` when inside, else the error naming `field`, `v` and the range.
    pub fn check(&self, field: &str, v: f64) -> Result<f64, RangeError> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(RangeError {
                field: field.to_string(),
                value: show_number(v),
                range: self.to_string(),
            })
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_open { '(' } else { '[' };
        write!(
            f,
            "{open}{}, {}]",
            show_number(self.min),
            show_number(self.max)
        )?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A value outside its stated range (or over its budget).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: must be within {range}")]
pub struct RangeError {
    /// The field (YAML path, parameter or option).
    pub field: String,
    /// The value given, as [`show_number`] writes it.
    pub value: String,
    /// The range or budget, in words.
    pub range: String,
}

impl RangeError {
    /// An error with a budget written in words (`at most 200000 grid points`).
    pub fn budget(field: &str, value: impl fmt::Display, budget: impl Into<String>) -> RangeError {
        RangeError {
            field: field.to_string(),
            value: value.to_string(),
            range: budget.into(),
        }
    }
}

/// A number as short as it reads well: `1e300`, not three hundred digits; `0.25` as is.
pub fn show_number(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Longest topic name, node name and namespace accepted, in bytes (DDS limits a topic name to
/// 256 bytes including the `rt/` prefix ROS adds).
pub const MAX_NAME_BYTES: usize = 250;
/// Longest free-text parameter (`frame_id`, `hardware_id`, `exposure_shift_start`), in bytes.
pub const MAX_TEXT_BYTES: usize = 256;
/// Longest file path accepted, in bytes (Linux `PATH_MAX`).
pub const MAX_PATH_BYTES: usize = 4096;

/// Checks a name's length against [`MAX_NAME_BYTES`]; the error names what it is.
pub fn check_name_length(what: &str, name: &str) -> Result<(), RangeError> {
    check_length(what, name, MAX_NAME_BYTES)
}

/// Checks a text's length against `max` bytes.
pub fn check_length(what: &str, text: &str, max: usize) -> Result<(), RangeError> {
    if text.len() <= max {
        return Ok(());
    }
    let shown: String = text.chars().take(32).collect();
    Err(RangeError::budget(
        what,
        format!("{shown:?}... ({} bytes)", text.len()),
        format!("at most {max} bytes long"),
    ))
}

/// `text` for an error message: as is up to 80 characters, else its start and its length.
pub fn shorten(text: &str) -> String {
    if text.chars().count() <= 80 {
        return text.to_string();
    }
    let start: String = text.chars().take(60).collect();
    format!("{start}... ({} bytes)", text.len())
}

/// A floor point of the car body, m from its c.g.: x forward within this range (a car up to
/// 24 m long) ...
pub const FLOOR_X_M: Range = Range::closed(-12.0, 12.0, "m");
/// ... and y to the left within this one (up to 3.2 m wide).
pub const FLOOR_Y_M: Range = Range::closed(-1.6, 1.6, "m");

/// Frequencies the CLI's `frf` computes, Hz (the model has rigid bodies only: its modes lie
/// below 40 Hz).
pub const FRF_FREQUENCY_HZ: Range = Range::above(0.0, 1000.0, "Hz");
/// Most frequencies one `frf` call computes.
pub const MAX_FRF_POINTS: usize = 1_000_000;
/// `replay --speedup`: log time per wall time (1e-3: a 100 s bag in 28 h at the slowest).
pub const REPLAY_SPEEDUP: Range = Range::closed(1e-3, 1e6, "");
/// `study --max-evaluations`: evaluations of the continuous optimiser (each about 1 ms).
pub const STUDY_EVALUATIONS: Range = Range::closed(1.0, 100_000.0, "");
/// `replay --tolerance`, relative.
pub const CHECK_TOLERANCE: Range = Range::closed(0.0, 1.0, "");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_name_field_value_and_range() {
        let r = Range::closed(10.0, 20000.0, "kg");
        assert_eq!(r.check("vehicle.axle.mass_kg", 1685.0), Ok(1685.0));
        let e = r.check("vehicle.axle.mass_kg", 1e12).expect_err("refused");
        assert_eq!(
            e.to_string(),
            "vehicle.axle.mass_kg = 1e12: must be within [10, 20000] kg"
        );
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 9.99, 20000.5] {
            assert!(!r.contains(bad), "{bad}");
        }
        let open = Range::above(0.0, 1.0, "");
        assert!(!open.contains(0.0));
        assert!(open.contains(1.0));
        assert_eq!(open.to_string(), "(0, 1]");
        assert_eq!(show_number(1e300), "1e300");
        assert_eq!(show_number(0.25), "0.25");
        assert_eq!(show_number(-1e-300), "-1e-300");
    }

    #[test]
    fn long_names_are_refused_with_their_length() {
        assert!(check_name_length("speed_topic", "/train/speed").is_ok());
        let long = "a".repeat(100_000);
        let e = check_name_length("speed_topic", &long).expect_err("refused");
        assert!(e.to_string().contains("100000 bytes"), "{e}");
        assert!(e.to_string().contains("at most 250 bytes"), "{e}");
        assert!(e.to_string().len() < 200, "{e}");
    }
}
