//! What `ros2 param describe` says of each parameter: the rcl `ParameterDescriptor` of a
//! parameter of [`PARAMETERS`], with its description, type, range and whether it is read only.
//!
//! How it fits: the node's parameter services (`dds::parameters`) answer
//! `describe_parameters` with [`descriptor`]; the description is the parameter table's own
//! text and unit, the ranges come from the one table of ranges ([`ranges`]), and `read_only`
//! is [`Change::Startup`]. rcl ranges are closed, so a range open at its minimum (a rate that
//! must be positive) says so in `additional_constraints`.

use ros2_client::parameters::raw::{FloatingPointRange, IntegerRange, ParameterDescriptor};
use ros2_client::ParameterValue;

use crate::node_config::parameters::{spec_of, Change, ParamSpec};
use crate::node_config::ranges::{integer_range_of, range_of};

/// The descriptor of parameter `name` holding `value`; `None` for a name the node does not have.
pub fn descriptor(name: &str, value: &ParameterValue) -> Option<ParameterDescriptor> {
    let spec = spec_of(name)?;
    let range = range_of(name);
    let floating_point_range = range
        .map(|r| FloatingPointRange {
            from_value: r.min,
            to_value: r.max,
            step: 0.0,
        })
        .into_iter()
        .collect();
    let integer_range = integer_range_of(name)
        .map(|r| IntegerRange {
            from_value: r.min,
            to_value: r.max,
            step: 1,
        })
        .into_iter()
        .collect();
    let additional_constraints = match range {
        Some(r) if r.min_open => format!("must be above {}", r.min),
        _ => String::new(),
    };
    Some(ParameterDescriptor {
        name: name.to_string(),
        r#type: ParameterValue::to_parameter_type_raw(value),
        description: description(spec),
        additional_constraints,
        read_only: spec.change == Change::Startup,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    })
}

/// The table's text, with the unit and whether a set takes effect while the node runs.
fn description(spec: &ParamSpec) -> String {
    let unit = if spec.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", spec.unit)
    };
    let when = match spec.change {
        Change::Startup => "read at start-up only",
        Change::Runtime => "may be set while the node runs",
    };
    format!("{}{unit} ({when})", spec.doc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::node_config::parameters::PARAMETERS;

    #[test]
    fn every_parameter_has_a_description_and_its_type() {
        for p in PARAMETERS {
            let value = p.default.to_value();
            let d = descriptor(p.name, &value).unwrap_or_else(|| panic!("{}", p.name));
            assert_eq!(d.name, p.name);
            assert!(d.description.starts_with(p.doc), "{}", d.description);
            assert_eq!(d.r#type, ParameterValue::to_parameter_type_raw(&value));
            assert_ne!(d.r#type, 0, "{} has no type", p.name);
        }
        assert!(descriptor("no_such_parameter", &ParameterValue::Boolean(true)).is_none());
    }

    #[test]
    fn ranges_come_from_the_range_table() {
        let rate = descriptor("evaluation_rate_hz", &ParameterValue::Double(1.0)).unwrap();
        let r = &rate.floating_point_range[0];
        assert_eq!((r.from_value, r.to_value, r.step), (0.01, 1000.0, 0.0));
        assert!(rate.integer_range.is_empty());
        let k = descriptor("measured_harmonics", &ParameterValue::Integer(4)).unwrap();
        let r = &k.integer_range[0];
        assert_eq!((r.from_value, r.to_value, r.step), (1, 20, 1));
        assert!(k.floating_point_range.is_empty());
        // Open at 0: rcl's range cannot say so, the constraint text does.
        let caution = descriptor(
            "exposure_caution_lower_m_per_s2",
            &ParameterValue::Double(0.45),
        )
        .unwrap();
        assert_eq!(caution.additional_constraints, "must be above 0");
        let topic = descriptor("speed_topic", &ParameterValue::String("/x".into())).unwrap();
        assert!(topic.floating_point_range.is_empty() && topic.integer_range.is_empty());
    }

    #[test]
    fn docs_node_md_lists_exactly_the_live_parameters() {
        let doc = include_str!("../../docs/node.md");
        let para = doc
            .split("Live parameters (may be set while the node runs")
            .nth(1)
            .and_then(|rest| rest.split("\n\n").next())
            .expect("docs/node.md has the list of live parameters");
        let listed: Vec<&str> = para.split('`').skip(1).step_by(2).collect();
        let live: Vec<&str> = PARAMETERS
            .iter()
            .filter(|p| p.change == Change::Runtime)
            .map(|p| p.name)
            .collect();
        assert_eq!(listed, live);
    }

    #[test]
    fn start_up_parameters_are_read_only_and_the_live_ones_are_not() {
        let ro = |n: &str| {
            let spec = spec_of(n).unwrap();
            descriptor(n, &spec.default.to_value()).unwrap().read_only
        };
        for n in [
            "speed_topic",
            "config_path",
            "use_sim_time",
            "frame_id",
            "fleet.enabled",
            "fleet.keystore",
            "measured_window_s",
        ] {
            assert!(ro(n), "{n} should be read only");
        }
        for n in [
            "measured_margin",
            "measured_hold_s",
            "measured_harmonics",
            "imu_gap_limit_s",
            "evaluation_rate_hz",
            "stale_timeout_s",
            "resonance_margin",
            "exposure_caution_upper_m_per_s2",
            "exposure_shift_start",
        ] {
            assert!(!ro(n), "{n} should change at run time");
        }
    }
}
