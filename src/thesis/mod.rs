//! The thesis's results that the model is compared with, read from `config/thesis_results.yaml`
//! (compiled in): Table 2.1, Table 4.3, the mode and wheel frequencies its text states, the
//! chapter-4 figures' peaks (`figures`), the mode shifts of secs. 5.3.7-5.3.15 (`shifts`), the
//! orderings of secs. 5.3.1-5.3.2, the claims of secs. 5.3.3-5.3.16, the optimal set's reductions (sec. 5.4)
//! and the conclusions and recommendations of sec. 6.3, each with its section and wording.
//!
//! That file is the one place these facts live: the validation report compares every entry
//! with the model and the study report quotes the sec. 6.3 conclusions and the Fig. 5.17
//! reductions from it. Parsing checks what the types cannot (a claim's value is present when its
//! kind needs one, levels are 80 or 120 %, families exist), so the comparisons never meet a
//! malformed entry.

mod figures;
mod shifts;

use crate::modal::Family;
use crate::study::{Axis, Measure, Parameter};
pub use figures::{FigurePeaks, PeakQuantity, PeakReading, PrintedHz};
use serde::{Deserialize, Serialize};
pub use shifts::{ModeShift, ShiftClaim, ShiftQuantity};
use std::sync::OnceLock;

/// The data file, compiled in.
pub const THESIS_RESULTS_YAML: &str = include_str!("../../config/thesis_results.yaml");

/// A data file that does not parse or holds an entry the comparisons cannot use.
#[derive(Debug, thiserror::Error)]
pub enum ThesisError {
    #[error("thesis results: {path}: {message}")]
    Parse { path: String, message: String },
    #[error("thesis results: {0}")]
    Invalid(String),
}

/// Everything in `config/thesis_results.yaml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisResults {
    pub source: String,
    pub table_2_1: Table21,
    pub table_4_3: Table43,
    pub mode_statements: Vec<ModeStatement>,
    pub figure_peaks: Vec<FigurePeaks>,
    pub mode_shifts: Vec<ModeShift>,
    pub wheel_frequency: Vec<WheelFrequency>,
    pub operating: Vec<OperatingStatement>,
    pub load_model: LoadModelFacts,
    pub design: Vec<DesignStatement>,
    pub optimal_set: OptimalSet,
    pub conclusions: Vec<Conclusion>,
    pub recommendations: Vec<Recommendation>,
    pub slips: Vec<Slip>,
}

/// Table 2.1: equivalent eccentricity against out-of-roundness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table21 {
    pub section: String,
    pub rows: Vec<EccentricityRow>,
}

/// A row of Table 2.1 (mm, as printed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EccentricityRow {
    pub oor_mm: f64,
    pub eccentricity_mm: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table43 {
    pub section: String,
    pub rows: Vec<ModeRow>,
}

/// A row of Table 4.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeRow {
    /// The mode family's key (`car_roll`, `bogie_vertical`, …; see [`family`]).
    pub family: String,
    pub label: String,
    pub natural_hz: f64,
    pub damped_hz: f64,
    pub damping_ratio: f64,
    /// The frequency of predominant vibration in the measured data ("†" = none).
    pub measured_hz: Option<f64>,
}

/// Natural or damped natural frequency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencyKind {
    Natural,
    Damped,
}

/// Whether a frequency is the thesis's model or its reading of the field data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrequencySource {
    Model,
    Measured,
}

/// A mode frequency stated in the prose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeStatement {
    pub section: String,
    /// The family of the Table 4.3 row.
    pub family: String,
    /// The Table 4.3 row (1-based, frequency order) the statement is about.
    pub table_row: usize,
    pub quantity: FrequencyKind,
    pub hz: f64,
    pub source: FrequencySource,
    pub wording: String,
    #[serde(default)]
    pub note: Option<String>,
    /// The design parameter changed for this statement, at `level` % of nominal.
    #[serde(default)]
    pub parameter: Option<Parameter>,
    #[serde(default)]
    pub level: Option<u32>,
}

/// A tyre rolling frequency stated at a speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelFrequency {
    pub section: String,
    pub speed_kmh: f64,
    pub hz: f64,
    /// Half a unit of the last digit the text prints (Hz).
    pub precision_hz: f64,
    pub wording: String,
}

/// Speed (km/h) or passenger load (%).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OperatingGroup {
    Speed,
    Load,
}

/// What a sentence of secs. 5.3.1-5.3.2 says about the order of the rms values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrderClaim {
    /// The rms at the first level exceeds the rms at the second.
    Higher,
    /// The rms falls from each level to the next.
    Decreasing,
    /// The rms rises from each level to the next.
    Increasing,
    /// Every level is within the "small" threshold of the last one.
    Small,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatingStatement {
    pub section: String,
    pub figure: String,
    pub group: OperatingGroup,
    pub wording: String,
    #[serde(default)]
    pub reading: Option<String>,
    #[serde(default)]
    pub alternative: Option<String>,
    pub claims: Vec<OperatingClaim>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatingClaim {
    pub axes: Vec<Axis>,
    pub measures: Vec<Measure>,
    pub claim: OrderClaim,
    /// km/h for speed, % for load.
    pub levels: Vec<f64>,
}

/// Table 4.1's car body mass and the rated passenger count behind the load model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadModelFacts {
    pub car_body_mass_kg: f64,
    pub car_body_mass_section: String,
    pub passengers: u32,
    pub passengers_section: String,
    pub wording: String,
}

/// What a sentence of secs. 5.3.3-5.3.16 says about a change against nominal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChangeClaim {
    /// The signed change `value` (%).
    Percent,
    /// A change of the sign of `value`, no larger than |value|.
    UpTo,
    /// A change of the sign of `value`, at least |value|.
    MoreThan,
    Increase,
    Decrease,
    /// Little or no change.
    Small,
    /// A change either way ("is affected by").
    Changes,
    /// The change exceeds that of the `other_*` selector in the claim's `direction`.
    LargerThan,
}

/// Which way a [`ChangeClaim::LargerThan`] compares two changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChangeDirection {
    /// The rms rises more.
    Increase,
    /// The rms falls more.
    Decrease,
    /// The magnitude of change is larger, whichever way.
    Either,
}

impl ChangeClaim {
    fn needs_value(self) -> bool {
        matches!(
            self,
            ChangeClaim::Percent | ChangeClaim::UpTo | ChangeClaim::MoreThan
        )
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignStatement {
    pub section: String,
    pub figure: String,
    pub parameter: Parameter,
    pub wording: String,
    #[serde(default)]
    pub reading: Option<String>,
    #[serde(default)]
    pub alternative: Option<String>,
    pub claims: Vec<DesignClaim>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignClaim {
    pub axes: Vec<Axis>,
    pub measures: Vec<Measure>,
    /// % of nominal: 80 or 120.
    pub levels: Vec<u32>,
    pub claim: ChangeClaim,
    #[serde(default)]
    pub value: Option<f64>,
    #[serde(default)]
    pub other_level: Option<u32>,
    #[serde(default)]
    pub other_axis: Option<Axis>,
    #[serde(default)]
    pub other_measure: Option<Measure>,
    /// Which way `larger_than` compares (that claim only).
    #[serde(default)]
    pub direction: Option<ChangeDirection>,
}

/// Design claims about one parameter (a sec. 6.3 conclusion's own claims).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterClaims {
    pub parameter: Parameter,
    pub claims: Vec<DesignClaim>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalSet {
    pub section: String,
    pub wording: String,
    pub reductions: Vec<ThesisReduction>,
}

/// A reduction of the optimal set, % (positive = the rms falls).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThesisReduction {
    pub axis: Axis,
    pub measure: Measure,
    pub percent: f64,
    pub section: String,
    pub wording: String,
    #[serde(default)]
    pub alternative: Option<String>,
    /// The same reduction quoted again elsewhere in the thesis with another number.
    #[serde(default)]
    pub restated: Option<Restatement>,
}

/// A number the thesis quotes a second time, elsewhere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Restatement {
    pub percent: f64,
    pub section: String,
    pub wording: String,
}

/// A table of the validation report that a conclusion is judged on besides its own rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RowGroup {
    /// Table 4.3's measured column and the text's measured mode frequencies.
    MeasuredFrequencies,
    /// The optimal set's reductions (sec. 5.4, Fig. 5.17).
    OptimalSet,
}

/// An ISO 2631-1 Annex C range as sec. 6.3 quotes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComfortRange {
    pub label: String,
    pub low_m_per_s2: f64,
    pub high_m_per_s2: f64,
}

/// A conclusion of sec. 6.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conclusion {
    pub id: String,
    pub bullet: u32,
    pub sections: String,
    pub summary: String,
    pub wording: String,
    #[serde(default)]
    pub range_m_per_s2: Option<[f64; 2]>,
    /// Half a unit of the last digit of `range_m_per_s2` as printed (m/s²).
    #[serde(default)]
    pub range_precision_m_per_s2: Option<f64>,
    #[serde(default)]
    pub comfort_ranges: Vec<ComfortRange>,
    /// The bullet's own claims, as changes at 80 / 120 % of nominal.
    #[serde(default)]
    pub design: Vec<ParameterClaims>,
    /// Tables of the report the bullet is judged on besides its own rows.
    #[serde(default)]
    pub judged_by: Vec<RowGroup>,
}

impl Conclusion {
    /// "6.3 bullet 5 (5.3.2, 5.3.3)".
    pub fn source(&self) -> String {
        format!("6.3 bullet {} ({})", self.bullet, self.sections)
    }
}

/// Which way sec. 6.3 recommends moving a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Higher,
    Lower,
    AwayFromNominal,
}

impl Direction {
    pub fn words(self) -> &'static str {
        match self {
            Direction::Higher => "higher",
            Direction::Lower => "lower",
            Direction::AwayFromNominal => "either way from nominal",
        }
    }

    /// Whether a design factor (1 = nominal) moves this way.
    pub fn holds(self, factor: f64) -> bool {
        match self {
            Direction::Higher => factor > 1.0,
            Direction::Lower => factor < 1.0,
            Direction::AwayFromNominal => factor != 1.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recommendation {
    pub parameter: Parameter,
    pub direction: Direction,
    pub bullet: u32,
    pub wording: String,
}

/// A slip of the text and how the comparisons read it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Slip {
    pub section: String,
    pub text: String,
    pub reading: String,
}

/// The mode family of a data-file key (the snake-case name of [`Family`]).
pub fn family(key: &str) -> Option<Family> {
    Family::ALL.into_iter().find(|f| family_key(*f) == key)
}

/// The data-file key of a family: its name with `_` for spaces, `car_bogie_lateral` for "car
/// and bogie lateral" (the enum's snake-case name).
pub fn family_key(f: Family) -> String {
    match f {
        Family::CarBogieLateral => "car_bogie_lateral".into(),
        other => other.name().replace(' ', "_"),
    }
}

impl ThesisResults {
    /// Parses and checks the data file's text.
    pub fn from_yaml_str(text: &str) -> Result<ThesisResults, ThesisError> {
        let de = serde_yaml_ng::Deserializer::from_str(text);
        let results: ThesisResults =
            serde_path_to_error::deserialize(de).map_err(|e| ThesisError::Parse {
                path: e.path().to_string(),
                message: e.inner().to_string(),
            })?;
        results.check()?;
        Ok(results)
    }

    /// The compiled-in data file, parsed once.
    ///
    /// The file is part of the source (not input) and a unit test parses it, so a failure here is
    /// a build defect, reported like [`crate::params::Config::mr73`]'s.
    pub fn embedded() -> &'static ThesisResults {
        static RESULTS: OnceLock<ThesisResults> = OnceLock::new();
        RESULTS.get_or_init(|| match ThesisResults::from_yaml_str(THESIS_RESULTS_YAML) {
            Ok(r) => r,
            Err(e) => panic!("embedded config/thesis_results.yaml is invalid: {e}"),
        })
    }

    /// The conclusion with this id.
    pub fn conclusion(&self, id: &str) -> Option<&Conclusion> {
        self.conclusions.iter().find(|c| c.id == id)
    }

    /// The optimal set's reduction (%) of one axis and measure.
    pub fn reduction_percent(&self, axis: Axis, measure: Measure) -> Option<f64> {
        self.optimal_set
            .reductions
            .iter()
            .find(|r| r.axis == axis && r.measure == measure)
            .map(|r| r.percent)
    }

    /// The recommendation for a parameter, if sec. 6.3 gives one.
    pub fn recommendation(&self, p: Parameter) -> Option<&Recommendation> {
        self.recommendations.iter().find(|r| r.parameter == p)
    }

    fn check(&self) -> Result<(), ThesisError> {
        let bad = |m: String| Err(ThesisError::Invalid(m));
        for (i, r) in self.table_4_3.rows.iter().enumerate() {
            if family(&r.family).is_none() {
                return bad(format!("table_4_3.rows[{i}]: unknown family {}", r.family));
            }
        }
        for (i, m) in self.mode_statements.iter().enumerate() {
            if family(&m.family).is_none()
                || !(1..=self.table_4_3.rows.len()).contains(&m.table_row)
            {
                return bad(format!(
                    "mode_statements[{i}]: unknown family {} or no Table 4.3 row {}",
                    m.family, m.table_row
                ));
            }
            if m.parameter.is_some() != m.level.is_some() {
                return bad(format!(
                    "mode_statements[{i}]: parameter and level go together"
                ));
            }
        }
        for (i, p) in self.figure_peaks.iter().enumerate() {
            let bodies_ok = if p.quantity == PeakQuantity::Excitation {
                p.bodies.is_empty()
            } else {
                !p.bodies.is_empty()
                    && p.bodies
                        .iter()
                        .all(|b| crate::model::Dof::of(*b, p.axis).is_some())
            };
            if !bodies_ok || p.hz.is_empty() {
                return bad(format!(
                    "figure_peaks[{i}]: every body must have the axis as a DOF (none for the excitation), and hz must not be empty"
                ));
            }
        }
        for (i, m) in self.mode_shifts.iter().enumerate() {
            if let Some(problem) = m.problem() {
                return bad(format!("mode_shifts[{i}]: {problem}"));
            }
        }
        for (i, s) in self.design.iter().enumerate() {
            for (j, c) in s.claims.iter().enumerate() {
                check_design_claim(c, &format!("design[{i}].claims[{j}]"))?;
            }
        }
        for (i, c) in self.conclusions.iter().enumerate() {
            for (j, p) in c.design.iter().enumerate() {
                for (k, claim) in p.claims.iter().enumerate() {
                    check_design_claim(
                        claim,
                        &format!("conclusions[{i}].design[{j}].claims[{k}]"),
                    )?;
                }
            }
            if c.range_m_per_s2.is_some() != c.range_precision_m_per_s2.is_some() {
                return bad(format!(
                    "conclusions[{i}]: range_m_per_s2 and range_precision_m_per_s2 go together"
                ));
            }
        }
        // The percentages' reading precision is the gap between a restated bar's two numbers
        // (src/verdict/, `Precision`): at least one must differ.
        if !self
            .optimal_set
            .reductions
            .iter()
            .any(|r| r.restated.as_ref().is_some_and(|s| s.percent != r.percent))
        {
            return bad("optimal_set: no reduction is restated with another number".into());
        }
        for (i, w) in self.wheel_frequency.iter().enumerate() {
            if !(w.precision_hz > 0.0 && w.precision_hz < w.hz) {
                return bad(format!(
                    "wheel_frequency[{i}]: precision_hz must be positive and below hz"
                ));
            }
        }
        for (i, s) in self.operating.iter().enumerate() {
            for (j, c) in s.claims.iter().enumerate() {
                let n = c.levels.len();
                let ok = match c.claim {
                    OrderClaim::Higher => n == 2,
                    _ => n >= 2,
                };
                if !ok || c.axes.is_empty() || c.measures.is_empty() {
                    return bad(format!(
                        "operating[{i}].claims[{j}]: higher compares 2 levels, the others at least 2"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What the types cannot say about one design claim.
fn check_design_claim(c: &DesignClaim, at: &str) -> Result<(), ThesisError> {
    let bad = |m: String| Err(ThesisError::Invalid(format!("{at}: {m}")));
    if c.axes.is_empty() || c.measures.is_empty() || c.levels.is_empty() {
        return bad("axes, measures and levels must not be empty".into());
    }
    let levels = c.levels.iter().chain(c.other_level.iter());
    if levels.clone().any(|l| *l != 80 && *l != 120) {
        return bad("levels are 80 or 120 (% of nominal)".into());
    }
    if c.claim.needs_value() != c.value.is_some() {
        return bad("a value goes with percent, up_to and more_than only".into());
    }
    let other = c.other_level.is_some() || c.other_axis.is_some() || c.other_measure.is_some();
    let larger = c.claim == ChangeClaim::LargerThan;
    if larger != other || larger != c.direction.is_some() {
        return bad("other_* and direction go with larger_than only, and it needs both".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::THESIS_TABLE_4_3;

    #[test]
    fn the_embedded_file_parses() {
        let r = ThesisResults::from_yaml_str(THESIS_RESULTS_YAML).expect("valid");
        assert_eq!(r.table_4_3.rows.len(), 23);
        let covered: std::collections::BTreeSet<Parameter> =
            r.design.iter().map(|s| s.parameter).collect();
        assert_eq!(
            covered.len(),
            Parameter::ALL.len(),
            "every design parameter"
        );
        assert_eq!(r.optimal_set.reductions.len(), 9);
    }

    /// src/modal.rs keeps Table 4.3 as a const for `metro_ride modes`; it must hold the data
    /// file's numbers, row by row.
    #[test]
    fn modal_table_4_3_equals_the_data_file() {
        let rows = &ThesisResults::embedded().table_4_3.rows;
        assert_eq!(rows.len(), THESIS_TABLE_4_3.len());
        for (row, &(fam, f_n, f_d, zeta)) in rows.iter().zip(&THESIS_TABLE_4_3) {
            assert_eq!(family(&row.family), Some(fam), "{}", row.label);
            assert_eq!(
                (row.natural_hz, row.damped_hz, row.damping_ratio),
                (f_n, f_d, zeta),
                "{}",
                row.label
            );
        }
    }

    #[test]
    fn printed_frequencies_keep_their_precision() {
        let p = PrintedHz::try_from("26.6".to_string()).expect("valid");
        assert_eq!((p.hz, p.decimals), (26.6, 1));
        assert!((p.precision_hz() - 0.05).abs() < 1e-15);
        let p = PrintedHz::try_from("6".to_string()).expect("valid");
        assert_eq!(p.precision_hz(), 0.5);
        assert_eq!(
            String::from(PrintedHz::try_from("6.25".to_string()).expect("valid")),
            "6.25"
        );
        for bad in ["", "6.", "1e3", "-2", "2.3.1", "0"] {
            assert!(PrintedHz::try_from(bad.to_string()).is_err(), "{bad:?}");
        }
        // The data file's peaks: a body without the axis as a DOF is refused.
        let text = THESIS_RESULTS_YAML.replacen(
            "bodies: [car], axis: pitch,",
            "bodies: [axle1], axis: pitch,",
            1,
        );
        assert!(ThesisResults::from_yaml_str(&text).is_err());
        assert!(ThesisResults::embedded().figure_peaks.len() >= 30);
    }

    #[test]
    fn family_keys_round_trip() {
        for f in Family::ALL {
            assert_eq!(family(&family_key(f)), Some(f));
        }
        assert_eq!(family("car_bogie_lateral"), Some(Family::CarBogieLateral));
        assert_eq!(family("wagon"), None);
    }

    #[test]
    fn malformed_claims_are_errors() {
        let text = THESIS_RESULTS_YAML.replacen(
            "levels: [80], claim: percent, value: 37.0",
            "levels: [80], claim: percent",
            1,
        );
        assert!(matches!(
            ThesisResults::from_yaml_str(&text),
            Err(ThesisError::Invalid(_))
        ));
        let text = THESIS_RESULTS_YAML.replacen(
            "levels: [80], claim: percent",
            "levels: [90], claim: percent",
            1,
        );
        assert!(ThesisResults::from_yaml_str(&text).is_err());
        let text = THESIS_RESULTS_YAML.replacen("family: car_roll,", "family: car_rol,", 1);
        assert!(ThesisResults::from_yaml_str(&text).is_err());
        // "Larger than" says which way; a conclusion's own claims are checked like the others.
        let text =
            THESIS_RESULTS_YAML.replacen("direction: decrease, other_level", "other_level", 1);
        assert!(ThesisResults::from_yaml_str(&text).is_err());
        let text = THESIS_RESULTS_YAML.replacen(
            "{axes: [roll], measures: [overall, weighted], levels: [80, 120], claim: changes}",
            "{axes: [roll], measures: [overall, weighted], levels: [80, 100], claim: changes}",
            1,
        );
        assert!(ThesisResults::from_yaml_str(&text).is_err());
    }
}
