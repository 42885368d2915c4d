"""The car side's Zenoh wire format (issue 20, docs/fleet.md) against an independent peer.

A real metro_ride_node runs in a car namespace of fleet_net.py with the fleet settings, its DDS
graph on the car's own lo fed by the Cyclone feeder (speed, load and a 200 Hz floor IMU, so all
six outputs are published). Across the car's veth link it connects, as a Zenoh client, to a
router that is not ours: PyPI eclipse-zenoh (peers/zenoh_probe.py) in the centre namespace,
subscribing ``metro/**`` and the cars' liveliness. No metro_ride control centre is involved.

Checked: the key layout ``metro/<line>/<car_id>/ride/<output>`` for the six outputs and nothing
else under the car's prefix; every payload is CDR little endian decodable by rosbags against
msg/ (types parsed from the .msg files, independent of the crate), with the values the feeder
set; the 33-byte attachment (sequence per key from 1 without holes, source timestamp just before
arrival, one 16-byte GID per car, the same after a restart); the liveliness token
``metro/<line>/<car_id>/alive``; and the history cache: a subscriber that joins late still gets
the latest sample of every output.

Skipped (with the reason) while target/release/metro_ride_node has no fleet settings.
"""

from __future__ import annotations

import hashlib
import os
import time
from collections import defaultdict

import fleet_harness as fh
import pytest
import ros_types as rt
from fleet_net import FleetNet, NetnsUnavailable

LINE = "green"
CAR = "car07"
PREFIX = f"metro/{LINE}/{CAR}/"
SPEED = 14.0   # m/s, what the feeder sets before the checks
LOAD = 0.3     # fraction of rated load
#: The attachment's source timestamp is the car's wall clock at publication and the probe's
#: arrival time is the same machine's clock (namespaces share it): arrival - stamp is the
#: transport delay over a veth on this machine (ms); 2 s bounds it with room for a loaded 2-core
#: machine's scheduling, and still catches a stamp in another unit or epoch (off by years).
STAMP_SLACK_NS = 2_000_000_000
NODE_PARAMS = ("evaluation_rate_hz:=2.0", "measured_window_s:=2.0")
#: The node's cap on evaluations (config/node.yaml max_evaluation_rate_hz): no output is
#: published more often, so no more than this many per second can precede the car's Zenoh
#: session reaching the router.
MAX_RATE_HZ = 10.0


def first_seq_bound(first_stamp_ns: int, started_ns: int) -> int:
    """The highest sequence number the first sample seen on a key may carry if the car numbers
    from 1: those published before its session reached the router (a car must not wait for the
    centre to start, so they may go nowhere) are at most MAX_RATE_HZ per second since start."""
    return 1 + int((first_stamp_ns - started_ns) / 1e9 * MAX_RATE_HZ + 1)


@pytest.fixture(scope="module")
def wire(bin_dir):
    fh.require(*fh.node_has_fleet(bin_dir))
    env = dict(os.environ, ROS_DOMAIN_ID="0")
    try:
        net = FleetNet(cars=1).__enter__()
    except NetnsUnavailable as e:
        pytest.skip(f"named network namespaces are not available here: {e}")
    try:
        car = net.cars[0]
        router = net.proc(net.centre, fh.probe_argv(
            "--mode", "router", "--listen", "tcp/0.0.0.0:7447", "--sub", "metro/**",
            "--liveliness", "metro/*/*/alive"), lifetime=180).__enter__()
        router.wait_stdout('"ready"', timeout=15)
        started_ns = time.time_ns()
        node = net.proc(car.ns, fh.node_argv(bin_dir, LINE, CAR, car.router_endpoint,
                                             *NODE_PARAMS), lifetime=180, env=env).__enter__()
        feed = net.proc(car.ns, fh.feeder_argv(0, imu_hz=200.0), lifetime=180, env=env,
                        stdin=True).__enter__()
        fh.wait_until("the feeder matched the node", lambda: fh.events(feed, "ready"), 30,
                      explain=lambda: node.stderr_text()[-3000:])
        feed.send(f'{{"speed": {SPEED}, "load": {LOAD}}}')
        # The load change republishes /ride/modes; a 2 s IMU window gives /ride/measured.
        fh.wait_until("all six outputs at the probe", lambda: {
            k.rsplit("/", 1)[1] for k in keys_seen(router)} >= set(fh.OUTPUTS), 30,
            explain=lambda: f"keys: {sorted(keys_seen(router))}; node: "
                            f"{node.stderr_text()[-2000:]}")
        time.sleep(3.0)  # a few more samples per key for the sequence checks
        yield net, router, node, started_ns
    finally:
        net.close()


def keys_seen(router) -> set[str]:
    return {e["key"] for e in fh.events(router, "sample")}


def car_samples(router) -> dict[str, list[dict]]:
    by_key = defaultdict(list)
    for e in fh.events(router, "sample"):
        if e["key"].startswith(PREFIX):
            by_key[e["key"]].append(e)
    return by_key


def test_key_layout_is_metro_line_car_ride_output(wire):
    _, router, _, _ = wire
    assert keys_seen(router) == {f"{PREFIX}ride/{o}" for o in fh.OUTPUTS}


def test_payloads_are_cdr_decodable_against_msg(wire):
    _, router, _, _ = wire
    store = rt.typestore()
    for key, samples in car_samples(router).items():
        msgtype = fh.OUTPUTS[key.rsplit("/", 1)[1]]
        for e in samples:
            msg = fh.decode(store, e["payload"], msgtype)
            raw = bytes.fromhex(e["payload"])
            again = bytes(store.serialize_cdr(msg, msgtype))
            # Nothing but the message: re-encoding gives the same bytes, up to the 0-3 bytes
            # of final alignment padding a CDR writer may or may not append.
            assert raw[:len(again)] == again and len(raw) - len(again) in range(4) \
                and not any(raw[len(again):]), (key, raw.hex(), again.hex())
            assert msg.header.frame_id == "operator_floor", key
    comfort = [fh.decode(store, e["payload"], fh.OUTPUTS["comfort"])
               for e in car_samples(router)[PREFIX + "ride/comfort"]]
    # The feeder's values reach the Zenoh side unchanged (the same doubles, exact).
    assert any(c.speed == SPEED and c.load_fraction == LOAD for c in comfort), \
        [(c.speed, c.load_fraction) for c in comfort]
    modes = [fh.decode(store, e["payload"], fh.OUTPUTS["modes"])
             for e in car_samples(router)[PREFIX + "ride/modes"]]
    assert modes[-1].load_fraction == LOAD and len(modes[-1].modes) == 23


def test_attachment_sequence_timestamp_and_gid(wire):
    _, router, _, started_ns = wire
    gids = set()
    for key, samples in car_samples(router).items():
        atts = [fh.Attachment.parse(bytes.fromhex(e["attachment"])) for e in samples]
        seqs = [a.seq for a in atts]
        # Per key from 1 (up to those sent before the car's session was up); then, over a
        # healthy reliable link, every sample arrives: consecutive numbers, no hole.
        assert 1 <= seqs[0] <= first_seq_bound(atts[0].stamp_ns, started_ns), (key, seqs[:10])
        assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), (key, seqs)
        for a, e in zip(atts, samples):
            assert 0 <= e["t_ns"] - a.stamp_ns < STAMP_SLACK_NS, (key, a.stamp_ns, e["t_ns"])
        gids |= {a.gid for a in atts}
    assert len(gids) == 1, [g.hex() for g in gids]
    assert next(iter(gids)) == car_gid(LINE, CAR), (next(iter(gids)).hex(), car_gid(LINE, CAR).hex())


def car_gid(line: str, car_id: str) -> bytes:
    """The car's GID as src/fleet/attachment.rs (Gid::of_car) defines it, recomputed here with
    Python's hashlib: the first 16 bytes of SHA-256 over a fixed tag, the line and the id, so it
    survives restarts and differs between cars."""
    h = hashlib.sha256(b"metro_ride fleet car\0" + line.encode() + b"\0" + car_id.encode())
    return h.digest()[:16]


def test_source_timestamp_is_at_publication(wire):
    """The attachment's stamp is taken when the output is published: not before the node's own
    header stamp of that evaluation (same wall clock: use_sim_time is false), and within one
    evaluation period (0.5 s at 2 Hz) after it."""
    _, router, _, _ = wire
    store = rt.typestore()
    for e in car_samples(router)[PREFIX + "ride/comfort"]:
        a = fh.Attachment.parse(bytes.fromhex(e["attachment"]))
        h = fh.decode(store, e["payload"], fh.OUTPUTS["comfort"]).header.stamp
        header_ns = h.sec * 10**9 + h.nanosec
        assert 0 <= a.stamp_ns - header_ns < 500_000_000, (a.stamp_ns, header_ns)


def test_liveliness_token_is_the_cars(wire):
    _, router, _, _ = wire
    alive = fh.events(router, "alive")
    assert [(e["key"], e["kind"]) for e in alive] == [(f"{PREFIX}alive", "put")], alive


def test_a_late_subscriber_gets_the_latest_of_every_output(wire):
    """The history cache (zenoh-ext AdvancedPublisher, 1 per key): a subscriber joining now,
    with history, gets every output's latest sample, including /ride/modes, published once
    at the load change seconds ago, at its latest sequence number."""
    net, router, _, _ = wire
    published = {k: fh.Attachment.parse(bytes.fromhex(v[-1]["attachment"])).seq
                 for k, v in car_samples(router).items()}
    with net.proc(net.centre, fh.probe_argv(
            "--mode", "client", "--connect", "tcp/127.0.0.1:7447",
            "--advanced-sub", PREFIX + "ride/*"), lifetime=30) as late:
        got = fh.wait_until("the cache's latest of the six outputs", lambda: (
            {e["key"] for e in fh.events(late, "history")} >= set(published)), 10,
            explain=lambda: str({e["key"] for e in fh.events(late, "history")}))
    assert got
    first = {}
    for e in fh.events(late, "history"):
        first.setdefault(e["key"], fh.Attachment.parse(bytes.fromhex(e["attachment"])).seq)
    modes_key = PREFIX + "ride/modes"
    # modes is not republished in between: the cached sample is the last one sent live.
    assert first[modes_key] == fh.Attachment.parse(bytes.fromhex(
        car_samples(router)[modes_key][-1]["attachment"])).seq
    for k, seq in published.items():
        assert first[k] >= seq, (k, first[k], seq)


def test_restart_keeps_the_gid_and_restarts_the_sequence(wire, bin_dir):
    """The GID is a stable hash of (line, car_id): the same after the node restarts; the
    sequence numbers start again from 1; the token goes and comes back."""
    net, router, node, _ = wire
    car = net.cars[0]
    gid = fh.Attachment.parse(bytes.fromhex(
        car_samples(router)[PREFIX + "ride/comfort"][0]["attachment"])).gid
    n_before = len(car_samples(router)[PREFIX + "ride/comfort"])
    node.kill()  # SIGTERM: a clean stop
    fh.wait_until("the token gone", lambda: [e["kind"] for e in fh.events(router, "alive")]
                  == ["put", "delete"], fh.ZENOH_LEASE_S)
    env = dict(os.environ, ROS_DOMAIN_ID="0")
    restarted_ns = time.time_ns()
    with net.proc(car.ns, fh.node_argv(bin_dir, LINE, CAR, car.router_endpoint, *NODE_PARAMS),
                  lifetime=60, env=env):
        fh.wait_until("comfort from the restarted node", lambda: len(
            car_samples(router)[PREFIX + "ride/comfort"]) > n_before, 20)
        fh.wait_until("the token back", lambda: [e["kind"] for e in fh.events(router, "alive")]
                      == ["put", "delete", "put"], 10)
    comfort = car_samples(router)[PREFIX + "ride/comfort"]
    before = fh.Attachment.parse(bytes.fromhex(comfort[n_before - 1]["attachment"]))
    after = fh.Attachment.parse(bytes.fromhex(comfort[n_before]["attachment"]))
    assert after.gid == gid, (after.gid.hex(), gid.hex())
    # Numbered from 1 again (up to those sent before the session was up), not continued.
    assert 1 <= after.seq <= first_seq_bound(after.stamp_ns, restarted_ns), after.seq
    assert after.seq < before.seq, (after.seq, before.seq)
