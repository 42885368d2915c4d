"""Independent readers on the bag `metro_ride synth` writes (docs/synthetic.md).

The bag is read with the Python `mcap` library + `mcap-ros2-support` (decoding from the schema
embedded in the file) and with `rosbags` (`AnyReader` on the directory, through metadata.yaml,
decoding with its own ROS 2 Jazzy definitions). Both must decode every message to the same
values; the IMU stamps are the sample times at the stated rate, the orientation is flagged
absent, and the inputs carry the commanded speed and load. Pure Python on files: no DDS.

Run: `cargo build --release` first (the `bin_dir` fixture), then
`.venv/bin/python -m pytest tests/interop/test_synth_bag.py`.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

RATE_HZ = 200
DURATION_S = 60
START_NS = 1_767_225_600 * 10**9
SPEED_M_PER_S = 60 / 3.6
GRAVITY = 9.80665


@pytest.fixture(scope="module")
def synth_bag(bin_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("synth") / "bag"
    subprocess.run([str(bin_dir / "metro_ride"), "synth", "--speed-kmh", "60", "--duration",
                    str(DURATION_S), "--rate", str(RATE_HZ), "--seed", "9", "--out", str(out)],
                   check=True, capture_output=True)
    return out


def imu_values(stamp_ns: int, msg) -> tuple:
    return (stamp_ns, msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id,
            msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z,
            msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z,
            tuple(msg.orientation_covariance), tuple(msg.linear_acceleration_covariance),
            tuple(msg.angular_velocity_covariance),
            (msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w))


def read_mcap(bag: Path) -> dict[str, list]:
    (path,) = bag.glob("*.mcap")
    out: dict[str, list] = {}
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            if channel.topic == "/ride/measured/imu":
                assert schema.name == "sensor_msgs/msg/Imu"
                value = imu_values(message.log_time, decoded)
            else:
                value = (message.log_time, decoded.data)
            out.setdefault(channel.topic, []).append(value)
    return out


def read_rosbags(bag: Path) -> dict[str, list]:
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for connection, timestamp, raw in reader.messages():
            decoded = reader.deserialize(raw, connection.msgtype)
            if connection.topic == "/ride/measured/imu":
                value = imu_values(timestamp, decoded)
            else:
                value = (timestamp, decoded.data)
            out.setdefault(connection.topic, []).append(value)
    return out


def test_both_readers_decode_the_same_record(synth_bag: Path):
    a, b = read_mcap(synth_bag), read_rosbags(synth_bag)
    assert set(a) == {"/ride/measured/imu", "/train/speed", "/train/load"}
    for topic in a:
        assert sorted(a[topic]) == sorted(b[topic]), topic


def test_the_imu_messages_are_the_samples_at_their_times(synth_bag: Path):
    imu = sorted(read_mcap(synth_bag)["/ride/measured/imu"])
    assert len(imu) == RATE_HZ * DURATION_S
    for i, m in enumerate(imu):
        stamp_ns, sec, nanosec = m[0], m[1], m[2]
        # Exact: 200 Hz puts every sample on a whole 5 ms.
        assert stamp_ns == START_NS + i * 10**9 // RATE_HZ
        assert sec * 10**9 + nanosec == stamp_ns
        assert m[10][0] == -1.0  # orientation: no estimate (Imu.msg)
        assert m[13] == (0.0, 0.0, 0.0, 1.0)
        assert m[11][0] > 0 and m[11][8] == 0.0  # only z holds an acceleration
    z = [m[6] for m in imu]
    mean = sum(z) / len(z)
    # The dynamic part has no mean; its lines average to < 1e-3 m/s² over a minute.
    assert abs(mean - GRAVITY) < 1e-3
    rms = math.sqrt(sum((x - mean) ** 2 for x in z) / len(z))
    # The 60 km/h prediction's overall vertical rms is 0.3-0.4 m/s² (metro_ride rms); a record
    # of a minute is within a factor 2 of it whatever the draw.
    assert 0.15 < rms < 0.8


def test_the_inputs_carry_the_commanded_speed_and_load(synth_bag: Path):
    got = read_mcap(synth_bag)
    speed, load = got["/train/speed"], got["/train/load"]
    assert len(speed) == len(load) == 5 * DURATION_S
    assert all(v == SPEED_M_PER_S for _, v in speed)
    assert all(v == 1.0 for _, v in load)
    assert [t for t, _ in speed] == [START_NS + k * 200_000_000 for k in range(len(speed))]
