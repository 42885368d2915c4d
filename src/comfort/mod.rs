//! Ride comfort of the operator point per ISO 2631-1.
//!
//! The chain is `weighting` → `metrics` → `class`:
//! - [`weighting`] gives the exact analog frequency weightings (Wk, Wd, We, Wb);
//! - [`metrics`] turns what the response module upstream produces (a continuous
//!   acceleration PSD on a frequency grid plus deterministic wheel lines) into
//!   band-limited, optionally weighted, mean squares and rms values, and the
//!   point vibration total value;
//! - [`class`] maps the governing weighted rms to the ISO 2631-1 Annex C
//!   comfort reactions.
//!
//! The evaluate pipeline downstream calls these to build its report. Anything
//! a caller can get wrong (grids, bands, negative or NaN values) comes back as
//! a [`ComfortError`] rather than a silent NaN.

pub mod class;
pub mod metrics;
pub mod weighting;

pub use crate::params::WeightingScheme;
pub use class::{assess, ComfortAssessment, ComfortClass};
pub use metrics::{
    line_mean_square, mean_square, point_vibration_total_value, Band, Line, Parts, Spectrum,
};
pub use weighting::Weighting;

/// What can be wrong with the inputs of the comfort computations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComfortError {
    /// The PSD and its frequency grid must pair up one to one.
    #[error("spectrum has {freq} frequencies but {psd} PSD values")]
    LengthMismatch { freq: usize, psd: usize },

    /// An integral over a band needs at least two grid points.
    #[error("spectrum has {len} points, need at least 2")]
    TooFewPoints { len: usize },

    /// The trapezoid rule needs the grid in strictly increasing order.
    #[error(
        "spectrum frequency grid is not strictly increasing at index {index} ({prev} Hz then {next} Hz)"
    )]
    GridNotIncreasing { index: usize, prev: f64, next: f64 },

    /// NaN or infinity somewhere in the spectrum.
    #[error("spectrum {what} at index {index} is not finite: {value}")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },

    /// An auto-PSD is never negative; a negative value means an upstream bug.
    #[error("spectrum PSD at index {index} is negative: {value}")]
    NegativePsd { index: usize, value: f64 },

    /// Integrating where the PSD is unknown would silently underestimate the rms.
    #[error(
        "band {lo_hz}-{hi_hz} Hz is not covered by the spectrum grid {grid_lo_hz}-{grid_hi_hz} Hz"
    )]
    BandNotCovered {
        lo_hz: f64,
        hi_hz: f64,
        grid_lo_hz: f64,
        grid_hi_hz: f64,
    },

    /// A band needs finite edges with 0 <= lo < hi.
    #[error("invalid band {lo_hz}-{hi_hz} Hz (need finite 0 <= lo < hi)")]
    InvalidBand { lo_hz: f64, hi_hz: f64 },

    /// A deterministic line with a NaN or infinite frequency or amplitude.
    #[error("line {index} is not finite: {freq_hz} Hz, amplitude {amplitude}")]
    InvalidLine {
        index: usize,
        freq_hz: f64,
        amplitude: f64,
    },

    /// A mean square must be finite and non-negative.
    #[error("{what} mean square must be finite and >= 0, got {value}")]
    InvalidMeanSquare { what: &'static str, value: f64 },

    /// A weighted rms acceleration must be finite and non-negative.
    #[error("weighted rms acceleration must be finite and >= 0 m/s², got {value}")]
    InvalidAcceleration { value: f64 },
}
