"""A multi-host topology in network namespaces made by the test itself (issue 20, fleet tests).

One control-centre namespace and N car namespaces; car i is linked to the centre by its own veth
pair, ``fc<i>`` (10.77.<i>.1/30) in the centre and ``fleet0`` (10.77.<i>.2/30) in the car, and
every namespace has ``lo`` up. Nothing else is connected: no namespace is linked to the host's,
and every ``ip`` command names its namespace (``ip -n NS ...``), so the host's interfaces are
never touched. The pytest process itself stays in the session's lo-only namespace and opens no
socket; everything that talks runs in these namespaces, started with :meth:`FleetNet.proc`
(``ip netns exec NS`` through peers/netns_fleet.sh, which also sets loopback-only DDS discovery,
so each car's DDS graph stays on its own lo and only Zenoh crosses the veth).

    with FleetNet(cars=3) as net:
        with net.proc(net.centre, [python, "zenoh_probe.py", ...]) as router, \\
                net.proc(net.cars[0], [...]) as car:
            net.link_down(0); ...; net.link_up(0)

Names are unique per run (``mrfl<pid>k<n>c`` for the centre, ``mrfl<pid>k<n>a<i>`` for car i) and
registered in /run/metro_ride_fleet/ (what netns_fleet.sh accepts). Teardown (leaving the
``with``, a failing test, KeyboardInterrupt, or at interpreter exit at the latest) kills the
processes started here and deletes the namespaces (``ip netns del``; the veth pairs go with
them). Namespaces left by a run that was SIGKILLed (its pid gone) are deleted by the next run.
"""

from __future__ import annotations

import atexit
import itertools
import json
import os
import re
import shutil
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import netns
from procs import Proc

NETNS_FLEET_SH = netns.PEERS_DIR / "netns_fleet.sh"
PREFIX = "mrfl"
_NAME = re.compile(rf"^{PREFIX}(\d+)k\d+(c|a\d+)$")
_counter = itertools.count()

#: Interface names inside the namespaces (names are per namespace, so they repeat freely).
CAR_IF = "fleet0"
ZENOH_PORT = 7447


class NetnsUnavailable(RuntimeError):
    """``ip netns add`` (or veth pairs) cannot be used on this machine."""


@dataclass(frozen=True)
class Car:
    """One car host: its namespace, its link to the centre and the addresses on that link."""
    index: int
    ns: str
    centre_if: str   # the veth end in the centre namespace
    address: str     # the car's address on its link
    centre_address: str  # the centre's address on the car's link

    @property
    def router_endpoint(self) -> str:
        """The Zenoh endpoint of the control centre as this car reaches it."""
        return f"tcp/{self.centre_address}:{ZENOH_PORT}"


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20, check=check)


def _sysctl(ns: str, key: str, value: str) -> None:
    # `ip netns exec` remounts /proc/sys for the namespace; the write is the namespace's own.
    path = "/proc/sys/" + key.replace(".", "/")
    subprocess.run(["ip", "netns", "exec", ns, "sh", "-c", f"echo {value} > {path}"],
                   check=True, timeout=20, capture_output=True)


def available() -> str | None:
    """None when this machine can make named namespaces with veth pairs; else why not."""
    if shutil.which("ip") is None:
        return "'ip' (iproute2) is missing"
    if os.geteuid() != 0:
        return "ip netns add needs root (CI runs as root)"
    return None


def sweep_stale() -> list[str]:
    """Delete the namespaces (and registry files) of earlier runs whose process is gone, after
    killing what still runs in them (a SIGKILLed pytest leaves its peers behind)."""
    out = _ip("netns", "list", check=False).stdout
    removed = []
    for line in out.splitlines():
        name = line.split()[0] if line.split() else ""
        m = _NAME.match(name)
        if m and not Path(f"/proc/{m.group(1)}").exists():
            for pid in _ip("netns", "pids", name, check=False).stdout.split():
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            _ip("netns", "del", name, check=False)
            (netns.FLEET_REGISTRY / name).unlink(missing_ok=True)
            removed.append(name)
    return removed


class FleetNet:
    """The topology (a context manager). ``cars``: how many car namespaces (the issue: >= 3)."""

    def __init__(self, cars: int = 3):
        if not 1 <= cars <= 250:
            raise ValueError(f"cars must be 1..250 (10.77.<i>.0/30 per car), got {cars}")
        self.cars_wanted = cars
        self.centre = ""
        self.cars: list[Car] = []
        self._made: list[str] = []
        self._procs: list[Proc] = []

    def __enter__(self) -> "FleetNet":
        if self._made:
            raise RuntimeError("FleetNet entered twice")
        why = available()
        if why:
            raise NetnsUnavailable(why)
        sweep_stale()
        atexit.register(self.close)
        base = f"{PREFIX}{os.getpid()}k{next(_counter)}"
        try:
            self.centre = self._add(f"{base}c", [f"fc{i}" for i in range(self.cars_wanted)])
            for i in range(self.cars_wanted):
                self.cars.append(self._add_car(base, i))
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _add(self, name: str, interfaces: list[str]) -> str:
        netns.FLEET_REGISTRY.mkdir(mode=0o755, exist_ok=True)
        (netns.FLEET_REGISTRY / name).write_text("".join(f"{i}\n" for i in interfaces))
        r = _ip("netns", "add", name, check=False)
        if r.returncode != 0:
            (netns.FLEET_REGISTRY / name).unlink(missing_ok=True)
            raise NetnsUnavailable(f"ip netns add {name}: {r.stderr.strip()}")
        self._made.append(name)
        _ip("-n", name, "link", "set", "lo", "up")
        return name

    def _add_car(self, base: str, i: int) -> Car:
        ns = self._add(f"{base}a{i}", [CAR_IF])
        car = Car(index=i, ns=ns, centre_if=f"fc{i}", address=f"10.77.{i}.2",
                  centre_address=f"10.77.{i}.1")
        r = _ip("-n", self.centre, "link", "add", car.centre_if, "type", "veth",
                "peer", "name", CAR_IF, "netns", ns, check=False)
        if r.returncode != 0:
            raise NetnsUnavailable(f"veth pair {self.centre}/{car.centre_if} - {ns}/{CAR_IF}: "
                                   f"{r.stderr.strip()}")
        for ns_, ifname in ((self.centre, car.centre_if), (ns, CAR_IF)):
            # IPv4 only: no IPv6 link-local chatter (router solicitations, MLD), so a link
            # carries exactly what the test's processes send.
            _sysctl(ns_, f"net.ipv6.conf.{ifname}.disable_ipv6", "1")
        _ip("-n", self.centre, "addr", "add", f"{car.centre_address}/30", "dev", car.centre_if)
        _ip("-n", ns, "addr", "add", f"{car.address}/30", "dev", CAR_IF)
        _ip("-n", self.centre, "link", "set", car.centre_if, "up")
        _ip("-n", ns, "link", "set", CAR_IF, "up")
        return car

    # --- links ------------------------------------------------------------------------------

    def link_down(self, i: int) -> None:
        """Take car i's link down at both ends (a cut cable: no FIN, no RST, packets vanish)."""
        car = self.cars[i]
        _ip("-n", self.centre, "link", "set", car.centre_if, "down")
        _ip("-n", car.ns, "link", "set", CAR_IF, "down")

    def link_up(self, i: int) -> None:
        """Bring car i's link back (its addresses stay configured)."""
        car = self.cars[i]
        _ip("-n", car.ns, "link", "set", CAR_IF, "up")
        _ip("-n", self.centre, "link", "set", car.centre_if, "up")

    def counters(self, ns: str) -> dict[str, dict[str, int]]:
        """Per-interface packet/byte counters inside namespace ``ns`` (netns.proc_net_dev)."""
        r = self.run(ns, [sys.executable, "-c",
                          "import json, netns; print(json.dumps(netns.proc_net_dev()))"],
                     timeout=15, capture_output=True, text=True, check=True,
                     cwd=netns.PEERS_DIR)
        return json.loads(r.stdout)

    def link_is_up(self, i: int) -> bool:
        out = _ip("-n", self.centre, "-o", "link", "show", self.cars[i].centre_if).stdout
        return "state UP" in out or ",UP" in out.split(">")[0]

    # --- processes --------------------------------------------------------------------------

    def launcher(self, ns: str):
        """A :class:`procs.Proc` launcher running argv inside namespace ``ns`` (one of ours)."""
        if ns not in self._made:
            raise ValueError(f"{ns!r} is not a namespace of this topology ({self._made})")
        return lambda argv: [str(NETNS_FLEET_SH), ns, *map(str, argv)]

    def proc(self, ns: str, argv: list, **kw) -> Proc:
        """A :class:`procs.Proc` of ``argv`` in namespace ``ns``, killed at teardown at the latest."""
        p = Proc(argv, launcher=self.launcher(ns), **kw)
        self._procs.append(p)
        return p

    def run(self, ns: str, argv: list, timeout: float, **kw) -> subprocess.CompletedProcess:
        """``subprocess.run`` of ``argv`` in namespace ``ns`` (a timeout is required)."""
        return subprocess.run(self.launcher(ns)(argv), timeout=timeout, **kw)

    def close(self) -> None:
        """Kill what was started here, delete the namespaces and their registry files
        (idempotent; errors are collected and raised at the end, after everything was tried)."""
        for p in self._procs:
            try:
                p.kill()
            except Exception:  # noqa: BLE001 - teardown goes on whatever one process did
                pass
        self._procs.clear()
        errors = []
        for name in reversed(self._made):
            r = _ip("netns", "del", name, check=False)
            if r.returncode != 0 and "No such file" not in r.stderr:
                errors.append(f"ip netns del {name}: {r.stderr.strip()}")
            (netns.FLEET_REGISTRY / name).unlink(missing_ok=True)
        self._made.clear()
        atexit.unregister(self.close)
        if errors:
            raise RuntimeError("; ".join(errors))

    def names(self) -> list[str]:
        """The namespaces this topology holds now."""
        return list(self._made)


def existing() -> list[str]:
    """Names of every namespace on the machine (``ip netns list``)."""
    return [line.split()[0] for line in _ip("netns", "list", check=False).stdout.splitlines()
            if line.split()]
