//! What a study case varies: the two operating parameters (speed, load) and the 14 design
//! parameters of secs. 5.3.3-5.3.16, each described once, by one row of [`PARAMETERS`].
//!
//! A row holds everything the study, the report and the validation need to know about a design
//! parameter: its key (file names, tables), the thesis's name, section and figure, its SI unit
//! and the one configuration field it scales. The field is written once, as a path into
//! [`Config`], from which the row derives both the YAML path string and the accessors, so the
//! path that the tables print is the path that the case changes.

use super::Axis;
use crate::params::Config;
use serde::{Deserialize, Serialize};

/// The 14 design parameters of secs. 5.3.3-5.3.16, in the thesis's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    CarMass,
    CarRollInertia,
    CarPitchInertia,
    SpringStiffness,
    SpringDamping,
    BogieMass,
    BogieRollInertia,
    BogiePitchInertia,
    RubberMountStiffness,
    RubberMountDamping,
    AxleMass,
    AxleRollInertia,
    TyreStiffness,
    TyreDamping,
}

/// Number of design parameters.
pub const N_PARAMETER: usize = 14;

/// How a group of cases is named and where the thesis shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Labels {
    /// Snake-case key, used in case ids, file names and tables.
    pub key: &'static str,
    /// The thesis's name.
    pub name: &'static str,
    /// The thesis section, e.g. `5.3.3`.
    pub section: &'static str,
    /// The thesis figure, e.g. `5.3`.
    pub figure: &'static str,
}

/// The one configuration field a design parameter scales.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// The YAML path, e.g. `vehicle.car_body.mass_kg`.
    pub path: &'static str,
    pub get: fn(&Config) -> f64,
    pub get_mut: fn(&mut Config) -> &mut f64,
}

/// A [`Field`] from its path in [`Config`]: the path string and both accessors come from the
/// same tokens, so they cannot disagree.
macro_rules! field {
    ($($f:ident).+) => {
        Field {
            path: stringify!($($f).+),
            get: |c| c $(.$f)+,
            get_mut: |c| &mut c $(.$f)+,
        }
    };
}

/// The motions a design parameter belongs to. The car is left/right symmetric but for the
/// springs' small offsets (docs/study.md, bullet 1), so its motions split into two sets that
/// barely couple: bounce and pitch (vertical plane, front/rear) and roll with lateral (transverse
/// plane). A roll or pitch inertia belongs to one set; a mass, stiffness or damper to both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// Bounce and pitch: the vertical and pitch axes.
    BouncePitch,
    /// Roll and lateral: the roll axis.
    RollLateral,
    /// Both sets.
    Both,
}

impl Plane {
    /// Whether motions of this set can reach `axis` (a one-set parameter reaches only its own).
    pub fn reaches(self, axis: Axis) -> bool {
        match self {
            Plane::Both => true,
            Plane::BouncePitch => matches!(axis, Axis::Vertical | Axis::Pitch),
            Plane::RollLateral => axis == Axis::Roll,
        }
    }
}

/// Everything known about one design parameter: one row of [`PARAMETERS`].
#[derive(Debug, Clone, Copy)]
pub struct ParameterFacts {
    pub parameter: Parameter,
    pub labels: Labels,
    /// SI unit of the field.
    pub unit: &'static str,
    pub field: Field,
    /// The motions it belongs to.
    pub plane: Plane,
}

/// The design parameters in the thesis's order (the order of [`Parameter`], checked at compile
/// time below).
///
/// Rubber-mount and tyre stiffness and damping are the vertical elements (k_r, c_r, k_t, c_t):
/// the radial/lateral ones stay nominal, so that a case changes one field only. Car mass is the
/// car-body mass at the reference load; its inertias are separate parameters and stay nominal.
/// docs/study.md lists the same fields.
pub const PARAMETERS: [ParameterFacts; N_PARAMETER] = [
    ParameterFacts {
        parameter: Parameter::CarMass,
        labels: Labels {
            key: "car_mass",
            name: "car mass",
            section: "5.3.3",
            figure: "5.3",
        },
        unit: "kg",
        field: field!(vehicle.car_body.mass_kg),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::CarRollInertia,
        labels: Labels {
            key: "car_roll_inertia",
            name: "car roll inertia",
            section: "5.3.4",
            figure: "5.4",
        },
        unit: "kg·m²",
        field: field!(vehicle.car_body.roll_inertia_kg_m2),
        plane: Plane::RollLateral,
    },
    ParameterFacts {
        parameter: Parameter::CarPitchInertia,
        labels: Labels {
            key: "car_pitch_inertia",
            name: "car pitch inertia",
            section: "5.3.5",
            figure: "5.5",
        },
        unit: "kg·m²",
        field: field!(vehicle.car_body.pitch_inertia_kg_m2),
        plane: Plane::BouncePitch,
    },
    ParameterFacts {
        parameter: Parameter::SpringStiffness,
        labels: Labels {
            key: "spring_stiffness",
            name: "elastomeric spring stiffness",
            section: "5.3.6",
            figure: "5.6",
        },
        unit: "N/m",
        field: field!(vehicle.elastomeric_spring.stiffness_n_per_m),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::SpringDamping,
        labels: Labels {
            key: "spring_damping",
            name: "elastomeric spring damping",
            section: "5.3.7",
            figure: "5.7",
        },
        unit: "N·s/m",
        field: field!(vehicle.elastomeric_spring.damping_n_s_per_m),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::BogieMass,
        labels: Labels {
            key: "bogie_mass",
            name: "bogie mass",
            section: "5.3.8",
            figure: "5.8",
        },
        unit: "kg",
        field: field!(vehicle.bogie.mass_kg),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::BogieRollInertia,
        labels: Labels {
            key: "bogie_roll_inertia",
            name: "bogie roll inertia",
            section: "5.3.9",
            figure: "5.9",
        },
        unit: "kg·m²",
        field: field!(vehicle.bogie.roll_inertia_kg_m2),
        plane: Plane::RollLateral,
    },
    ParameterFacts {
        parameter: Parameter::BogiePitchInertia,
        labels: Labels {
            key: "bogie_pitch_inertia",
            name: "bogie pitch inertia",
            section: "5.3.10",
            figure: "5.10",
        },
        unit: "kg·m²",
        field: field!(vehicle.bogie.pitch_inertia_kg_m2),
        plane: Plane::BouncePitch,
    },
    ParameterFacts {
        parameter: Parameter::RubberMountStiffness,
        labels: Labels {
            key: "rubber_mount_stiffness",
            name: "rubber mount stiffness",
            section: "5.3.11",
            figure: "5.11",
        },
        unit: "N/m",
        field: field!(vehicle.rubber_mount.stiffness_n_per_m),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::RubberMountDamping,
        labels: Labels {
            key: "rubber_mount_damping",
            name: "rubber mount damping",
            section: "5.3.12",
            figure: "5.12",
        },
        unit: "N·s/m",
        field: field!(vehicle.rubber_mount.damping_n_s_per_m),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::AxleMass,
        labels: Labels {
            key: "axle_mass",
            name: "axle mass",
            section: "5.3.13",
            figure: "5.13",
        },
        unit: "kg",
        field: field!(vehicle.axle.mass_kg),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::AxleRollInertia,
        labels: Labels {
            key: "axle_roll_inertia",
            name: "axle roll inertia",
            section: "5.3.14",
            figure: "5.14",
        },
        unit: "kg·m²",
        field: field!(vehicle.axle.roll_inertia_kg_m2),
        plane: Plane::RollLateral,
    },
    ParameterFacts {
        parameter: Parameter::TyreStiffness,
        labels: Labels {
            key: "tyre_stiffness",
            name: "tyre stiffness",
            section: "5.3.15",
            figure: "5.15",
        },
        unit: "N/m",
        field: field!(vehicle.tyre.stiffness_n_per_m),
        plane: Plane::Both,
    },
    ParameterFacts {
        parameter: Parameter::TyreDamping,
        labels: Labels {
            key: "tyre_damping",
            name: "tyre damping",
            section: "5.3.16",
            figure: "5.16",
        },
        unit: "N·s/m",
        field: field!(vehicle.tyre.damping_n_s_per_m),
        plane: Plane::Both,
    },
];

// `Parameter::facts` indexes the table by the enum's discriminant.
const _: () = {
    let mut i = 0;
    while i < N_PARAMETER {
        assert!(
            PARAMETERS[i].parameter as usize == i,
            "PARAMETERS is out of order"
        );
        i += 1;
    }
};

impl Parameter {
    pub const ALL: [Parameter; N_PARAMETER] = {
        let mut all = [Parameter::CarMass; N_PARAMETER];
        let mut i = 0;
        while i < N_PARAMETER {
            all[i] = PARAMETERS[i].parameter;
            i += 1;
        }
        all
    };

    pub fn index(self) -> usize {
        self as usize
    }

    /// The parameter's row of [`PARAMETERS`].
    pub fn facts(self) -> &'static ParameterFacts {
        &PARAMETERS[self.index()]
    }

    /// Snake-case key, used in file names and tables.
    pub fn key(self) -> &'static str {
        self.facts().labels.key
    }

    /// The thesis's name of the parameter.
    pub fn name(self) -> &'static str {
        self.facts().labels.name
    }

    /// The thesis section (5.3.3-5.3.16).
    pub fn section(self) -> &'static str {
        self.facts().labels.section
    }

    /// The thesis figure showing this parameter (Figs. 5.3-5.16).
    pub fn figure(self) -> &'static str {
        self.facts().labels.figure
    }

    /// The one configuration field (YAML path) the parameter scales; see [`PARAMETERS`].
    pub fn config_path(self) -> &'static str {
        self.facts().field.path
    }

    /// SI unit of the field.
    pub fn unit(self) -> &'static str {
        self.facts().unit
    }

    /// The motions it belongs to.
    pub fn plane(self) -> Plane {
        self.facts().plane
    }

    /// Whether it is a damping coefficient (unit N·s/m): under modal damping it changes no
    /// mode's damping ratio.
    pub fn is_damping(self) -> bool {
        self.unit() == "N·s/m"
    }

    /// The field this parameter scales.
    pub fn value_mut(self, c: &mut Config) -> &mut f64 {
        (self.facts().field.get_mut)(c)
    }

    /// The field's value in `c`.
    pub fn value(self, c: &Config) -> f64 {
        (self.facts().field.get)(c)
    }

    /// A clone of `nominal` with this one field multiplied by `factor`.
    pub fn scaled(self, nominal: &Config, factor: f64) -> Config {
        let mut c = nominal.clone();
        *self.value_mut(&mut c) *= factor;
        c
    }
}

/// The nominal configuration with every parameter scaled by its factor
/// (`factors[p.index()]`); a factor of exactly 1 leaves the field bit-identical.
pub fn apply_factors(nominal: &Config, factors: &[f64; N_PARAMETER]) -> Config {
    let mut c = nominal.clone();
    for p in Parameter::ALL {
        let f = factors[p.index()];
        if f != 1.0 {
            *p.value_mut(&mut c) *= f;
        }
    }
    c
}

/// What a case varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// Sec. 5.3.1, Fig. 5.1.
    Speed,
    /// Sec. 5.3.2, Fig. 5.2.
    Load,
    /// Secs. 5.3.3-5.3.16, Figs. 5.3-5.16.
    Design(Parameter),
}

/// The labels of [`Group::Speed`].
pub const SPEED: Labels = Labels {
    key: "speed",
    name: "speed",
    section: "5.3.1",
    figure: "5.1",
};

/// The labels of [`Group::Load`].
pub const LOAD: Labels = Labels {
    key: "load",
    name: "passenger load",
    section: "5.3.2",
    figure: "5.2",
};

impl Group {
    /// The group's key, name, section and figure.
    pub fn labels(self) -> &'static Labels {
        match self {
            Group::Speed => &SPEED,
            Group::Load => &LOAD,
            Group::Design(p) => &p.facts().labels,
        }
    }

    pub fn key(self) -> &'static str {
        self.labels().key
    }

    pub fn name(self) -> &'static str {
        self.labels().name
    }

    pub fn section(self) -> &'static str {
        self.labels().section
    }

    pub fn figure(self) -> &'static str {
        self.labels().figure
    }
}
