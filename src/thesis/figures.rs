//! The peak frequencies the chapter-4 text states for its figures (`figure_peaks` in the data
//! file): the figure, the curve it shows, the bodies and axis, and each frequency as printed.

use crate::model::{Body, Motion};
use serde::{Deserialize, Serialize};

use super::FrequencySource;

/// A frequency as the text prints it: the value and half a unit of its last printed digit, the
/// precision the text can be read to ("2.3" is 2.3 ± 0.05 Hz, "6" is 6 ± 0.5 Hz).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct PrintedHz {
    pub hz: f64,
    /// Digits after the decimal point as printed.
    pub decimals: u32,
}

impl PrintedHz {
    /// Half a unit of the last printed digit (Hz).
    pub fn precision_hz(&self) -> f64 {
        0.5 * 10f64.powi(-(self.decimals as i32))
    }
}

impl TryFrom<String> for PrintedHz {
    type Error = String;
    fn try_from(s: String) -> Result<PrintedHz, String> {
        let t = s.trim();
        let ok = !t.is_empty()
            && t.chars().all(|c| c.is_ascii_digit() || c == '.')
            && t.matches('.').count() <= 1
            && !t.ends_with('.');
        let hz: f64 = t
            .parse()
            .ok()
            .filter(|v: &f64| ok && *v > 0.0)
            .ok_or_else(|| format!("{s:?} is not a printed frequency (digits, one point)"))?;
        let decimals = t.split_once('.').map_or(0, |(_, d)| d.len() as u32);
        Ok(PrintedHz { hz, decimals })
    }
}

impl From<PrintedHz> for String {
    fn from(p: PrintedHz) -> String {
        format!("{:.*}", p.decimals as usize, p.hz)
    }
}

/// What a chapter-4 figure shows (`figure_peaks` in the data file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PeakQuantity {
    /// |q/z_o| to identical vertical inputs at all wheels (sec. 4.2.1).
    Transmissibility,
    /// The acceleration PSD due to the track alone (sec. 4.3).
    Track,
    /// Due to the wheels' mass unbalance alone (sec. 4.4).
    Unbalance,
    /// Due to the tyres' radius variations alone (sec. 4.5).
    NonUniformity,
    /// The radius variation as an effective input (Fig. 4.11), no body.
    Excitation,
    /// Track and wheel defects together (sec. 4.6).
    Total,
}

/// Whether each listed body shows each peak, or the curves together do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PeakReading {
    Each,
    Any,
}

/// Peak frequencies the text states for one chapter-4 figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigurePeaks {
    pub section: String,
    pub figure: String,
    pub quantity: PeakQuantity,
    pub bodies: Vec<Body>,
    pub axis: Motion,
    pub reading: PeakReading,
    pub source: FrequencySource,
    pub hz: Vec<PrintedHz>,
    pub wording: String,
    #[serde(default)]
    pub note: Option<String>,
    /// Why the model cannot show these peaks, when it cannot.
    #[serde(default)]
    pub untestable: Option<String>,
}
