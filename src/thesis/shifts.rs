//! The mode shifts the text of secs. 5.3.3-5.3.16 states for a design parameter's change
//! (`mode_shifts` in the data file): which modes, natural frequency or damping ratio, which way.

use crate::study::Parameter;
use serde::{Deserialize, Serialize};

/// What a mode shift is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShiftQuantity {
    Natural,
    DampingRatio,
}

/// The way the modes move: up, down, either way ("affects"), or hardly ("minimal affect").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShiftClaim {
    Increase,
    Decrease,
    Changes,
    Small,
}

impl ShiftClaim {
    pub fn words(self) -> &'static str {
        match self {
            ShiftClaim::Increase => "increase",
            ShiftClaim::Decrease => "decrease",
            ShiftClaim::Changes => "change",
            ShiftClaim::Small => "minimal change",
        }
    }
}

/// One stated shift of a set of modes with a parameter at each of `levels` % of nominal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeShift {
    pub section: String,
    pub parameter: Parameter,
    pub levels: Vec<u32>,
    pub quantity: ShiftQuantity,
    /// The families of the modes meant (a mode counts when any of its families is listed);
    /// empty: every family.
    #[serde(default)]
    pub families: Vec<String>,
    /// The band (Hz) the modes' nominal natural frequencies lie in; none: any.
    #[serde(default)]
    pub band_hz: Option<[f64; 2]>,
    pub claim: ShiftClaim,
    pub wording: String,
    #[serde(default)]
    pub note: Option<String>,
}

impl ModeShift {
    /// What the types cannot say: levels of 80 or 120 %, known families, an ordered band.
    pub(super) fn problem(&self) -> Option<String> {
        if self.levels.is_empty() || self.levels.iter().any(|l| *l != 80 && *l != 120) {
            return Some("levels are 80 or 120 (% of nominal)".into());
        }
        if let Some(f) = self.families.iter().find(|f| super::family(f).is_none()) {
            return Some(format!("unknown family {f}"));
        }
        match self.band_hz {
            Some([lo, hi]) if !(lo >= 0.0 && hi > lo) => Some("band_hz must be [low, high]".into()),
            _ => None,
        }
    }

    /// Whether a nominal mode (its families and natural frequency) is one the claim is about.
    pub fn selects(&self, families: &[crate::modal::Family], natural_hz: f64) -> bool {
        let family_ok = self.families.is_empty()
            || self
                .families
                .iter()
                .any(|k| super::family(k).is_some_and(|f| families.contains(&f)));
        let band_ok = self
            .band_hz
            .is_none_or(|[lo, hi]| (lo..=hi).contains(&natural_hz));
        family_ok && band_ok
    }
}
