"""Self-test of the fleet tests' multi-host topology (peers/fleet_net.py), with independent peers
only (PyPI eclipse-zenoh, no metro_ride binary): a Zenoh router in the control-centre namespace,
a client per car namespace over its own veth link, multicast scouting off everywhere.

It shows what the fleet tests rely on: the namespaces are isolated (a car reaches the centre's
address on its own link and nothing else; the pytest process's namespace stays lo-only), samples
and liveliness cross each link, and a link taken down really cuts that car alone: with a 1 s
lease its token goes, the others keep flowing, and after the link is back the client
reconnects and zenoh-ext's sample-miss detection counts exactly the samples it missed.
"""

from __future__ import annotations

import subprocess
import sys
import time

import fleet_harness as fh
import netns
import pytest
from fleet_net import CAR_IF, FleetNet, NetnsUnavailable, existing

RATE_HZ = 20.0
LEASE_MS = 1000  # the self-test's lease: 1 s instead of Zenoh's 10 s keeps it short
OUTAGE_S = 3.0


@pytest.fixture
def net():
    try:
        with FleetNet(cars=3) as n:
            yield n
    except NetnsUnavailable as e:
        pytest.skip(f"named network namespaces are not available here: {e}")


def interfaces_in(net, ns):
    r = net.run(ns, ["ip", "-o", "-4", "addr", "show"], timeout=10, capture_output=True,
                text=True, check=True)
    return sorted((f.split()[1], f.split()[3]) for f in r.stdout.splitlines())


def test_topology_is_isolated_and_torn_down():
    with FleetNet(cars=3) as net:
        names = net.names()
        assert len(set(names)) == 4 and all(n in existing() for n in names)
        assert interfaces_in(net, net.centre) == [("fc0", "10.77.0.1/30"), ("fc1", "10.77.1.1/30"),
                                                  ("fc2", "10.77.2.1/30"), ("lo", "127.0.0.1/8")]
        for car in net.cars:
            assert interfaces_in(net, car.ns) == [(CAR_IF, f"{car.address}/30"),
                                                  ("lo", "127.0.0.1/8")]
        # Car 0 has a route to its own link only: the centre's address on car 1's link and car
        # 1 itself are unreachable (ENETUNREACH at once), so cars meet only through the centre.
        probe = ("import socket, sys\n"
                 "for host in sys.argv[1:]:\n"
                 "    try:\n"
                 "        socket.create_connection((host, 9), timeout=2)\n"
                 "        print(host, 'open')\n"
                 "    except OSError as e:\n"
                 "        print(host, e.errno)\n")
        r = net.run(net.cars[0].ns, [sys.executable, "-c", probe, "10.77.0.1", "10.77.1.1",
                                     "10.77.1.2"], timeout=15, capture_output=True, text=True)
        got = dict(line.split() for line in r.stdout.splitlines())
        assert got["10.77.0.1"] == "111", got  # ECONNREFUSED: reached the centre, port closed
        assert got["10.77.1.1"] == "101" and got["10.77.1.2"] == "101", got  # ENETUNREACH
        # A namespace that is not ours is refused by the launcher.
        r = subprocess.run([str(netns.PEERS_DIR / "netns_fleet.sh"), "mrfl1k0c", "true"],
                              capture_output=True, text=True, timeout=10)
        assert r.returncode == netns.REFUSED, r.stderr
    assert not set(names) & set(existing())
    assert not any((netns.FLEET_REGISTRY / n).exists() for n in names)
    # The session's own namespace was never given an interface.
    assert netns.interfaces() == ["lo"]


def test_zenoh_crosses_each_link_and_an_outage_is_counted(net):
    start = time.monotonic()
    lease = ("--lease-ms", str(LEASE_MS))
    with net.proc(net.centre, fh.probe_argv(
            "--mode", "router", "--listen", "tcp/0.0.0.0:7447", *lease,
            "--advanced-sub", "selftest/**", "--liveliness", "selftest/*/alive"),
            lifetime=60) as router:
        router.wait_stdout('"ready"', timeout=15)
        cars = []
        for car in net.cars:
            p = net.proc(car.ns, fh.probe_argv(
                "--mode", "client", "--connect", car.router_endpoint, *lease,
                "--pub", f"selftest/car{car.index}/n", "--advanced", "--rate", str(RATE_HZ),
                "--token", f"selftest/car{car.index}/alive"), lifetime=60)
            cars.append(p.__enter__())
        zids = [fh.wait_until(f"car {i} ready", lambda p=p: fh.events(p, "ready"), 15)[0]["zid"]
                for i, p in enumerate(cars)]

        def samples(i):
            return [e for e in fh.events(router, "history") if e["key"] == f"selftest/car{i}/n"]

        def alive(i):
            return [e["kind"] for e in fh.events(router, "alive")
                    if e["key"] == f"selftest/car{i}/alive"]

        for i in range(3):
            fh.wait_until(f"samples of car {i} at the centre", lambda i=i: len(samples(i)) >= 5, 10)
            fh.wait_until(f"car {i}'s token", lambda i=i: alive(i) == ["put"], 5)
        # Payload and attachment cross unchanged: n as text and as i64 LE.
        for e in samples(0):
            n = int(bytes.fromhex(e["payload"]))
            assert bytes.fromhex(e["attachment"]) == n.to_bytes(8, "little")

        net.link_down(1)
        t_down = time.time_ns()
        time.sleep(OUTAGE_S)
        t_up = time.time_ns()
        # With the link cut, the lease (1 s; probed every lease/4) closes car 1's session and
        # its token goes; 2 lease periods is the bound (detection at 1 s plus one probe period).
        deleted = [e for e in fh.events(router, "alive")
                   if e["key"] == "selftest/car1/alive" and e["kind"] == "delete"]
        assert deleted, fh.events(router, "alive")
        assert deleted[0]["t_ns"] - t_down < 2 * LEASE_MS * 1e6
        # The other cars flowed on: at 20 Hz over 3 s about 60 samples each; 80 % of that allows
        # scheduling jitter on two shared cores, far above what a stalled router would give.
        for i in (0, 2):
            during = [e for e in samples(i) if t_down <= e["t_ns"] <= t_up]
            assert len(during) >= 0.8 * RATE_HZ * OUTAGE_S, (i, len(during))
            assert "delete" not in alive(i)
        net.link_up(1)
        # The client retries its router (1 s, 2 s, 4 s back-off in zenoh 1.x): back within 8 s.
        fh.wait_until("car 1's token again", lambda: alive(1) == ["put", "delete", "put"], 8)
        fh.wait_until("car 1's samples again",
                      lambda: any(e["t_ns"] > t_up for e in samples(1)), 8)
        time.sleep(1.0)  # a heartbeat (0.5 s) or two after the reconnection

        # zenoh-ext counted car 1's gap exactly: the misses equal the holes in n the advanced
        # subscriber saw (n is the publisher's own counter, one per put).
        ns_seen = sorted(int(bytes.fromhex(e["payload"])) for e in samples(1))
        holes = sum(b - a - 1 for a, b in zip(ns_seen, ns_seen[1:]) if b > a + 1)
        misses = fh.events(router, "miss")
        by_car = {i: sum(m["nb"] for m in misses if zids[i] in m["source"]) for i in range(3)}
        assert holes > 0, "a 3 s outage at 20 Hz must lose samples once the session closed"
        print(f"selftest: token gone {(deleted[0]['t_ns'] - t_down) / 1e6:.0f} ms after link down; holes {holes}; misses {by_car}")
        assert by_car[1] == holes, (by_car, holes, misses)
        assert by_car[0] == 0 and by_car[2] == 0, by_car
        for p in cars:
            assert p.p.poll() is None, p.stderr_text()
    assert time.monotonic() - start < 20


def test_a_cars_dds_graph_stays_on_its_own_lo(net, bin_dir, domain_id):
    """metro_ride_node (no fleet settings) and the Cyclone feeder in one car namespace find each
    other over that namespace's lo, and not one packet goes out on the car's veth link: the
    link carries Zenoh only (IPv6 is off on the veths, so no kernel chatter either)."""
    car = net.cars[0]
    node = [bin_dir / "metro_ride_node", "--ros-args", "--params-file", fh.NODE_PARAMS,
            "-p", "evaluation_rate_hz:=4.0"]
    with net.proc(car.ns, node, lifetime=60) as n, \
            net.proc(car.ns, fh.feeder_argv(domain_id), lifetime=60, stdin=True) as feed:
        fh.wait_until("the feeder matched the node's speed reader",
                      lambda: fh.events(feed, "ready"), 30,
                      explain=lambda: n.stderr_text()[-2000:] + feed.stderr_text()[-2000:])
        feed.send('{"speed": 15.0}')
        time.sleep(2.0)  # 20 speed samples and 8 evaluations' outputs on the car's DDS graph
        car_dev = net.counters(car.ns)
        centre_dev = net.counters(net.centre)
        assert n.p.poll() is None, n.stderr_text()
    assert sorted(car_dev) == [CAR_IF, "lo"], car_dev
    assert car_dev["lo"]["tx_packets"] > 100, car_dev  # DDS discovery and data did flow
    assert car_dev[CAR_IF]["tx_packets"] == 0 and car_dev[CAR_IF]["rx_packets"] == 0, car_dev
    assert centre_dev[car.centre_if]["rx_packets"] == 0, centre_dev
