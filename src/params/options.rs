//! The configuration's option types that the stages below interpret: the weighting of the
//! vertical axis (`analysis.weighting`) and the Welch settings of a measured track profile
//! (`track.welch`, with its window and the continuation of the estimated table).
//!
//! How it fits: they are plain data here, deserialised with the rest of [`super::Config`];
//! what they mean is implemented where they are used (the comfort stage maps the scheme to its
//! filters, the track excitation runs the Welch estimate).

use serde::{Deserialize, Serialize};

/// Which weighting the weighted rms of the vertical axis uses (config `analysis.weighting`).
/// Roll and pitch take We either way: We has no upward step, so eq. 5.11 does not change it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum WeightingScheme {
    /// ISO 2631-1 Wk (the default).
    #[default]
    #[serde(rename = "iso_2631")]
    Iso2631,
    /// The thesis's eq. 5.11: Wk with Hs squared.
    #[serde(rename = "thesis_eq_5_11")]
    ThesisEq511,
}

impl WeightingScheme {
    /// The config key's value.
    pub fn key(self) -> &'static str {
        match self {
            WeightingScheme::Iso2631 => "iso_2631",
            WeightingScheme::ThesisEq511 => "thesis_eq_5_11",
        }
    }
}

/// Data window applied to each Welch segment (periodic, i.e. DFT-even, forms).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    #[default]
    Hann,
    Hamming,
    Rectangular,
}

/// What a tabulated track PSD (`excitation::track::TabulatedPsd`) returns outside its frequency range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extrapolation {
    /// No energy outside the tabulated band.
    Zero,
    /// The default: continue from the end value as a power law whose slope is the least-squares
    /// log-log slope over the end octave of the table (the two end points if the octave holds
    /// fewer). Zero outside if the end value is 0 or no slope can be fitted. The fitted slope is
    /// used as is (the caller's analysis band bounds how far it is carried).
    #[default]
    EndSlope,
}

/// Welch estimation settings (config `track.welch`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WelchOptions {
    /// Resampling step of a measured profile (m); the thesis used 0.13 m.
    pub dx_m: f64,
    /// Segment length (samples).
    pub nfft: usize,
    /// Fraction of a segment shared with the next, in `[0, 1)`.
    pub overlap: f64,
    /// Segment window.
    pub window: Window,
    /// Remove each segment's mean before windowing.
    pub detrend: bool,
    /// How the estimated table is continued outside its band (default: end slopes).
    pub extrapolation: Extrapolation,
}

impl Default for WelchOptions {
    fn default() -> Self {
        WelchOptions {
            dx_m: 0.13,
            nfft: 1024,
            overlap: 0.5,
            window: Window::Hann,
            detrend: true,
            extrapolation: Extrapolation::EndSlope,
        }
    }
}
