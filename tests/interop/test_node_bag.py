"""A bag recorded BY metro_ride_node (``--record``, inside the lo-only namespace the session runs
in, see conftest.py) opens with the mcap reader + mcap-ros2-support (every message decodes from
the embedded schema) and with rosbags (AnyReader on the directory); it passes
``metro_ride replay --check`` (comfort, rms, advice and exposure); and replaying it gives the
live node's daily exposure A(8) within the bound that the timing of the two allows."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

import ros_types as rt
from cyclone_peer import Peer, wait_matched
from procs import Proc

TOPICS = {"/train/speed", "/train/load", "/ride/comfort", "/ride/rms", "/ride/advice",
          "/ride/exposure", "/ride/modes", "/diagnostics"}


@pytest.fixture(scope="module")
def node_bag(bin_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("node_bag") / "ride"
    node = subprocess.Popen([str(bin_dir / "metro_ride_node"), "--demo", "--record", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "ROS_DOMAIN_ID": "230"})  # a domain of its own
    time.sleep(4)
    assert node.poll() is None, node.stderr.read()
    node.send_signal(signal.SIGTERM)
    _, err = node.communicate(timeout=20)
    assert node.returncode == 0, err
    return out


def test_mcap_decodes_every_message_of_a_node_bag(node_bag):
    (mcap_path,) = node_bag.glob("*.mcap")
    seen: dict[str, int] = {}
    with mcap_path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            assert channel.metadata.get("offered_qos_profiles")
            assert decoded is not None
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
    assert TOPICS <= set(seen), seen


def test_rosbags_anyreader_reads_a_node_bag(node_bag):
    from rosbags.highlevel import AnyReader

    n = 0
    topics = set()
    with AnyReader([node_bag]) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            topics.add(connection.topic)
            n += 1
        assert reader.message_count == n
    assert TOPICS <= topics, topics


def replay_check(bin_dir: Path, bag: Path) -> str:
    """``metro_ride replay BAG --check``; its stdout. The check must pass and must have
    covered exposure and advice messages, not only comfort and rms."""
    r = subprocess.run([str(bin_dir / "metro_ride"), "replay", str(bag), "--check"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "check passed" in r.stdout
    counts = re.search(r"(\d+) /ride/exposure messages against the accumulation rule, "
                       r"(\d+) /ride/advice messages", r.stdout)
    assert counts and int(counts[1]) > 0 and int(counts[2]) > 0, r.stdout
    return r.stdout


def test_replay_check_passes_on_a_node_bag(node_bag, bin_dir: Path):
    replay_check(bin_dir, node_bag)


# ------------------------------------------------------------------------------------------
# A(8): live node against its replay

HOUR_S = 3600.0
REFERENCE_S = 8 * HOUR_S
#: Bound on how far apart the live node and the replay put the stamp of the evaluation that
#: follows one operating-point change, s. Replay stamps at the log (receive) time of the
#: sample that triggered it; the live node stamps after draining and evaluating it (2-3 ms for
#: a speed, 10-40 ms for a load: the modal re-decomposition), plus scheduling on a busy 2-core
#: machine. Coalescing (max_evaluation_rate_hz = 10: at most one change-triggered evaluation
#: per 0.1 s) can move a change by up to 0.1 s when a sample lands on the boundary in one run
#: and not in the other. So 0.1 s + 0.05 s of scheduling.
DELTA_S = 0.15
#: (speed m/s, load fraction, seconds held): standing, 3 speeds, a load change at speed.
PROFILE = [(0.0, 1.0, 1.0), (11.0, 1.0, 1.5), (17.7, 1.0, 1.5), (17.7, 0.5, 1.5),
           (14.0, 0.5, 1.5)]
RATE_HZ = 20.0


def exposures(bag: Path) -> list[tuple[int, float, float]]:
    """(header stamp ns, a8, current_weighted_rms) of every /ride/exposure message, decoded
    with mcap + mcap-ros2-support from the schema in the file."""
    (mcap_path,) = bag.glob("*.mcap")
    out = []
    with mcap_path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, _, m in reader.iter_decoded_messages(topics=["/ride/exposure"]):
            stamp = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
            out.append((stamp, m.a8, m.current_weighted_rms))
    return out


def dose_at(series: list[tuple[int, float, float]], t_ns: int) -> float:
    """Sum of a_w^2 T ((m/s^2)^2 s) of an exposure series at time ``t_ns``: its last message at
    or before ``t_ns``, extended at that message's current rms."""
    stamp, a8, a = [x for x in series if x[0] <= t_ns][-1]
    return a8 * a8 * REFERENCE_S + a * a * (t_ns - stamp) * 1e-9


def feed_profile(speed_w, load_w) -> None:
    """The PROFILE at RATE_HZ speed messages; the load at each level start and twice a
    second."""
    period = 1.0 / RATE_HZ
    next_t = time.monotonic()
    for speed, load, seconds in PROFILE:
        for i in range(round(seconds * RATE_HZ)):
            if i % 10 == 0:
                load_w.write(rt.Float64(data=load))
            speed_w.write(rt.Float64(data=speed))
            next_t += period
            time.sleep(max(0.0, next_t - time.monotonic()))


def test_replayed_bag_gives_the_live_nodes_a8(bin_dir: Path, tmp_path: Path, domain_id):
    live, replayed = tmp_path / "live", tmp_path / "replayed"
    with Peer() as peer:
        speed_w = peer.writer("/train/speed", rt.Float64)
        load_w = peer.writer("/train/load", rt.Float64)
        with Proc([bin_dir / "metro_ride_node", "--record", live], lifetime=90) as node:
            node.wait_stderr("publishing /ride/exposure", timeout=30)
            wait_matched(speed_w, timeout=20)
            wait_matched(load_w, timeout=20)
            feed_profile(speed_w, load_w)
            time.sleep(0.5)
            os.kill(node.p.pid, signal.SIGINT)  # netns.sh and unshare exec: the node's pid
            assert node.wait(timeout=20) == 0, node.stderr_text()
    r = subprocess.run([str(bin_dir / "metro_ride"), "replay", str(live), "--out", str(replayed)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr

    ours, theirs = exposures(live), exposures(replayed)
    assert len(ours) >= 6 and len(theirs) >= 6, (len(ours), len(theirs))
    t_end = ours[-1][0]
    live_dose = ours[-1][1] ** 2 * REFERENCE_S
    replay_dose = dose_at(theirs, t_end)
    a8_live, a8_replay = ours[-1][1], (replay_dose / REFERENCE_S) ** 0.5
    # Both clearly non-zero: about 6 s at 0.3-0.6 m/s^2 is A(8) ~ 0.007 m/s^2.
    assert a8_live > 2e-3 and a8_replay > 2e-3, (a8_live, a8_replay)
    # Each operating-point change (a step of a_w) moves the dose by at most |delta(a_w^2)| * DELTA_S.
    steps = sum(abs(b[2] ** 2 - a[2] ** 2) for a, b in zip(ours, ours[1:]))
    assert steps > 0.1, steps  # the profile did change the operating point
    bound = steps * DELTA_S
    diff = abs(live_dose - replay_dose)
    print(f"A(8) live {a8_live:.6e}, replay {a8_replay:.6e} m/s^2 at t = {t_end} ns; "
          f"|dose difference| {diff:.3e} (m/s^2)^2 s, bound {bound:.3e} "
          f"(sum |delta a_w^2| {steps:.4f} x {DELTA_S} s)")
    # The stated bound itself: the stamps of the evaluations where a_w changes, side by side.
    def changes(series):
        return [(t, a) for (t, _, a), (_, _, prev) in zip(series[1:], series) if a != prev]
    live_changes, replay_changes = changes(ours), changes(theirs)
    if [a for _, a in live_changes] == [a for _, a in replay_changes]:
        shifts = [abs(t1 - t2) * 1e-9 for (t1, _), (t2, _) in zip(live_changes, replay_changes)]
        print(f"stamp shift per operating-point change: max {max(shifts):.4f} s, "
              f"mean {sum(shifts) / len(shifts):.4f} s over {len(shifts)} changes")
        assert max(shifts) <= DELTA_S, shifts
    assert diff <= bound, (diff, bound)
    # The live bag (with its advice and exposure messages) passes the check.
    replay_check(bin_dir, live)
