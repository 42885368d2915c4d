"""The fleet link with mutual TLS and access control over the multi-host topology (issue 21,
"The fleet link"; docs/fleet.md "Security").

make_keystore.sh writes a keystore for the cars green/car00 and green/car01, the centre's
certificate naming the centre's addresses on both car links. fleet_net.py makes the centre's
namespace and two car namespaces. The centre runs ``metro_ride fleet --keystore KS --http
127.0.0.1:8080`` (tls/0.0.0.0:7447). Car 0 runs a real metro_ride_node with ``fleet.keystore``
and ``tls/10.77.0.1:7447``, fed by the Cyclone feeder; car 1 runs one with the foreign keystore
(car01's name, but a certificate issued by another CA). In the centre's namespace independent
Zenoh clients (PyPI eclipse-zenoh): a console with its certificate, and a tampered car00 (its
certificate, none of the car's own rules) subscribed to everything, and later a second session
of it publishing under car01's keys. /api/cars is polled every 100 ms.

Checked:
1. car 0 is online with its comfort, in /api/cars and in the console's summaries;
2. car 1 never appears and never connects: its node goes on (its DDS side is not the fleet's);
3. the tampered car00 receives nothing at all (no summary, no car's sample) while the console
   gets summaries, and its puts and token under car01's keys never make car01 appear;
4. a node whose keystore lacks its certificate refuses to start, naming the file; one given a
   plain tcp/ endpoint beside a keystore refuses too.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import fleet_harness as fh
import pytest
import ros_types as rt
from fleet_net import ZENOH_PORT, FleetNet, NetnsUnavailable

HTTP_PORT = 8080
CARS = [("green", "car00", 12.0), ("green", "car01", 14.0)]
NODE_PARAMS = ("evaluation_rate_hz:=2.0",)
#: How long what must not happen is watched for: summaries come every second, a refused
#: client retries after 1, 2, then 4 s.
QUIET_S = 8.0


def tls_endpoint(car) -> str:
    return f"tls/{car.centre_address}:{ZENOH_PORT}"


def fleet_files(ks: Path, role: str) -> list[str]:
    return [str(ks / "fleet" / "ca.cert.pem"), str(ks / "fleet" / role / "cert.pem"),
            str(ks / "fleet" / role / "key.pem")]


def car00_files(ks: Path) -> list[str]:
    return fleet_files(ks, f"cars/{CARS[0][0]}/{CARS[0][1]}")


@pytest.fixture(scope="module")
def keystore():
    d = Path(tempfile.mkdtemp(prefix="metro_ride_fleet_tls_"))
    env = dict(os.environ, METRO_RIDE_FLEET_CARS=" ".join(f"{l}/{c}" for l, c, _ in CARS),
               METRO_RIDE_FLEET_CENTRE_NAMES="IP:10.77.0.1,IP:10.77.1.1,IP:127.0.0.1")
    subprocess.run(["sh", str(fh.REPO / "launch_scripts" / "make_keystore.sh"), str(d / "ks")],
                   env=env, check=True, capture_output=True, timeout=120)
    yield d / "ks"
    shutil.rmtree(d, ignore_errors=True)


class Secure:
    def __init__(self, net, centre, poller, console, tampered, nodes, keystore):
        self.net, self.centre, self.poller = net, centre, poller
        self.console, self.tampered = console, tampered
        self.nodes, self.keystore = nodes, keystore
        self.store = rt.typestore()

    def api(self) -> list[fh.Snapshot]:
        return fh.api_snapshots(self.poller)

    def explain(self) -> str:
        return (f"centre stderr: {self.centre.stderr_text()[-3000:]}\n"
                f"car nodes' stderr: {[n.stderr_text()[-1500:] for n in self.nodes]}")


@pytest.fixture(scope="module")
def secure(bin_dir, keystore):
    fh.require(*fh.centre_has_fleet(bin_dir))
    fh.require(*fh.node_has_fleet(bin_dir))
    env = dict(os.environ, ROS_DOMAIN_ID="0")
    try:
        net = FleetNet(cars=len(CARS)).__enter__()
    except NetnsUnavailable as e:
        pytest.skip(f"named network namespaces are not available here: {e}")
    try:
        centre = net.proc(net.centre, [bin_dir / "metro_ride", "fleet", "--keystore", keystore,
                                       "--http", f"127.0.0.1:{HTTP_PORT}"],
                          lifetime=240).__enter__()
        poller = net.proc(net.centre, [sys.executable, fh.HTTP_POLL,
                                       f"http://127.0.0.1:{HTTP_PORT}/api/cars"],
                          lifetime=240).__enter__()
        fh.wait_until("the centre's /api/cars answering", lambda: fh.api_snapshots(poller), 20,
                      explain=lambda: centre.stderr_text()[-3000:])
        local = f"tls/127.0.0.1:{ZENOH_PORT}"
        console = net.proc(net.centre, fh.probe_argv(
            "--connect", local, "--tls", *fleet_files(keystore, "console"),
            "--sub", fh.SUMMARY_KEY), lifetime=240).__enter__()
        console.wait_stdout('"ready"', timeout=20)
        tampered = net.proc(net.centre, fh.probe_argv(
            "--connect", local, "--tls", *car00_files(keystore), "--sub", "**",
            "--sub", fh.SUMMARY_KEY), lifetime=240).__enter__()
        tampered.wait_stdout('"ready"', timeout=20)
        nodes, feeds = [], []
        for car, (line, car_id, speed), ks in zip(net.cars, CARS,
                                                  [keystore, keystore / "foreign_fleet"]):
            node, feed = fh.start_car(net, car.ns, fh.node_argv(
                bin_dir, line, car_id, tls_endpoint(car), *NODE_PARAMS,
                f"fleet.keystore:={ks}"), speed, env, lifetime=240)
            nodes.append(node)
            feeds.append(feed)
        fh.wait_fed(nodes, feeds)
        yield Secure(net, centre, poller, console, tampered, nodes, keystore)
    finally:
        net.close()



def test_an_admitted_car_is_online_with_its_comfort(secure):
    line, car_id, speed = CARS[0]
    got = fh.wait_until(f"{line}/{car_id} online with its speed in /api/cars", lambda: fh.first(
        secure.api(), lambda s: fh.online(s, line, car_id)
        and fh.car_value(s.car(line, car_id), "speed") == speed), 30, explain=secure.explain)
    assert fh.car_value(got.car(line, car_id), "comfort_class") in range(6)
    summaries = fh.summary_snapshots(secure.console, secure.store)
    assert any(fh.online(s, line, car_id) for s in summaries), "the console's summaries"


def test_a_car_with_a_foreign_certificate_is_refused(secure):
    line, car_id, _ = CARS[1]
    fh.wait_until("car00 online", lambda: fh.first(secure.api(), lambda s: fh.online(
        s, *CARS[0][:2])), 30, explain=secure.explain)
    time.sleep(QUIET_S)
    assert all(s.car(line, car_id) is None for s in secure.api()), secure.explain()
    assert secure.nodes[1].p.poll() is None, "the foreign car's node stopped"


def test_a_tampered_car_gets_nothing_and_cannot_publish_as_another(secure):
    fh.wait_until("car00 online", lambda: fh.first(secure.api(), lambda s: fh.online(
        s, *CARS[0][:2])), 30, explain=secure.explain)
    # A second session with car00's certificate publishes under car01's keys: what it
    # publishes the first must not get either.
    l1, c1, _ = CARS[1]
    with secure.net.proc(secure.net.centre, fh.probe_argv(
            "--connect", f"tls/127.0.0.1:{ZENOH_PORT}", "--tls", *car00_files(secure.keystore),
            "--pub", f"metro/{l1}/{c1}/ride/comfort", "--token", f"metro/{l1}/{c1}/alive",
            "--rate", "5"), lifetime=60) as forger:
        forger.wait_stdout('"ready"', timeout=20)
        t0 = time.time_ns()
        time.sleep(QUIET_S)
        puts = fh.events(forger, "put")
    assert len(puts) >= QUIET_S * 5 * 0.5, "the tampered client did not publish"
    received = fh.events(secure.tampered, "sample")
    assert received == [], f"the centre sent a car {len(received)} samples: {received[:3]}"
    console_summaries = [e for e in fh.events(secure.console, "sample") if e["t_ns"] > t0]
    assert len(console_summaries) >= QUIET_S - 2, "the console's summaries stopped"
    line, car_id, _ = CARS[1]
    assert all(s.car(line, car_id) is None for s in secure.api()), secure.explain()


def test_a_node_refuses_a_keystore_without_its_certificate(secure, bin_dir, keystore, tmp_path):
    car = secure.net.cars[0]
    partial = tmp_path / "ks"
    shutil.copytree(keystore / "fleet", partial / "fleet")
    missing = partial / "fleet" / "cars" / "green" / "car00" / "cert.pem"
    missing.unlink()
    env = dict(os.environ, ROS_DOMAIN_ID="0")
    argv = fh.node_argv(bin_dir, "green", "car00", tls_endpoint(car), f"fleet.keystore:={partial}")
    r = secure.net.run(car.ns, argv, timeout=60, capture_output=True, text=True, env=env)
    assert r.returncode != 0, r.stderr
    assert str(missing) in r.stderr, r.stderr
    argv = fh.node_argv(bin_dir, "green", "car00", car.router_endpoint,
                        f"fleet.keystore:={keystore}")
    r = secure.net.run(car.ns, argv, timeout=60, capture_output=True, text=True, env=env)
    assert r.returncode != 0, r.stderr
    assert "fleet.connect" in r.stderr and "tls/" in r.stderr, r.stderr
