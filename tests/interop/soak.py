"""Soak of metro_ride_node: a long 1 kHz speed + 100 Hz load feed with garbage (issue 23).

Not a test (pytest does not collect this file: no ``test_`` prefix, no test functions). Run it
through ``launch_scripts/soak.sh``, which enters a private lo-only network namespace with
``tests/interop/peers/netns.sh`` first; the Cyclone DDS peer refuses to start anywhere else.

    launch_scripts/soak.sh [--duration-s 1800] [--warmup-s 60] [--speed-hz 1000]
                           [--load-hz 100] [--garbage 0.2] [--seed 1] [--rss-csv FILE]
                           [--imu-hz 1000]

What it does:

* starts ``target/release/metro_ride_node --ros-args --params-file config/node.yaml`` (the
  defaults, as ``launch_scripts/run_node.sh`` starts it) through ``procs.Proc``;
* waits until the node answers a valid speed on /ride/comfort (discovery done), then for
  ``--duration-s`` seconds (warm-up included) publishes ``std_msgs/Float64`` on /train/speed at
  ``--speed-hz`` and on /train/load at ``--load-hz`` (best effort, as the node reads them), on
  a monotonic schedule: sample k is due at t0 + k / rate, and everything due is written in one
  batch when the loop wakes, so a late wake-up is caught up rather than dropped. The feed is
  bounded: exactly rate x duration samples per topic, then it stops;
* a deterministic (``--seed``) fraction ``--garbage`` of the samples of each topic is garbage
  the node must reject: NaN, +inf, -inf, negative values (down to -5e-324), absurd values
  (speeds above the 25 m/s limit up to 1.8e308; loads above 1.5 or below 0, up to 1e308);
* the valid speeds hold a level for 0.3-1.5 s with jitter of +/-0.05 m/s (below the node's
  0.25 m/s evaluation threshold, so the jitter alone triggers nothing), then step to a new
  level in [1, 24] m/s that differs by at least 1 m/s from each of the last three levels. The
  valid loads jitter by +/-0.005 (below the 0.02 rebuild threshold) around a level held
  20-40 s, then step to a new level in [0, 1.5] differing by at least 0.1 (each such step
  rebuilds the modal model and sweeps the advice again);
* with ``--imu-hz``, also publishes a floor IMU (``sensor_msgs/Imu`` on /ride/measured/imu,
  best effort, stamps on the schedule, gravity plus a 2.5 Hz bounce) and counts the node's
  /ride/measured windows;
* every second reads VmRSS and VmHWM of the node from /proc/<pid>/status, and at the warm-up
  and at the end its CPU time (/proc/<pid>/stat) for the node's share of one core.

Figures printed at the end:

* RSS after warm-up (the first sample at or after t0 + ``--warmup-s``), RSS at the end (the
  last sample before the feed stopped), growth (end - after warm-up), peak (VmHWM), the
  slope of a least-squares line through the samples after warm-up (a single allocator step
  makes it large on a short run: read it with the list of RSS changes printed after it);
* samples sent and garbage sent per topic, and the achieved rates (sent / time from the first
  to the last write), with the largest lag of a write behind its schedule and the number of
  writes more than 5 ms late (on a busy machine the loop catches up in batches);
* comfort messages received, and the speed-to-comfort delay.

The delay, precisely. A *step* is the first valid speed sample of a new level (it moves the
speed by at least 1 m/s - 0.1 m/s of jitter, four times the node's 0.25 m/s threshold, from
every valid sample of the last three levels, so from the last speed the node evaluated). Every
valid speed value sent is distinct, so a RideComfort message's ``speed`` field names exactly
the sample it was evaluated at. The delay of a step is from the step's publish time (taken
just before ``write``) to the receipt of the first /ride/comfort message whose ``speed`` is
that of the step or of any later valid sample. Receipt time is when this loop takes the
message, which it polls at every wake-up (at most 1 ms apart at 1 kHz), so it includes the
DDS delivery, the node's coalescing (at most ``max_evaluation_rate_hz`` = 10 evaluations/s,
so up to 100 ms), its evaluation and the poll. A second figure, the stamp delay, uses the
same messages' ``header.stamp`` (the node's wall-clock time of the evaluation) minus the
step's wall-clock publish time: the part spent before the node's evaluation. Steps not
answered when the feed stops are counted, not measured.

Exit status: 0 when the RSS growth is below 1 MB (1,048,576 bytes) and the node was alive
until the end (and answered at least one step); 1 otherwise.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "peers"))

import netns  # noqa: E402
import ros_types as rt  # noqa: E402
from cyclone_peer import (Peer, best_effort, feed_until, reliable_volatile,  # noqa: E402
                          take_all)
from procs import Proc  # noqa: E402

REPO = netns.REPO_ROOT
PARAMS = REPO / "config" / "node.yaml"
MB = 1_048_576

# The node's limits and thresholds in config/mr73.yaml and config/node.yaml (defaults).
MAX_SPEED = 25.0
MAX_LOAD = 1.5
SPEED_THRESHOLD = 0.25
LOAD_THRESHOLD = 0.02

LATE_S = 0.005
SPEED_JITTER = 0.05
LOAD_JITTER = 0.005


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration-s", type=float, default=1800.0,
                    help="length of the feed, warm-up included (default 1800)")
    ap.add_argument("--warmup-s", type=float, default=60.0,
                    help="RSS reference taken this long after the feed starts (default 60)")
    ap.add_argument("--speed-hz", type=float, default=1000.0)
    ap.add_argument("--load-hz", type=float, default=100.0)
    ap.add_argument("--garbage", type=float, default=0.2,
                    help="fraction of garbage samples on each topic (default 0.2)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rss-csv", type=Path, help="write the RSS samples (t_s,vmrss_kb,vmhwm_kb)")
    ap.add_argument("--imu-hz", type=float, default=0.0,
                    help="also feed a floor IMU (sensor_msgs/Imu on /ride/measured/imu) at this "
                         "rate (default 0: none)")
    ap.add_argument("--node", type=Path,
                    default=Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
                    / "release" / "metro_ride_node")
    a = ap.parse_args(argv)
    if not (0 < a.warmup_s < a.duration_s) or not math.isfinite(a.duration_s):
        ap.error("need 0 < --warmup-s < --duration-s (finite)")
    if not (0 < a.speed_hz <= 10_000 and 0 < a.load_hz <= 10_000 and 0 <= a.imu_hz <= 10_000):
        ap.error("rates must be in (0, 10000] Hz (--imu-hz also 0)")
    if not 0 <= a.garbage < 1:
        ap.error("--garbage must be in [0, 1)")
    if not a.node.is_absolute():
        a.node = REPO / a.node
    return a


# --- the input signals ----------------------------------------------------------------------

def garbage_speed(rng: random.Random) -> float:
    kind = rng.randrange(6)
    if kind == 0:
        return math.nan
    if kind == 1:
        return math.inf
    if kind == 2:
        return -math.inf
    if kind == 3:
        return rng.choice([-5e-324, -1e-9, -rng.uniform(0.001, 30.0), -1e300])
    if kind == 4:
        return rng.choice([math.nextafter(MAX_SPEED, math.inf), rng.uniform(25.001, 1000.0)])
    return rng.choice([1e300, 1.7976931348623157e308, 10.0 ** rng.uniform(3, 300)])


def garbage_load(rng: random.Random) -> float:
    kind = rng.randrange(5)
    if kind == 0:
        return math.nan
    if kind == 1:
        return rng.choice([math.inf, -math.inf])
    if kind == 2:
        return rng.choice([-5e-324, -rng.uniform(0.001, 5.0), -1e308])
    if kind == 3:
        return rng.choice([math.nextafter(MAX_LOAD, math.inf), rng.uniform(1.501, 10.0)])
    return rng.choice([1e9, 1e308, 10.0 ** rng.uniform(1, 300)])


class Levels:
    """A piecewise-constant signal with jitter: ``next(t)`` gives (value, is_step)."""

    def __init__(self, rng: random.Random, lo: float, hi: float, min_step: float,
                 jitter: float, hold: tuple[float, float], start: float, memory: int):
        self.rng, self.lo, self.hi, self.min_step = rng, lo, hi, min_step
        self.jitter, self.hold, self.memory = jitter, hold, memory
        self.recent = [start]
        self.level = start
        self.until = -1.0  # the first call steps

    def _new_level(self) -> float:
        while True:
            v = self.rng.uniform(self.lo + self.jitter, self.hi - self.jitter)
            if all(abs(v - r) >= self.min_step for r in self.recent):
                return v

    def jittered(self) -> float:
        """Another value of the current level."""
        return self.level + self.rng.uniform(-self.jitter, self.jitter)

    def next(self, t: float) -> tuple[float, bool]:
        step = t >= self.until
        if step:
            self.level = self._new_level()
            self.recent = (self.recent + [self.level])[-self.memory:]
            self.until = t + self.rng.uniform(*self.hold)
        return self.jittered(), step


# --- measurement ----------------------------------------------------------------------------

def cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of the process so far (/proc/<pid>/stat fields 14 and 15)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError):
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def imu_sample(t: float, wall_ns: int) -> "rt.Imu":
    """A floor IMU sample at feed time t: gravity plus a 2.5 Hz bounce and small roll and pitch
    rates (the node measures them; their size does not matter to its cost)."""
    w = 2 * math.pi * 2.5
    return rt.Imu(
        header=rt.Header(stamp=rt.Time(sec=wall_ns // 10**9, nanosec=wall_ns % 10**9),
                         frame_id="operator_floor"),
        angular_velocity=rt.Vector3(x=0.01 * math.sin(w * t), y=0.005 * math.cos(w * t), z=0.0),
        linear_acceleration=rt.Vector3(x=0.0, y=0.0, z=9.80665 + 0.3 * math.sin(w * t)),
    )


def read_rss(pid: int) -> tuple[int, int] | None:
    """(VmRSS, VmHWM) in kB, or None when the process is gone."""
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as f:
            txt = f.read()
    except (FileNotFoundError, ProcessLookupError):
        return None
    vals = {}
    for line in txt.splitlines():
        k, _, v = line.partition(":")
        if k in ("VmRSS", "VmHWM"):
            vals[k] = int(v.split()[0])
    if "VmRSS" not in vals:
        return None  # a zombie has no memory lines
    return vals["VmRSS"], vals.get("VmHWM", 0)


def percentile(xs: list[float], q: float) -> float:
    """Nearest-rank percentile (q in 0..100) of a non-empty list."""
    s = sorted(xs)
    k = max(0, math.ceil(q / 100 * len(s)) - 1)
    return s[k]


def slope_kb_per_min(samples: list[tuple[float, int, int]], t_from: float) -> float | None:
    pts = [(t, r) for t, r, _ in samples if t >= t_from]
    if len(pts) < 3:
        return None
    n = len(pts)
    mt = sum(t for t, _ in pts) / n
    mr = sum(r for _, r in pts) / n
    var = sum((t - mt) ** 2 for t, _ in pts)
    if var == 0:
        return None
    return sum((t - mt) * (r - mr) for t, r in pts) / var * 60.0


def ms(x: float) -> str:
    return f"{x * 1e3:.1f} ms"


# --- the run --------------------------------------------------------------------------------

def run(a: argparse.Namespace) -> int:
    netns.require_private_netns("the soak")
    if not a.node.exists():
        print(f"soak: {a.node} is missing; build it with cargo build --release --bins",
              file=sys.stderr)
        return 1
    os.environ.setdefault("ROS_DOMAIN_ID", "7")
    rng_speed_sig = random.Random(f"{a.seed}/speed-signal")
    rng_load_sig = random.Random(f"{a.seed}/load-signal")
    rng_speed_mix = random.Random(f"{a.seed}/speed-garbage")
    rng_load_mix = random.Random(f"{a.seed}/load-garbage")

    n_speed = int(round(a.speed_hz * a.duration_s))
    n_load = int(round(a.load_hz * a.duration_s))
    lifetime = a.duration_s + 180.0  # hard bound on the node's life

    argv = [a.node, "--ros-args", "--params-file", PARAMS]
    with Peer() as peer, Proc(argv, lifetime=lifetime, cwd=REPO) as node:
        pid = node.p.pid  # netns.sh execs (inside the namespace it runs the node in place)
        speed_w = peer.writer("/train/speed", rt.Float64, qos=best_effort(depth=10))
        load_w = peer.writer("/train/load", rt.Float64, qos=best_effort(depth=10))
        comfort_r = peer.reader("/ride/comfort", rt.RideComfort, qos=reliable_volatile(1000))
        imu_w = peer.writer("/ride/measured/imu", rt.Imu, qos=best_effort(depth=10)) \
            if a.imu_hz > 0 else None
        measured_r = peer.reader("/ride/measured", rt.RideMeasured, qos=reliable_volatile(100))

        # Discovery: feed one valid point until the node answers it.
        first_speed, first_load = 5.0, 1.0
        feed_until(comfort_r, lambda s: any(m.speed == first_speed for m in s),
                   (speed_w, rt.Float64(data=first_speed)),
                   (load_w, rt.Float64(data=first_load)), timeout=60.0)
        try:
            with open(f"/proc/{pid}/comm", encoding="ascii") as f:
                comm = f.read().strip()
        except OSError:
            comm = "?"
        if not comm.startswith("metro_ride"):
            print(f"soak: pid {pid} is {comm!r}, not the node", file=sys.stderr)
            return 1
        print(f"soak: node pid {pid} answering; feeding {a.duration_s:g} s "
              f"({n_speed} speed, {n_load} load samples, garbage {a.garbage:g}, "
              f"seed {a.seed})", flush=True)

        speed_sig = Levels(rng_speed_sig, 1.0, 24.0, 1.0, SPEED_JITTER, (0.3, 1.5),
                           first_speed, memory=3)
        load_sig = Levels(rng_load_sig, 0.0, MAX_LOAD, 0.1, LOAD_JITTER, (20.0, 40.0),
                          first_load, memory=1)

        index_of: dict[float, int] = {}      # valid speed value -> its valid-sample index
        order: list[float] = []               # values in index order, for pruning the dict
        pending: list[tuple[int, float, int]] = []  # steps: (index, monotonic, wall ns)
        delays: list[float] = []
        stamp_delays: list[float] = []
        comfort_n = 0
        unmatched = 0
        newest_answered = -1
        sent = {"speed": 0, "load": 0}
        garbage = {"speed": 0, "load": 0}
        max_lag = 0.0
        late = 0  # writes more than LATE_S behind their schedule
        rss: list[tuple[float, int, int]] = []
        alive = True
        valid_i = 0

        def take_comfort(now: float) -> None:
            nonlocal comfort_n, unmatched, newest_answered
            for m in take_all(comfort_r):
                comfort_n += 1
                j = index_of.get(m.speed)
                if j is None:
                    unmatched += 1
                    continue
                if j <= newest_answered:
                    continue
                newest_answered = j
                stamp_ns = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
                while pending and pending[0][0] <= j:
                    _, t_pub, wall_pub = pending.pop(0)
                    delays.append(now - t_pub)
                    stamp_delays.append((stamp_ns - wall_pub) / 1e9)

        t0 = time.monotonic()
        t_end = t0 + a.duration_s
        k_speed = k_load = k_imu = 0
        n_imu = int(round(a.imu_hz * a.duration_s))
        wall0_ns = time.time_ns()
        measured_n = 0
        cpu_at_warmup = None
        next_rss = t0
        first_write = last_write = None
        while k_speed < n_speed or k_load < n_load or k_imu < n_imu:
            now = time.monotonic()
            while imu_w is not None and k_imu < n_imu and t0 + k_imu / a.imu_hz <= now:
                t_k = k_imu / a.imu_hz
                imu_w.write(imu_sample(t_k, wall0_ns + int(round(t_k * 1e9))))
                k_imu += 1
            while k_speed < n_speed and t0 + k_speed / a.speed_hz <= now:
                due = t0 + k_speed / a.speed_hz
                if rng_speed_mix.random() < a.garbage:
                    v = garbage_speed(rng_speed_mix)
                    garbage["speed"] += 1
                    step = valid = False
                else:
                    v, step = speed_sig.next(due - t0)
                    valid = True
                    while v in index_of:  # every valid value distinct
                        v = speed_sig.jittered()
                    index_of[v] = valid_i
                    order.append(v)
                    if len(order) > 20_000:  # keep the last ~20 s of values
                        for old in order[:10_000]:
                            index_of.pop(old, None)
                        del order[:10_000]
                t_pub = time.monotonic()
                if step:
                    pending.append((valid_i, t_pub, time.time_ns()))
                speed_w.write(rt.Float64(data=v))
                if valid:
                    valid_i += 1
                sent["speed"] += 1
                max_lag = max(max_lag, t_pub - due)
                late += t_pub - due > LATE_S
                k_speed += 1
                first_write = first_write or t_pub
                last_write = t_pub
            while k_load < n_load and t0 + k_load / a.load_hz <= now:
                due = t0 + k_load / a.load_hz
                if rng_load_mix.random() < a.garbage:
                    v = garbage_load(rng_load_mix)
                    garbage["load"] += 1
                else:
                    v, _ = load_sig.next(due - t0)
                t_pub = time.monotonic()
                load_w.write(rt.Float64(data=v))
                sent["load"] += 1
                max_lag = max(max_lag, t_pub - due)
                late += t_pub - due > LATE_S
                k_load += 1
                last_write = t_pub
            now = time.monotonic()
            take_comfort(now)
            measured_n += len(take_all(measured_r))
            if cpu_at_warmup is None and now - t0 >= a.warmup_s:
                cpu_at_warmup = (now, cpu_seconds(pid))
            if now >= next_rss:
                r = read_rss(pid)
                if r is None or node.p.poll() is not None:
                    alive = False
                    print(f"soak: the node is gone at t = {now - t0:.1f} s", file=sys.stderr)
                    break
                rss.append((now - t0, r[0], r[1]))
                next_rss += 1.0
            nxt = min(t0 + k_speed / a.speed_hz if k_speed < n_speed else t_end,
                      t0 + k_load / a.load_hz if k_load < n_load else t_end,
                      t0 + k_imu / a.imu_hz if k_imu < n_imu else t_end,
                      next_rss)
            time.sleep(max(0.0, nxt - time.monotonic()))

        # The feed has stopped: the end RSS and CPU, then one more second for the last answers.
        cpu_end = (time.monotonic(), cpu_seconds(pid))
        r = read_rss(pid)
        if alive and r is not None and node.p.poll() is None:
            rss.append((time.monotonic() - t0, r[0], r[1]))
        else:
            alive = False
        drain_until = time.monotonic() + 1.0
        while time.monotonic() < drain_until:
            take_comfort(time.monotonic())
            time.sleep(0.001)
        alive = alive and node.p.poll() is None
        node.kill()
        exit_code = node.p.returncode
        stderr_lines = len(node.stderr)
        panics = [ln for ln in node.stderr if "panic" in ln.lower()]

    # --- report ----------------------------------------------------------------------------
    feed_s = (last_write - first_write) if first_write and last_write else float("nan")
    print(f"soak: feed {a.duration_s:g} s, warm-up {a.warmup_s:g} s, seed {a.seed}")
    for topic, hz in (("speed", a.speed_hz), ("load", a.load_hz)):
        n = sent[topic]
        print(f"  /train/{topic}: sent {n} ({garbage[topic]} garbage, "
              f"{garbage[topic] / max(n, 1):.1%}), achieved {n / feed_s:.1f} Hz "
              f"(target {hz:g})")
    print(f"  largest lag of a write behind its schedule: {ms(max_lag)}; writes more than "
          f"{ms(LATE_S)} late: {late} of {sent['speed'] + sent['load']}")
    after = next((s for s in rss if s[0] >= a.warmup_s), None)
    ok = alive
    if after is None or not rss:
        print("  RSS: no sample after the warm-up")
        ok = False
    else:
        end = rss[-1]
        growth = (end[1] - after[1]) * 1024
        peak = max(s[2] for s in rss)
        slope = slope_kb_per_min(rss, a.warmup_s)
        print(f"  RSS after warm-up (t = {after[0]:.0f} s): {after[1]} kB")
        print(f"  RSS at the end    (t = {end[0]:.0f} s): {end[1]} kB")
        print(f"  growth: {growth:+d} bytes ({growth / MB:+.3f} MB; limit < 1 MB)")
        print(f"  peak (VmHWM): {peak} kB")
        if slope is not None:
            print(f"  least-squares slope after warm-up: {slope:+.1f} kB/min "
                  f"over {sum(1 for s in rss if s[0] >= a.warmup_s)} samples")
        rises = [(t, r - prev) for (_, prev, _), (t, r, _) in zip(rss, rss[1:])
                 if t >= a.warmup_s and r != prev]
        shown = ", ".join(f"{d:+d} kB at {t:.0f} s" for t, d in rises[:10])
        print(f"  RSS changes after warm-up: {len(rises)}" + (f" ({shown}"
              + (", ..." if len(rises) > 10 else "") + ")" if rises else ""))
        ok = ok and growth < MB
    print(f"  /ride/comfort messages: {comfort_n} ({unmatched} at a speed not from the feed)")
    if a.imu_hz > 0:
        print(f"  /ride/measured/imu: sent {k_imu} at {a.imu_hz:g} Hz; /ride/measured "
              f"messages: {measured_n}")
    if cpu_at_warmup and cpu_at_warmup[1] is not None and cpu_end[1] is not None:
        share = (cpu_end[1] - cpu_at_warmup[1]) / (cpu_end[0] - cpu_at_warmup[0])
        print(f"  node CPU after warm-up: {share:.1%} of one core")
    steps = len(delays) + len(pending)
    print(f"  speed steps: {steps}, answered {len(delays)}, unanswered at the end {len(pending)}")
    if delays:
        print(f"  speed-to-comfort delay (receipt): p50 {ms(percentile(delays, 50))}, "
              f"p99 {ms(percentile(delays, 99))}, max {ms(max(delays))}")
        print(f"  speed-to-evaluation (header.stamp): p50 {ms(percentile(stamp_delays, 50))}, "
              f"p99 {ms(percentile(stamp_delays, 99))}, max {ms(max(stamp_delays))}")
    else:
        ok = False
    print(f"  node alive to the end: {'yes' if alive else 'NO'}; exit code after SIGTERM "
          f"{exit_code}; stderr lines {stderr_lines}; panics {len(panics)}")
    if panics:
        ok = False
        print("  " + panics[0])
    if a.rss_csv:
        with open(a.rss_csv, "w", encoding="ascii") as f:
            f.write("t_s,vmrss_kb,vmhwm_kb\n")
            for t, r1, r2 in rss:
                f.write(f"{t:.3f},{r1},{r2}\n")
    print(f"soak: {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    return run(parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
