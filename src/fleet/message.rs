//! One ride output of a car as the fleet link carries it, decoded from its CDR: the type that
//! [`super::received`] produces and [`super::checks`] bounds (its own module, so the two do not
//! depend on each other).

use super::keys::Output;
use crate::msg::{
    from_cdr, FromCdrError, RideAdvice, RideComfort, RideExposure, RideMeasured, RideModes, RideRms,
};

/// One decoded ride output.
#[derive(Debug, Clone, PartialEq)]
pub enum RideMessage {
    /// `RideComfort`.
    Comfort(RideComfort),
    /// `RideRms`.
    Rms(RideRms),
    /// `RideExposure`.
    Exposure(RideExposure),
    /// `RideAdvice`.
    Advice(RideAdvice),
    /// `RideModes`.
    Modes(RideModes),
    /// `RideMeasured`.
    Measured(RideMeasured),
}

impl RideMessage {
    /// Decodes the CDR `payload` (with its encapsulation header) as `output`'s type.
    pub fn from_cdr(output: Output, payload: &[u8]) -> Result<RideMessage, FromCdrError> {
        Ok(match output {
            Output::Comfort => RideMessage::Comfort(from_cdr(payload)?),
            Output::Rms => RideMessage::Rms(from_cdr(payload)?),
            Output::Exposure => RideMessage::Exposure(from_cdr(payload)?),
            Output::Advice => RideMessage::Advice(from_cdr(payload)?),
            Output::Modes => RideMessage::Modes(from_cdr(payload)?),
            Output::Measured => RideMessage::Measured(from_cdr(payload)?),
        })
    }
}
