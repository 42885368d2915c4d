"""ros_types (Cyclone DDS classes built from msg/*.msg via rosbags' parser) against rosbags'
own CDR codec. No DDS participant is created here."""

from __future__ import annotations

import math
import re

import pytest
import ros_types as rt

EXPECTED = {
    "ride_msgs/msg/RideAdvice",
    "ride_msgs/msg/RideExposure",
    "ride_msgs/msg/AxisRms",
    "ride_msgs/msg/Mode",
    "ride_msgs/msg/RideComfort",
    "ride_msgs/msg/RideModes",
    "ride_msgs/msg/RideRms",
    "ride_msgs/msg/RideMeasured",
    "ride_msgs/msg/RideComfortEn12299",
    "ride_msgs/msg/RideTyres",
    "ride_msgs/msg/RideTyre",
    "ride_msgs/msg/MeasuredAxis",
    "ride_msgs/msg/FleetSummary",
    "ride_msgs/msg/FleetCar",
    "std_msgs/msg/Header",
    "std_msgs/msg/Float64",
    "builtin_interfaces/msg/Time",
    "rosgraph_msgs/msg/Clock",
    "diagnostic_msgs/msg/DiagnosticArray",
    "diagnostic_msgs/msg/DiagnosticStatus",
    "diagnostic_msgs/msg/KeyValue",
    "sensor_msgs/msg/Imu",
    "geometry_msgs/msg/Quaternion",
    "geometry_msgs/msg/Vector3",
    "rcl_interfaces/msg/Log",
    "rcl_interfaces/msg/ParameterEvent",
    "rcl_interfaces/msg/Parameter",
    "rcl_interfaces/msg/ParameterValue",
    "rcl_interfaces/msg/ParameterDescriptor",
    "rcl_interfaces/msg/FloatingPointRange",
    "rcl_interfaces/msg/IntegerRange",
    "rcl_interfaces/msg/ListParametersResult",
    "rcl_interfaces/msg/SetParametersResult",
    "service_msgs/msg/ServiceEventInfo",
    "type_description_interfaces/msg/Field",
    "type_description_interfaces/msg/FieldType",
    "type_description_interfaces/msg/IndividualTypeDescription",
    "type_description_interfaces/msg/KeyValue",
    "type_description_interfaces/msg/TypeDescription",
    "type_description_interfaces/msg/TypeSource",
}

CDR_LE = bytes([0, 1, 0, 0])


def test_every_msg_file_has_a_type():
    assert set(rt.TYPES) == EXPECTED
    assert set(rt.MSG_FILES) == EXPECTED


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_dds_typename_and_field_order(name):
    cls = rt.TYPES[name]
    pkg, _, short = name.split("/")
    assert cls.__idl_typename__ == f"{pkg}::msg::dds_::{short}_"
    # Field names in .msg order, read with a deliberately naive regex (a third opinion); a
    # field may carry a default value after its name (Quaternion's `float64 w 1`).
    text = rt.MSG_FILES[name].read_text()
    names = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.match(r"^\S+\s+([a-z_][a-z0-9_]*)(\s+\S+)?\s*$", line)
        # A constant is `TYPE NAME=value` (`=` after the name; `string<=N` is a bounded type).
        if m and not re.match(r"^\S+\s+\w+\s*=", line):
            names.append(m.group(1))
    assert list(cls.__annotations__) == names


def test_constants_are_class_attributes():
    assert rt.RideComfort.NOT_UNCOMFORTABLE == 0
    assert rt.RideComfort.FAIRLY_UNCOMFORTABLE == 2
    assert rt.RideComfort.EXTREMELY_UNCOMFORTABLE == 5
    assert (rt.DiagnosticStatus.OK, rt.DiagnosticStatus.WARN) == (0, 1)
    assert (rt.DiagnosticStatus.ERROR, rt.DiagnosticStatus.STALE) == (2, 3)


def test_ride_comfort_cyclone_serialize_rosbags_deserialize():
    msg = rt.RideComfort(
        header=rt.Header(stamp=rt.Time(sec=1_797_144_604, nanosec=924_457_948), frame_id="op"),
        governing_weighted_rms=0.61234567890123,
        comfort_class=rt.RideComfort.FAIRLY_UNCOMFORTABLE,
        comfort_label="fairly uncomfortable",
        overlapping_labels=["a little uncomfortable", "fairly uncomfortable"],
        speed=16.666666666666668,
        load_fraction=1.25,
        wheel_frequency=5.5,
        stale_input=True,
    )
    data = msg.serialize(use_version_2=False)
    assert data[:4] == CDR_LE
    back = rt.typestore().deserialize_cdr(data, "ride_msgs/msg/RideComfort")
    assert back.header.stamp.sec == 1_797_144_604
    assert back.header.stamp.nanosec == 924_457_948
    assert back.header.frame_id == "op"
    assert back.governing_weighted_rms == 0.61234567890123
    assert back.comfort_class == 2
    assert back.comfort_label == "fairly uncomfortable"
    assert list(back.overlapping_labels) == ["a little uncomfortable", "fairly uncomfortable"]
    assert back.speed == 16.666666666666668
    assert back.load_fraction == 1.25
    assert back.wheel_frequency == 5.5
    assert back.stale_input is True
    assert rt.to_plain(back) == rt.to_plain(msg)


def test_non_finite_floats_survive():
    msg = rt.RideComfort(governing_weighted_rms=math.inf, speed=-0.0, load_fraction=math.nan)
    back = rt.typestore().deserialize_cdr(msg.serialize(use_version_2=False),
                                          "ride_msgs/msg/RideComfort")
    assert back.governing_weighted_rms == math.inf
    assert math.copysign(1.0, back.speed) == -1.0
    assert math.isnan(back.load_fraction)


@pytest.mark.parametrize("name", sorted(EXPECTED))
@pytest.mark.parametrize("seed", [1, 7])
def test_every_type_round_trips_both_ways_byte_identical(name, seed):
    cls = rt.TYPES[name]
    store = rt.typestore()
    msg = rt.example(cls, seed)
    data = msg.serialize(use_version_2=False)
    assert data[:4] == CDR_LE
    back = store.deserialize_cdr(data, name)
    assert rt.to_plain(back) == rt.to_plain(msg)
    assert store.serialize_cdr(back, name) == data
    assert cls.deserialize(data) == msg
    assert rt.from_plain(cls, rt.to_plain(msg)) == msg


def test_defaults_are_zero_values():
    m = rt.RideModes()
    assert m.header.stamp.sec == 0 and m.header.frame_id == "" and m.modes == []
    assert rt.to_plain(rt.typestore().deserialize_cdr(m.serialize(use_version_2=False),
                                                      "ride_msgs/msg/RideModes")) == rt.to_plain(m)
