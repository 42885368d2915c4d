"""A car talks to exactly its configured endpoint and is told nothing of anyone else (issue #30,
items 6 and 7; docs/fleet.md "Session", "Security").

Everything runs in this session's lo-only namespace (conftest) on 127.0.0.1, except the
across-hosts test (fleet_net.py's namespaces, each process through netns_fleet.sh); the hostile
or independent sessions are PyPI eclipse-zenoh, multicast scouting off everywhere.

Checked:
1. gossip: a listening eclipse-zenoh peer that reached a gossiping eclipse-zenoh router (Zenoh's
   defaults, standing in for a misconfigured centre) is connected to by a default peer that
   reached the same router (the positive twin: gossip does carry its locator), but never by a
   ``metro_ride_node`` in ``fleet.mode peer`` connected to that router, while that node is
   online there;
   and the same across hosts: in fleet_net.py's namespaces, the gossiping router and a
   listening peer in the centre, the node (peer mode) in car 0, a default peer in car 1 (the
   twin, which does reach the listening peer across its own link);
2. the same against ``metro_ride fleet``: the centre gossips no locator (a default peer never
   reaches the listening one), and the peer-mode node is online in /api/cars;
3. with a keystore, a console's subscriptions never reach a car: a car01 session without rules
   of its own (tampered) declaring publishers sees its own output key matched (the centre's
   subscription: the twin) but neither a key only a console subscribed to (another car's) nor
   the summary the console reads;
4. with a keystore, a console's query with a payload never reaches a car's queryable, while
   the same query from a session with the centre's certificate (a joined centre) does.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import fleet_harness as fh
import pytest
import zenoh
from procs import Proc

#: Longest wait for what must happen; far above the milliseconds it takes on lo.
WAIT_S = 20.0
#: How long what must not happen is watched for, after its twin was seen: many gossip rounds
#: (Zenoh sends link states on every change, at once) and the car's 1-2-4 s connect retries.
QUIET_S = 5.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def require_binaries(bin_dir: Path, node: bool = True) -> None:
    checks = [fh.centre_has_fleet(bin_dir)] + ([fh.node_has_fleet(bin_dir)] if node else [])
    for ok, reason in checks:
        if not ok and os.environ.get("CI"):
            pytest.fail(reason)
        fh.require(ok, reason)


def api_cars(http: int) -> list:
    with urllib.request.urlopen(f"http://127.0.0.1:{http}/api/cars", timeout=10) as r:
        return json.loads(r.read())


def config(mode: str, connect: list[str], listen: list[str] | None = None,
           gossip: bool | None = None, tls: tuple[str, ...] | None = None) -> zenoh.Config:
    """An eclipse-zenoh configuration; gossip left at Zenoh's default unless given."""
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(mode))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("connect/endpoints", json.dumps(connect))
    c.insert_json5("listen/endpoints", json.dumps(listen or []))
    if gossip is not None:
        c.insert_json5("scouting/gossip/enabled", json.dumps(gossip))
    if tls is not None:
        ca, cert, key = tls
        c.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(ca))
        c.insert_json5("transport/link/tls/connect_certificate", json.dumps(cert))
        c.insert_json5("transport/link/tls/connect_private_key", json.dumps(key))
        c.insert_json5("transport/link/tls/enable_mtls", "true")
    return c


def peers(session: zenoh.Session) -> set[str]:
    return {str(z) for z in session.info.peers_zid()}


def node_argv(bin_dir: Path, car_id: str, endpoint: str, *params: str) -> list:
    """The node in fleet.mode peer (the mode where gossip would matter)."""
    argv = fh.node_argv(bin_dir, "green", car_id, endpoint, "fleet.mode:=peer", *params)
    assert argv[-1] == "fleet.mode:=peer"
    return argv


def alive(session: zenoh.Session, car_id: str) -> bool:
    replies = session.liveliness().get(f"metro/green/{car_id}/alive", timeout=2.0)
    return any(r.ok is not None for r in replies)


def test_a_peer_car_never_follows_a_routers_gossip(bin_dir, domain_id):
    require_binaries(bin_dir)
    router_port, hostile_port = free_port(), free_port()
    router_ep, hostile_ep = f"tcp/127.0.0.1:{router_port}", f"tcp/127.0.0.1:{hostile_port}"
    router = zenoh.open(config("router", [], [router_ep]))
    hostile = zenoh.open(config("peer", [router_ep], [hostile_ep]))
    try:
        # The positive twin: a peer with Zenoh's defaults that reached the router is told of
        # the hostile peer and connects to it.
        twin = zenoh.open(config("peer", [router_ep]))
        twin_zid = str(twin.info.zid())
        try:
            fh.wait_until("the default peer connecting to the gossiped one",
                          lambda: twin_zid in peers(hostile), WAIT_S, poll=0.1)
        finally:
            twin.close()
        fh.wait_until("the default peer gone", lambda: twin_zid not in peers(hostile), WAIT_S,
                      poll=0.1)
        with Proc(node_argv(bin_dir, "gossiped", router_ep), lifetime=120) as node:
            fh.wait_until("the peer-mode node online at the router",
                          lambda: alive(router, "gossiped"), WAIT_S, poll=0.2,
                          explain=lambda: node.stderr_text()[-2000:])
            deadline = time.monotonic() + QUIET_S
            while time.monotonic() < deadline:
                assert not peers(hostile), \
                    f"the car opened a session with the gossiped peer: {peers(hostile)}"
                time.sleep(0.1)
            assert node.p.poll() is None, node.stderr_text()[-2000:]
    finally:
        hostile.close()
        router.close()


def test_across_hosts_a_peer_car_talks_only_to_its_endpoint(bin_dir, domain_id):
    from fleet_net import ZENOH_PORT, FleetNet, NetnsUnavailable

    require_binaries(bin_dir)
    try:
        net = FleetNet(cars=2).__enter__()
    except NetnsUnavailable as e:
        if os.environ.get("CI"):
            pytest.fail(str(e))
        pytest.skip(str(e))
    try:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))
        router = net.proc(net.centre, fh.probe_argv(
            "--mode", "router", "--gossip", "--listen", f"tcp/0.0.0.0:{ZENOH_PORT}",
            "--liveliness", "metro/*/*/alive"), lifetime=120).__enter__()
        router.wait_stdout('"ready"', timeout=WAIT_S)
        hostile = net.proc(net.centre, fh.probe_argv(
            "--mode", "peer", "--gossip", "--connect", f"tcp/127.0.0.1:{ZENOH_PORT}",
            "--listen", f"tcp/0.0.0.0:{ZENOH_PORT + 1}", "--report-peers"),
            lifetime=120).__enter__()
        hostile.wait_stdout('"ready"', timeout=WAIT_S)
        car0, car1 = net.cars
        twin = net.proc(car1.ns, fh.probe_argv(
            "--mode", "peer", "--gossip", "--connect", car1.router_endpoint),
            lifetime=120).__enter__()
        twin_zid = json.loads(twin.wait_stdout('"ready"', timeout=WAIT_S))["zid"]

        def hostile_peers() -> set[str]:
            reports = fh.events(hostile, "peers")
            return set(reports[-1]["peers"]) if reports else set()
        fh.wait_until("car 1's default peer reaching the gossiped peer across its link",
                      lambda: twin_zid in hostile_peers(), WAIT_S, poll=0.2)
        node = net.proc(car0.ns, node_argv(bin_dir, "far", car0.router_endpoint),
                        lifetime=120, env=env).__enter__()
        fh.wait_until("car 0's peer-mode node online at the router",
                      lambda: any(e["key"] == "metro/green/far/alive" and e["kind"] == "put"
                                  for e in fh.events(router, "alive")), WAIT_S, poll=0.2,
                      explain=lambda: node.stderr_text()[-2000:])
        t_online = time.time_ns()
        time.sleep(QUIET_S)
        after = [set(e["peers"]) for e in fh.events(hostile, "peers") if e["t_ns"] > t_online]
        assert len(after) >= QUIET_S / 0.5, f"{len(after)} peer reports in {QUIET_S} s"
        assert all(p <= {twin_zid} for p in after), \
            f"the hostile peer had sessions besides car 1's twin: {after[-1]}"
        assert node.p.poll() is None, node.stderr_text()[-2000:]
    finally:
        net.close()


def test_the_centre_gossips_no_locator(bin_dir, domain_id):
    require_binaries(bin_dir)
    port, hostile_port, http = free_port(), free_port(), free_port()
    centre_ep, hostile_ep = f"tcp/127.0.0.1:{port}", f"tcp/127.0.0.1:{hostile_port}"
    with Proc([bin_dir / "metro_ride", "fleet", "--listen", centre_ep,
               "--http", f"127.0.0.1:{http}"], lifetime=120) as centre:
        centre.wait_stderr("fleet page on", timeout=WAIT_S)
        hostile = zenoh.open(config("peer", [centre_ep], [hostile_ep]))
        try:
            with Proc(node_argv(bin_dir, "quiet", centre_ep), lifetime=120) as node:
                def listed():
                    return any(c["car_id"] == "quiet" and c["online"] for c in api_cars(http))
                fh.wait_until("the peer-mode node online in /api/cars", listed, WAIT_S,
                              poll=0.2, explain=lambda: node.stderr_text()[-2000:])
                # A peer with Zenoh's defaults (gossip on, autoconnect to peers) connects to the
                # centre: the centre tells it of no one.
                twin = zenoh.open(config("peer", [centre_ep]))
                try:
                    deadline = time.monotonic() + QUIET_S
                    while time.monotonic() < deadline:
                        assert not peers(hostile), \
                            f"the centre gossiped the hostile peer's locator: {peers(hostile)}"
                        time.sleep(0.1)
                    assert any(True for _ in twin.info.routers_zid()), "the twin never connected"
                finally:
                    twin.close()
                assert node.p.poll() is None, node.stderr_text()[-2000:]
        finally:
            hostile.close()


@pytest.fixture(scope="module")
def keystore():
    d = Path(tempfile.mkdtemp(prefix="metro_ride_fleet_isolation_"))
    env = dict(os.environ, METRO_RIDE_FLEET_CARS="green/car01 green/car02")
    subprocess.run(["sh", str(fh.REPO / "launch_scripts" / "make_keystore.sh"), str(d / "ks")],
                   env=env, check=True, capture_output=True, timeout=120)
    yield d / "ks"
    shutil.rmtree(d, ignore_errors=True)


def identity(keystore: Path, who: str) -> tuple[str, str, str]:
    fleet = keystore / "fleet"
    d = fleet / who
    return str(fleet / "ca.cert.pem"), str(d / "cert.pem"), str(d / "key.pem")


@pytest.fixture
def secure_centre(bin_dir, keystore):
    require_binaries(bin_dir, node=False)
    port = free_port()
    with Proc([bin_dir / "metro_ride", "fleet", "--keystore", keystore,
               "--listen", f"tls/127.0.0.1:{port}"], lifetime=120) as centre:
        centre.wait_stderr("fleet: router", timeout=WAIT_S)
        yield centre, f"tls/127.0.0.1:{port}"


def test_a_consoles_subscriptions_never_reach_a_car(secure_centre, keystore):
    centre, ep = secure_centre
    console = zenoh.open(config("client", [ep], tls=identity(keystore, "console")))
    car01 = zenoh.open(config("client", [ep], tls=identity(keystore, "cars/green/car01")))
    try:
        summaries = console.declare_subscriber(fh.SUMMARY_KEY)
        watched = console.declare_subscriber("metro/green/car02/**")
        # The console reads the summary (its grant works) ...
        fh.wait_until("a summary at the console", lambda: summaries.try_recv() is not None,
                      WAIT_S, poll=0.1, explain=lambda: centre.stderr_text()[-2000:])
        own = car01.declare_publisher("metro/green/car01/ride/comfort")
        other = car01.declare_publisher("metro/green/car02/secret")
        summary = car01.declare_publisher(fh.SUMMARY_KEY)
        # ... and car01 is told of the centre's subscription (the twin) ...
        fh.wait_until("car01's output key matched by the centre's subscription",
                      lambda: own.matching_status.matching, WAIT_S, poll=0.1)
        # ... but never of the console's.
        deadline = time.monotonic() + QUIET_S
        while time.monotonic() < deadline:
            assert not other.matching_status.matching, \
                "car01 was told a console watches car02"
            assert not summary.matching_status.matching, \
                "car01 was told a console reads the summary"
            time.sleep(0.1)
        del watched
    finally:
        car01.close()
        console.close()


def test_a_consoles_query_never_reaches_a_car(secure_centre, keystore):
    centre, ep = secure_centre
    car01 = zenoh.open(config("client", [ep], tls=identity(keystore, "cars/green/car01")))
    got: list[tuple[str, int]] = []

    def on_query(q):
        size = 0 if q.payload is None else len(q.payload.to_bytes())
        got.append((str(q.key_expr), size))
        q.reply("metro/green/car01/ride/comfort/@adv/pub/probe", b"cached")

    queryable = car01.declare_queryable("metro/green/car01/ride/comfort/@adv/pub/probe",
                                        on_query)
    payload = bytes(256 << 10)
    selector = "metro/*/*/ride/*/@adv/**"
    try:
        # The twin: a joined centre's query (trusted with everything) reaches the queryable.
        joined = zenoh.open(config("client", [ep], tls=identity(keystore, "centre")))
        try:
            def answered():
                replies = joined.get(selector, payload=b"twin", timeout=2.0)
                return any(r.ok is not None for r in replies)
            fh.wait_until("the joined centre's query answered by car01", answered, WAIT_S,
                          poll=0.2, explain=lambda: centre.stderr_text()[-2000:])
        finally:
            joined.close()
        assert any(size == len(b"twin") for _, size in got), got
        got.clear()
        console = zenoh.open(config("client", [ep], tls=identity(keystore, "console")))
        try:
            for _ in range(5):
                replies = list(console.get(selector, payload=payload, timeout=1.0))
                assert not any(r.ok is not None for r in replies), "car01 answered the console"
            time.sleep(1.0)
        finally:
            console.close()
        assert not got, f"the console's queries reached car01: {got}"
        del queryable
    finally:
        car01.close()
