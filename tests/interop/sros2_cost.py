"""The cost of SROS2 on metro_ride_node: CPU share and speed-step-to-comfort delay at 100 Hz
speed input, plain and secure (a script, not a test; docs/security.md has its figures).

    tests/interop/peers/netns.sh .venv/bin/python tests/interop/sros2_cost.py [--duration-s 60]

The Fast DDS peer publishes speed at 100 Hz, holding each of eight speeds for 0.5 s; another
Fast DDS peer reads /ride/comfort. The delay of a step is the time from the peer's first write
of the new speed to the first comfort message at it within that step, both stamped when their
lines reach this process (the same pipe delay on both sides; a few ms of jitter). CPU is the node's utime+stime over the run.
Secure: a keystore from launch_scripts/make_keystore.sh, node /metro_ride, peers
/peers/telemetry, data ENCRYPT.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE / "peers"))

import netns  # noqa: E402

SPEEDS = [10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 15.0, 11.0]
HOLD_WRITES = 50  # 0.5 s at 100 Hz
CLK_TCK = os.sysconf("SC_CLK_TCK")


class Stamped:
    """A subprocess whose stdout lines are kept with their arrival time."""

    def __init__(self, argv, env=None):
        self.p = subprocess.Popen(netns.launcher_argv([str(a) for a in argv]),
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                  env=env, start_new_session=True)
        self.lines: list[tuple[float, str]] = []
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self):
        for line in self.p.stdout:
            self.lines.append((time.monotonic(), line))

    def stop(self):
        if self.p.poll() is None:
            self.p.terminate()
            try:
                self.p.wait(5)
            except subprocess.TimeoutExpired:
                self.p.kill()


def cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def node_pid(p: subprocess.Popen) -> int:
    pid = p.pid
    for _ in range(50):
        if Path(f"/proc/{pid}/comm").read_text().strip().startswith("metro_ride"):
            return pid
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        if children:
            return int(children[0])
        time.sleep(0.1)
    return pid


def run(secure: bool, duration: float, ks: Path, fdds: Path, bin_dir: Path) -> dict:
    env = dict(os.environ)
    node_argv = [bin_dir / "metro_ride_node", "--ros-args", "--params-file",
                 REPO / "config" / "node.yaml", "-p", "speed_change_threshold_m_per_s:=0.25"]
    peer_sec: list = []
    if secure:
        env.update(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce",
                   ROS_SECURITY_KEYSTORE=str(ks))
        node_argv += ["--enclave", "/metro_ride"]
        peer_sec = ["--enclave", ks / "enclaves" / "peers" / "telemetry"]
    values = [str(v) for v in SPEEDS for _ in range(HOLD_WRITES)]
    node = Stamped(node_argv, env)
    sub = Stamped([fdds, "sub", "RideComfort", duration + 20, *peer_sec])
    time.sleep(2)
    pub = Stamped([fdds, "pub", duration + 5, "100", *values, "--wait-match", *peer_sec])
    pid = node_pid(node.p)
    # Measure after the handshake: from the first comfort message at a fed speed.
    while not any('"speed":1' in line for _, line in sub.lines):
        time.sleep(0.1)
        if pub.p.poll() is not None:
            raise SystemExit("the publisher ended before the node answered")
    c0, t0 = cpu_s(pid), time.monotonic()
    time.sleep(duration)
    c1, t1 = cpu_s(pid), time.monotonic()
    for p in (pub, sub, node):
        p.stop()
    writes = [(t, json.loads(line)["data"]) for t, line in pub.lines if line.startswith("{")]
    comforts = [(t, json.loads(line)["speed"]) for t, line in sub.lines if line.startswith("{")]
    delays = []
    prev = None
    for t, v in writes:
        if t0 <= t <= t1 - 1 and v != prev:
            # The two pipes are read by different threads: a reply faster than their jitter
            # can be stamped before its cause, so the window opens 100 ms early and closes
            # before the next step (0.5 s).
            hit = next((tc for tc, s in comforts if t - 0.1 <= tc < t + 0.45 and s == v), None)
            if hit is not None:
                delays.append(hit - t)
        prev = v
    delays.sort()
    return {
        "secure": secure,
        "cpu_percent_of_one_core": 100 * (c1 - c0) / (t1 - t0),
        "steps": len(delays),
        "delay_p50_ms": 1e3 * statistics.median(delays) if delays else None,
        "delay_max_ms": 1e3 * delays[-1] if delays else None,
        "comfort_messages_per_s": sum(1 for t, _ in comforts if t0 <= t <= t1) / (t1 - t0),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration-s", type=float, default=60.0)
    ap.add_argument("--fdds-peer", type=Path,
                    default=REPO / "tests/interop/peers/fastdds/build/fdds_peer")
    ap.add_argument("--bin-dir", type=Path, default=REPO / "target" / "release")
    a = ap.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", "41")
    with tempfile.TemporaryDirectory() as tmp:
        ks = Path(tmp) / "keystore"
        subprocess.run(["sh", REPO / "launch_scripts" / "make_keystore.sh", ks], check=True,
                       capture_output=True)
        for secure in (False, True):
            print(json.dumps(run(secure, a.duration_s, ks, a.fdds_peer, a.bin_dir)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
