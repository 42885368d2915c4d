"""Keep every DDS participant of the Python test harness inside a lo-only network namespace.

Default DDS discovery multicasts out of the host's external interface, which is not allowed on
these machines. The rule (see tests/interop/peers/netns.sh, the single launcher):

* :func:`ensure_private_netns` is called by ``tests/interop/conftest.py`` when pytest starts. If this
  process is not yet inside a namespace holding only ``lo`` with the loopback discovery
  configuration exported, it re-executes the whole interpreter command line through
  ``tests/interop/peers/netns.sh`` (``unshare -n``; ``ip link set lo up``; env), so ``pytest tests/``
  run from anywhere is safe.
* :func:`require_private_netns` raises unless that is already the case; the Cyclone peer
  (:mod:`cyclone_peer`) and the Fast DDS / node launchers call it before starting anything.
* :func:`launcher_argv` prefixes a command with netns.sh; use it for every subprocess that opens
  a DDS participant (inside the namespace netns.sh runs it in place, so it shares the test's
  namespace and can talk to the test's own participants).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

PEERS_DIR = Path(__file__).resolve().parent
REPO_ROOT = PEERS_DIR.parent.parent.parent
NETNS_SH = PEERS_DIR / "netns.sh"
CYCLONE_XML = REPO_ROOT / "launch_scripts" / "cyclonedds-loopback.xml"
FASTDDS_XML = PEERS_DIR / "fastdds_loopback.xml"

#: What netns.sh exports; checked here so a process started any other way is refused.
EXPECTED_ENV = {
    "CYCLONEDDS_URI": f"file://{CYCLONE_XML}",
    "FASTRTPS_DEFAULT_PROFILES_FILE": str(FASTDDS_XML),
    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
    "METRO_RIDE_NETNS": "1",
}

#: Exit code netns.sh uses when it refuses to run.
REFUSED = 97


class UnsafeNetworkError(RuntimeError):
    """Raised instead of starting a DDS participant outside a lo-only namespace."""


def interfaces() -> list[str]:
    """Names of the network interfaces of this process's namespace.

    Read from /proc/self/net/dev, which follows the process's network namespace (unlike
    /sys/class/net, which shows the namespace that mounted /sys, i.e. the host's).
    """
    return sorted(proc_net_dev())


def in_lo_only_netns() -> bool:
    """True when the only interface in this namespace is ``lo``."""
    try:
        return interfaces() == ["lo"]
    except OSError:
        return False


#: Where fleet_net.py registers the namespaces it made (one file per namespace, listing the
#: interfaces allowed in it besides lo); netns_fleet.sh reads the same.
FLEET_REGISTRY = Path("/run/metro_ride_fleet")


def in_fleet_netns() -> bool:
    """True inside a namespace of the fleet tests' topology (fleet_net.py), entered through
    netns_fleet.sh: ``$METRO_RIDE_FLEET_NETNS`` names a registered namespace, this process is in
    it (same nsfs inode as /run/netns/NAME) and it holds only lo and the interfaces registered."""
    name = os.environ.get("METRO_RIDE_FLEET_NETNS", "")
    registry = FLEET_REGISTRY / name
    if not name.startswith("mrfl") or "/" in name or not registry.is_file():
        return False
    try:
        ours = os.stat(f"/run/netns/{name}")
        here = os.stat("/proc/self/ns/net")
        allowed = set(registry.read_text().split()) | {"lo"}
        return (ours.st_dev, ours.st_ino) == (here.st_dev, here.st_ino) and \
            set(interfaces()) <= allowed
    except OSError:
        return False


def _env_ok() -> bool:
    return all(os.environ.get(k) == v for k, v in EXPECTED_ENV.items()) and (
        "ROS_LOCALHOST_ONLY" not in os.environ
    )


def is_safe() -> bool:
    """Inside a lo-only namespace with the loopback discovery configuration exported."""
    return in_lo_only_netns() and _env_ok()


def require_private_netns(what: str = "a DDS participant") -> None:
    """Raise :class:`UnsafeNetworkError` unless :func:`is_safe` (or, for the fleet topology,
    inside one of its registered namespaces with the same loopback discovery env)."""
    if not in_lo_only_netns() and not in_fleet_netns():
        raise UnsafeNetworkError(
            f"refusing to start {what}: this network namespace has interfaces {interfaces()}, "
            f"not just lo; run it through {NETNS_SH}"
        )
    if not _env_ok():
        got = {k: os.environ.get(k) for k in EXPECTED_ENV}
        got["ROS_LOCALHOST_ONLY"] = os.environ.get("ROS_LOCALHOST_ONLY")
        raise UnsafeNetworkError(
            f"refusing to start {what}: loopback discovery env not set as netns.sh sets it "
            f"(got {got}); run it through {NETNS_SH}"
        )


def launcher_argv(argv: list[str]) -> list[str]:
    """``argv`` prefixed with the netns.sh launcher."""
    return [str(NETNS_SH), *map(str, argv)]


def ensure_private_netns() -> None:
    """Return if already safe; otherwise re-exec this interpreter's command line via netns.sh.

    Does not return in the re-exec case. Refuses (raises) if a re-exec already happened and the
    namespace is still not lo-only, so it can never loop.
    """
    if is_safe():
        return
    if os.environ.get("METRO_RIDE_NETNS_PY_REEXEC") == "1":
        require_private_netns("the test session")  # raises with the reason
    argv = [sys.executable, *sys.orig_argv[1:]]
    env = dict(os.environ, METRO_RIDE_NETNS_PY_REEXEC="1")
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(str(NETNS_SH), launcher_argv(argv), env)


def proc_net_dev() -> dict[str, dict[str, int]]:
    """Per-interface counters from /proc/self/net/dev (this process's namespace).

    Keys: rx_bytes, rx_packets, tx_bytes, tx_packets.
    """
    out: dict[str, dict[str, int]] = {}
    with open("/proc/self/net/dev", encoding="ascii") as f:
        for line in f.readlines()[2:]:
            name, _, rest = line.partition(":")
            v = [int(x) for x in rest.split()]
            out[name.strip()] = {
                "rx_bytes": v[0],
                "rx_packets": v[1],
                "tx_bytes": v[8],
                "tx_packets": v[9],
            }
    return out


def run_in_netns(argv: list[str], **kw) -> subprocess.CompletedProcess:
    """``subprocess.run`` of ``argv`` through netns.sh (a timeout is required)."""
    if "timeout" not in kw:
        raise TypeError("run_in_netns needs a timeout")
    return subprocess.run(launcher_argv(argv), **kw)
