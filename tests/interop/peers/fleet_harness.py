"""Helpers shared by the fleet tests (test_fleet_*.py): the independent Zenoh probe, the Cyclone
speed/load feeder, the node and control-centre command lines, the 33-byte attachment, JSON over
HTTP from inside a namespace, and the checks that skip a test while the binaries it needs do not
have the fleet features yet (issue 20). Set ``METRO_RIDE_FLEET_REQUIRED=1`` to make those skips
failures (once the fleet code has landed).
"""

from __future__ import annotations

import dataclasses
import json
import os
import struct
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import netns
import pytest
from procs import Proc

PEERS = netns.PEERS_DIR
REPO = netns.REPO_ROOT
PROBE = PEERS / "zenoh_probe.py"
FEEDER = PEERS / "fleet_feeder.py"
NODE_PARAMS = REPO / "config" / "node.yaml"
MSG_DIR = REPO / "msg" / "msg"

#: The six car outputs of the contract and their message types.
OUTPUTS = {
    "comfort": "ride_msgs/msg/RideComfort",
    "rms": "ride_msgs/msg/RideRms",
    "exposure": "ride_msgs/msg/RideExposure",
    "advice": "ride_msgs/msg/RideAdvice",
    "modes": "ride_msgs/msg/RideModes",
    "measured": "ride_msgs/msg/RideMeasured",
}
SUMMARY_KEY = "metro/fleet/summary"
SUMMARY_TYPE = "ride_msgs/msg/FleetSummary"
#: Zenoh's default transport lease (zenoh 1.x, transport/link/tx/lease = 10 000 ms): how long a
#: silent link is kept open. A car whose link is cut goes offline after at most this long (a
#: killed process closes its TCP connection at once, so goes offline sooner).
ZENOH_LEASE_S = 10.0


def require(ok: bool, reason: str) -> None:
    """Skip (or fail, with METRO_RIDE_FLEET_REQUIRED=1) unless ``ok``."""
    if ok:
        return
    if os.environ.get("METRO_RIDE_FLEET_REQUIRED") == "1":
        pytest.fail(reason)
    pytest.skip(reason)


# --- what the binaries can do ---------------------------------------------------------------

def first_line(text: str) -> str:
    lines = [x for x in text.strip().splitlines() if x.strip()]
    return lines[0][:240] if lines else "(no output)"


def centre_has_fleet(bin_dir: Path) -> tuple[bool, str]:
    exe = bin_dir / "metro_ride"
    if not exe.exists():
        return False, f"{exe} is not built"
    r = subprocess.run([exe, "fleet", "--help"], capture_output=True, text=True, timeout=30)
    if r.returncode != 0 or "--listen" not in r.stdout + r.stderr:
        return False, (f"{exe} has no `fleet` subcommand with --listen (issue 20's control "
                       f"centre has not landed): {first_line(r.stderr or r.stdout)}")
    return True, ""


def node_has_fleet(bin_dir: Path) -> tuple[bool, str]:
    """The contract: with fleet.enabled and no fleet.connect in client mode the node refuses to
    start with an error naming fleet.connect. A node without the fleet settings names
    fleet.enabled instead (unknown parameter), or starts."""
    exe = bin_dir / "metro_ride_node"
    if not exe.exists():
        return False, f"{exe} is not built"
    argv = [exe, "--ros-args", "--params-file", NODE_PARAMS, "-p", "fleet.enabled:=true",
            "-p", "fleet.line:=probe", "-p", "fleet.car_id:=probe", "-p", "fleet.mode:=client"]
    try:
        r = subprocess.run(netns.launcher_argv(argv), capture_output=True, text=True, timeout=8)
        text = r.stdout + r.stderr
    except subprocess.TimeoutExpired as e:
        text = f"(still running after 8 s) {e.stderr or ''}"
        r = None
    if r is not None and r.returncode != 0 and "fleet.connect" in text:
        return True, ""
    return False, ("metro_ride_node does not accept the fleet settings (issue 20's car side has "
                   f"not landed): {first_line(text)}")


def summary_msg_defined() -> bool:
    return (MSG_DIR / "FleetSummary.msg").exists() and (MSG_DIR / "FleetCar.msg").exists()


# --- command lines --------------------------------------------------------------------------

def probe_argv(*args: str) -> list:
    return [sys.executable, PROBE, *args]


def feeder_argv(domain: int, imu_hz: float = 0.0) -> list:
    return [sys.executable, FEEDER, "--domain", str(domain), "--imu-hz", str(imu_hz)]


def node_argv(bin_dir: Path, line: str, car_id: str, endpoint: str, *params: str) -> list:
    argv = [bin_dir / "metro_ride_node", "--ros-args", "--params-file", NODE_PARAMS,
            "-p", "fleet.enabled:=true", "-p", f"fleet.line:={line}",
            "-p", f"fleet.car_id:={car_id}", "-p", f"fleet.connect:=['{endpoint}']",
            "-p", "fleet.mode:=client"]
    for p in params:
        argv += ["-p", p]
    return argv


def start_car(net, ns: str, node: list, speed: float, env: dict, lifetime: float = 300):
    """A car's node and its Cyclone feeder (speed, ``--watch``) in namespace ``ns``, entered;
    wait for them with ``wait_fed``."""
    node_proc = net.proc(ns, node, lifetime=lifetime, env=env).__enter__()
    feed = net.proc(ns, feeder_argv(0) + ["--speed", str(speed), "--watch"],
                    lifetime=lifetime, env=env, stdin=True).__enter__()
    return node_proc, feed


def wait_fed(nodes: list, feeds: list, timeout: float = 30) -> None:
    """Until each feeder has matched its node (its "ready" event)."""
    for i, (node, feed) in enumerate(zip(nodes, feeds)):
        wait_until(f"car {i}'s feeder matched its node", lambda f=feed: events(f, "ready"),
                   timeout, explain=lambda n=node: n.stderr_text()[-3000:])


def centre_argv(bin_dir: Path, http_port: int, *extra: str) -> list:
    return [bin_dir / "metro_ride", "fleet", "--listen", "tcp/0.0.0.0:7447",
            "--http", f"127.0.0.1:{http_port}", *extra]


# --- the attachment -------------------------------------------------------------------------

@dataclass(frozen=True)
class Attachment:
    """The contract's 33 bytes: i64 LE sequence number, i64 LE source timestamp (ns since the
    UNIX epoch), the 16-byte GID as a length-prefixed sequence (0x10 then 16 bytes)."""
    seq: int
    stamp_ns: int
    gid: bytes

    @classmethod
    def parse(cls, raw: bytes) -> "Attachment":
        if len(raw) != 33:
            raise ValueError(f"attachment is {len(raw)} bytes, not 33: {raw.hex()}")
        seq, stamp = struct.unpack_from("<qq", raw, 0)
        if raw[16] != 16:
            raise ValueError(f"GID length prefix is {raw[16]}, not 16: {raw.hex()}")
        return cls(seq=seq, stamp_ns=stamp, gid=bytes(raw[17:33]))


# --- events from the probe ------------------------------------------------------------------

def events(p: Proc, ev: str | None = None) -> list[dict]:
    """The JSON lines a probe / feeder wrote so far (``ev``: only those events)."""
    out = []
    for line in list(p.stdout):
        if not line.startswith("{"):
            continue
        e = json.loads(line)
        if ev is None or e.get("ev") == ev:
            out.append(e)
    return out


def wait_until(what: str, predicate: Callable[[], object], timeout: float,
               poll: float = 0.05, explain: Callable[[], str] = lambda: "") -> object:
    """Poll ``predicate`` until it returns something truthy (returned); AssertionError after
    ``timeout`` seconds saying ``what`` and ``explain()``."""
    deadline = time.monotonic() + timeout
    while True:
        v = predicate()
        if v:
            return v
        if time.monotonic() >= deadline:
            raise AssertionError(f"{what}: not within {timeout} s. {explain()}")
        time.sleep(poll)


def decode(typestore, raw_hex: str, msgtype: str):
    """CDR (4-byte encapsulation header + body) -> a rosbags message; refuses a header that is
    not CDR little endian (00 01 00 00), the contract's encapsulation."""
    raw = bytes.fromhex(raw_hex)
    if raw[:4] != b"\x00\x01\x00\x00":
        raise ValueError(f"{msgtype}: encapsulation header {raw[:4].hex()}, not 00010000")
    return typestore.deserialize_cdr(raw, msgtype)


# --- HTTP from inside a namespace -----------------------------------------------------------

_GET = ("import sys, urllib.request\n"
        "with urllib.request.urlopen(sys.argv[1], timeout=5) as r:\n"
        "    sys.stdout.write(r.read().decode())\n")


def http_get(net, ns: str, url: str) -> str:
    """GET ``url`` from inside namespace ``ns`` (the pytest process opens no socket)."""
    r = net.run(ns, [sys.executable, "-c", _GET, url], timeout=15, capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"GET {url} in {ns}: exit {r.returncode}: {r.stderr[-500:]}")
    return r.stdout


def http_json(net, ns: str, url: str):
    return json.loads(http_get(net, ns, url))


# --- the control centre's view: summaries and the JSON API ----------------------------------

HTTP_POLL = PEERS / "http_poll.py"

#: The FleetCar fields the tests read (msg/msg/FleetCar.msg, defined by the centre's side) and
#: their names in /api/cars (the contract: the same fields). The one place to reconcile if the
#: .msg file names them otherwise.
CAR_FIELDS = {
    "line": "line",
    "car_id": "car_id",
    "online": "online",
    "comfort_class": "comfort_class",
    "a_w": "a_w",                    # governing Wk-weighted rms, m/s² (RideComfort's)
    "speed": "speed",                # m/s
    "load": "load_fraction",
    "a8": "a8",                      # m/s²
    "in_alarm": "in_alarm",
    "samples_missed": "samples_missed",
}


def car_value(car, what: str):
    """Field ``what`` (a CAR_FIELDS key) of a FleetCar message or an /api/cars entry."""
    name = CAR_FIELDS[what]
    if isinstance(car, dict):
        if name not in car:
            raise KeyError(f"/api/cars entry has no {name!r} ({what}); it has {sorted(car)}")
        return car[name]
    if not hasattr(car, name):
        have = [f.name for f in dataclasses.fields(car)]
        raise KeyError(f"FleetCar has no {name!r} ({what}); it has {have}")
    return getattr(car, name)


@dataclass(frozen=True)
class Snapshot:
    """The centre's state at one moment: when it was seen (wall clock, ns), where from
    ("summary" or "api"), and the cars by (line, car_id)."""
    t_ns: int
    source: str
    cars: dict

    def car(self, line: str, car_id: str):
        return self.cars.get((line, car_id))


def _by_id(cars) -> dict:
    return {(car_value(c, "line"), car_value(c, "car_id")): c for c in cars}


def summary_snapshots(probe: Proc, store) -> list[Snapshot]:
    """Every metro/fleet/summary the probe received, decoded (FleetSummary against msg/)."""
    out = []
    for e in events(probe, "sample"):
        if e["key"] == SUMMARY_KEY:
            msg = decode(store, e["payload"], SUMMARY_TYPE)
            out.append(Snapshot(e["t_ns"], "summary", _by_id(msg.cars)))
    return out


def api_cars_list(body) -> list:
    """/api/cars answers a JSON list of cars (or an object with a "cars" list)."""
    if isinstance(body, dict) and "cars" in body:
        return body["cars"]
    if not isinstance(body, list):
        raise AssertionError(f"/api/cars is not a list of cars: {str(body)[:300]}")
    return body


def api_snapshots(poller: Proc) -> list[Snapshot]:
    return [Snapshot(e["t_ns"], "api", _by_id(api_cars_list(e["body"])))
            for e in events(poller, "http") if e.get("status") == 200]


def online(snapshot: Snapshot, line: str, car_id: str) -> bool:
    """Whether ``snapshot`` lists the car as online."""
    c = snapshot.car(line, car_id)
    return c is not None and bool(car_value(c, "online"))


def first(snapshots: list[Snapshot], predicate, after_ns: int = 0) -> Snapshot | None:
    """The first snapshot seen at or after ``after_ns`` for which ``predicate(snapshot)``."""
    for s in snapshots:
        if s.t_ns >= after_ns and predicate(s):
            return s
    return None
