//! The fleet's key expressions: which car, which output, and the names the control centre
//! subscribes to.
//!
//! A car's line and id become key-expression chunks, so they are checked here once: 1 to 64
//! characters of `[A-Za-z0-9_-]`, which rules out the separators and wildcards (`/`, `*`, `$`,
//! `?`, `#`, `@`) that would let one car's key name another's.

use std::fmt;

use thiserror::Error;

use crate::msg::{
    RideAdvice, RideComfort, RideExposure, RideMeasured, RideModes, RideRms, RosMessage,
};

/// The control centre's fleet summary.
pub const SUMMARY: &str = "metro/fleet/summary";

/// Every car's ride outputs.
pub const ALL_OUTPUTS: &str = "metro/*/*/ride/*";

/// Every car's liveliness token.
pub const ALL_ALIVE: &str = "metro/*/*/alive";

const ROOT: &str = "metro";
const MAX_NAME_LEN: usize = 64;

/// A rejected line or car id.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum KeyError {
    /// Empty or longer than the limit.
    #[error("fleet.{field} = {value:?}: must be 1 to {MAX_NAME_LEN} characters long")]
    Length {
        /// Which setting.
        field: &'static str,
        /// The value given.
        value: String,
    },
    /// Holds a character outside `[A-Za-z0-9_-]`.
    #[error("fleet.{field} = {value:?}: {bad:?} is not allowed (only A-Z, a-z, 0-9, '_' and '-')")]
    Character {
        /// Which setting.
        field: &'static str,
        /// The value given.
        value: String,
        /// The first character not allowed.
        bad: char,
    },
}

/// One of a car's outputs on the fleet link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Output {
    /// `RideComfort`.
    Comfort,
    /// `RideRms`.
    Rms,
    /// `RideExposure`.
    Exposure,
    /// `RideAdvice`.
    Advice,
    /// `RideModes`.
    Modes,
    /// `RideMeasured`.
    Measured,
}

impl Output {
    /// Every output, in key order.
    pub const ALL: [Output; 6] = [
        Output::Comfort,
        Output::Rms,
        Output::Exposure,
        Output::Advice,
        Output::Modes,
        Output::Measured,
    ];

    /// The last key chunk.
    pub fn name(self) -> &'static str {
        match self {
            Output::Comfort => "comfort",
            Output::Rms => "rms",
            Output::Exposure => "exposure",
            Output::Advice => "advice",
            Output::Modes => "modes",
            Output::Measured => "measured",
        }
    }

    /// The ROS 2 type of its payload (`ride_msgs/msg/...`).
    pub fn type_name(self) -> &'static str {
        match self {
            Output::Comfort => RideComfort::TYPE_NAME,
            Output::Rms => RideRms::TYPE_NAME,
            Output::Exposure => RideExposure::TYPE_NAME,
            Output::Advice => RideAdvice::TYPE_NAME,
            Output::Modes => RideModes::TYPE_NAME,
            Output::Measured => RideMeasured::TYPE_NAME,
        }
    }

    /// The output a key chunk names.
    pub fn from_name(name: &str) -> Option<Output> {
        Output::ALL.into_iter().find(|output| output.name() == name)
    }
}

/// A checked line or car id.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Name(String);

impl Name {
    /// Checks `value` as the setting `field` (named in the error).
    pub fn new(field: &'static str, value: &str) -> Result<Name, KeyError> {
        if value.is_empty() || value.len() > MAX_NAME_LEN {
            return Err(KeyError::Length {
                field,
                value: value.to_owned(),
            });
        }
        match value
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
        {
            Some(bad) => Err(KeyError::Character {
                field,
                value: value.to_owned(),
                bad,
            }),
            None => Ok(Name(value.to_owned())),
        }
    }

    /// The name as written.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// One car of the fleet: its line and id, the prefix of all its keys.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Car {
    /// The line it runs on.
    pub line: Name,
    /// Its id, unique on the line.
    pub car_id: Name,
}

impl Car {
    /// Checks the settings `fleet.line` and `fleet.car_id`.
    pub fn new(line: &str, car_id: &str) -> Result<Car, KeyError> {
        Ok(Car {
            line: Name::new("line", line)?,
            car_id: Name::new("car_id", car_id)?,
        })
    }

    /// `metro/<line>/<car_id>/ride/<output>`.
    pub fn output_key(&self, output: Output) -> String {
        format!("{}/ride/{}", self.prefix(), output.name())
    }

    /// `metro/<line>/<car_id>/alive`: the car's liveliness token.
    pub fn alive_key(&self) -> String {
        format!("{}/alive", self.prefix())
    }

    /// `metro/<line>/<car_id>/**`: everything the car may publish.
    pub fn all_keys(&self) -> String {
        format!("{}/**", self.prefix())
    }

    /// The bag topic of one output, `/metro/<line>/<car_id>/ride/<output>`.
    pub fn bag_topic(&self, output: Output) -> String {
        format!("/{}", self.output_key(output))
    }

    fn prefix(&self) -> String {
        format!("{ROOT}/{}/{}", self.line, self.car_id)
    }
}

impl fmt::Display for Car {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.line, self.car_id)
    }
}

/// A received key: which car, which output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputKey {
    /// The car that published it.
    pub car: Car,
    /// Which of its outputs.
    pub output: Output,
}

/// Reads `metro/<line>/<car_id>/ride/<output>`; `None` for any other key.
pub fn parse_output_key(key: &str) -> Option<OutputKey> {
    match key.split('/').collect::<Vec<_>>().as_slice() {
        [ROOT, line, car_id, "ride", output] => Some(OutputKey {
            car: Car::new(line, car_id).ok()?,
            output: Output::from_name(output)?,
        }),
        _ => None,
    }
}

/// Reads `metro/<line>/<car_id>/alive`; `None` for any other key.
pub fn parse_alive_key(key: &str) -> Option<Car> {
    match key.split('/').collect::<Vec<_>>().as_slice() {
        [ROOT, line, car_id, "alive"] => Car::new(line, car_id).ok(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip() {
        let car = Car::new("green", "car-042").expect("valid names");
        for output in Output::ALL {
            let key = car.output_key(output);
            assert_eq!(
                parse_output_key(&key),
                Some(OutputKey {
                    car: car.clone(),
                    output
                })
            );
        }
        assert_eq!(
            car.output_key(Output::Comfort),
            "metro/green/car-042/ride/comfort"
        );
        assert_eq!(parse_alive_key(&car.alive_key()), Some(car.clone()));
        assert_eq!(car.bag_topic(Output::Rms), "/metro/green/car-042/ride/rms");
    }

    #[test]
    fn names_that_would_reach_other_keys_are_refused() {
        for bad in ["a/b", "*", "**", "a$b", "q?", "#1", "@x", "car 1", "é"] {
            let error = Car::new("green", bad).expect_err(bad);
            assert!(error.to_string().starts_with("fleet.car_id = "), "{error}");
        }
        assert!(matches!(
            Car::new("", "c1"),
            Err(KeyError::Length { field: "line", .. })
        ));
        assert!(Car::new(&"x".repeat(64), "c1").is_ok());
        assert!(Car::new(&"x".repeat(65), "c1").is_err());
    }

    #[test]
    fn foreign_keys_are_not_outputs() {
        for key in [
            SUMMARY,
            "metro/green/c1/ride",
            "metro/green/c1/ride/comfort/x",
            "metro/green/c1/ride/speed",
            "other/green/c1/ride/comfort",
            "metro/gr*en/c1/ride/comfort",
        ] {
            assert_eq!(parse_output_key(key), None, "{key}");
        }
        assert_eq!(parse_alive_key("metro/green/c1/ride/alive"), None);
    }
}
