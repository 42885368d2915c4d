"""The control centre against a hostile car and a hostile operator input (issue #30, items 8
and 10; docs/fleet.md "What the centre accepts", "Security").

``metro_ride fleet`` runs in this session's lo-only namespace (conftest), listening on
127.0.0.1 only; the cars and the console are independent Zenoh sessions (PyPI eclipse-zenoh)
opened by this process, multicast scouting off.

Checked:
1. a hostile car's samples out of bounds (a 64 MiB label, a 10 kB label, class 254, sequence
   numbers that would wrap, a source time of i64::MIN) are refused and counted against it,
   reported in /api/refused, and change nothing; a good car's later sample shows within the
   deadline; /api/summary stays small;
2. a flood of 1,100 car names (tokens) from one session never holds more than the centre's
   1,024 places, and the good car stays listed and current;
3. with a keystore, an endpoint with a ``#enable_mtls=false`` suffix is refused at start-up,
   naming --listen and the value; the start-up line of a plain ``tls/`` endpoint says mutual
   TLS is in force, and a TLS client without a certificate cannot open a session.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import struct
import subprocess
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import fleet_harness as fh
import pytest
import ros_types as rt
import zenoh
from procs import Proc

#: Longest wait for what must happen; far above the milliseconds it takes on lo.
WAIT_S = 20.0
#: The centre's places without a roster (src/fleet/state/mod.rs, MAX_CARS).
MAX_CARS = 1024
GOOD = ("green", "good")
BAD = ("green", "bad")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def require_binary(bin_dir: Path) -> None:
    ok, reason = fh.centre_has_fleet(bin_dir)
    if not ok and os.environ.get("CI"):
        pytest.fail(reason)
    fh.require(ok, reason)


def session(port: int, tls: list[str] | None = None, scheme: str = "tcp") -> zenoh.Session:
    c = zenoh.Config()
    c.insert_json5("mode", '"client"')
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("scouting/gossip/enabled", "false")
    c.insert_json5("connect/endpoints", json.dumps([f"{scheme}/127.0.0.1:{port}"]))
    c.insert_json5("connect/timeout_ms", "3000")
    if tls is not None:
        c.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(tls[0]))
        if len(tls) == 3:
            c.insert_json5("transport/link/tls/connect_certificate", json.dumps(tls[1]))
            c.insert_json5("transport/link/tls/connect_private_key", json.dumps(tls[2]))
            c.insert_json5("transport/link/tls/enable_mtls", "true")
    return zenoh.open(c)


def attachment(seq: int, stamp_ns: int, gid: bytes = bytes(16)) -> bytes:
    return struct.pack("<qq", seq, stamp_ns) + bytes([16]) + gid


class Comfort:
    """RideComfort CDR from msg/ with rosbags (independent of the crate's encoder)."""

    def __init__(self):
        self.store = rt.typestore()
        t = self.store.types
        self.Time, self.Header = t["builtin_interfaces/msg/Time"], t["std_msgs/msg/Header"]
        self.Comfort = t["ride_msgs/msg/RideComfort"]

    def cdr(self, cls: int, label: str, speed: float, a_w: float = 0.4) -> bytes:
        m = self.Comfort(
            header=self.Header(stamp=self.Time(sec=0, nanosec=0), frame_id="floor"),
            governing_weighted_rms=a_w, comfort_class=cls, comfort_label=label,
            overlapping_labels=[], worst_case_governing_weighted_rms=a_w,
            worst_case_comfort_class=min(cls, 5), worst_case_comfort_label="",
            speed=speed, load_fraction=0.5, wheel_frequency=0.0, stale_input=False)
        return bytes(self.store.serialize_cdr(m, "ride_msgs/msg/RideComfort"))


def get_json(http: int, path: str):
    with urllib.request.urlopen(f"http://127.0.0.1:{http}{path}", timeout=10) as r:
        body = r.read()
    return json.loads(body), len(body)


def car_row(http: int, line: str, car_id: str) -> dict | None:
    cars, _ = get_json(http, "/api/cars")
    return next((c for c in cars if c["line"] == line and c["car_id"] == car_id), None)


class Car:
    """A Zenoh session publishing under one car's keys, with its token."""

    def __init__(self, port: int, line: str, car_id: str):
        self.s = session(port)
        self.key = f"metro/{line}/{car_id}/ride/comfort"
        self.token = self.s.liveliness().declare_token(f"metro/{line}/{car_id}/alive")
        self.pub = self.s.declare_publisher(self.key)

    def put(self, cdr: bytes, seq: int, stamp_ns: int | None = None) -> None:
        stamp = time.time_ns() if stamp_ns is None else stamp_ns
        self.pub.put(cdr, attachment=attachment(seq, stamp))

    def close(self) -> None:
        self.s.close()


def until_speed(centre: Proc, http: int, car, speed: float, send=None) -> dict:
    """Until /api/cars shows ``car`` at ``speed`` (``send()`` again every 0.2 s while not:
    a client's first puts can precede the centre's subscription reaching it)."""
    def done():
        if send is not None:
            send()
        row = car_row(http, *car)
        return row if row and row["speed"] == speed else None
    return fh.wait_until(f"{car} at {speed} m/s in /api/cars", done, WAIT_S, poll=0.2,
                         explain=lambda: centre.stderr_text()[-2000:])


@pytest.fixture
def plain_centre(bin_dir):
    require_binary(bin_dir)
    port, http = free_port(), free_port()
    with Proc([bin_dir / "metro_ride", "fleet", "--listen", f"tcp/127.0.0.1:{port}",
               "--http", f"127.0.0.1:{http}"], lifetime=180) as centre:
        centre.wait_stderr("fleet page on", timeout=WAIT_S)
        yield centre, port, http


def test_a_hostile_car_is_refused_and_reported_and_the_others_flow(plain_centre):
    centre, port, http = plain_centre
    comfort = Comfort()
    good, bad = Car(port, *GOOD), Car(port, *BAD)
    try:
        seq = iter(range(1, 10_000))
        until_speed(centre, http, GOOD, 10.0,
                    lambda: good.put(comfort.cdr(1, "a little uncomfortable", 10.0), next(seq)))
        until_speed(centre, http, BAD, 5.0, lambda: bad.put(comfort.cdr(1, "fine", 5.0), 1))
        before = car_row(http, *BAD)

        now = time.time_ns()
        hostile = [
            (comfort.cdr(2, "H" * (64 << 20), 6.0), 2, now),      # 64 MiB label
            (comfort.cdr(2, "L" * 10_000, 6.0), 3, now),          # 10 kB label
            (comfort.cdr(254, "worst", 6.0, a_w=9.0), 4, now),    # class 254
            (comfort.cdr(2, "x", 6.0), 2**63 - 1, now),           # would wrap samples_missed
            (comfort.cdr(2, "x", 6.0), -6, now),
            (comfort.cdr(2, "x", 6.0), 5, -2**63),                # source time i64::MIN
        ]
        for cdr, s, stamp in hostile:
            bad.put(cdr, s, stamp)
        t0 = time.monotonic()
        until_speed(centre, http, GOOD, 11.0,
                    lambda: good.put(comfort.cdr(1, "a little uncomfortable", 11.0), next(seq)))
        took = time.monotonic() - t0

        row = car_row(http, *BAD)
        assert (row["comfort_class"], row["comfort_label"], row["speed"]) == (1, "fine", 5.0), row
        assert row["samples_missed"] == 0, row
        assert row["last_source_stamp"] == before["last_source_stamp"], row
        assert row["bad_payloads"] >= len(hostile) - 1, row  # the 64 MiB one may end at Zenoh
        summary, size = get_json(http, "/api/summary")
        assert size < 16_384, f"/api/summary is {size} bytes"
        assert summary["worst_comfort_class"] == 1, summary
        refused, _ = get_json(http, "/api/refused")
        cars = {c["car"]: c for c in refused["cars"]}
        assert set(cars) == {"green/bad"}, refused
        kinds = cars["green/bad"]["by_kind"]
        for kind in ("RideComfort.comfort_class", "attachment sequence_number",
                     "attachment source_timestamp_ns", "ride_msgs/msg/RideComfort payload"):
            assert kinds.get(kind, 0) >= 1, (kind, kinds)
        assert "refused a sample" in centre.stderr_text(), centre.stderr_text()[-2000:]
        assert took < WAIT_S
    finally:
        good.close()
        bad.close()


def test_a_flood_of_car_names_never_grows_past_the_places(plain_centre):
    centre, port, http = plain_centre
    comfort = Comfort()
    good = Car(port, *GOOD)
    flood = session(port)
    try:
        seq = iter(range(1, 10_000))
        until_speed(centre, http, GOOD, 10.0,
                    lambda: good.put(comfort.cdr(1, "ok", 10.0), next(seq)))
        tokens = [flood.liveliness().declare_token(f"metro/fake/f{i}/alive")
                  for i in range(MAX_CARS + 76)]
        fh.wait_until("the centre refusing new names", lambda: get_json(
            http, "/api/refused")[0]["new_cars_refused"] > 0, WAIT_S, poll=0.2,
            explain=lambda: centre.stderr_text()[-2000:])
        cars, _ = get_json(http, "/api/cars")
        assert len(cars) <= MAX_CARS, len(cars)
        until_speed(centre, http, GOOD, 12.0,
                    lambda: good.put(comfort.cdr(1, "ok", 12.0), next(seq)))
        assert "no room for a new car" in centre.stderr_text(), centre.stderr_text()[-2000:]
        del tokens
    finally:
        flood.close()
        good.close()


@pytest.fixture(scope="module")
def keystore():
    d = Path(tempfile.mkdtemp(prefix="metro_ride_fleet_hardening_"))
    env = dict(os.environ, METRO_RIDE_FLEET_CARS="green/car01")
    subprocess.run(["sh", str(fh.REPO / "launch_scripts" / "make_keystore.sh"), str(d / "ks")],
                   env=env, check=True, capture_output=True, timeout=120)
    yield d / "ks"
    shutil.rmtree(d, ignore_errors=True)


def test_an_endpoint_suffix_cannot_turn_mutual_tls_off(bin_dir, keystore):
    require_binary(bin_dir)
    port = free_port()
    ca = str(keystore / "fleet" / "ca.cert.pem")
    # Positive twin: the plain tls/ endpoint starts, says mutual TLS is in force, and a client
    # with the console's certificate opens a session.
    with Proc([bin_dir / "metro_ride", "fleet", "--keystore", keystore,
               "--listen", f"tls/127.0.0.1:{port}"], lifetime=60) as centre:
        line = centre.wait_stderr("fleet: router", timeout=WAIT_S)
        assert "mutual TLS (client certificates required)" in line, line
        console = [ca, *(str(keystore / "fleet" / "console" / f) for f in ("cert.pem", "key.pem"))]
        session(port, console, scheme="tls").close()
        with pytest.raises(zenoh.ZError):
            session(port, [ca], scheme="tls").close()
    bad = f"tls/127.0.0.1:{port}#enable_mtls=false"
    with Proc([bin_dir / "metro_ride", "fleet", "--keystore", keystore, "--listen", bad],
              lifetime=60) as refused:
        deadline = time.monotonic() + WAIT_S
        while refused.p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        if refused.p.poll() is None:
            # Still running: it took the suffix. Say whether a client without a certificate
            # now gets in, then fail.
            try:
                session(port, [ca], scheme="tls").close()
                how = "and a client without a certificate opened a session"
            except zenoh.ZError:
                how = "(a client without a certificate was still refused)"
            pytest.fail(f"--listen {bad} was accepted {how}: {refused.stderr_text()[-2000:]}")
        rc = refused.wait(timeout=5)
        assert rc != 0
        assert "--listen" in refused.stderr_text() and bad in refused.stderr_text(), \
            refused.stderr_text()


def test_never_finished_requests_do_not_starve_the_api_or_the_cars(bin_dir):
    """The issue's reproducer: 1,100 requests whose header never ends, against a centre with
    the common 1,024-descriptor limit. The API still answers, a new car still connects over
    Zenoh, every such connection is closed (made room for, or after the header-read timeout)
    and the refusals are logged. A page of another origin (DNS rebinding: its own name in
    Host) is refused."""
    require_binary(bin_dir)
    port, http = free_port(), free_port()
    argv = ["sh", "-c", 'ulimit -n 1024 && exec "$@"', "sh", str(bin_dir / "metro_ride"),
            "fleet", "--listen", f"tcp/127.0.0.1:{port}", "--http", f"127.0.0.1:{http}"]
    comfort = Comfort()
    with Proc(argv, lifetime=120) as centre:
        centre.wait_stderr("fleet page on", timeout=WAIT_S)
        waiting = []
        try:
            for _ in range(1100):
                s = socket.create_connection(("127.0.0.1", http), timeout=5)
                s.sendall(b"GET /api/summary HTTP/1.1\r\nHost: 127.0.0.1\r\n")
                waiting.append(s)
            t0 = time.monotonic()
            summary, _ = get_json(http, "/api/summary")
            assert "cars" in summary
            car = Car(port, "green", "late")
            try:
                seq = iter(range(1, 10_000))
                until_speed(centre, http, ("green", "late"), 9.0,
                            lambda: car.put(comfort.cdr(1, "ok", 9.0), next(seq)))
            finally:
                car.close()
            took = time.monotonic() - t0
            still_open = 0
            for s in waiting:
                s.settimeout(25)
                try:
                    while s.recv(65536):
                        pass
                except ConnectionResetError:
                    pass
                except (TimeoutError, socket.timeout):
                    still_open += 1
            assert still_open == 0, f"{still_open} never-finished requests were still open"
        finally:
            for s in waiting:
                s.close()
        log = centre.stderr_text()
        assert "connections open (the cap)" in log, log[-2000:]
        assert took < WAIT_S
        req = urllib.request.Request(f"http://127.0.0.1:{http}/api/summary",
                                     headers={"Host": f"rebound.example:{http}"})
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(req, timeout=10)
        assert refused.value.code == 421
        assert "rebound.example" in centre.wait_stderr("refused", timeout=5) + centre.stderr_text()


def test_https_serves_console_certificates_only(bin_dir, keystore):
    """--https: the centre's certificate, clients with the console's certificate served; a
    car's certificate (same CA, another common name) and no certificate are refused."""
    import http.client
    import ssl

    require_binary(bin_dir)
    port, https = free_port(), free_port()
    fleet = keystore / "fleet"
    ca = str(fleet / "ca.cert.pem")

    def get(cert_dir: Path | None):
        ctx = ssl.create_default_context(cafile=ca)
        if cert_dir is not None:
            ctx.load_cert_chain(str(cert_dir / "cert.pem"), str(cert_dir / "key.pem"))
        with urllib.request.urlopen(f"https://127.0.0.1:{https}/api/summary", context=ctx,
                                    timeout=10) as r:
            return r.status, json.loads(r.read())

    refusals = (ssl.SSLError, ConnectionError, http.client.RemoteDisconnected,
                urllib.error.URLError)
    with Proc([bin_dir / "metro_ride", "fleet", "--keystore", keystore,
               "--listen", f"tls/127.0.0.1:{port}", "--https", f"127.0.0.1:{https}"],
              lifetime=60) as centre:
        centre.wait_stderr("https://", timeout=WAIT_S)
        status, summary = get(fleet / "console")
        assert status == 200 and "cars" in summary, summary
        with pytest.raises(refusals):
            get(fleet / "cars" / "green" / "car01")
        with pytest.raises(refusals):
            get(None)
        line = centre.wait_stderr("is not the console's", timeout=5)
        assert "metro/green/car01" in line, line
