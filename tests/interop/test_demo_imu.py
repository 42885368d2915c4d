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


def test_the_demo_node_measures_its_own_imu_against_the_prediction(domain_id, bin_dir: Path):
    """The node reads the demo's IMU back over DDS (the feed has its own participant), so
    ``/ride/measured`` carries windows of the live meter: 5 s at 200 Hz, the three axes
    present, the prediction for the window beside it, and the text line shows both."""
    from cyclone_peer import reliable_volatile
    argv = [bin_dir / "metro_ride_node", "--demo", "--ros-args", "-p", "measured_window_s:=5.0"]
    with Peer() as peer:
        measured = peer.reader("/ride/measured", rt.RideMeasured, qos=reliable_volatile(10))
        with Proc(argv, lifetime=60) as node:
            wait_matched(measured, timeout=20)
            # The profile starts at a station stop: the first window may have nothing to
            # compare with (STATUS_NO_PREDICTION); wait for two windows of a moving car.
            got = wait_for(measured, lambda s: sum(m.vertical.predicted_weighted_rms > 0
                                                   for m in s) >= 2, timeout=40)
            node.wait_stdout("measured a_w", timeout=10)
    assert all(m.status == rt.RideMeasured.STATUS_NO_PREDICTION
               for m in got if not m.vertical.predicted_weighted_rms > 0)
    got = [m for m in got if m.vertical.predicted_weighted_rms > 0]
    for m in got:
        # ns-rounded stamps 5 ms apart; the meter measures the period over 2000 steps.
        assert abs(m.sample_rate - 200.0) < 0.01, m.sample_rate
        # The window closes at the first sample 5 s after its first: 1000 intervals.
        assert abs(m.window_duration - 5.0) < 0.011, m.window_duration
        assert m.dropped_count == 0
        for axis in (m.vertical, m.roll, m.pitch):
            assert axis.present and axis.sample_count > 900, axis
            assert axis.weighted_rms > 0 and axis.predicted_weighted_rms > 0
            assert axis.predicted_worst_case_weighted_rms >= axis.predicted_weighted_rms
        assert m.status in (rt.RideMeasured.STATUS_OK, rt.RideMeasured.STATUS_ABOVE_BOUND), \
            m.status_text
        assert m.comfort_label
