"""Writes the replay input bags of `tests/data/` with an independent writer (rosbags).

Each bag is a rosbag2 directory (metadata.yaml version 9, one MCAP file) holding
`std_msgs/msg/Float64` on `/train/speed` (m/s, 10 Hz) and `/train/load` (passenger load fraction,
1 Hz), offered as ROS 2's default QoS (reliable, volatile, keep last 10). None of this uses
metro_ride's own Rust writer, so the Rust reader is tested on bags it did not make.

* `line_segment` (120 s): 5 s standing, 0 -> 75 km/h at 1 m/s^2, 9 s at 75 km/h, down to the
  bogie-vertical resonance speed (wheel rotation frequency f_w = v / (2 pi 0.45 m) = 6.27 Hz at
  v = 17.73 m/s) and a cruise sweeping 17.2 -> 18.2 m/s through it, braking at 1 m/s^2 to a stop;
  load 1.0 throughout.
* `station_stop` (60 s): braking from 15 m/s to 0 at 1 m/s^2, 20 s standing while the load
  steps 1.0 -> 0.4 (alighting) -> 0.8 (boarding), then 0 -> 15 m/s at 1 m/s^2 and a cruise.
* `bad_inputs` (20 s): the start of `line_segment`'s acceleration with NaN, negative and 1e6
  speed samples mixed in, and loads of 7.0 and -1.0.

Run: `.venv/bin/python tests/interop/make_input_bags.py [OUT_DIR]` (default `tests/data`); existing bags
of these names are replaced. The output is deterministic.
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

T0_NS = 1_700_000_000_000_000_000
SPEED_PERIOD_NS = 100_000_000  # 10 Hz
LOAD_PERIOD_NS = 1_000_000_000  # 1 Hz
WHEEL_RADIUS_M = 0.45
RESONANCE_HZ = 6.27
V_RESONANCE = 2 * math.pi * WHEEL_RADIUS_M * RESONANCE_HZ  # 17.73 m/s
V_MAX = 75 / 3.6  # 20.83 m/s
ACCEL = 1.0  # m/s^2

INFINITE = QosTime(sec=9223372036, nsec=854775807)
DEFAULT_QOS = Qos(
    history=QosHistory.KEEP_LAST,
    depth=10,
    reliability=QosReliability.RELIABLE,
    durability=QosDurability.VOLATILE,
    deadline=INFINITE,
    lifespan=INFINITE,
    liveliness=QosLiveliness.AUTOMATIC,
    liveliness_lease_duration=INFINITE,
    avoid_ros_namespace_conventions=False,
)


def ramp(t: float, t_start: float, v_start: float, rate: float, v_end: float) -> float:
    """Speed at `t` of a constant-rate ramp from `v_start` at `t_start` towards `v_end`."""
    v = v_start + rate * (t - t_start)
    return min(v, v_end) if rate > 0 else max(v, v_end)


def line_segment_speed(t: float) -> float:
    t_top = 5 + V_MAX / ACCEL  # end of the acceleration
    t_down = t_top + 9  # start slowing to the resonance speed
    t_cruise = t_down + (V_MAX - 17.2) / ACCEL
    t_brake = 95.0
    if t < 5:
        return 0.0
    if t < t_down:
        return ramp(t, 5, 0.0, ACCEL, V_MAX)
    if t < t_cruise:
        return ramp(t, t_down, V_MAX, -ACCEL, 17.2)
    if t < t_brake:
        return 17.2 + (18.2 - 17.2) * (t - t_cruise) / (t_brake - t_cruise)
    return ramp(t, t_brake, 18.2, -ACCEL, 0.0)


def station_stop_speed(t: float) -> float:
    if t < 15:
        return ramp(t, 0, 15.0, -ACCEL, 0.0)
    if t < 35:
        return 0.0
    return ramp(t, 35, 0.0, ACCEL, 15.0)


def station_stop_load(t: float) -> float:
    if t < 20:
        return 1.0
    if t < 27:
        return 0.4
    return 0.8


BAD_SPEEDS = {30: math.nan, 61: -3.0, 90: 1e6, 121: math.nan, 150: -0.5, 170: 1e6}
BAD_LOADS = {5: 7.0, 12: -1.0}


def bad_speed(k: int) -> float:
    return BAD_SPEEDS.get(k, line_segment_speed(k * SPEED_PERIOD_NS / 1e9))


def bad_load(k: int) -> float:
    return BAD_LOADS.get(k, 1.0)


def series(duration_s: int, speed_at, load_at) -> list[tuple[int, str, float]]:
    """(log time ns, topic, value) in time order; at equal times speed comes first."""
    out = []
    for k in range(duration_s * 10):
        out.append((T0_NS + k * SPEED_PERIOD_NS, "/train/speed", float(speed_at(k))))
    for k in range(duration_s):
        out.append((T0_NS + k * LOAD_PERIOD_NS, "/train/load", float(load_at(k))))
    out.sort(key=lambda x: (x[0], x[1] != "/train/speed"))
    return out


def write_bag(path: Path, samples: list[tuple[int, str, float]]) -> None:
    typestore = get_typestore(Stores.ROS2_JAZZY)
    float64 = typestore.types["std_msgs/msg/Float64"]
    if path.exists():
        shutil.rmtree(path)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {
            topic: writer.add_connection(topic, float64.__msgtype__, typestore=typestore,
                                         offered_qos_profiles=[DEFAULT_QOS])
            for topic in ("/train/speed", "/train/load")
        }
        for timestamp, topic, value in samples:
            data = typestore.serialize_cdr(float64(data=value), float64.__msgtype__)
            writer.write(connections[topic], timestamp, data)


BAGS = {
    "line_segment": series(120, lambda k: line_segment_speed(k / 10), lambda k: 1.0),
    "station_stop": series(60, lambda k: station_stop_speed(k / 10), station_stop_load),
    "bad_inputs": series(20, bad_speed, bad_load),
}


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "data"
    out.mkdir(parents=True, exist_ok=True)
    for name, samples in BAGS.items():
        write_bag(out / name, samples)
        size = sum(f.stat().st_size for f in (out / name).iterdir())
        print(f"{out / name}: {len(samples)} messages, {size} bytes")


if __name__ == "__main__":
    main()
