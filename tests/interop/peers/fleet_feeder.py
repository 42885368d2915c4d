"""A car's speed/load feed for the fleet tests: a Cyclone DDS peer (cyclone_peer.Peer) in one car
namespace of fleet_net.py, feeding that car's metro_ride_node over the car's own lo-only DDS graph.

    fleet_feeder.py --domain 0 [--rate 10] [--imu-hz 200] [--speed 12] [--load 0.5]

Publishes /train/speed and /train/load (std_msgs/Float64, reliable, volatile) at --rate, and with
--imu-hz a floor IMU (sensor_msgs/Imu, best effort: gravity plus a 2.5 Hz bounce) so the node also
publishes /ride/measured. Commands on stdin, one JSON object a line: {"speed": 14.5},
{"load": 0.3}. Writes JSON lines: {"ev": "ready"} once the node's speed reader matched, and
{"ev": "set", "speed", "load", "t_ns"} when a command took effect (t_ns: wall clock, ns). With
--watch it also reads the node's /ride/comfort and /diagnostics on the car's DDS graph:
{"ev": "comfort", "speed", "load", "a_w"} per sample and {"ev": "diag", "name", "level",
"message", "values"} per status whose name starts with "metro_ride: fleet" (the car's Zenoh
link), so a test sees that the DDS side goes on while the link is down.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import time

import ros_types as rt
from cyclone_peer import Peer, best_effort, take_all, wait_matched

GRAVITY = 9.80665


def imu(t: float, wall_ns: int) -> "rt.Imu":
    w = 2 * math.pi * 2.5
    return rt.Imu(
        header=rt.Header(stamp=rt.Time(sec=wall_ns // 10**9, nanosec=wall_ns % 10**9),
                         frame_id="operator_floor"),
        angular_velocity=rt.Vector3(x=0.01 * math.sin(w * t), y=0.005 * math.cos(w * t), z=0.0),
        linear_acceleration=rt.Vector3(x=0.0, y=0.0, z=GRAVITY + 0.3 * math.sin(w * t)),
    )


def emit(**fields) -> None:
    fields.setdefault("t_ns", time.time_ns())
    sys.stdout.write(json.dumps(fields) + "\n")
    sys.stdout.flush()


def report(comfort_r, diag_r) -> None:
    for c in take_all(comfort_r):
        emit(ev="comfort", speed=c.speed, load=c.load_fraction, a_w=c.governing_weighted_rms)
    for d in take_all(diag_r):
        for st in d.status:
            if st.name.startswith("metro_ride: fleet"):
                emit(ev="diag", name=st.name, level=int(st.level), message=st.message,
                     values={kv.key: kv.value for kv in st.values})


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--rate", type=float, default=10.0)
    ap.add_argument("--imu-hz", type=float, default=0.0)
    ap.add_argument("--speed", type=float, default=12.0)
    ap.add_argument("--load", type=float, default=0.5)
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--watch", action="store_true")
    a = ap.parse_args()

    state = {"speed": a.speed, "load": a.load}
    lock = threading.Lock()

    def commands() -> None:
        for line in sys.stdin:
            if not line.strip():
                continue
            cmd = json.loads(line)
            with lock:
                state.update({k: float(v) for k, v in cmd.items() if k in state})
                emit(ev="set", **state)

    with Peer(a.domain) as peer:
        speed_w = peer.writer("/train/speed", rt.Float64)
        load_w = peer.writer("/train/load", rt.Float64)
        imu_w = peer.writer("/ride/measured/imu", rt.Imu, qos=best_effort(10)) \
            if a.imu_hz > 0 else None
        watch = [peer.reader("/ride/comfort", rt.RideComfort),
                 peer.reader("/diagnostics", rt.DiagnosticArray)] if a.watch else []
        wait_matched(speed_w, timeout=30)
        emit(ev="ready")
        threading.Thread(target=commands, daemon=True).start()
        t0 = time.monotonic()
        wall0 = time.time_ns()  # IMU stamps: the samples' times, 1/imu_hz apart
        next_feed = t0
        k_imu = 0
        while time.monotonic() - t0 < a.duration:
            now = time.monotonic()
            if now >= next_feed:
                with lock:
                    speed, load = state["speed"], state["load"]
                load_w.write(rt.Float64(data=load))
                speed_w.write(rt.Float64(data=speed))
                next_feed += 1.0 / a.rate
            if watch:
                report(*watch)
            if imu_w is not None:
                while t0 + k_imu / a.imu_hz <= now:
                    t_k = k_imu / a.imu_hz
                    imu_w.write(imu(t_k, wall0 + int(round(t_k * 1e9))))
                    k_imu += 1
            time.sleep(0.002 if imu_w is not None else
                       min(0.05, max(0.0, next_feed - time.monotonic())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
