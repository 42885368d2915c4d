"""metro_ride_node in a real ROS 2 graph: rclpy (ROS 2 Kilted on rmw_fastrtps_cpp, the PyPI
wheels) sees it, feeds it and reads it the way ROS 2 tools and nodes do.

What only a real ROS 2 stack can check, and the Cyclone/Fast DDS peers of test_node_interop.py
cannot: rcl's graph (node names, enclaves, the node of each endpoint, type hashes read from the
endpoints' USER_DATA), rcl's QoS compatibility events, the generated Python types of ride_msgs
(built from msg/ by tests/interop/ros2/install.sh with colcon, as the README tells a ROS 2 user),
rcl_interfaces' parameter services as rclcpp serves them, type_description_interfaces'
GetTypeDescription, /rosout and /parameter_events as rcl writes them, and /clock. Expected
numbers come from the library through the CLI (`metro_ride rms/advise/modes --format json`) and
the expected type descriptions and hashes from the files rosidl generated; never from the node.

The node is started twice (module fixtures, each on a DDS domain of its own): ``main`` (fed
by rclpy: speed reliable, load best effort, a floor IMU at 200 Hz) and ``sim_time``
(``use_sim_time:=true`` with /clock from rclpy). Everything runs inside the lo-only network
namespace of conftest.py; rclpy's Fast DDS reads the loopback profile netns.sh exports.
Under CI (CI=true) a missing ROS 2 install is a failure; elsewhere the module is skipped with
the reason.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "ros2"))
import ros2_env  # noqa: E402

try:
    ros2_env.activate()
    MISSING = ""
except ros2_env.Ros2Missing as e:
    MISSING = str(e)
    if not os.environ.get("CI"):
        pytest.skip(f"no ROS 2 for rclpy: {e}", allow_module_level=True)

if not MISSING:
    import yaml
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rcl_interfaces.msg import Log, Parameter, ParameterEvent, ParameterType, ParameterValue
    from rcl_interfaces.srv import (DescribeParameters, GetParameters, ListParameters,
                                    SetParameters, SetParametersAtomically)
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64
    from type_description_interfaces.srv import GetTypeDescription

    from echo_yaml import message_to_yaml
    from procs import Proc
    from rclpy_peer import Inbox, RclpyPeer, qos

    RideAdvice = ros2_env.message_type("ride_msgs/msg/RideAdvice")
    RideComfort = ros2_env.message_type("ride_msgs/msg/RideComfort")
    RideComfortEn12299 = ros2_env.message_type("ride_msgs/msg/RideComfortEn12299")
    RideTyres = ros2_env.message_type("ride_msgs/msg/RideTyres")
    RideExposure = ros2_env.message_type("ride_msgs/msg/RideExposure")
    RideMeasured = ros2_env.message_type("ride_msgs/msg/RideMeasured")
    RideModes = ros2_env.message_type("ride_msgs/msg/RideModes")
    RideRms = ros2_env.message_type("ride_msgs/msg/RideRms")


@pytest.fixture(scope="module", autouse=True)
def _ros2_installed() -> None:
    """Under CI a missing ROS 2 install fails every test of this module, with the reason
    (elsewhere the module was skipped above)."""
    if MISSING:
        pytest.fail(f"ROS 2 is required under CI: {MISSING}", pytrace=False)


REPO = Path(__file__).resolve().parents[2]
PARAMS = REPO / "config" / "node.yaml"
NODE = "metro_ride"
#: DDS domains of the two node fixtures: above conftest's per-test range (20..199).
DOMAIN_MAIN, DOMAIN_SIM = 211, 212
SPEED, LOAD = 16.7, 0.8  # the operating point rclpy feeds, m/s and fraction
REL = 1e-9  # the library's numbers pass through CDR unchanged: only the JSON print rounds
GRAVITY = 9.80665
IMU_RATE_HZ = 200
#: The floor IMU rclpy publishes: gravity plus a 4 Hz vertical sine of this amplitude (m/s²),
#: about 2× the predicted worst-case weighted rms at the operating point: above the bound at
#: measured_margin 0, far below it at 10 (checked in the test, not assumed).
IMU_SINE_HZ, IMU_SINE_AMPLITUDE = 4.0, 2.0

#: Topics and types the node publishes and subscribes without use_sim_time (docs/node.md).
PUBLISHED = {
    "/ride/comfort": "ride_msgs/msg/RideComfort",
    "/ride/rms": "ride_msgs/msg/RideRms",
    "/ride/advice": "ride_msgs/msg/RideAdvice",
    "/ride/exposure": "ride_msgs/msg/RideExposure",
    "/ride/modes": "ride_msgs/msg/RideModes",
    "/ride/measured": "ride_msgs/msg/RideMeasured",
    "/ride/en12299": "ride_msgs/msg/RideComfortEn12299",
    "/ride/tyres": "ride_msgs/msg/RideTyres",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/rosout": "rcl_interfaces/msg/Log",
    "/parameter_events": "rcl_interfaces/msg/ParameterEvent",
}
SUBSCRIBED = {
    "/train/speed": "std_msgs/msg/Float64",
    "/train/load": "std_msgs/msg/Float64",
    "/ride/measured/imu": "sensor_msgs/msg/Imu",
    "/ride/measured/bogie_front/imu": "sensor_msgs/msg/Imu",
    "/ride/measured/bogie_rear/imu": "sensor_msgs/msg/Imu",
}
PARAMETER_SERVICES = {
    f"/{NODE}/{name}": f"rcl_interfaces/srv/{srv}" for name, srv in (
        ("describe_parameters", "DescribeParameters"),
        ("get_parameter_types", "GetParameterTypes"),
        ("get_parameters", "GetParameters"),
        ("list_parameters", "ListParameters"),
        ("set_parameters", "SetParameters"),
        ("set_parameters_atomically", "SetParametersAtomically"),
    )
}
#: docs/node.md "Topics and QoS": reliability and durability of each endpoint of the node
#: (the history depth is not part of DDS discovery data, so no remote peer can check it).
QOS: dict = {}
if not MISSING:
    RELIABLE, BEST_EFFORT = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
    VOLATILE, TRANSIENT_LOCAL = DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL
    QOS = {
        "/train/speed": (BEST_EFFORT, VOLATILE),
        "/train/load": (BEST_EFFORT, VOLATILE),
        "/ride/measured/imu": (BEST_EFFORT, VOLATILE),
        "/ride/measured/bogie_front/imu": (BEST_EFFORT, VOLATILE),
        "/ride/measured/bogie_rear/imu": (BEST_EFFORT, VOLATILE),
        "/ride/comfort": (RELIABLE, VOLATILE),
        "/ride/rms": (RELIABLE, VOLATILE),
        "/ride/advice": (RELIABLE, VOLATILE),
        "/ride/exposure": (RELIABLE, VOLATILE),
        "/ride/measured": (RELIABLE, VOLATILE),
        "/ride/en12299": (RELIABLE, VOLATILE),
        "/ride/tyres": (RELIABLE, VOLATILE),
        "/ride/modes": (RELIABLE, TRANSIENT_LOCAL),
        "/diagnostics": (RELIABLE, VOLATILE),
        "/rosout": (RELIABLE, TRANSIENT_LOCAL),
        # docs/node.md: ros2-client's own writer, transient local where rcl's
        # qos_profile_parameter_events is volatile (a volatile reader matches either).
        "/parameter_events": (RELIABLE, TRANSIENT_LOCAL),
    }
ROSOUT_LIFESPAN_NS = 10 * 10**9


# --- helpers ------------------------------------------------------------------------------

def close(a: float, b: float, rel: float = REL) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def stamp_ns(t: Time) -> int:
    return t.sec * 10**9 + t.nanosec


def node_argv(bin_dir: Path, *params: str) -> list:
    argv: list = [bin_dir / "metro_ride_node", "--ros-args", "--params-file", PARAMS]
    for p in params:
        argv += ["-p", p]
    return argv


def cli_json(bin_dir: Path, *args: str) -> Any:
    out = subprocess.run([bin_dir / "metro_ride", *args, "--format", "json"], check=True,
                         capture_output=True, text=True, timeout=60)
    return json.loads(out.stdout)


def at_point(msgs: list) -> list:
    """The messages evaluated at the operating point rclpy feeds."""
    return [m for m in msgs if m.speed == SPEED and m.load_fraction == LOAD]


def of_node(infos: list) -> list:
    return [i for i in infos if i.node_name == NODE and i.node_namespace == "/"]


def param_value(v: ParameterValue) -> Any:
    """The Python value of an rcl_interfaces ParameterValue."""
    return {
        ParameterType.PARAMETER_BOOL: lambda: v.bool_value,
        ParameterType.PARAMETER_INTEGER: lambda: v.integer_value,
        ParameterType.PARAMETER_DOUBLE: lambda: v.double_value,
        ParameterType.PARAMETER_STRING: lambda: v.string_value,
        ParameterType.PARAMETER_STRING_ARRAY: lambda: list(v.string_array_value),
        ParameterType.PARAMETER_NOT_SET: lambda: None,
    }[v.type]()


def double(name: str, value: float) -> Parameter:
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                     double_value=value))


def string(name: str, value: str) -> Parameter:
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                     string_value=value))


def fields_of(description: Any) -> list[dict]:
    """The fields of a type_description_interfaces IndividualTypeDescription as the generated
    JSON files write them."""
    return [{"name": f.name,
             "type": {"type_id": f.type.type_id, "capacity": f.type.capacity,
                      "string_capacity": f.type.string_capacity,
                      "nested_type_name": f.type.nested_type_name},
             "default_value": f.default_value} for f in description.fields]


# --- the node fed by rclpy ------------------------------------------------------------------

class Feeder(threading.Thread):
    """rclpy's inputs to the node: the floor IMU at 200 Hz (stamps on a 5 ms grid of the wall
    clock, best effort) and, five times a second, the speed (reliable publisher) and the load
    (best-effort publisher), until stopped."""

    def __init__(self, peer: RclpyPeer):
        super().__init__(name="rclpy-feeder", daemon=True)
        self.speed = peer.publisher("/train/speed", Float64, qos(reliable=True))
        self.load = peer.publisher("/train/load", Float64, qos(reliable=False))
        self.imu = peer.publisher("/ride/measured/imu", Imu, qos(reliable=False, depth=1000))
        self.stop = threading.Event()

    def run(self) -> None:
        period_ns = 10**9 // IMU_RATE_HZ
        t0 = (time.time_ns() // period_ns + 1) * period_ns
        i = 0
        while not self.stop.is_set():
            t = t0 + i * period_ns
            delay = (t - time.time_ns()) * 1e-9
            if delay > 0:
                time.sleep(delay)
            msg = Imu()
            msg.header.stamp = Time(sec=t // 10**9, nanosec=t % 10**9)
            msg.header.frame_id = "floor_imu"
            msg.orientation_covariance[0] = -1.0  # no orientation
            msg.linear_acceleration.z = GRAVITY + IMU_SINE_AMPLITUDE * math.sin(
                2 * math.pi * IMU_SINE_HZ * i / IMU_RATE_HZ)
            self.imu.publish(msg)
            if i % (IMU_RATE_HZ // 5) == 0:
                self.speed.publish(Float64(data=SPEED))
                self.load.publish(Float64(data=LOAD))
            i += 1


@dataclass
class Main:
    """The main fixture: the node, the rclpy peer and what it subscribed before the start."""

    peer: RclpyPeer
    node: Proc
    inbox: dict[str, Inbox]
    control: Inbox  # a deliberately incompatible subscription: the QoS events do fire

    def node_client(self, srv_type: Any, service: str) -> Any:
        """A client of the node's ``service`` (the node has been up for seconds by now)."""
        return self.peer.service(srv_type, f"/{NODE}/{service}", timeout=10.0)


@pytest.fixture(scope="module")
def main(bin_dir: Path):
    """rclpy subscribes every output (and /rosout, /parameter_events) and starts its feed, then
    the node starts (1 s measurement windows; measured_margin 10, which the set test lowers)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_MAIN))
    with RclpyPeer(DOMAIN_MAIN) as peer:
        inbox = {
            # rcl's own /rosout and /parameter_events subscription profiles.
            "/rosout": peer.subscribe("/rosout", Log, qos(transient_local=True, depth=1000)),
            "/parameter_events": peer.subscribe("/parameter_events", ParameterEvent,
                                                qos(depth=1000)),
            "/diagnostics": peer.subscribe("/diagnostics", DiagnosticArray, qos(depth=100)),
            "/ride/modes": peer.subscribe("/ride/modes", RideModes, qos(transient_local=True)),
        }
        for topic, msg_type in (("/ride/comfort", RideComfort), ("/ride/rms", RideRms),
                                ("/ride/advice", RideAdvice), ("/ride/exposure", RideExposure),
                                ("/ride/measured", RideMeasured),
                                ("/ride/en12299", RideComfortEn12299),
                                ("/ride/tyres", RideTyres)):
            inbox[topic] = peer.subscribe(topic, msg_type, qos(depth=100))
        # Transient local asks for more than the volatile writer offers: rcl must report it.
        control = peer.subscribe("/ride/comfort", RideComfort, qos(transient_local=True))
        feeder = Feeder(peer)
        feeder.start()
        argv = node_argv(bin_dir, "evaluation_rate_hz:=4.0", "measured_window_s:=1.0",
                         "measured_margin:=10.0")
        try:
            with Proc(argv, lifetime=300, env=env) as node:
                peer.wait_graph(lambda: (NODE, "/") in peer.node.get_node_names_and_namespaces(),
                                timeout=30, what=f"node /{NODE}")
                yield Main(peer=peer, node=node, inbox=inbox, control=control)
        finally:
            feeder.stop.set()
            feeder.join(timeout=5)


@pytest.fixture(scope="module")
def lib(bin_dir: Path) -> dict:
    """The library's values at the fed operating point (the CLI, no DDS)."""
    load = ("--load", repr(LOAD))
    # `advise` takes km/h only (the README says --speed-m-per-s works everywhere; it does
    # not there); 16.7 × 3.6 / 3.6 is 16.7 again in binary64, so the point is the same.
    assert SPEED * 3.6 / 3.6 == SPEED
    return {
        "rms": cli_json(bin_dir, "rms", "--speed-m-per-s", repr(SPEED), *load),
        "advise": cli_json(bin_dir, "advise", "--speed-kmh", repr(SPEED * 3.6), *load),
        "modes": cli_json(bin_dir, "modes", "--load", repr(LOAD)),
    }


def steady(main: Main, topic: str, count: int = 1, timeout: float = 30.0) -> list:
    """``count`` messages of ``topic`` at the fed operating point."""
    got = main.inbox[topic].wait_for(lambda msgs: len(at_point(msgs)) >= count, timeout=timeout)
    return at_point(got)


# --- 1. the graph ---------------------------------------------------------------------------

def test_rcl_graph_shows_the_node_with_every_topic_and_its_type(main: Main):
    """rcl maps every endpoint to /metro_ride (ros_discovery_info) with its ROS type name:
    exactly the documented topics, publishers and subscriptions, and the parameter services."""
    peer = main.peer.node

    def pubs():
        got = dict(peer.get_publisher_names_and_types_by_node(NODE, "/"))
        return got if set(PUBLISHED) <= set(got) else None

    got_pubs = main.peer.wait_graph(pubs, timeout=20, what="the node's publishers")
    assert {t: list(types) for t, types in got_pubs.items()} == \
        {t: [ty] for t, ty in PUBLISHED.items()}
    subs = dict(peer.get_subscriber_names_and_types_by_node(NODE, "/"))
    assert {t: list(types) for t, types in subs.items()} == \
        {t: [ty] for t, ty in SUBSCRIBED.items()}
    services = dict(peer.get_service_names_and_types_by_node(NODE, "/"))
    for name, srv in PARAMETER_SERVICES.items():
        assert services.get(name) == [srv], (name, services)


def test_endpoint_qos_as_documented_and_no_incompatible_qos_events(main: Main):
    """rclpy's get_*_info_by_topic reads each endpoint's QoS from discovery: reliability and
    durability as docs/node.md's table says, /rosout with rcl's 10 s lifespan. rclpy's
    subscriptions (rclcpp's defaults; transient local for the latched ones) and publishers
    report no incompatible QoS, while a transient-local reader of the volatile /ride/comfort
    does (so the check can see one)."""
    peer = main.peer.node
    steady(main, "/ride/comfort")
    wrong = []
    for topic, (reliability, durability) in QOS.items():
        if topic in PUBLISHED:
            infos = of_node(peer.get_publishers_info_by_topic(topic))
        else:
            infos = of_node(peer.get_subscriptions_info_by_topic(topic))
        assert len(infos) == 1, (topic, infos)
        q = infos[0].qos_profile
        if (q.reliability, q.durability) != (reliability, durability):
            wrong.append(f"{topic}: {q.reliability.name}/{q.durability.name}, documented "
                         f"{reliability.name}/{durability.name}")
        if topic == "/rosout" and q.lifespan.nanoseconds != ROSOUT_LIFESPAN_NS:
            wrong.append(f"/rosout lifespan {q.lifespan.nanoseconds} ns, documented 10 s")
    main.control.wait_for(lambda _: bool(main.control.incompatible), timeout=10)
    events = {t: len(i.incompatible) for t, i in main.inbox.items() if i.incompatible}
    events.update({t: len(e) for t, e in main.peer.incompatible.items() if e})
    wrong += [f"{t}: {n} incompatible QoS event(s) on rclpy's endpoint" for t, n in events.items()]
    assert not wrong, "\n".join(wrong)


# --- 2. values through the generated types --------------------------------------------------

def test_outputs_decoded_by_the_generated_types_equal_the_library(main: Main, lib: dict):
    """Speed from a reliable and load from a best-effort rclpy publisher reach the node; every
    output, decoded by ride_msgs' generated Python classes, holds the library's values at that
    operating point."""
    rms = lib["rms"]
    c = steady(main, "/ride/comfort")[-1]
    assert isinstance(c, RideComfort)
    assert close(c.governing_weighted_rms, rms["point_vibration_total_value_m_per_s2"])
    assert close(c.worst_case_governing_weighted_rms,
                 rms["point_vibration_total_value_worst_case_m_per_s2"])
    assert close(c.wheel_frequency, rms["wheel_frequency_hz"])
    assert c.comfort_label == rms["comfort"]["class"].replace("_", " ")
    assert c.worst_case_comfort_label == rms["worst_case_comfort"]["class"].replace("_", " ")
    assert c.header.frame_id == "operator_floor" and not c.stale_input

    r = steady(main, "/ride/rms")[-1]
    for axis in ("vertical", "roll", "pitch"):
        for kind in ("overall", "weighted", "band"):
            for part in ("track", "wheel", "total", "wheel_worst_case", "total_worst_case"):
                ours = getattr(getattr(r, axis), f"{kind}_{part}")
                assert close(ours, rms[axis][kind][part]), (axis, kind, part, ours)
    assert close(r.point_vibration_total_value, rms["point_vibration_total_value_m_per_s2"])
    # One evaluation's comfort, rms, advice and exposure carry one stamp (docs/node.md).
    same = stamp_ns(c.header.stamp)
    for topic in ("/ride/rms", "/ride/advice", "/ride/exposure"):
        main.inbox[topic].wait_for(
            lambda msgs: any(stamp_ns(m.header.stamp) == same for m in msgs), timeout=5)

    a = main.inbox["/ride/advice"].wait_for(
        lambda msgs: any(m.load_fraction == LOAD and m.current_speed == SPEED for m in msgs))
    a = [m for m in a if m.load_fraction == LOAD and m.current_speed == SPEED][-1]
    adv = lib["advise"]
    assert close(a.range_min_speed, adv["settings"]["from_m_per_s"])
    assert close(a.range_max_speed, adv["settings"]["to_m_per_s"])
    assert close(a.band_tolerance, adv["settings"]["band_tolerance"])
    assert close(a.band_min_speed, adv["band_min_m_per_s"])
    assert close(a.band_max_speed, adv["band_max_m_per_s"])
    assert close(a.best_speed, adv["best"]["speed_m_per_s"])
    assert close(a.predicted_weighted_rms_best, adv["best"]["weighted_vertical_rms"])
    assert close(a.predicted_weighted_rms_band_max, adv["band_max_rms"])
    assert a.band_warning_free == adv["warning_free"]
    assert close(a.predicted_weighted_rms_now, adv["now"]["weighted_vertical_rms"])
    assert close(a.wheel_frequency, adv["now"]["wheel_frequency_hz"])
    assert a.in_band == adv["now"]["in_band"]
    assert a.resonance_warning == (adv["now"]["resonance"] is not None)

    e = main.inbox["/ride/exposure"].wait_for(
        lambda msgs: any(close(m.current_weighted_rms, rms["vertical"]["weighted"]["total"])
                         for m in msgs))
    assert e[-1].axes.startswith("z")

    modes = main.inbox["/ride/modes"].wait_for(
        lambda msgs: any(m.load_fraction == LOAD for m in msgs))
    m = [m for m in modes if m.load_fraction == LOAD][-1]
    lib_modes = lib["modes"]["modes"]
    assert len(m.modes) == len(lib_modes) == 23
    for ours, theirs in zip(m.modes, lib_modes):
        assert ours.label == theirs["label"], (ours, theirs)
        assert close(ours.natural_frequency, theirs["natural_frequency_hz"]), (ours, theirs)
        assert close(ours.damped_frequency, theirs["damped_frequency_hz"]), (ours, theirs)
        assert close(ours.damping_ratio, theirs["damping_ratio"]), (ours, theirs)

    # A floor IMU window measured wholly at the steady point: its prediction is the library's
    # (every evaluation in it at the same point), and the meter ran at rclpy's 200 Hz stamps.
    after = time.time() + 2.0
    got = main.inbox["/ride/measured"].wait_for(
        lambda msgs: any(stamp_ns(x.header.stamp) > after * 1e9 for x in msgs), timeout=20)
    w = [x for x in got if stamp_ns(x.header.stamp) > after * 1e9][-1]
    assert abs(w.sample_rate - IMU_RATE_HZ) < 0.01, w.sample_rate
    assert abs(w.window_duration - 1.0) < 0.011, w.window_duration
    assert close(w.vertical.predicted_weighted_rms, rms["vertical"]["weighted"]["total"])
    assert close(w.vertical.predicted_worst_case_weighted_rms,
                 rms["vertical"]["weighted"]["total_worst_case"])
    assert close(w.wheel_frequency, rms["wheel_frequency_hz"])


def analog_wb(f_hz: float) -> float:
    """|Wb(f)| of ISO 8041-1 (Table 3: f1 = 0.4, f2 = 100, f3 = f4 = 16 Hz, Q4 = 0.55,
    f5 = 2.5 Hz, Q5 = 0.9, f6 = 4 Hz, Q6 = 0.95, K = 1.024), written here from the standard so
    the node's digital Wb is checked against another implementation (0.3853 at 1 Hz, the
    standard's design value)."""
    s = 2j * math.pi * f_hz
    w1, w2, w3, w5, w6 = (2 * math.pi * f for f in (0.4, 100.0, 16.0, 2.5, 4.0))
    q1 = 1 / math.sqrt(2)
    high = s * s / (s * s + w1 * s / q1 + w1 * w1)
    low = w2 * w2 / (s * s + w2 * s / q1 + w2 * w2)
    transition = (1 + s / w3) / (1 + s / (0.55 * w3) + (s / w3) ** 2)
    step = (s * s + s * w5 / 0.9 + w5 * w5) / (s * s + s * w6 / 0.95 + w6 * w6)
    return abs(1.024 * high * low * transition * step)


def test_en12299_comfort_decodes_with_the_tone_s_wb_rms(main: Main):
    """/ride/en12299 decodes as the generated RideComfortEn12299: a reading a second on the
    IMU's clock, C_Cz of rclpy's 4 Hz sine = A/sqrt(2)·|Wb(4 Hz)| within 1 % (the digital Wb at
    200 Hz is far inside its 4 % bound at 4 Hz; a dropped best-effort sample only leaves the
    rms over the others); x and y, sent as 0 with variance 0 (measured), read 0; no zone in the
    test's minutes; the vertical predicted, x and y not in the model."""
    assert abs(analog_wb(1.0) - 0.3853) < 1e-4
    got = main.inbox["/ride/en12299"].wait_for(lambda msgs: len(msgs) >= 8, timeout=30)
    last = got[-4:]
    stamps = [stamp_ns(m.header.stamp) for m in last]
    assert all(abs((b - a) - 10**9) < 10**6 for a, b in zip(stamps, stamps[1:])), stamps
    want = IMU_SINE_AMPLITUDE / math.sqrt(2) * analog_wb(IMU_SINE_HZ)
    for m in last:
        assert m.c_cz_present and abs(m.c_cz / want - 1) < 1e-2, (m.c_cz, want)
        assert m.c_cx_present and m.c_cy_present and m.c_cx == 0.0 and m.c_cy == 0.0, m
        assert m.zone_status == RideComfortEn12299.ZONE_NONE_YET and math.isnan(m.n_mv), m
        assert m.predicted_z_status == RideComfortEn12299.PREDICTION_GIVEN, m
        assert m.predicted_c_cz > 0 and m.predicted_a_zp95 > m.predicted_c_cz, m
        assert m.predicted_x_status == RideComfortEn12299.PREDICTION_NOT_IN_MODEL, m
        assert m.predicted_y_status == RideComfortEn12299.PREDICTION_NOT_IN_MODEL, m


# --- 3. diagnostics, rosout, parameter events -----------------------------------------------

def test_diagnostics_rosout_and_parameter_events_as_rcl_types(main: Main):
    """/diagnostics decodes as diagnostic_msgs with the node's status at the fed point,
    /rosout as rcl_interfaces/Log records named after the node, and a parameter change as one
    rcl_interfaces/ParameterEvent from /metro_ride (measured_hold_s: no other test reads it)."""
    diags = main.inbox["/diagnostics"].wait_for(lambda msgs: any(
        st.name == f"{NODE}: ride comfort" and dict((kv.key, kv.value) for kv in st.values)
        .get("speed_m_per_s") not in (None, "0", "0.0") for d in msgs for st in d.status))
    st = [st for d in diags for st in d.status if st.name == f"{NODE}: ride comfort"][-1]
    values = {kv.key: kv.value for kv in st.values}
    assert st.hardware_id == "MR-73"
    assert st.level == DiagnosticStatus.OK, (st.level, st.message)
    assert float(values["speed_m_per_s"]) == SPEED, values
    assert float(values["load_fraction"]) == LOAD, values

    logs = main.inbox["/rosout"].wait_for(lambda msgs: len(msgs) >= 3)
    assert all(x.name == NODE for x in logs), {x.name for x in logs}
    assert {x.level for x in logs} <= {Log.DEBUG, Log.INFO, Log.WARN, Log.ERROR, Log.FATAL}
    assert any(x.level == Log.INFO for x in logs)
    assert all(stamp_ns(x.stamp) > 0 for x in logs)

    # rcl announces declarations and changes on /parameter_events (volatile: the start-up
    # declarations are gone before any reader matches, as with rclcpp), so make a change.
    setp = main.node_client(SetParameters, "set_parameters")
    t = time.time()
    res = main.peer.call(setp, SetParameters.Request(
        parameters=[double("measured_hold_s", 31.0)]), timeout=5).results
    assert [r.successful for r in res] == [True], [r.reason for r in res]
    events = main.inbox["/parameter_events"].wait_for(lambda msgs: any(
        p.name == "measured_hold_s" for ev in msgs for p in ev.changed_parameters), timeout=5)
    ev = [ev for ev in events if any(p.name == "measured_hold_s" for p in ev.changed_parameters)]
    assert len(ev) == 1, ev
    assert ev[0].node == f"/{NODE}"
    assert [(p.name, param_value(p.value)) for p in ev[0].changed_parameters] == \
        [("measured_hold_s", 31.0)]
    assert not ev[0].new_parameters and not ev[0].deleted_parameters
    assert abs(stamp_ns(ev[0].stamp) * 1e-9 - t) < 5.0, ev[0].stamp


# --- 5. ros2 topic echo ---------------------------------------------------------------------

def test_ride_comfort_as_ros2_topic_echo_prints_it(main: Main, lib: dict):
    """A received RideComfort printed as YAML the way `ros2 topic echo` does (echo_yaml.py:
    message_to_yaml's rules) parses back to the definition's fields, in order, with the
    library's numbers bit for bit."""
    c = steady(main, "/ride/comfort")[-1]
    text = message_to_yaml(c)
    doc = yaml.safe_load(text)
    definition = [line.split()[1] for line in
                  (REPO / "msg" / "msg" / "RideComfort.msg").read_text().splitlines()
                  if line.strip() and not line.lstrip().startswith("#") and "=" not in line]
    assert list(doc) == definition, text
    assert list(doc["header"]) == ["stamp", "frame_id"]
    assert list(doc["header"]["stamp"]) == ["sec", "nanosec"]
    assert doc["header"]["stamp"] == {"sec": c.header.stamp.sec,
                                      "nanosec": c.header.stamp.nanosec}
    rms = lib["rms"]
    assert doc["governing_weighted_rms"] == c.governing_weighted_rms
    assert close(doc["governing_weighted_rms"], rms["point_vibration_total_value_m_per_s2"])
    assert doc["speed"] == SPEED and doc["load_fraction"] == LOAD
    assert doc["comfort_label"] == rms["comfort"]["class"].replace("_", " ")
    assert doc["overlapping_labels"] == list(c.overlapping_labels) and doc["overlapping_labels"]
    assert doc["stale_input"] is False
    assert f"speed: {SPEED!r}\n" in text


# --- 6a. type hashes ------------------------------------------------------------------------

def test_every_endpoint_announces_the_type_hash_rosidl_computes(main: Main):
    """rcl reads each endpoint's RIHS01 type hash from its USER_DATA (``typehash=...;``): for
    every topic of the node it must be version 1 and equal the hash rosidl generated for that
    type (share/<pkg>/msg/<Type>.json); rclpy's own endpoints of the same types agree with the
    files, so the files are the right oracle."""
    peer = main.peer.node
    steady(main, "/ride/comfort")
    wrong, checked = [], 0
    for topics, info_of in ((PUBLISHED, peer.get_publishers_info_by_topic),
                            (SUBSCRIBED, peer.get_subscriptions_info_by_topic)):
        for topic, type_name in topics.items():
            expected = ros2_env.type_hash_string(type_name)
            infos = info_of(topic)
            for info in of_node(infos):
                checked += 1
                h = info.topic_type_hash
                if h.version != 1 or str(h) != expected:
                    wrong.append(f"{topic} ({type_name}): {h} (version {h.version}), "
                                 f"rosidl: {expected}")
    # rclpy's endpoints of the same types: the oracle agrees with rcl's own type support.
    for info in peer.get_subscriptions_info_by_topic("/ride/comfort") + \
            peer.get_publishers_info_by_topic("/train/speed"):
        if info.node_name == main.peer.node_name:
            assert str(info.topic_type_hash) == ros2_env.type_hash_string(info.topic_type)
    assert checked == len(PUBLISHED) + len(SUBSCRIBED)
    assert not wrong, "\n".join(wrong)


# --- 6b. GetTypeDescription -----------------------------------------------------------------

def type_description_problems(main: Main, client: Any, rcl: Any, type_name: str) -> list[str]:
    """What the node's get_type_description answer for ``type_name`` (asked by name and its
    RIHS01 hash, with sources) gets wrong against rosidl's description file, and, for
    ride_msgs, against the source text rcl serves (``rcl``: the rclpy node's own service)."""
    want = ros2_env.type_description_file(type_name)["type_description_msg"]
    req = GetTypeDescription.Request(type_name=type_name,
                                     type_hash=ros2_env.type_hash_string(type_name),
                                     include_type_sources=True)
    got = main.peer.call(client, req, timeout=5)
    if not got.successful:
        return [f"{type_name}: refused: {got.failure_reason!r}"]
    wrong = []
    td = got.type_description
    if td.type_description.type_name != type_name:
        wrong.append(f"{type_name}: described as {td.type_description.type_name}")
    if fields_of(td.type_description) != want["type_description"]["fields"]:
        wrong.append(f"{type_name}: fields differ from rosidl's")
    refs = {r.type_name: fields_of(r) for r in td.referenced_type_descriptions}
    want_refs = {r["type_name"]: r["fields"] for r in want["referenced_type_descriptions"]}
    if refs != want_refs:
        wrong.append(f"{type_name}: referenced types {sorted(refs)}, rosidl "
                     f"{sorted(want_refs)} (or their fields differ)")
    own = [s for s in got.type_sources if s.type_name == type_name]
    if not own or not own[0].raw_file_contents or not own[0].encoding:
        wrong.append(f"{type_name}: no source of its own in {len(got.type_sources)} "
                     "type_sources")
    elif type_name.startswith("ride_msgs/"):
        theirs = main.peer.call(rcl, req, timeout=5)
        assert theirs.successful, (type_name, theirs.failure_reason)  # the oracle
        ref = [s for s in theirs.type_sources if s.type_name == type_name][0]
        ours_src, rcl_src = own[0].raw_file_contents, ref.raw_file_contents
        if (own[0].encoding, ours_src) != (ref.encoding, rcl_src):
            how = ("only at the end: ...{!r} against rcl's ...{!r}".format(
                ours_src[-12:], rcl_src[-12:]) if ours_src.strip() == rcl_src.strip()
                else f"{len(ours_src)} against rcl's {len(rcl_src)} characters")
            wrong.append(f"{type_name}: source ({own[0].encoding!r}) differs from rcl's "
                         f"({ref.encoding!r}) {how}")
    return wrong


def test_get_type_description_describes_every_topic_type_of_the_node(main: Main):
    """/metro_ride/get_type_description answers for every message type of the node's topics
    with the description rosidl generated: the type's own fields and every referenced type's;
    with include_type_sources, a definition of its own (for ride_msgs exactly the text rcl
    serves: rclpy's node, which uses the same types, is asked the same). An unknown type is
    refused (successful False with a reason), as rcl refuses it."""
    client = main.node_client(GetTypeDescription, "get_type_description")
    rcl = main.peer.service(GetTypeDescription, f"/{main.peer.node_name}/get_type_description")
    types = sorted(set(PUBLISHED.values()) | set(SUBSCRIBED.values()))
    wrong = [w for t in types for w in type_description_problems(main, client, rcl, t)]
    assert not wrong, "\n".join(wrong)

    unknown = main.peer.call(client, GetTypeDescription.Request(
        type_name="ride_msgs/msg/NoSuchType", type_hash="RIHS01_" + "0" * 64,
        include_type_sources=True), timeout=5)
    assert not unknown.successful and unknown.failure_reason


def test_get_type_description_describes_the_service_types_of_the_node(main: Main):
    """rcl's type description service also knows the types of a node's services (rclpy's node
    answers for its rcl_interfaces/srv/* and GetTypeDescription itself); so must the node,
    for every service type rcl's graph shows for it."""
    client = main.node_client(GetTypeDescription, "get_type_description")
    rcl = main.peer.service(GetTypeDescription, f"/{main.peer.node_name}/get_type_description")
    services = main.peer.node.get_service_names_and_types_by_node(NODE, "/")
    types = sorted({t for _, ts in services for t in ts})
    assert set(PARAMETER_SERVICES.values()) <= set(types), types
    wrong = [w for t in types for w in type_description_problems(main, client, rcl, t)]
    assert not wrong, "\n".join(wrong)


# --- 6c. parameter descriptors --------------------------------------------------------------

FLOAT_RANGES = {"evaluation_rate_hz": (0.01, 1000.0), "measured_margin": (0.0, 10.0),
                "stale_timeout_s": (0.01, 3600.0)}
INTEGER_RANGES = {"measured_harmonics": (1, 20), "resonance_harmonics": (1, 20)}
READ_ONLY = ("speed_topic", "config_path", "use_sim_time", "fleet.enabled", "frame_id")
WRITABLE = ("measured_margin", "evaluation_rate_hz", "stale_timeout_s")


def all_parameters(main: Main) -> dict[str, Any]:
    names = main.peer.call(main.node_client(ListParameters, "list_parameters"),
                           ListParameters.Request(), timeout=5).result.names
    values = main.peer.call(main.node_client(GetParameters, "get_parameters"),
                            GetParameters.Request(names=list(names)), timeout=5).values
    return dict(zip(names, values))


def test_describe_parameters_like_rclcpp(main: Main):
    """describe_parameters for every listed parameter: its own name, a real description, the
    type of its value; the documented ranges as floating_point_range / integer_range; and
    read_only where a set cannot take effect while the node runs."""
    params = all_parameters(main)
    assert len(params) >= 40 and "measured_margin" in params, sorted(params)
    got = main.peer.call(main.node_client(DescribeParameters, "describe_parameters"),
                         DescribeParameters.Request(names=list(params)), timeout=5).descriptors
    assert [d.name for d in got] == list(params)
    wrong = []
    for d in got:
        value_type = params[d.name].type
        if not d.description or d.description == "(description missing, not implemented)":
            wrong.append(f"{d.name}: description {d.description!r}")
        if d.type != value_type or d.type == ParameterType.PARAMETER_NOT_SET:
            wrong.append(f"{d.name}: type {d.type}, its value's {value_type}")
    desc = {d.name: d for d in got}
    for name, (lo, hi) in FLOAT_RANGES.items():
        r = desc[name].floating_point_range
        if [(x.from_value, x.to_value) for x in r] != [(lo, hi)]:
            wrong.append(f"{name}: floating_point_range "
                         f"{[(x.from_value, x.to_value) for x in r]}, documented [{lo}, {hi}]")
    for name, (lo, hi) in INTEGER_RANGES.items():
        r = desc[name].integer_range
        if [(x.from_value, x.to_value) for x in r] != [(lo, hi)]:
            wrong.append(f"{name}: integer_range {[(x.from_value, x.to_value) for x in r]}, "
                         f"documented [{lo}, {hi}]")
    wrong += [f"{n}: read_only False" for n in READ_ONLY if not desc[n].read_only]
    wrong += [f"{n}: read_only True" for n in WRITABLE if desc[n].read_only]
    assert not wrong, "\n".join(wrong)


# --- 6d. setting parameters -----------------------------------------------------------------

def margin_events(main: Main) -> list[float]:
    """measured_margin values announced as changed on /parameter_events by the node."""
    return [param_value(p.value) for ev in main.inbox["/parameter_events"].messages()
            if ev.node == f"/{NODE}" for p in ev.changed_parameters if p.name == "measured_margin"]


def windows_after(main: Main, t_set: float, count: int = 2) -> list:
    """``count`` /ride/measured windows wholly measured after wall time ``t_set`` (the IMU
    stamps are wall time)."""
    first = (t_set + 1.2) * 1e9  # a 1 s window ends at its last sample
    got = main.inbox["/ride/measured"].wait_for(
        lambda msgs: sum(stamp_ns(m.header.stamp) > first for m in msgs) >= count, timeout=15)
    return [m for m in got if stamp_ns(m.header.stamp) > first][:count]


def test_set_parameters_takes_effect_refuses_what_it_must_and_is_announced(main: Main):
    """measured_margin set from rclpy changes the next windows' verdicts (the IMU's a_w is
    between 1× and 11× the predicted worst case: above the bound at margin 0, within it at 10);
    an out-of-range value and a read-only parameter are refused with the reason, and an atomic
    set with one bad value changes nothing; each accepted change is announced once on
    /parameter_events."""
    setp = main.node_client(SetParameters, "set_parameters")
    atomic = main.node_client(SetParametersAtomically, "set_parameters_atomically")
    getp = main.node_client(GetParameters, "get_parameters")

    def get(*names: str) -> list:
        values = main.peer.call(getp, GetParameters.Request(names=list(names)), timeout=5).values
        return [param_value(v) for v in values]

    assert get("measured_margin") == [10.0]  # the start-up value
    before = windows_after(main, time.time() - 1.2, count=1)[0]
    ratio = before.vertical.weighted_rms / before.vertical.predicted_worst_case_weighted_rms
    assert 1.2 < ratio < 10.0, f"precondition: IMU a_w / worst case = {ratio}"
    assert not before.vertical.above_bound and before.status == RideMeasured.STATUS_OK, \
        before.status_text

    t = time.time()
    res = main.peer.call(setp, SetParameters.Request(parameters=[double("measured_margin", 0.0)]),
                         timeout=5).results
    assert [r.successful for r in res] == [True], [r.reason for r in res]
    assert get("measured_margin") == [0.0]
    for w in windows_after(main, t):
        assert w.vertical.above_bound, w
        assert w.status == RideMeasured.STATUS_ABOVE_BOUND, w.status_text

    bad = main.peer.call(setp, SetParameters.Request(
        parameters=[double("measured_margin", 50.0)]), timeout=5).results[0]
    assert not bad.successful
    assert re.search(r"\[\s*0(\.0*)?\s*,\s*10(\.0*)?\s*\]", bad.reason), bad.reason
    assert get("measured_margin") == [0.0]

    ro = main.peer.call(setp, SetParameters.Request(parameters=[string("frame_id", "elsewhere")]),
                        timeout=5).results[0]
    assert not ro.successful and "frame_id" in ro.reason, ro.reason
    assert get("frame_id") == ["operator_floor"]

    both = main.peer.call(atomic, SetParametersAtomically.Request(parameters=[
        double("measured_margin", 1.0), double("stale_timeout_s", 1e6)]), timeout=5).result
    assert not both.successful and both.reason
    assert get("measured_margin", "stale_timeout_s") == [0.0, 3.0]

    t = time.time()
    res = main.peer.call(setp, SetParameters.Request(
        parameters=[double("measured_margin", 10.0)]), timeout=5).results
    assert [r.successful for r in res] == [True], [r.reason for r in res]
    for w in windows_after(main, t):
        assert not w.vertical.above_bound and w.status == RideMeasured.STATUS_OK, w.status_text
    time.sleep(0.5)  # a duplicate announcement would be here by now
    assert margin_events(main) == [0.0, 10.0]


# --- 6e. graph hygiene ----------------------------------------------------------------------

def test_no_clock_endpoint_without_use_sim_time(main: Main):
    """Without use_sim_time the node has no /clock reader (rclcpp creates none either)."""
    steady(main, "/ride/comfort")
    assert main.peer.node.get_subscriptions_info_by_topic("/clock") == []
    assert main.peer.node.get_publishers_info_by_topic("/clock") == []


START_LINE = re.compile(r"^\[INFO\] \[[0-9.]+\] \[metro_ride\]: (.*)$")


def test_rosout_records_name_their_source_and_include_the_start_up_lines(main: Main):
    """Every /rosout record says where it was logged, as rcl's records do: a file of src/ (not
    the logging module itself) and a line within it, and a function (not the logger's name),
    and the first INFO line the node printed to stderr reached rclpy's transient-local /rosout
    reader, subscribed before the node started."""
    logs = main.inbox["/rosout"].wait_for(lambda msgs: len(msgs) >= 3)
    first = next(m.group(1) for line in main.node.stderr if (m := START_LINE.match(line)))

    def misplaced(x: Log) -> bool:
        source = REPO / x.file
        return (not x.file.startswith("src/") or x.file == "src/engine/logging.rs"
                or not source.is_file() or not 0 < x.line <= len(source.read_text().splitlines())
                or x.function in ("", NODE, "metro_ride_node") or "engine::logging" in x.function)

    wrong = [f"{x.msg[:60]!r}: {x.file}:{x.line} in {x.function!r}" for x in logs if misplaced(x)]
    assert not wrong, "\n".join(wrong[:10])
    assert any(x.msg == first and x.level == Log.INFO for x in logs), \
        (first, [x.msg for x in logs[:5]])


def test_enclave_is_the_root_enclave(main: Main):
    """rcl's graph reports the node's security enclave; without SROS2 it is '/'."""
    got = [e for e in main.peer.node.get_node_names_and_namespaces_with_enclaves()
           if e[0] == NODE]
    assert got == [(NODE, "/", "/")], got


# --- 6f. first calls of fresh clients -------------------------------------------------------

LATENCY_FILE_NAME = "rclpy_latency.txt"


def test_first_calls_of_fresh_service_clients_answer_within_a_second(main: Main):
    """20 fresh clients (each on a new rclpy node, so new DDS endpoints the node must match)
    call /metro_ride/list_parameters once each, right after wait_for_service: every call
    answers within 1 s. p50/p99 go to stdout and target/rclpy_latency.txt."""
    latencies = [main.peer.first_call(f"latency_probe_{i}", ListParameters,
                                      f"/{NODE}/list_parameters", ListParameters.Request(),
                                      timeout=5.0) for i in range(20)]
    ordered = sorted(latencies)
    p50, p99 = ordered[len(ordered) // 2], ordered[math.ceil(0.99 * len(ordered)) - 1]
    report = (f"list_parameters first call of 20 fresh clients: p50 {p50 * 1e3:.1f} ms, "
              f"p99 {p99 * 1e3:.1f} ms, max {ordered[-1] * 1e3:.1f} ms; all (ms): "
              + ", ".join(f"{x * 1e3:.1f}" for x in latencies))
    print(report)
    (ros2_env.target_dir() / LATENCY_FILE_NAME).write_text(report + "\n")
    slow = [(i, x) for i, x in enumerate(latencies) if x > 1.0]
    assert not slow, report


# --- 4. use_sim_time with /clock ------------------------------------------------------------

@dataclass
class SimTime:
    peer: RclpyPeer
    node: Proc
    comfort: Inbox
    clock: Any


@pytest.fixture(scope="module")
def sim_time(bin_dir: Path):
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_SIM))
    with RclpyPeer(DOMAIN_SIM, node_name="rclpy_sim_probe") as peer:
        comfort = peer.subscribe("/ride/comfort", RideComfort, qos(depth=100))
        # rclcpp's ClockQoS (what ros2 bag play --clock offers): best effort, keep last 1.
        clock = peer.publisher("/clock", Clock, qos(reliable=False, depth=1))
        argv = node_argv(bin_dir, "use_sim_time:=true", "evaluation_rate_hz:=10.0")
        with Proc(argv, lifetime=120, env=env) as node:
            peer.wait_graph(lambda: (NODE, "/") in peer.node.get_node_names_and_namespaces(),
                            timeout=30, what=f"node /{NODE}")
            yield SimTime(peer=peer, node=node, comfort=comfort, clock=clock)


def publish_clock(sim: SimTime, start_ns: int, step_ns: int, count: int, period_s: float) -> set:
    """Publish ``count`` /clock times from ``start_ns`` by ``step_ns``, one every
    ``period_s``; the set of times sent."""
    sent = set()
    for k in range(count):
        t = start_ns + k * step_ns
        sim.clock.publish(Clock(clock=Time(sec=t // 10**9, nanosec=t % 10**9)))
        sent.add(t)
        time.sleep(period_s)
    return sent


def test_sim_time_stamps_follow_the_clock(sim_time: SimTime):
    """With use_sim_time the outputs are stamped zero until the first /clock, then with the
    latest /clock time received (exactly, never the wall clock), following a jump at once."""
    before = sim_time.comfort.wait_for(lambda msgs: len(msgs) >= 2, timeout=20)
    assert all(stamp_ns(m.header.stamp) == 0 for m in before), \
        [m.header.stamp for m in before]
    n0 = len(sim_time.comfort.messages())
    base = 1_000_000 * 10**9
    sent = publish_clock(sim_time, base, 50_000_000, 40, 0.05)  # 2 s of wall time
    later = [stamp_ns(m.header.stamp) for m in sim_time.comfort.messages()[n0:]]
    first = next((i for i, t in enumerate(later) if t != 0), len(later))
    stamps = later[first:]
    assert len(stamps) >= 10 and 0 not in stamps, later
    assert set(stamps) <= sent, sorted(set(stamps) - sent)[:5]
    assert stamps == sorted(stamps)
    assert max(stamps) >= base + 30 * 50_000_000  # followed to the end, not stuck at the first

    n1 = len(sim_time.comfort.messages())
    jump = 2_000_000 * 10**9
    sent = publish_clock(sim_time, jump, 100_000_000, 10, 0.1)
    after = [stamp_ns(m.header.stamp) for m in sim_time.comfort.messages()[n1:]]
    assert after and set(after[-3:]) <= sent, after


def test_sim_time_node_reads_clock_as_rosgraph_msgs_clock_only(sim_time: SimTime):
    """With use_sim_time the node's one /clock endpoint is a rosgraph_msgs/msg/Clock reader,
    and no endpoint of another type is on /clock."""
    peer = sim_time.peer.node
    subs = sim_time.peer.wait_graph(lambda: of_node(peer.get_subscriptions_info_by_topic(
        "/clock")), timeout=20, what="the node's /clock reader")
    assert [s.topic_type for s in subs] == ["rosgraph_msgs/msg/Clock"], subs
    types = dict(peer.get_topic_names_and_types()).get("/clock")
    assert types == ["rosgraph_msgs/msg/Clock"], types
    assert of_node(peer.get_publishers_info_by_topic("/clock")) == []
