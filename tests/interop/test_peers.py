"""The two test peers against each other, before the Rust node exists: the Cyclone DDS Python
peer (cyclone_peer.py) and the Fast DDS C++ peer (fdds_peer), both with types generated from
msg/*.msg, exchange ROS 2 messages over loopback inside the session's lo-only namespace.

Every exchange is bounded: a fixed number of samples, process lifetimes and waits with
timeouts.
"""

from __future__ import annotations

import math
import subprocess
import sys

import netns
import pytest
import ros_types as rt
from cyclone_peer import (Peer, publish, reliable_volatile, transient_local, wait_for,
                          wait_matched)
from procs import LineTimeout, Proc, discovery_attempts, explained

MATCH_TIMEOUT = 15.0


def plain(msgs):
    return [rt.to_plain(m) for m in msgs]


def assert_only_lo_carried_traffic():
    dev = netns.proc_net_dev()
    assert sorted(dev) == ["lo"], dev
    assert dev["lo"]["tx_packets"] > 0  # the exchange did go over loopback


# --- the retry helper ------------------------------------------------------------------------

def test_discovery_attempts_retry_nothing_but_an_empty_exchange():
    """discovery_attempts runs an exchange again only when nothing at all arrived, warns when it
    does, and lets wrong data and a second empty exchange fail."""
    from cyclone_peer import WaitTimeout

    runs = []
    with pytest.warns(UserWarning, match="nothing discovered on attempt 1 of 2"):
        for attempt in discovery_attempts("empty then fine"):
            with attempt, explained():  # the report wrapper keeps the cause visible
                runs.append(1)
                if len(runs) == 1:
                    raise WaitTimeout("no sample", [])
    assert len(runs) == 2
    runs.clear()
    with pytest.warns(UserWarning):
        for attempt in discovery_attempts("no match line, then fine"):
            with attempt:
                runs.append(1)
                if len(runs) == 1:
                    raise LineTimeout("matched writers 1", "no line with 'matched writers 1'")
    assert len(runs) == 2
    for failure in (WaitTimeout("some samples", [1]), AssertionError("wrong value"),
                    LineTimeout("reader ready", "the peer did not start")):
        runs.clear()
        with pytest.raises(AssertionError):
            for attempt in discovery_attempts("wrong data"):
                with attempt:
                    runs.append(1)
                    raise failure
        assert len(runs) == 1
    runs.clear()
    with pytest.warns(UserWarning), pytest.raises(WaitTimeout):
        for attempt in discovery_attempts("empty twice"):
            with attempt:
                runs.append(1)
                raise WaitTimeout("no sample", [])
    assert len(runs) == 2


# --- network safety -------------------------------------------------------------------------

def test_session_runs_in_lo_only_namespace_with_loopback_config():
    assert netns.interfaces() == ["lo"]
    assert netns.is_safe()
    with open("/proc/self/net/dev") as f:
        names = [line.split(":")[0].strip() for line in f.readlines()[2:]]
    assert names == ["lo"]
    out = subprocess.run(["ip", "-o", "link"], capture_output=True, text=True, timeout=10,
                         check=True).stdout
    assert [line.split(":")[1].strip() for line in out.splitlines()] == ["lo"]


NESTED_WITH_VETH = "ip link add v0 type veth peer name v1 && ip link set lo up && "


def _nested(script: str) -> subprocess.CompletedProcess:
    """Run ``script`` in a fresh namespace nested in ours, holding lo plus a veth pair (both
    ends inside it, no addresses, down): a stand-in for a namespace with a real NIC."""
    return subprocess.run(["unshare", "-n", "sh", "-c", NESTED_WITH_VETH + script],
                          capture_output=True, text=True, timeout=30)


def test_netns_sh_refuses_a_namespace_with_other_interfaces():
    r = _nested(f"METRO_RIDE_NETNS_REEXEC=1 {netns.NETNS_SH} true")
    assert r.returncode == netns.REFUSED, r
    assert "refusing" in r.stderr


def test_netns_sh_reexecs_into_a_fresh_lo_only_namespace():
    r = _nested(f"env -u METRO_RIDE_NETNS_REEXEC {netns.NETNS_SH} sh -c "
                "'ip -o link | cut -d: -f2; echo $CYCLONEDDS_URI $ROS_AUTOMATIC_DISCOVERY_RANGE'")
    assert r.returncode == 0, r
    lines = r.stdout.split("\n")
    assert lines[0].strip() == "lo"
    assert lines[1] == f"{netns.EXPECTED_ENV['CYCLONEDDS_URI']} LOCALHOST"


def test_cyclone_peer_refuses_outside_lo_only_namespace():
    code = ("import sys; sys.path.insert(0, %r); import cyclone_peer, netns\n"
            "try:\n    cyclone_peer.Peer(0).__enter__()\nexcept netns.UnsafeNetworkError:\n"
            "    sys.exit(42)\nsys.exit(1)\n") % str(netns.PEERS_DIR)
    r = _nested(f"{sys.executable} -c \"{code}\"")
    assert r.returncode == 42, r


def test_fdds_peer_refuses_outside_lo_only_namespace(fdds_peer):
    r = _nested(f"{fdds_peer} sub RideComfort 1")
    assert r.returncode == netns.REFUSED, r
    assert "refusing" in r.stderr
    r = subprocess.run([str(fdds_peer), "sub", "RideComfort", "1"], capture_output=True,
                       text=True, timeout=10, env={"PATH": "/usr/bin:/bin"})
    assert r.returncode == netns.REFUSED, r  # lo-only here, but no loopback XML profile
    assert "FASTRTPS_DEFAULT_PROFILES_FILE" in r.stderr


def test_fdds_peer_knows_every_generated_type(fdds_peer):
    r = subprocess.run([str(fdds_peer), "types"], capture_output=True, text=True, timeout=10,
                       check=True)
    assert sorted(r.stdout.split()) == sorted(rt.TYPES)


# --- Cyclone -> Fast DDS --------------------------------------------------------------------

def cyclone_to_fdds(fdds_peer, type_name, msgs, *, topic=None, qos_args=(), late_join=False,
                    writer_qos=None):
    """Cyclone writes ``msgs``; fdds_peer sub must print exactly them. With ``late_join`` the
    samples are written before fdds_peer starts (transient-local)."""
    cls = rt.get(type_name)
    topic = topic or {
        "RideComfort": "/ride/comfort", "RideRms": "/ride/rms", "RideModes": "/ride/modes",
        "DiagnosticArray": "/diagnostics", "Clock": "/clock", "Float64": "/train/speed",
    }[cls.__name__]
    argv = [fdds_peer, "sub", cls.__rosname__, "20", "--count", str(len(msgs)),
            "--topic", topic, *qos_args]
    for attempt in discovery_attempts(f"Cyclone -> fdds_peer {type_name}"):
        with attempt, Peer() as cyc:
            w = cyc.writer(topic, cls, qos=writer_qos or reliable_volatile())
            if late_join:
                publish(w, msgs, rate_hz=50)
            with Proc(argv, lifetime=40) as sub, explained(fdds_sub=sub):
                sub.wait_stderr("reader ready", timeout=MATCH_TIMEOUT)
                # A late joiner may get the history and exit at once: count past matches too.
                wait_matched(w, 1, timeout=MATCH_TIMEOUT, ever=late_join)
                if not late_join:
                    sub.wait_stderr("matched writers 1", timeout=MATCH_TIMEOUT)
                    publish(w, msgs, rate_hz=20)
                rc = sub.wait(timeout=25)
                got = sub.json_lines()
                assert rc == 0, "fdds_peer sub failed"
    assert got == plain(msgs)
    assert_only_lo_carried_traffic()
    return got


def test_cyclone_ride_comfort_to_fastdds(fdds_peer, domain_id):
    msgs = [rt.example(rt.RideComfort, seed) for seed in range(1, 6)]
    msgs[0].comfort_class = rt.RideComfort.FAIRLY_UNCOMFORTABLE
    msgs[0].comfort_label = "fairly uncomfortable"
    msgs[0].overlapping_labels = []
    msgs[0].stale_input = True
    msgs[1].stale_input = False
    got = cyclone_to_fdds(fdds_peer, "RideComfort", msgs)
    assert got[0]["comfort_class"] == 2 and got[0]["overlapping_labels"] == []
    assert [g["stale_input"] for g in got[:2]] == [True, False]


@pytest.mark.parametrize("type_name", ["RideRms", "DiagnosticArray", "Clock", "Float64"])
def test_cyclone_other_types_to_fastdds(fdds_peer, domain_id, type_name):
    cyclone_to_fdds(fdds_peer, type_name, [rt.example(type_name, s) for s in (1, 2, 3)])


def test_cyclone_transient_local_ride_modes_to_late_fastdds_reader(fdds_peer, domain_id):
    msgs = [rt.example(rt.RideModes, s) for s in (1, 2, 3)]
    cyclone_to_fdds(fdds_peer, "RideModes", msgs, late_join=True, writer_qos=transient_local(),
                    qos_args=["--durability", "transient_local"])


def test_non_finite_and_long_values_reach_fastdds(fdds_peer, domain_id):
    big = rt.RideComfort(
        governing_weighted_rms=math.inf,
        speed=-math.inf,
        load_fraction=5e-324,
        comfort_label="x" * 1000,                           # > fastddsgen's 255-char default
        overlapping_labels=[f"label {i}" for i in range(150)],  # > its 100-element default
    )
    nan = rt.RideComfort(wheel_frequency=math.nan, header=rt.Header(frame_id="tab\t\"nl\n"))
    got = cyclone_to_fdds(fdds_peer, "RideComfort", [big], topic="/ride/comfort_big")
    assert len(got[0]["comfort_label"]) == 1000
    sub_argv = [fdds_peer, "sub", "RideComfort", "20", "--count", "1"]
    for attempt in discovery_attempts("Cyclone -> fdds_peer RideComfort with NaN"):
        with attempt, Peer() as cyc:
            w = cyc.writer("/ride/comfort", rt.RideComfort)
            with Proc(sub_argv, lifetime=40) as sub, explained(fdds_sub=sub):
                sub.wait_stderr("reader ready", timeout=MATCH_TIMEOUT)
                wait_matched(w, 1, timeout=MATCH_TIMEOUT)
                sub.wait_stderr("matched writers 1", timeout=MATCH_TIMEOUT)
                w.write(nan)
                assert sub.wait(timeout=25) == 0, "fdds_peer sub failed"
                (g,) = sub.json_lines()
    assert math.isnan(g["wheel_frequency"])
    assert g["header"]["frame_id"] == "tab\t\"nl\n"


# --- Fast DDS -> Cyclone --------------------------------------------------------------------

def test_fastdds_float64_to_cyclone(fdds_peer, domain_id):
    """Every sample, in order. Both ends are transient-local: discovery is not symmetric (the
    writer may match the reader seconds before the reader has the writer's SEDP announcement,
    one builtin heartbeat period under load), and a volatile reader drops what was written in
    that gap; a transient-local one asks for it when it matches (a CI run lost all 8 so)."""
    values = [1.5, -2.25, 3.125, 16.666666666666668]
    n = 8
    argv = [fdds_peer, "pub", "20", "20", *map(repr, values), "--wait-match",
            "--count", str(n), "--durability", "transient_local", "--depth", str(n)]
    for attempt in discovery_attempts("fdds_peer -> Cyclone Float64"):
        with attempt, Peer() as cyc:
            r = cyc.reader("/train/speed", rt.Float64, qos=transient_local(depth=n))
            with Proc(argv, lifetime=40) as pub, explained(fdds_pub=pub):
                samples = wait_for(r, lambda s: len(s) >= n, timeout=25)
                assert pub.wait(timeout=25) == 0, "fdds_peer pub failed"
                written = pub.json_lines()
    expected = [values[i % len(values)] for i in range(n)]
    assert [s.data for s in samples] == expected
    assert [w["data"] for w in written] == expected
    assert_only_lo_carried_traffic()


def test_fastdds_float64_on_other_topic_best_effort(fdds_peer, domain_id):
    """The node's second input (e.g. the passenger load) the same way, best-effort writer to a
    best-effort reader; a best-effort writer is not seen by a reliable reader."""
    from cyclone_peer import best_effort

    argv = [fdds_peer, "pub", "20", "20", "0.75", "--topic", "/train/load",
            "--reliability", "best_effort", "--wait-match", "--count", "20"]
    for attempt in discovery_attempts("fdds_peer -> Cyclone Float64, best effort"):
        with attempt, Peer() as cyc:
            r_be = cyc.reader("/train/load", rt.Float64, qos=best_effort())
            with Proc(argv, lifetime=40) as pub, explained(fdds_pub=pub):
                samples = wait_for(r_be, lambda s: len(s) >= 5, timeout=25)
                assert pub.wait(timeout=25) == 0, "fdds_peer pub failed"
    assert {s.data for s in samples} == {0.75}
