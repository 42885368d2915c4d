//! Parameters set while the node runs: the engine's parts take the new settings at once, with
//! the start-up checks, all or nothing.
//!
//! How it fits: the node's parameter services (`dds::parameters`) hand each accepted
//! `set_parameters` / `set_parameters_atomically` request to [`Engine::set_parameters`], which
//! builds the new [`NodeSettings`] with [`NodeSettings::updated`] (the same checks as at
//! start-up, plus the model's speed limit), prepares every part that can refuse, and only then
//! commits them: the input rules (rates, thresholds, staleness), the advisor (a new sweep), the
//! dosimeter (the dose so far kept) and the meter's comparison. One INFO line names each change.

use ros2_client::ParameterValue;

use crate::engine::logging::site;
use crate::engine::Engine;
use crate::node_config::parameters::show;
use crate::node_config::settings::{NodeSettings, SettingsError};

impl Engine {
    /// Applies `changes` to the running engine, or refuses the whole set with the reason
    /// (nothing changed then).
    pub fn set_parameters(
        &mut self,
        changes: &[(String, ParameterValue)],
    ) -> Result<(), SettingsError> {
        let new = self.settings.updated(changes)?;
        new.check_against_model(self.evaluator.config().operation.max_speed_m_per_s)?;
        let refused = |name: &str, reason: String| SettingsError::Invalid {
            name: name.to_string(),
            value: show(new.values.get(name).unwrap_or(&ParameterValue::NotSet)),
            reason,
        };
        let dosimeter = self
            .dosimeter
            .with_settings(&new.exposure)
            .map_err(|e| refused("exposure_caution_lower_m_per_s2", e.to_string()))?;
        // The last part that can refuse; everything after it only assigns.
        self.measured
            .set_settings(new.measured)
            .map_err(|e| refused("imu_gap_limit_s", e.to_string()))?;
        // The same StreamConfig check as the line above: it passes when that one did.
        self.en12299
            .set_gap_limit(new.measured.gap_limit_s)
            .map_err(|e| refused("imu_gap_limit_s", e.to_string()))?;
        self.dosimeter = dosimeter;
        self.input.set_rules(new.timing, new.thresholds);
        self.advisor.set_settings(new.advice);
        let said = describe_changes(&self.settings, &new);
        self.settings = new;
        if !said.is_empty() {
            self.info(site!(), &format!("parameters set: {said}"));
        }
        Ok(())
    }

    /// The settings in force (parameter values included).
    pub fn settings(&self) -> &NodeSettings {
        &self.settings
    }
}

/// `name old → new` for every value that differs, in name order.
fn describe_changes(old: &NodeSettings, new: &NodeSettings) -> String {
    new.values
        .iter()
        .filter_map(|(name, value)| {
            let before = old.values.get(name)?;
            (before != value).then(|| format!("{name} {} → {}", show(before), show(value)))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
    use std::sync::{Arc, Mutex};

    use crate::engine::logging::NodeLog;
    use crate::engine::outputs::Fanout;
    use crate::evaluate::{Evaluator, OperatingPoint};
    use crate::params::Config;

    /// An engine on the default parameters, and the lines it logs.
    fn engine_with_log() -> (Engine, Arc<Mutex<Vec<String>>>) {
        let settings = NodeSettings::from_parameters(&BTreeMap::new(), false, str::to_string)
            .unwrap_or_else(|e| panic!("{e}"));
        let evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
        let initial = OperatingPoint {
            speed_m_per_s: 0.0,
            load_fraction: 1.0,
        };
        let (log, lines) = NodeLog::capturing("test");
        let engine = Engine::new(settings, evaluator, initial, log, Fanout::new()).expect("engine");
        (engine, lines)
    }

    fn set(engine: &mut Engine, name: &str, value: ParameterValue) -> Result<(), SettingsError> {
        engine.set_parameters(&[(name.to_string(), value)])
    }

    #[test]
    fn a_live_parameter_changes_at_once_and_is_logged_once() {
        let (mut engine, lines) = engine_with_log();
        set(&mut engine, "measured_margin", ParameterValue::Double(0.5)).unwrap();
        assert_eq!(engine.settings().measured.margin, 0.5);
        assert_eq!(
            engine.settings().values["measured_margin"],
            ParameterValue::Double(0.5)
        );
        let said: Vec<String> = lines.lock().unwrap().clone();
        let changes: Vec<&String> = said
            .iter()
            .filter(|l| l.contains("parameters set"))
            .collect();
        assert_eq!(changes.len(), 1, "{said:?}");
        assert!(
            changes[0].contains("measured_margin 0.25 → 0.5"),
            "{}",
            changes[0]
        );
        set(&mut engine, "stale_timeout_s", ParameterValue::Double(7.0)).unwrap();
        assert_eq!(engine.settings().timing.stale_timeout.as_secs_f64(), 7.0);
    }

    #[test]
    fn an_out_of_range_value_is_refused_with_its_range_and_nothing_changes() {
        let (mut engine, _) = engine_with_log();
        let before = engine.settings().clone();
        let e = set(&mut engine, "measured_margin", ParameterValue::Double(50.0)).unwrap_err();
        assert!(e.to_string().contains("within [0, 10]"), "{e}");
        assert_eq!(engine.settings(), &before);
        let e = set(
            &mut engine,
            "measured_harmonics",
            ParameterValue::Integer(21),
        )
        .unwrap_err();
        assert!(e.to_string().contains("must be 1 to 20"), "{e}");
        let e = set(
            &mut engine,
            "measured_harmonics",
            ParameterValue::Double(2.0),
        )
        .unwrap_err();
        assert!(e.to_string().contains("must be an integer"), "{e}");
        assert_eq!(engine.settings(), &before);
    }

    #[test]
    fn a_start_up_parameter_is_refused_with_the_reason() {
        let (mut engine, _) = engine_with_log();
        let e = set(
            &mut engine,
            "speed_topic",
            ParameterValue::String("/other".into()),
        )
        .unwrap_err();
        assert!(e.to_string().contains("read at start-up only"), "{e}");
        let e = set(&mut engine, "no_such", ParameterValue::Boolean(true)).unwrap_err();
        assert!(e.to_string().contains("unknown parameter"), "{e}");
    }

    #[test]
    fn a_set_is_all_or_nothing_including_the_rules_between_parameters() {
        let (mut engine, _) = engine_with_log();
        let before = engine.settings().clone();
        // The margin alone is fine; the rate below evaluation_rate_hz is not: neither changes.
        let e = engine
            .set_parameters(&[
                ("measured_margin".into(), ParameterValue::Double(1.0)),
                ("max_evaluation_rate_hz".into(), ParameterValue::Double(0.5)),
            ])
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("must be at least evaluation_rate_hz"),
            "{e}"
        );
        assert_eq!(engine.settings(), &before);
        // The model's top speed bounds the advice sweep (25 m/s for the MR-73).
        let e = set(
            &mut engine,
            "advice_max_speed_m_per_s",
            ParameterValue::Double(30.0),
        )
        .unwrap_err();
        assert!(e.to_string().contains("operation.max_speed_m_per_s"), "{e}");
        assert_eq!(engine.settings(), &before);
    }
}
