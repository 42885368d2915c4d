"""The fleet over a multi-host topology (issue 20, "How it is checked", docs/fleet.md).

fleet_net.py makes a control-centre namespace and three car namespaces, each car on its own veth
link (10.77.<i>.2 to the centre's 10.77.<i>.1). The centre runs ``metro_ride fleet --listen
tcp/0.0.0.0:7447 --http 127.0.0.1:8080``; each car runs a real metro_ride_node with the fleet
settings (client of tcp/10.77.<i>.1:7447) and its own lo-only DDS graph, fed speed and load by
the Cyclone feeder in that car's namespace. In the centre namespace an independent Zenoh client
(PyPI eclipse-zenoh) records every ``metro/fleet/summary`` and every car output as it arrives,
and a poller reads ``GET /api/cars`` every 100 ms. All clocks are the machine's one wall clock.

Checked, in order (one topology for the module; the last test kills a car):
1. every car is on the centre, online, within 5 s of its node being started;
2. a car's comfort reaches the summary within 1 s of its publication (attachment stamp);
3. taking car 2's link down for 30 s: it goes offline within Zenoh's lease (10 s) plus the
   reconnection check, the other cars stay online and current, its DDS side goes on, and once
   the link is back it is online with the state it reached during the outage (nothing of the
   latest lost) and the centre counts samples missed for it (> 0, no more than the independent
   subscriber's holes) and for no other car;
4. the per-car history of weighted rms over the last hour follows what the car published;
5. SIGKILL of car 0's node: offline within the liveliness timeout, the others online.

Skipped (with the reason) while target/release/metro_ride has no ``fleet`` subcommand or
metro_ride_node no fleet settings; the summary checks also while msg/ has no FleetSummary.
"""

from __future__ import annotations

import os
import sys
import time

import fleet_harness as fh
import pytest
import ros_types as rt
from fleet_net import FleetNet, NetnsUnavailable

HTTP_PORT = 8080
CARS = [("green", "car00", 10.0), ("green", "car01", 12.0), ("orange", "car02", 14.0)]
NODE_PARAMS = ("evaluation_rate_hz:=2.0",)
EVAL_HZ = 2.0
#: The issue's bounds.
APPEAR_S = 5.0
COMFORT_TO_SUMMARY_S = 1.0
OUTAGE_S = 30.0
#: A client whose router went away retries it with a back-off of 1, 2, 4 s (zenoh 1.x defaults,
#: connect/retry): after the link is back it reconnects within 4 s plus the handshake; 10 s
#: leaves room for a loaded 2-core machine.
RECONNECT_S = 10.0


class Fleet:
    def __init__(self, net, centre, probe, poller, cars, feeds, started_ns):
        self.net, self.centre, self.probe, self.poller = net, centre, probe, poller
        self.nodes, self.feeds, self.started_ns = cars, feeds, started_ns
        self.store = rt.typestore()

    def snapshots(self) -> list[fh.Snapshot]:
        """The centre's view from every source there is: the summaries (when msg/ defines
        FleetSummary) and /api/cars, in arrival order within each source."""
        out = fh.api_snapshots(self.poller)
        if fh.summary_msg_defined():
            out = fh.summary_snapshots(self.probe, self.store) + out
        return out

    def sources(self) -> list[str]:
        return ["summary", "api"] if fh.summary_msg_defined() else ["api"]

    def comfort_samples(self, line, car_id):
        """(arrival ns, attachment, RideComfort) of every comfort the probe got from a car."""
        key = f"metro/{line}/{car_id}/ride/comfort"
        return [(e["t_ns"], fh.Attachment.parse(bytes.fromhex(e["attachment"])),
                 fh.decode(self.store, e["payload"], fh.OUTPUTS["comfort"]))
                for e in fh.events(self.probe, "sample") if e["key"] == key]

    def explain(self) -> str:
        return (f"centre stderr: {self.centre.stderr_text()[-3000:]}\n"
                f"last /api/cars: {(fh.events(self.poller, 'http') or [{}])[-1]}")


@pytest.fixture(scope="module")
def fleet(bin_dir):
    fh.require(*fh.centre_has_fleet(bin_dir))
    fh.require(*fh.node_has_fleet(bin_dir))
    env = dict(os.environ, ROS_DOMAIN_ID="0")  # each car has its own DDS graph on its own lo
    try:
        net = FleetNet(cars=len(CARS)).__enter__()
    except NetnsUnavailable as e:
        pytest.skip(f"named network namespaces are not available here: {e}")
    try:
        centre = net.proc(net.centre, fh.centre_argv(bin_dir, HTTP_PORT), lifetime=300).__enter__()
        probe = net.proc(net.centre, fh.probe_argv(
            "--mode", "client", "--connect", "tcp/127.0.0.1:7447", "--sub", fh.SUMMARY_KEY,
            "--sub", "metro/*/*/ride/*", "--liveliness", "metro/*/*/alive"),
            lifetime=300).__enter__()
        probe.wait_stdout('"ready"', timeout=20)
        poller = net.proc(net.centre, [sys.executable, fh.HTTP_POLL,
                                       f"http://127.0.0.1:{HTTP_PORT}/api/cars"],
                          lifetime=300).__enter__()
        fh.wait_until("the centre's /api/cars answering", lambda: fh.api_snapshots(poller), 20,
                      explain=lambda: centre.stderr_text()[-3000:])
        nodes, feeds, started = [], [], []
        for car, (line, car_id, speed) in zip(net.cars, CARS):
            started.append(time.time_ns())
            node, feed = fh.start_car(net, car.ns, fh.node_argv(
                bin_dir, line, car_id, car.router_endpoint, *NODE_PARAMS), speed, env)
            nodes.append(node)
            feeds.append(feed)
        fh.wait_fed(nodes, feeds)
        yield Fleet(net, centre, probe, poller, nodes, feeds, started)
    finally:
        net.close()



def test_every_car_appears_within_5_s(fleet):
    for source in fleet.sources():
        for (line, car_id, _), t0 in zip(CARS, fleet.started_ns):
            snaps = lambda: [s for s in fleet.snapshots() if s.source == source]  # noqa: E731
            got = fh.wait_until(
                f"{line}/{car_id} online in the centre's {source}",
                lambda: fh.first(snaps(), lambda s: fh.online(s, line, car_id), t0),
                APPEAR_S + 10, explain=fleet.explain)
            # From starting the node (its DDS and Zenoh setup included) to the centre showing
            # it. The API is polled every 100 ms, within the 5 s.
            took = (got.t_ns - t0) / 1e9
            print(f"{source}: {line}/{car_id} online {took:.2f} s after its node started")
            assert took <= APPEAR_S, (source, line, car_id, took)
    s = fleet.snapshots()[-1]
    assert set(s.cars) == {(line, car_id) for line, car_id, _ in CARS}


def test_comfort_reaches_the_summary_within_1_s(fleet):
    """Car 1's speed is stepped five times; each step's first comfort sample (its attachment
    stamp: the car's wall clock at publication) is matched with the first summary (and API
    answer) showing that comfort for car 1: the same speed and the same a_w, exactly (the
    doubles are copied, not computed). The issue's bound is 1 s; the contract's own is 50 ms
    of coalescing after the change."""
    line, car_id, speed0 = CARS[1]
    feed = fleet.feeds[1]
    steps = [speed0 + 0.5 * k for k in range(1, 6)]  # > the 0.25 m/s change threshold
    for v in steps:
        feed.send(f'{{"speed": {v}}}')
        time.sleep(1.5)
    fh.wait_until("the last step in the centre", lambda: fh.first(
        fleet.snapshots(), lambda s: s.car(line, car_id) is not None
        and fh.car_value(s.car(line, car_id), "speed") == steps[-1]), 5, explain=fleet.explain)
    comforts = fleet.comfort_samples(line, car_id)
    for source in fleet.sources():
        snaps = [s for s in fleet.snapshots() if s.source == source]
        for v in steps:
            pub = next((x for x in comforts if x[2].speed == v), None)
            assert pub is not None, (v, [x[2].speed for x in comforts])
            _, att, msg = pub
            seen = fh.first(snaps, lambda s: s.car(line, car_id) is not None
                            and fh.car_value(s.car(line, car_id), "speed") == v
                            and fh.car_value(s.car(line, car_id), "a_w")
                            == msg.governing_weighted_rms)
            assert seen is not None, (source, v)
            took = (seen.t_ns - att.stamp_ns) / 1e9
            print(f"{source}: comfort at {v} m/s in the centre {took * 1000:.0f} ms after "
                  f"its publication")
            # The API poll adds up to its 100 ms period to what it measures.
            assert 0 < took <= COMFORT_TO_SUMMARY_S, (source, v, took)
            assert fh.car_value(seen.car(line, car_id), "comfort_class") == msg.comfort_class


def test_a_30_s_link_outage_loses_no_latest_state_and_counts_the_missed(fleet):
    net = fleet.net
    cut = 2
    line, car_id, speed0 = CARS[cut]
    feed = fleet.feeds[cut]
    net.link_down(cut)
    t_down = time.time_ns()
    time.sleep(2.0)
    # New state for the cut car while it cannot reach the centre.
    new_speed, new_load = speed0 + 3.0, 0.9
    feed.send(f'{{"speed": {new_speed}, "load": {new_load}}}')
    # Meanwhile the other cars' speeds change too, and must keep reaching the centre.
    for i in (0, 1):
        fleet.feeds[i].send(f'{{"speed": {CARS[i][2] + 1.0}}}')
    time.sleep(OUTAGE_S - 2.0)
    t_up_cmd = time.time_ns()
    net.link_up(cut)
    t_up = time.time_ns()
    fh.wait_until(f"{line}/{car_id} online again with its new state", lambda: fh.first(
        fleet.snapshots(), lambda s: fh.online(s, line, car_id)
        and fh.car_value(s.car(line, car_id), "speed") == new_speed
        and fh.car_value(s.car(line, car_id), "load") == new_load, t_up), RECONNECT_S,
        explain=fleet.explain)
    time.sleep(2.0)  # a summary or two after the reconnection
    snaps = fleet.snapshots()
    for source in fleet.sources():
        mine = [s for s in snaps if s.source == source]
        # Offline during the outage: a cut cable sends no FIN, so the lease (10 s) decides;
        # the centre shows it within the lease plus its own coalescing and the poll period.
        off = fh.first(mine, lambda s: not fh.online(s, line, car_id), t_down)
        assert off is not None and off.t_ns < t_up_cmd, (source, "never offline during outage")
        took = (off.t_ns - t_down) / 1e9
        print(f"{source}: cut car offline {took:.1f} s after its link went down")
        assert took <= fh.ZENOH_LEASE_S + 2.0, (source, took)
        # The other cars stayed online through the outage and their new speeds arrived.
        for i in (0, 1):
            l_, c_, v_ = CARS[i]
            assert all(fh.online(s, l_, c_) for s in mine if t_down <= s.t_ns <= t_up), (source, c_)
            assert fh.first(mine, lambda s: s.car(l_, c_) is not None
                            and fh.car_value(s.car(l_, c_), "speed") == v_ + 1.0,
                            t_down) is not None, (source, c_)
        # Nothing of the latest lost: after the outage every car shows what it last published.
        last = mine[-1]
        for l_, c_, v_ in CARS:
            assert fh.online(last, l_, c_), (source, c_)
        assert fh.car_value(last.car(line, car_id), "speed") == new_speed
        assert fh.car_value(last.car(line, car_id), "load") == new_load
        for i in (0, 1):
            assert fh.car_value(last.car(*CARS[i][:2]), "speed") == CARS[i][2] + 1.0

    # Samples missed: the car published ~4 outputs at 2 Hz during the outage; the centre counts
    # them missed once the link is back. An independent bound: the holes in the attachment
    # sequence numbers this probe (a subscriber on the same router) saw across the outage.
    holes = 0
    for out in fh.OUTPUTS:
        key = f"metro/{line}/{car_id}/ride/{out}"
        seqs = sorted(fh.Attachment.parse(bytes.fromhex(e["attachment"])).seq
                      for e in fh.events(fleet.probe, "sample") if e["key"] == key)
        holes += sum(b - a - 1 for a, b in zip(seqs, seqs[1:]) if b > a + 1)
    # At least a lease's worth of 4 outputs at 2 Hz went nowhere (no session to send them on).
    assert holes >= 4 * EVAL_HZ * (OUTAGE_S - fh.ZENOH_LEASE_S) * 0.8, holes
    for source in fleet.sources():
        last = [s for s in snaps if s.source == source][-1]
        missed = fh.car_value(last.car(line, car_id), "samples_missed")
        print(f"{source}: {missed} samples missed counted for the cut car; probe's holes {holes}")
        # <= holes + one per output: the centre recovers the cached latest sample per key (so
        # it may count fewer), and may see one sample at the edge of the outage that the probe
        # lost, or the reverse.
        assert 0 < missed <= holes + len(fh.OUTPUTS), (source, missed, holes)
        for i in (0, 1):
            assert fh.car_value(last.car(*CARS[i][:2]), "samples_missed") == 0, (source, i)

    # The DDS side went on: the cut car's comfort kept coming on its own lo at the evaluation
    # rate (2 Hz; 80 % for scheduling) and followed the new speed.
    dds = [e for e in fh.events(feed, "comfort") if t_down <= e["t_ns"] <= t_up]
    assert len(dds) >= 0.8 * EVAL_HZ * OUTAGE_S, len(dds)
    assert any(e["speed"] == new_speed for e in dds)
    # The car reports its link on /diagnostics (docs/fleet.md: "metro_ride: fleet link").
    diags = fh.events(feed, "diag")
    assert any(d["name"] == "metro_ride: fleet link" for d in diags), diags[-3:]


def test_history_follows_what_the_car_published(fleet):
    """GET /api/cars/<line>/<car_id>/history: [{t, a_w}], t in seconds since the UNIX epoch
    (the tests' reading of docs/fleet.md), in order, within this module's life; every a_w within
    what the car published (a point may be one sample or an energy mean of several, never
    outside them). At least 3 points: by now car 1 has published for about 45 s at 2 Hz, so
    even one point per 10-s bucket (the centre's, src/fleet/history.rs) gives 4."""
    line, car_id, _ = CARS[1]
    body = fh.http_json(fleet.net, fleet.net.centre,
                        f"http://127.0.0.1:{HTTP_PORT}/api/cars/{line}/{car_id}/history")
    now = time.time()
    assert isinstance(body, list) and len(body) >= 3, str(body)[:300]
    ts = [p["t"] for p in body]
    assert ts == sorted(ts), ts[:20]
    assert fleet.started_ns[1] / 1e9 - 1.0 <= ts[0] and ts[-1] <= now + 1.0, (ts[0], ts[-1], now)
    published = [x[2].governing_weighted_rms for x in fleet.comfort_samples(line, car_id)]
    lo, hi = min(published), max(published)
    for p in body:
        # 1e-9 relative: an average of doubles may round in its last bits.
        assert lo * (1 - 1e-9) <= p["a_w"] <= hi * (1 + 1e-9), (p, lo, hi)


def test_killing_a_car_marks_it_offline_within_the_liveliness_timeout(fleet):
    line, car_id, _ = CARS[0]
    fleet.nodes[0].sigkill()
    t_kill = time.time_ns()
    # A killed process's TCP connection is closed by the kernel at once, so the router sees
    # the token go at once; if that close were lost, the lease (10 s) would. The bound is the
    # lease, plus 1 s for the centre's coalescing (50 ms) and the API poll period (0.1 s).
    bound = fh.ZENOH_LEASE_S + 1.0
    for source in fleet.sources():
        got = fh.wait_until(f"{line}/{car_id} offline in the {source}", lambda: fh.first(
            [s for s in fleet.snapshots() if s.source == source],
            lambda s: s.car(line, car_id) is not None and not fh.online(s, line, car_id),
            t_kill), bound + 2, explain=fleet.explain)
        took = (got.t_ns - t_kill) / 1e9
        print(f"{source}: killed car offline {took:.2f} s after SIGKILL")
        assert took <= bound
        for l_, c_, _ in CARS[1:]:
            assert fh.online(got, l_, c_)
    if fh.summary_msg_defined():
        s = [e for e in fh.events(fleet.probe, "sample") if e["key"] == fh.SUMMARY_KEY][-1]
        msg = fh.decode(fleet.store, s["payload"], fh.SUMMARY_TYPE)
        assert (msg.cars_online, msg.cars_offline) == (2, 1)
