//! The operator's daily vibration exposure A(8), for health (ISO 2631-1:1997 §6, §7 and
//! Annex B; Directive 2002/44/EC).
//!
//! **Accumulation.** Over changing operating points the exposure is energy-equivalent
//! (ISO 2631-1 §6.1 and Annex B eq. B.1, a_w1·√T1 = a_w2·√T2): each interval of duration T_i at
//! the predicted frequency-weighted rms a_w,i adds a_w,i²·T_i, so
//! a_w,eq = √(Σ a_w,i² T_i / Σ T_i) and A(8) = a_w,eq·√(T/8 h) = √(Σ a_w,i² T_i / 8 h).
//! A constant a_w for 8 h gives A(8) = a_w; two 4 h halves at a1 and a2 give √((a1² + a2²)/2).
//!
//! **Which axes, which factors.** The health value is the Wk-weighted *vertical* rms at the
//! operator's floor point with the health multiplying factor k_z = 1 (ISO 2631-1 §7.2.3: seated,
//! z-axis; the 1.4 factors apply to x and y). Our model has no longitudinal or lateral motion
//! of the car body at the operator point, so x and y cannot be included. Roll and pitch are
//! **not** included: ISO 2631-1's health guidance (§7, Annex B) applies to translational
//! vibration at the seat surface only; the rotational factors 0.63 and 0.40 m/rad are comfort
//! factors (§8.2) and are not used here.
//!
//! **Zones.** Two independent classifications of A(8):
//! - ISO 2631-1 Annex B health guidance caution zone (HGCZ) for an 8 h daily exposure, read from
//!   Figure B.1 with eq. B.1: **0.45 to 0.90 m/s²** (below: health effects not clearly
//!   documented; in the zone: caution, potential health risks; above: health risks likely).
//!   The standard gives the zone only as a graph (based mainly on 4-8 h exposures); secondary
//!   sources read it as 0.43-0.86, 0.45-0.90 or 0.47-0.93 m/s². We use 0.45-0.90 (the most often
//!   quoted reading) and make both bounds configurable ([`ExposureLimits`]). Comparing A(8)
//!   with the 8 h bounds is the same as comparing a_w,eq with the eq. B.1 bounds for the
//!   actual duration T, i.e. 0.45·√(8 h/T) and 0.90·√(8 h/T).
//! - Directive 2002/44/EC, Art. 3 (whole-body vibration): daily exposure action value
//!   **0.5 m/s²** and limit value **1.15 m/s²**, A(8) based.
//!
//! The ROS node's dosimeter (bag replay runs the same code) feeds [`ShiftExposure`] at each
//! evaluation with the interval since the previous one at the previous evaluation's a_w,
//! publishes [`ExposureStatus`] as a `RideExposure` message on `/ride/exposure` (and so into
//! bags), and resets at the configured shift start ([`ShiftSchedule`]).

use serde::Serialize;

/// The reference duration of A(8), s.
pub const REFERENCE_DURATION_S: f64 = 8.0 * 3600.0;
/// ISO 2631-1 §7.2.3 health multiplying factor for the seated z axis.
pub const HEALTH_FACTOR_Z: f64 = 1.0;
/// Directive 2002/44/EC whole-body daily exposure action value, A(8), m/s².
pub const EU_ACTION_VALUE_M_PER_S2: f64 = 0.5;
/// Directive 2002/44/EC whole-body daily exposure limit value, A(8), m/s².
pub const EU_LIMIT_VALUE_M_PER_S2: f64 = 1.15;
/// ISO 2631-1 Fig. B.1 / eq. B.1 health guidance caution zone for 8 h, lower bound, m/s².
pub const HGCZ_LOWER_8H_M_PER_S2: f64 = 0.45;
/// ISO 2631-1 Fig. B.1 / eq. B.1 health guidance caution zone for 8 h, upper bound, m/s².
pub const HGCZ_UPPER_8H_M_PER_S2: f64 = 0.90;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExposureError {
    #[error("weighted acceleration must be finite and >= 0 m/s², got {0}")]
    Acceleration(f64),
    #[error("duration must be finite and >= 0 s, got {0}")]
    Duration(f64),
    #[error("dose (sum of a_w^2 T) must be finite and >= 0 (m/s^2)^2 s, got {0}")]
    Dose(f64),
    #[error(
        "exposure limits must satisfy 0 < caution lower < caution upper and 0 < action < limit"
    )]
    Limits,
    #[error("shift start `{0}` is not HH:MM (00:00-23:59)")]
    ShiftStart(String),
}

/// The thresholds A(8) is classified against (all m/s², 8 h values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExposureLimits {
    pub caution_lower: f64,
    pub caution_upper: f64,
    pub action_value: f64,
    pub limit_value: f64,
}

impl Default for ExposureLimits {
    fn default() -> Self {
        ExposureLimits {
            caution_lower: HGCZ_LOWER_8H_M_PER_S2,
            caution_upper: HGCZ_UPPER_8H_M_PER_S2,
            action_value: EU_ACTION_VALUE_M_PER_S2,
            limit_value: EU_LIMIT_VALUE_M_PER_S2,
        }
    }
}

impl ExposureLimits {
    pub fn validate(&self) -> Result<(), ExposureError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if ok(self.caution_lower)
            && ok(self.caution_upper)
            && ok(self.action_value)
            && ok(self.limit_value)
            && self.caution_lower < self.caution_upper
            && self.action_value < self.limit_value
        {
            Ok(())
        } else {
            Err(ExposureError::Limits)
        }
    }
}

/// ISO 2631-1 Annex B zone of A(8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthZone {
    /// Below the caution zone: health effects not clearly documented.
    BelowCaution = 0,
    /// In the zone: caution with respect to potential health risks.
    CautionZone = 1,
    /// Above the zone: health risks are likely.
    AboveCaution = 2,
}

impl HealthZone {
    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn label(self) -> &'static str {
        match self {
            HealthZone::BelowCaution => "below the health guidance caution zone",
            HealthZone::CautionZone => "in the health guidance caution zone",
            HealthZone::AboveCaution => "above the health guidance caution zone",
        }
    }
}

/// Directive 2002/44/EC level of A(8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EuLevel {
    /// Below the action value.
    BelowAction = 0,
    /// At or above the action value, below the limit value.
    ActionValueReached = 1,
    /// At or above the limit value.
    LimitValueReached = 2,
}

impl EuLevel {
    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn label(self) -> &'static str {
        match self {
            EuLevel::BelowAction => "below the EU action value",
            EuLevel::ActionValueReached => "EU action value reached",
            EuLevel::LimitValueReached => "EU limit value reached",
        }
    }
}

/// The zones of an A(8) value.
pub fn health_zone(a8: f64, limits: &ExposureLimits) -> HealthZone {
    if a8 < limits.caution_lower {
        HealthZone::BelowCaution
    } else if a8 <= limits.caution_upper {
        HealthZone::CautionZone
    } else {
        HealthZone::AboveCaution
    }
}

/// The Directive 2002/44/EC level of an A(8) value.
pub fn eu_level(a8: f64, limits: &ExposureLimits) -> EuLevel {
    if a8 >= limits.limit_value {
        EuLevel::LimitValueReached
    } else if a8 >= limits.action_value {
        EuLevel::ActionValueReached
    } else {
        EuLevel::BelowAction
    }
}

/// Energy-equivalent accumulator of the daily exposure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExposureMeter {
    /// Σ a_w,i²·T_i, (m/s²)²·s.
    dose: f64,
    /// Σ T_i, s.
    duration_s: f64,
    limits: ExposureLimits,
}

impl Default for ExposureMeter {
    fn default() -> Self {
        ExposureMeter {
            dose: 0.0,
            duration_s: 0.0,
            limits: ExposureLimits::default(),
        }
    }
}

/// A snapshot of the exposure, as published.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExposureStatus {
    /// Accumulated exposure time, s.
    pub duration_s: f64,
    /// Energy-equivalent weighted rms over the accumulated time, m/s².
    pub equivalent_rms: f64,
    /// A(8), m/s².
    pub a8: f64,
    pub health_zone: HealthZone,
    pub eu_level: EuLevel,
    /// Time until A(8) reaches the action value at the given a_w (0 if reached, None if never).
    pub time_to_action_s: Option<f64>,
    /// Time until A(8) reaches the limit value at the given a_w.
    pub time_to_limit_s: Option<f64>,
    pub limits: ExposureLimits,
}

impl ExposureMeter {
    pub fn new(limits: ExposureLimits) -> Result<ExposureMeter, ExposureError> {
        limits.validate()?;
        Ok(ExposureMeter {
            limits,
            ..ExposureMeter::default()
        })
    }

    /// A meter that already holds `dose` = Σ a_w,i²·T_i ((m/s²)²·s) over `duration_s`, e.g.
    /// rebuilt from a published A(8) (dose = A(8)²·8 h) to check the next value.
    pub fn with_dose(
        limits: ExposureLimits,
        dose: f64,
        duration_s: f64,
    ) -> Result<ExposureMeter, ExposureError> {
        if !(dose.is_finite() && dose >= 0.0) {
            return Err(ExposureError::Dose(dose));
        }
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(ExposureError::Duration(duration_s));
        }
        let mut meter = ExposureMeter::new(limits)?;
        meter.dose = dose;
        meter.duration_s = duration_s;
        Ok(meter)
    }

    pub fn limits(&self) -> &ExposureLimits {
        &self.limits
    }

    /// Σ a_w,i²·T_i, (m/s²)²·s.
    pub fn dose(&self) -> f64 {
        self.dose
    }

    /// Adds `duration_s` seconds at the health-weighted rms `a_w_m_per_s2` (k = 1, vertical).
    pub fn add(&mut self, a_w_m_per_s2: f64, duration_s: f64) -> Result<(), ExposureError> {
        if !(a_w_m_per_s2.is_finite() && a_w_m_per_s2 >= 0.0) {
            return Err(ExposureError::Acceleration(a_w_m_per_s2));
        }
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(ExposureError::Duration(duration_s));
        }
        let a = HEALTH_FACTOR_Z * a_w_m_per_s2;
        self.dose += a * a * duration_s;
        self.duration_s += duration_s;
        Ok(())
    }

    /// Accumulated exposure time, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// a_w,eq = √(Σ a²T / Σ T), m/s² (0 before any exposure).
    pub fn equivalent_rms(&self) -> f64 {
        if self.duration_s > 0.0 {
            (self.dose / self.duration_s).sqrt()
        } else {
            0.0
        }
    }

    /// A(8) = a_w,eq·√(T/8 h) = √(Σ a²T / 8 h), m/s².
    pub fn a8(&self) -> f64 {
        (self.dose / REFERENCE_DURATION_S).sqrt()
    }

    pub fn health_zone(&self) -> HealthZone {
        health_zone(self.a8(), &self.limits)
    }

    pub fn eu_level(&self) -> EuLevel {
        eu_level(self.a8(), &self.limits)
    }

    /// Seconds at `a_w_m_per_s2` until A(8) reaches `target_a8`: 0 if it already has, None if
    /// it never will (a_w = 0).
    pub fn time_to_reach(&self, target_a8: f64, a_w_m_per_s2: f64) -> Option<f64> {
        let needed = target_a8 * target_a8 * REFERENCE_DURATION_S - self.dose;
        if needed <= 0.0 {
            Some(0.0)
        } else if a_w_m_per_s2 > 0.0 {
            Some(needed / (a_w_m_per_s2 * a_w_m_per_s2))
        } else {
            None
        }
    }

    /// The state, with the times to the EU values at the current `a_w_m_per_s2`.
    pub fn status(&self, a_w_m_per_s2: f64) -> ExposureStatus {
        ExposureStatus {
            duration_s: self.duration_s,
            equivalent_rms: self.equivalent_rms(),
            a8: self.a8(),
            health_zone: self.health_zone(),
            eu_level: self.eu_level(),
            time_to_action_s: self.time_to_reach(self.limits.action_value, a_w_m_per_s2),
            time_to_limit_s: self.time_to_reach(self.limits.limit_value, a_w_m_per_s2),
            limits: self.limits,
        }
    }

    /// Starts a new exposure period.
    pub fn reset(&mut self) {
        self.dose = 0.0;
        self.duration_s = 0.0;
    }
}

const DAY_S: f64 = 86_400.0;

/// The daily shift start at which the exposure resets, as a local time of day.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShiftSchedule {
    /// Seconds after local midnight.
    pub start_s_of_day: f64,
    /// Local time minus UTC, s (e.g. −18 000 for UTC−5).
    pub utc_offset_s: f64,
}

impl ShiftSchedule {
    /// Parses `HH:MM` (local time).
    pub fn parse(hh_mm: &str, utc_offset_s: f64) -> Result<ShiftSchedule, ExposureError> {
        let bad = || ExposureError::ShiftStart(hh_mm.to_string());
        let (h, m) = hh_mm.trim().split_once(':').ok_or_else(bad)?;
        let h: u32 = h.parse().map_err(|_| bad())?;
        let m: u32 = m.parse().map_err(|_| bad())?;
        if h > 23 || m > 59 || !utc_offset_s.is_finite() {
            return Err(bad());
        }
        Ok(ShiftSchedule {
            start_s_of_day: f64::from(h * 3600 + m * 60),
            utc_offset_s,
        })
    }

    /// The number of the shift containing `unix_s` (days since the epoch, counted from the
    /// shift start).
    pub fn shift_of(&self, unix_s: f64) -> i64 {
        ((unix_s + self.utc_offset_s - self.start_s_of_day) / DAY_S).floor() as i64
    }

    /// Unix time at which shift `n` starts.
    pub fn start_of(&self, n: i64) -> f64 {
        n as f64 * DAY_S + self.start_s_of_day - self.utc_offset_s
    }
}

/// An [`ExposureMeter`] that resets itself at each shift start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShiftExposure {
    pub meter: ExposureMeter,
    pub schedule: ShiftSchedule,
    shift: Option<i64>,
}

impl ShiftExposure {
    pub fn new(meter: ExposureMeter, schedule: ShiftSchedule) -> ShiftExposure {
        ShiftExposure {
            meter,
            schedule,
            shift: None,
        }
    }

    /// Unix time of the start of the current period (the shift start, or None before data).
    pub fn period_start_unix_s(&self) -> Option<f64> {
        self.shift.map(|n| self.schedule.start_of(n))
    }

    /// Adds the interval that ends at `end_unix_s` and lasted `duration_s` at `a_w`. If a
    /// shift start falls inside the interval (or since the last one), the meter is reset and
    /// only the part after the shift start counts. Returns true when it reset.
    pub fn add_until(
        &mut self,
        end_unix_s: f64,
        a_w_m_per_s2: f64,
        duration_s: f64,
    ) -> Result<bool, ExposureError> {
        if !end_unix_s.is_finite() {
            return Err(ExposureError::Duration(end_unix_s));
        }
        let shift = self.schedule.shift_of(end_unix_s);
        let mut counted = duration_s;
        let reset = self.shift.is_some_and(|s| s != shift);
        if reset {
            self.meter.reset();
            let start = self.schedule.start_of(shift);
            counted = duration_s.min((end_unix_s - start).max(0.0));
        }
        self.meter.add(a_w_m_per_s2, counted)?;
        self.shift = Some(shift);
        Ok(reset)
    }
}
