"""``metro_ride_node --demo`` publishes the synthetic measured IMU (docs/synthetic.md) on
``/ride/measured/imu``: a Cyclone DDS reader (types from the repo's .msg files, parsed by rosbags)
receives ``sensor_msgs/msg/Imu`` samples stamped every 5 ms (200 Hz), with the orientation
flagged absent and the vertical at gravity plus the ride. Runs in the lo-only namespace
(conftest.py)."""

from __future__ import annotations

from pathlib import Path

import ros_types as rt
from cyclone_peer import Peer, best_effort, wait_for, wait_matched
from procs import Proc

GRAVITY = 9.80665
PERIOD_NS = 5_000_000


def test_the_demo_publishes_the_synthetic_imu(domain_id, bin_dir: Path):
    with Peer() as peer:
        imu = peer.reader("/ride/measured/imu", rt.Imu, qos=best_effort(1000))
        with Proc([bin_dir / "metro_ride_node", "--demo"], lifetime=60) as node:
            wait_matched(imu, timeout=20)
            # 1 s of samples; best effort on loopback loses none in practice, and the check
            # below only needs consecutive pairs.
            got = wait_for(imu, lambda s: len(s) >= 200, timeout=20)
            text = "".join(node.stdout + node.stderr)
    assert "synthetic measured IMU to /ride/measured/imu at 200 Hz" in text, text
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got]
    steps = [b - a for a, b in zip(stamps, stamps[1:])]
    # The stamps are the samples' times: consecutive samples 5 ms apart (a lost sample would
    # make a multiple of 5 ms, never anything else).
    assert steps and all(s > 0 and s % PERIOD_NS == 0 for s in steps), steps[:20]
    assert steps.count(PERIOD_NS) >= 0.9 * len(steps)
    for m in got:
        assert m.header.frame_id == "operator_floor"
        assert m.orientation_covariance[0] == -1.0
        assert (m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w) == (0, 0, 0, 1)
    # Gravity plus the ride: the predicted vertical rms on this profile is at most ~0.35 m/s²,
    # so 3 m/s² is beyond 8σ of the Gaussian part plus every wheel line at its worst case.
    assert all(abs(m.linear_acceleration.z - GRAVITY) < 3.0 for m in got)
