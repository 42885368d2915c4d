//! Configuration: the vehicle, track, wheel and analysis parameters, read from YAML and validated.
//!
//! This is the first stage of the pipeline (see the crate's `# Layout`): `config/mr73.yaml` is
//! deserialised into [`Config`] (unknown keys are errors), then [`Config::validate`] checks every
//! value and names the YAML path of the first bad one. The model stage reads the vehicle part;
//! the passenger load fraction enters only through [`Config::car_body_at_load`].
//! All values are SI; the YAML key names carry the unit where it is not obvious.

mod options;
pub mod ranges;

pub use options::{Extrapolation, WeightingScheme, WelchOptions, Window};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The default configuration (the MR-73 car of the thesis), compiled in so the library and the
/// tests need no file system.
pub const DEFAULT_CONFIG_YAML: &str = include_str!("../../config/mr73.yaml");

/// A configuration that could not be read or is not physically meaningful.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read config: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Syntax, a missing or unknown key, or a wrong type; `path` is the YAML path.
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    /// A value that parses but is out of range.
    #[error("{path}: must be {rule}, got {value}")]
    Invalid {
        path: String,
        rule: &'static str,
        value: String,
    },
    /// A value outside its stated range, or over a resource budget ([`crate::limits`]).
    #[error(transparent)]
    Range(#[from] crate::limits::RangeError),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub vehicle: Vehicle,
    pub geometry: Geometry,
    pub load: LoadModel,
    pub operation: Operation,
    pub track: Track,
    pub wheels: Wheels,
    pub damping: Damping,
    pub operator_point: OperatorPoint,
    pub analysis: Analysis,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    pub car_body: CarBody,
    pub bogie: Bogie,
    pub axle: Axle,
    pub elastomeric_spring: SpringDamper,
    pub rubber_mount: RubberMount,
    pub motor_mount: MotorMount,
    pub tyre: Tyre,
    pub torsion_bar: TorsionBar,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarBody {
    pub mass_kg: f64,
    pub roll_inertia_kg_m2: f64,
    pub pitch_inertia_kg_m2: f64,
    pub lateral_share_per_bogie: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bogie {
    pub mass_kg: f64,
    pub roll_inertia_kg_m2: f64,
    pub pitch_inertia_kg_m2: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axle {
    pub mass_kg: f64,
    pub roll_inertia_kg_m2: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDamper {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RubberMount {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
    pub radial_stiffness_n_per_m: f64,
    pub radial_damping_n_s_per_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorMount {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
    pub lateral_stiffness_n_per_m: f64,
    pub lateral_damping_n_s_per_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tyre {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
    pub lateral_stiffness_n_per_m: f64,
    pub lateral_damping_n_s_per_m: f64,
    pub radius_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionBar {
    pub stiffness_n_m_per_rad: f64,
    pub damping_n_m_s_per_rad: f64,
    pub lever_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub front_spring_x_m: f64,
    pub rear_spring_x_m: f64,
    pub front_spring_from_bogie_m: f64,
    pub rear_spring_from_bogie_m: f64,
    pub spring_left_m: f64,
    pub spring_right_m: f64,
    pub motor_mount_left_m: f64,
    pub motor_mount_right_m: f64,
    pub rubber_mount_left_m: f64,
    pub rubber_mount_right_m: f64,
    pub tyre_left_m: f64,
    pub tyre_right_m: f64,
    pub mount_below_bogie_cg_m: f64,
    pub mount_above_axle_cg_m: f64,
    pub axle_cg_height_m: f64,
    pub inner_mount_from_bogie_m: f64,
    pub outer_mount_from_bogie_m: f64,
    pub motor_mount_from_bogie_m: f64,
    pub axle_from_bogie_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadModel {
    pub reference_fraction: f64,
    pub rated_passenger_mass_kg: f64,
    pub max_fraction: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operation {
    pub max_speed_m_per_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackPsdKind {
    PowerLaw,
    Measured,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Track {
    pub enabled: bool,
    pub psd: TrackPsdKind,
    pub s0_m3: f64,
    pub n0_cycle_per_m: f64,
    pub waviness: f64,
    pub lr_coherence: f64,
    pub profile_csv: Option<PathBuf>,
    pub welch: WelchOptions,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EccentricitySource {
    /// Table 4.4's eccentricities (the default).
    Table,
    /// Eq. 2.23's polynomial of the out-of-roundness.
    OorPolynomial,
}

/// How the eight wheels' angles combine their lines (docs/model-notes.md, "Wheel angles").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelPhases {
    /// Expected value over independent, uniform wheel angles: per harmonic the sum of the
    /// wheels' own line mean squares (the default).
    Independent,
    /// The angles of `wheels.phase_rad`, for a car whose tyre run-out was measured.
    Given,
    /// Every angle 0: all out-of-roundness peaks at the contact at once.
    Aligned,
}

/// Per-wheel defects, ordered axle 1 left, axle 1 right, …, axle 4 right (as Table 4.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wheels {
    pub eccentricity_source: EccentricitySource,
    pub enabled: bool,
    pub phases: WheelPhases,
    pub oor_m: [f64; 8],
    pub eccentricity_m: [f64; 8],
    pub phase_rad: [f64; 8],
    pub harmonics: usize,
}

/// Where the damping of the modes comes from (docs/model-notes.md, "Damping").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingModel {
    /// Each mode's poles moved to the ratio of `damping.modal_ratios` at the same natural
    /// frequency, the mode shapes kept (the default).
    Modal,
    /// The damping matrix built from the elements' dampers (Table 4.1) as printed.
    Elements,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    pub model: DampingModel,
    pub modal_ratios: ModalRatios,
}

/// Damping ratios per mode family, each list in frequency order within its family (Table
/// 4.3's rows); a family with more modes than ratios gives the extra modes its last ratio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalRatios {
    pub car_roll: Vec<f64>,
    pub car_bogie_lateral: Vec<f64>,
    pub car_vertical: Vec<f64>,
    pub car_pitch: Vec<f64>,
    pub bogie_pitch: Vec<f64>,
    pub bogie_vertical: Vec<f64>,
    pub bogie_roll: Vec<f64>,
    pub axle_roll: Vec<f64>,
    pub axle_vertical: Vec<f64>,
    pub axle_lateral: Vec<f64>,
}

impl ModalRatios {
    /// Every family's list with its YAML key, in the order of the file.
    pub fn families(&self) -> [(&'static str, &[f64]); 10] {
        [
            ("car_roll", &self.car_roll),
            ("car_bogie_lateral", &self.car_bogie_lateral),
            ("car_vertical", &self.car_vertical),
            ("car_pitch", &self.car_pitch),
            ("bogie_pitch", &self.bogie_pitch),
            ("bogie_vertical", &self.bogie_vertical),
            ("bogie_roll", &self.bogie_roll),
            ("axle_roll", &self.axle_roll),
            ("axle_vertical", &self.axle_vertical),
            ("axle_lateral", &self.axle_lateral),
        ]
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorPoint {
    pub x_m: f64,
    pub y_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Analysis {
    pub band_low_hz: f64,
    pub band_high_hz: f64,
    pub comfort_band_low_hz: f64,
    pub comfort_band_high_hz: f64,
    pub max_step_hz: f64,
    pub resolution: f64,
    /// The vertical weighting of the weighted rms: ISO 2631-1 Wk (`iso_2631`, the default) or
    /// the thesis's eq. 5.11 with Hs squared (`thesis_eq_5_11`, for comparison only).
    #[serde(default)]
    pub weighting: WeightingScheme,
}

/// Car-body inertia at a given passenger load (model-notes "Load").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarBodyAtLoad {
    pub mass_kg: f64,
    pub roll_inertia_kg_m2: f64,
    pub pitch_inertia_kg_m2: f64,
}

/// The checks a value can fail, each with the words the error message uses.
#[derive(Clone, Copy)]
enum Rule {
    Positive,
    NonNegative,
    Finite,
    Fraction,
}

impl Rule {
    fn holds(self, v: f64) -> bool {
        match self {
            Rule::Positive => v.is_finite() && v > 0.0,
            Rule::NonNegative => v.is_finite() && v >= 0.0,
            Rule::Finite => v.is_finite(),
            Rule::Fraction => v.is_finite() && (0.0..=1.0).contains(&v),
        }
    }
    fn words(self) -> &'static str {
        match self {
            Rule::Positive => "> 0",
            Rule::NonNegative => ">= 0",
            Rule::Finite => "finite",
            Rule::Fraction => "within [0, 1]",
        }
    }
}

fn check(path: &str, value: f64, rule: Rule) -> Result<(), ConfigError> {
    if rule.holds(value) {
        Ok(())
    } else {
        Err(invalid(path, rule.words(), value))
    }
}

fn invalid(path: &str, rule: &'static str, value: impl std::fmt::Display) -> ConfigError {
    ConfigError::Invalid {
        path: path.to_string(),
        rule,
        value: value.to_string(),
    }
}

/// `check!(Rule, self.a.b.c)` checks a field and names it by its YAML path `a.b.c`.
macro_rules! check {
    ($rule:expr, $root:ident . $($field:ident).+) => {
        check(stringify!($($field).+).replace(' ', "").as_str(), $root.$($field).+, $rule)?
    };
}

impl Config {
    /// The compiled-in MR-73 configuration.
    pub fn mr73() -> Config {
        // The embedded file is validated by a unit test, so this cannot fail at run time.
        match Config::from_yaml_str(DEFAULT_CONFIG_YAML) {
            Ok(c) => c,
            Err(e) => panic!("embedded config/mr73.yaml is invalid: {e}"),
        }
    }

    /// Reads and validates a YAML file.
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let max = crate::limits::read::MAX_CONFIG_BYTES;
        let text = crate::limits::read::read_text(path, max).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut config = Config::from_yaml_str(&text)?;
        // A relative profile path is relative to the config file, as a user would expect.
        if let (Some(csv), Some(dir)) = (&config.track.profile_csv, path.parent()) {
            if csv.is_relative() {
                config.track.profile_csv = Some(dir.join(csv));
            }
        }
        Ok(config)
    }

    /// Parses and validates YAML text.
    pub fn from_yaml_str(text: &str) -> Result<Config, ConfigError> {
        let depth = crate::limits::read::MAX_YAML_DEPTH;
        crate::limits::read::check_yaml_depth(text, depth).map_err(|e| ConfigError::Parse {
            path: "config".into(),
            message: e.to_string(),
        })?;
        let de = serde_yaml_ng::Deserializer::from_str(text);
        let config: Config = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let message = e.inner().to_string();
            ConfigError::Parse {
                path: if path == "." { "config".into() } else { path },
                message,
            }
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every value; the error names the YAML path and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_vehicle()?;
        self.validate_geometry()?;
        self.validate_operation()?;
        self.validate_wheels()?;
        self.validate_damping()?;
        self.validate_analysis()?;
        Ok(ranges::check(self)?)
    }

    fn validate_vehicle(&self) -> Result<(), ConfigError> {
        use Rule::*;
        let c = self;
        check!(Positive, c.vehicle.car_body.mass_kg);
        check!(Positive, c.vehicle.car_body.roll_inertia_kg_m2);
        check!(Positive, c.vehicle.car_body.pitch_inertia_kg_m2);
        check!(Fraction, c.vehicle.car_body.lateral_share_per_bogie);
        check!(Positive, c.vehicle.bogie.mass_kg);
        check!(Positive, c.vehicle.bogie.roll_inertia_kg_m2);
        check!(Positive, c.vehicle.bogie.pitch_inertia_kg_m2);
        check!(Positive, c.vehicle.axle.mass_kg);
        check!(Positive, c.vehicle.axle.roll_inertia_kg_m2);
        check!(Positive, c.vehicle.elastomeric_spring.stiffness_n_per_m);
        check!(Positive, c.vehicle.elastomeric_spring.damping_n_s_per_m);
        check!(Positive, c.vehicle.rubber_mount.stiffness_n_per_m);
        check!(Positive, c.vehicle.rubber_mount.damping_n_s_per_m);
        check!(Positive, c.vehicle.rubber_mount.radial_stiffness_n_per_m);
        check!(Positive, c.vehicle.rubber_mount.radial_damping_n_s_per_m);
        check!(Positive, c.vehicle.motor_mount.stiffness_n_per_m);
        check!(Positive, c.vehicle.motor_mount.damping_n_s_per_m);
        check!(Positive, c.vehicle.motor_mount.lateral_stiffness_n_per_m);
        check!(NonNegative, c.vehicle.motor_mount.lateral_damping_n_s_per_m);
        check!(Positive, c.vehicle.tyre.stiffness_n_per_m);
        check!(Positive, c.vehicle.tyre.damping_n_s_per_m);
        check!(Positive, c.vehicle.tyre.lateral_stiffness_n_per_m);
        check!(Positive, c.vehicle.tyre.lateral_damping_n_s_per_m);
        check!(Positive, c.vehicle.tyre.radius_m);
        check!(Positive, c.vehicle.torsion_bar.stiffness_n_m_per_rad);
        check!(Positive, c.vehicle.torsion_bar.damping_n_m_s_per_rad);
        check!(Positive, c.vehicle.torsion_bar.lever_m);
        check!(Finite, c.load.reference_fraction);
        check!(Positive, c.load.rated_passenger_mass_kg);
        check!(Positive, c.load.max_fraction);
        // The empty car must keep a positive mass.
        let empty = self.car_body_mass_at(0.0);
        if empty <= 0.0 {
            return Err(invalid(
                "load.rated_passenger_mass_kg",
                "small enough that the empty car keeps a positive mass",
                self.load.rated_passenger_mass_kg,
            ));
        }
        Ok(())
    }

    fn validate_geometry(&self) -> Result<(), ConfigError> {
        use Rule::*;
        let c = self;
        check!(Positive, c.geometry.front_spring_x_m);
        check!(Positive, c.geometry.rear_spring_x_m);
        check!(Finite, c.geometry.front_spring_from_bogie_m);
        check!(Finite, c.geometry.rear_spring_from_bogie_m);
        check!(Positive, c.geometry.spring_left_m);
        check!(Positive, c.geometry.spring_right_m);
        check!(Positive, c.geometry.motor_mount_left_m);
        check!(Positive, c.geometry.motor_mount_right_m);
        check!(Positive, c.geometry.rubber_mount_left_m);
        check!(Positive, c.geometry.rubber_mount_right_m);
        check!(Positive, c.geometry.tyre_left_m);
        check!(Positive, c.geometry.tyre_right_m);
        check!(Positive, c.geometry.mount_below_bogie_cg_m);
        check!(Positive, c.geometry.mount_above_axle_cg_m);
        check!(Positive, c.geometry.axle_cg_height_m);
        check!(Positive, c.geometry.inner_mount_from_bogie_m);
        check!(Positive, c.geometry.outer_mount_from_bogie_m);
        check!(Positive, c.geometry.motor_mount_from_bogie_m);
        check!(Positive, c.geometry.axle_from_bogie_m);
        Ok(())
    }

    fn validate_operation(&self) -> Result<(), ConfigError> {
        use Rule::*;
        let c = self;
        check!(Positive, c.operation.max_speed_m_per_s);
        check!(Positive, c.track.s0_m3);
        check!(Positive, c.track.n0_cycle_per_m);
        check!(Positive, c.track.waviness);
        check!(Fraction, c.track.lr_coherence);
        if let Err(e) = self.track.welch.validate() {
            return Err(ConfigError::Parse {
                path: "track.welch".into(),
                message: e.to_string(),
            });
        }
        if self.track.psd == TrackPsdKind::Measured && self.track.profile_csv.is_none() {
            return Err(invalid(
                "track.profile_csv",
                "a CSV path when track.psd is measured",
                "~",
            ));
        }
        check!(Finite, c.operator_point.x_m);
        check!(Finite, c.operator_point.y_m);
        Ok(())
    }

    fn validate_wheels(&self) -> Result<(), ConfigError> {
        let w = &self.wheels;
        for i in 0..8 {
            check(&format!("wheels.oor_m[{i}]"), w.oor_m[i], Rule::NonNegative)?;
            check(
                &format!("wheels.eccentricity_m[{i}]"),
                w.eccentricity_m[i],
                Rule::NonNegative,
            )?;
            check(
                &format!("wheels.phase_rad[{i}]"),
                w.phase_rad[i],
                Rule::Finite,
            )?;
            // The semi-ellipse tread model needs the defect small against the radius.
            if w.oor_m[i] >= 0.1 * self.vehicle.tyre.radius_m {
                return Err(invalid(
                    &format!("wheels.oor_m[{i}]"),
                    "< 10 % of vehicle.tyre.radius_m",
                    w.oor_m[i],
                ));
            }
        }
        if w.harmonics == 0 || w.harmonics > 1000 {
            return Err(invalid("wheels.harmonics", "within 1..=1000", w.harmonics));
        }
        Ok(())
    }

    fn validate_damping(&self) -> Result<(), ConfigError> {
        for (family, ratios) in self.damping.modal_ratios.families() {
            let path = format!("damping.modal_ratios.{family}");
            if ratios.is_empty() {
                return Err(invalid(&path, "a list of at least one ratio", "[]"));
            }
            // Below 1: the calibration keeps every mode oscillatory (a complex pole pair).
            if let Some((i, r)) = ratios
                .iter()
                .enumerate()
                .find(|(_, r)| !(r.is_finite() && **r > 0.0 && **r < 1.0))
            {
                return Err(invalid(&format!("{path}[{i}]"), "within (0, 1)", r));
            }
        }
        Ok(())
    }

    fn validate_analysis(&self) -> Result<(), ConfigError> {
        use Rule::*;
        let c = self;
        check!(Positive, c.analysis.band_low_hz);
        check!(Positive, c.analysis.band_high_hz);
        check!(Positive, c.analysis.comfort_band_low_hz);
        check!(Positive, c.analysis.comfort_band_high_hz);
        check!(Positive, c.analysis.max_step_hz);
        check!(Positive, c.analysis.resolution);
        let a = &self.analysis;
        if a.band_high_hz <= a.band_low_hz {
            return Err(invalid(
                "analysis.band_high_hz",
                "> analysis.band_low_hz",
                a.band_high_hz,
            ));
        }
        if a.comfort_band_low_hz < a.band_low_hz || a.comfort_band_high_hz > a.band_high_hz {
            return Err(invalid(
                "analysis.comfort_band_low_hz",
                "a band inside [band_low_hz, band_high_hz]",
                format!("{}..{}", a.comfort_band_low_hz, a.comfort_band_high_hz),
            ));
        }
        if a.comfort_band_high_hz <= a.comfort_band_low_hz {
            return Err(invalid(
                "analysis.comfort_band_high_hz",
                "> analysis.comfort_band_low_hz",
                a.comfort_band_high_hz,
            ));
        }
        Ok(())
    }

    /// m_c(L) = m_c + (L − L_ref)·m_pass (model-notes "Load").
    fn car_body_mass_at(&self, load_fraction: f64) -> f64 {
        self.vehicle.car_body.mass_kg
            + (load_fraction - self.load.reference_fraction) * self.load.rated_passenger_mass_kg
    }

    /// Car-body mass and inertias at load fraction `load_fraction`; the inertias scale with the
    /// mass (passengers spread like the body).
    pub fn car_body_at_load(&self, load_fraction: f64) -> CarBodyAtLoad {
        let mass = self.car_body_mass_at(load_fraction);
        let scale = mass / self.vehicle.car_body.mass_kg;
        CarBodyAtLoad {
            mass_kg: mass,
            roll_inertia_kg_m2: self.vehicle.car_body.roll_inertia_kg_m2 * scale,
            pitch_inertia_kg_m2: self.vehicle.car_body.pitch_inertia_kg_m2 * scale,
        }
    }

    /// Longitudinal positions of the four axles from the car c.g. (m, forward positive):
    /// axles 1, 2 on the front bogie, 3, 4 on the rear; 1 and 3 lead.
    pub fn axle_x_m(&self) -> [f64; 4] {
        let g = &self.geometry;
        let front = g.front_spring_x_m - g.front_spring_from_bogie_m;
        let rear = -g.rear_spring_x_m - g.rear_spring_from_bogie_m;
        let a = g.axle_from_bogie_m;
        [front + a, front - a, rear + a, rear - a]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_config_is_valid() {
        Config::from_yaml_str(DEFAULT_CONFIG_YAML).expect("valid");
    }

    #[test]
    fn weighting_is_iso_unless_the_thesis_form_is_asked_for() {
        assert_eq!(Config::mr73().analysis.weighting, WeightingScheme::Iso2631);
        let thesis =
            DEFAULT_CONFIG_YAML.replace("weighting: iso_2631", "weighting: thesis_eq_5_11");
        let c = Config::from_yaml_str(&thesis).expect("thesis weighting");
        assert_eq!(c.analysis.weighting, WeightingScheme::ThesisEq511);
        // Left out, it is ISO; misspelt, an error naming the key.
        let omitted =
            DEFAULT_CONFIG_YAML.replace("  weighting: iso_2631", "  # weighting: iso_2631");
        let c = Config::from_yaml_str(&omitted).expect("omitted weighting");
        assert_eq!(c.analysis.weighting, WeightingScheme::Iso2631);
        let bad = DEFAULT_CONFIG_YAML.replace("weighting: iso_2631", "weighting: iso2631");
        match Config::from_yaml_str(&bad) {
            Err(ConfigError::Parse { path, .. }) => assert_eq!(path, "analysis.weighting"),
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn load_scales_car_body() {
        let c = Config::mr73();
        let full = c.car_body_at_load(1.0);
        assert_eq!(full.mass_kg, 16960.0);
        let empty = c.car_body_at_load(0.0);
        assert_eq!(empty.mass_kg, 16960.0 - 12000.0);
        let ratio = empty.mass_kg / full.mass_kg;
        assert!((empty.roll_inertia_kg_m2 / full.roll_inertia_kg_m2 - ratio).abs() < 1e-12);
        assert!((empty.pitch_inertia_kg_m2 / full.pitch_inertia_kg_m2 - ratio).abs() < 1e-12);
    }
}
