"""metro_ride_node against independent DDS implementations (issue: the ROS 2 node).

Cyclone DDS (the DDS behind rmw_cyclonedds) in this process and the Fast DDS C++ peer
(rmw_fastrtps's DDS) publish speed and load as std_msgs::msg::dds_::Float64_ and read the node's
outputs with types built from msg/*.msg by rosbags' parser. Expected values come from the
library through the CLI (`metro_ride rms --format json`), never from the node itself.

Every participant runs inside the lo-only network namespace that conftest.py guarantees.
"""

from __future__ import annotations

import json
import math
import os
import socket
import subprocess
import time
from pathlib import Path

import pytest

import ros_types as rt
from cyclone_peer import (Peer, WaitTimeout, best_effort, feed_until, transient_local, wait_for,
                          wait_matched)
from procs import NothingArrived, Proc, discovery_attempts, explained

REPO = Path(__file__).resolve().parents[2]
PARAMS = REPO / "config" / "node.yaml"
STALE = 3  # diagnostic_msgs/DiagnosticStatus levels
WARN = 1


def node_argv(bin_dir: Path, *params: str) -> list:
    argv = [bin_dir / "metro_ride_node", "--ros-args", "--params-file", PARAMS]
    for p in params:
        argv += ["-p", p]
    return argv


def expected(bin_dir: Path, speed: float, load: float) -> dict:
    out = subprocess.run(
        [bin_dir / "metro_ride", "rms", "--speed-m-per-s", repr(speed), "--load", repr(load),
         "--format", "json"],
        check=True, capture_output=True, text=True, timeout=60,
    )
    return json.loads(out.stdout)


def close(a: float, b: float, rel: float = 1e-9) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def f64(value: float) -> rt.Float64:
    return rt.Float64(data=value)


def at_point(speed: float, load: float):
    return lambda samples: any(
        s.speed == speed and s.load_fraction == load for s in samples
    )


def last_at(samples, speed, load):
    return [s for s in samples if s.speed == speed and s.load_fraction == load][-1]


@pytest.fixture
def peer(domain_id):
    with Peer() as p:
        yield p


def test_values_equal_the_library_and_follow_speed_and_load(peer, bin_dir):
    speed_w = peer.writer("/train/speed", rt.Float64)
    load_w = peer.writer("/train/load", rt.Float64)
    comfort = peer.reader("/ride/comfort", rt.RideComfort)
    rms = peer.reader("/ride/rms", rt.RideRms)
    modes = peer.reader("/ride/modes", rt.RideModes, qos=transient_local())
    with Proc(node_argv(bin_dir, "evaluation_rate_hz:=4.0"), lifetime=90) as node:
        wait_matched(speed_w, timeout=20)
        wait_matched(load_w, timeout=20)
        got = feed_until(comfort, at_point(15.0, 0.8), (load_w, f64(0.8)), (speed_w, f64(15.0)))
        c = last_at(got, 15.0, 0.8)
        r = last_at(wait_for(rms, at_point(15.0, 0.8), timeout=20), 15.0, 0.8)
        lib = expected(bin_dir, 15.0, 0.8)
        assert close(c.governing_weighted_rms, lib["point_vibration_total_value_m_per_s2"])
        assert close(c.wheel_frequency, lib["wheel_frequency_hz"])
        assert c.comfort_label == lib["comfort"]["class"].replace("_", " ")
        for axis in ("vertical", "roll", "pitch"):
            for kind in ("overall", "weighted", "band"):
                for part in ("track", "wheel", "total", "wheel_worst_case", "total_worst_case"):
                    ours = getattr(getattr(r, axis), f"{kind}_{part}")
                    assert close(ours, lib[axis][kind][part]), (axis, kind, part, ours)
                # The worst case over all wheel angles bounds the expected value.
                assert getattr(getattr(r, axis), f"{kind}_total_worst_case") >= \
                    getattr(getattr(r, axis), f"{kind}_total")
        assert close(r.point_vibration_total_value, lib["point_vibration_total_value_m_per_s2"])
        worst = lib["point_vibration_total_value_worst_case_m_per_s2"]
        assert close(r.point_vibration_total_value_worst_case, worst)
        assert close(c.worst_case_governing_weighted_rms, worst)
        assert c.worst_case_comfort_label == lib["worst_case_comfort"]["class"].replace("_", " ")

        # A speed step changes the published values.
        c2 = last_at(feed_until(comfort, at_point(20.0, 0.8), (speed_w, f64(20.0))), 20.0, 0.8)
        assert not close(c2.governing_weighted_rms, c.governing_weighted_rms, 1e-6)
        assert close(c2.governing_weighted_rms,
                     expected(bin_dir, 20.0, 0.8)["point_vibration_total_value_m_per_s2"])

        # A load change republishes the modes for the new load.
        got_modes = feed_until(modes, lambda s: any(m.load_fraction == 0.3 for m in s),
                               (load_w, f64(0.3)))
        m = [m for m in got_modes if m.load_fraction == 0.3][-1]
        assert len(m.modes) == 23
        assert all(a.natural_frequency <= b.natural_frequency for a, b in zip(m.modes, m.modes[1:]))
        assert node.p.poll() is None


def test_late_subscriber_still_receives_modes(peer, bin_dir):
    with Proc(node_argv(bin_dir), lifetime=60):
        time.sleep(3.0)  # the node publishes /ride/modes once at start
        late = peer.reader("/ride/modes", rt.RideModes, qos=transient_local())
        got = wait_for(late, timeout=20)
        assert len(got[-1].modes) == 23
        assert got[-1].load_fraction == 1.0


def any_status(predicate):
    """A predicate on DiagnosticArray samples: some status satisfies ``predicate``."""
    return lambda samples: any(predicate(st) for s in samples for st in s.status)


def diagnostics_matching(reader, predicate, timeout):
    return wait_for(reader, any_status(predicate), timeout=timeout)


def test_bad_speeds_warn_and_leave_the_operating_point(peer, bin_dir):
    speed_w = peer.writer("/train/speed", rt.Float64)
    comfort = peer.reader("/ride/comfort", rt.RideComfort)
    diags = peer.reader("/diagnostics", rt.DiagnosticArray)
    with Proc(node_argv(bin_dir, "evaluation_rate_hz:=4.0"), lifetime=60) as node:
        wait_matched(speed_w, timeout=20)
        feed_until(comfort, at_point(12.0, 1.0), (speed_w, f64(12.0)))
        for bad, text in ((float("nan"), "nan"), (-5.0, "-5")):
            warn = feed_until(diags, any_status(
                lambda st: st.level == WARN and text in st.message.lower()), (speed_w, f64(bad)))
            assert warn
            # Published operating point is unchanged.
            after = wait_for(comfort, lambda s: len(s) >= 3, timeout=10)
            assert all(s.speed == 12.0 for s in after[-2:]), [s.speed for s in after]
        assert node.p.poll() is None


def test_stopping_the_speed_feed_gives_stale(peer, bin_dir):
    speed_w = peer.writer("/train/speed", rt.Float64)
    comfort = peer.reader("/ride/comfort", rt.RideComfort)
    diags = peer.reader("/diagnostics", rt.DiagnosticArray)
    with Proc(node_argv(bin_dir, "stale_timeout_s:=1.5", "evaluation_rate_hz:=4.0"), lifetime=60):
        wait_matched(speed_w, timeout=20)
        feed_until(comfort, at_point(10.0, 1.0), (speed_w, f64(10.0)))
        diagnostics_matching(diags, lambda st: st.level == STALE, timeout=10)
        got = wait_for(comfort, lambda s: any(x.stale_input for x in s), timeout=10)
        assert any(x.stale_input for x in got)


def test_best_effort_publisher_is_heard(peer, bin_dir):
    speed_w = peer.writer("/train/speed", rt.Float64, qos=best_effort())
    comfort = peer.reader("/ride/comfort", rt.RideComfort)
    with Proc(node_argv(bin_dir), lifetime=60):
        wait_matched(speed_w, timeout=20)
        feed_until(comfort, at_point(9.0, 1.0), (speed_w, f64(9.0)))


def test_remapped_topics_and_parameters_are_used(peer, bin_dir):
    speed_w = peer.writer("/telemetry/v", rt.Float64)
    comfort = peer.reader("/x/comfort_out", rt.RideComfort)
    argv = node_argv(bin_dir, "comfort_topic:=comfort_out") + [
        "-r", "/train/speed:=/telemetry/v", "-r", "__ns:=/x", "-r", "__node:=ride_probe"]
    with Proc(argv, lifetime=60):
        wait_matched(speed_w, timeout=20)
        feed_until(comfort, at_point(11.0, 1.0), (speed_w, f64(11.0)))


def test_fast_dds_peer_receives_comfort_and_feeds_speed(domain_id, bin_dir, fdds_peer):
    with Proc(node_argv(bin_dir, "evaluation_rate_hz:=4.0"), lifetime=60) as node:
        for attempt in discovery_attempts("node <-> fdds_peer pub and sub"):
            with attempt, \
                    Proc([fdds_peer, "pub", "12", "10", "13.5", "--wait-match"], lifetime=30) as pub, \
                    Proc([fdds_peer, "sub", "RideComfort", "20"], lifetime=30) as sub, \
                    explained(node=node, fdds_pub=pub, fdds_sub=sub):
                deadline = time.monotonic() + 25
                seen = []
                while time.monotonic() < deadline:
                    seen = [json.loads(line) for line in sub.stdout if line.startswith("{")]
                    if any(s["speed"] == 13.5 for s in seen):
                        break
                    time.sleep(0.2)
                if not seen:
                    raise NothingArrived("Fast DDS saw no comfort message in 25 s")
                hits = [s for s in seen if s["speed"] == 13.5]
                assert hits, f"Fast DDS saw {len(seen)} comfort messages, none at 13.5 m/s"
                lib = expected(bin_dir, 13.5, 1.0)
                assert close(hits[-1]["governing_weighted_rms"],
                             lib["point_vibration_total_value_m_per_s2"])
                assert hits[-1]["comfort_label"] == lib["comfort"]["class"].replace("_", " ")


def test_node_is_reachable_when_another_process_holds_its_first_user_port(
        domain_id, bin_dir, fdds_peer):
    """RustDDS announces the well-known user-traffic port of its participant id even when
    another process holds it and RustDDS fell back to an ephemeral one; peers then send to the
    wrong port and a reader matches but receives nothing (a CI run hit this when the peers
    started together with the node). The node keeps RustDDS off such ids
    (src/ros/port_guard.rs): with id 0's user port taken, a Fast DDS reader still gets the
    comfort messages."""
    user_port_of_id_0 = 7400 + 250 * domain_id + 11
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as other_process:
        other_process.bind(("0.0.0.0", user_port_of_id_0))
        with Proc(node_argv(bin_dir, "evaluation_rate_hz:=4.0"), lifetime=60) as node:
            node.wait_stderr("started as", timeout=30)
            sub_argv = [fdds_peer, "sub", "RideComfort", "20", "--count", "3"]
            with Proc(sub_argv, lifetime=30) as sub, explained(node=node, fdds_sub=sub):
                assert sub.wait(timeout=25) == 0, "fdds_peer sub did not get 3 comfort messages"
            assert len(sub.json_lines()) == 3


def test_rosout_reaches_a_late_transient_local_reader(peer, bin_dir):
    """The node's own /rosout writer (rcl_interfaces/msg/Log, reliable, transient local: the
    profile rcl uses, and the one that carries the resource limit that keeps RustDDS from
    retaining every record, docs/node.md "Soak"): a reader that joins after start-up gets the
    latest records, named after the node, at the level they were logged, and the new ones."""
    Log = rt.Log
    with Proc(node_argv(bin_dir, "stale_timeout_s:=1.0"), lifetime=60) as node:
        node.wait_stderr("speed advice for load", timeout=30)
        rosout = peer.reader("/rosout", Log, qos=transient_local(100))
        got = wait_for(rosout, lambda s: any(x.level == Log.WARN for x in s), timeout=20)
    assert all(x.name == "metro_ride" for x in got), {x.name for x in got}
    # Before the reader joined: the last start-up line (RustDDS keeps at most 64 records, so
    # the first lines may be gone); after: the stale warning, logged 1 s after start.
    assert any(x.msg.startswith("speed advice for load 1.000") and x.level == Log.INFO
               for x in got), [x.msg for x in got]
    stale = [x for x in got if x.level == Log.WARN]
    assert "stale" in stale[0].msg, stale[0].msg
    assert len(got) <= 64 + len(stale), len(got)


def rss_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def node_pid(proc: Proc) -> int:
    """The node's pid: netns.sh execs it, so it is the launcher's pid or its only child."""
    pid = proc.p.pid
    comm = Path(f"/proc/{pid}/comm").read_text().strip()
    if comm.startswith("metro_ride"):
        return pid
    children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    return int(children[0]) if children else pid


def test_soak_1khz_speed_feed_latency_and_memory(peer, bin_dir):
    """1 kHz speed for 20 s: latency from a speed message to the comfort message evaluated at
    it stays bounded and the node's memory does not grow. The figures are printed."""
    speed_w = peer.writer("/train/speed", rt.Float64, qos=best_effort(depth=1))
    comfort = peer.reader("/ride/comfort", rt.RideComfort, qos=best_effort(depth=100))
    with Proc(node_argv(bin_dir, "speed_change_threshold_m_per_s:=0.0",
                        "max_evaluation_rate_hz:=50.0"), lifetime=90) as node:
        wait_matched(speed_w, timeout=20)
        time.sleep(1.0)
        sent: dict[float, float] = {}
        latencies: list[float] = []
        rss = []
        pid = node_pid(node)
        start = time.monotonic()
        i = 0
        next_t = start
        while time.monotonic() - start < 20.0:
            v = 5.0 + (i % 10000) * 1e-3  # distinct values
            sent[v] = time.time()
            speed_w.write(rt.Float64(data=v))
            i += 1
            if i % 50 == 0:
                for s in comfort.take(N=100):
                    t0 = sent.get(getattr(s, "speed", None))
                    if t0 is not None:
                        # The node's write time (DDS source timestamp, same host clock).
                        latencies.append(s.sample_info.source_timestamp * 1e-9 - t0)
            if i % 5000 == 0:
                rss.append(rss_kib(pid))
            next_t += 1e-3
            time.sleep(max(0.0, next_t - time.monotonic()))
        rate = i / (time.monotonic() - start)
        assert node.p.poll() is None
    assert latencies, "no comfort message matched a sent speed"
    latencies.sort()
    p50 = latencies[len(latencies) // 2] * 1e3
    p99 = latencies[int(0.99 * (len(latencies) - 1))] * 1e3
    print(f"\nsoak: {i} speed messages at {rate:.0f}/s, {len(latencies)} evaluations seen, "
          f"latency p50 {p50:.2f} ms p99 {p99:.2f} ms (speed sent -> comfort written), "
          f"RSS KiB {rss}")
    # Bounded: a backlog of 20 s of messages would give seconds. The target is p99 <= 5 ms; the
    # assertion leaves room for a loaded 2-core CI machine and reports the figure.
    assert p99 < 50.0, f"p99 latency {p99:.1f} ms"
    if len(rss) >= 3:
        assert rss[-1] - rss[1] < 8 * 1024, f"RSS grew from {rss[1]} to {rss[-1]} KiB"
