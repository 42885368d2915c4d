"""The type hashes metro_ride_node announces, as a second DDS implementation reads them.

Cyclone DDS (the DDS behind rmw_cyclonedds) reads the node's publications and subscriptions from
its built-in DCPSPublication / DCPSSubscription topics. Each one's USER_DATA must be
``typehash=RIHS01_<64 hex>;`` (rmw_dds_common's encoding, which rcl parses) with the hash that
rosbags computes from the repo's .msg files: a check of the node's PID_USER_DATA encoding by
another implementation, and of build/msgdef.rs's hashes by another hasher.

Every participant runs inside the lo-only network namespace that conftest.py guarantees.
"""

from __future__ import annotations

import time
from pathlib import Path

import ros_types as rt
from cyclone_peer import Peer
from cyclonedds.builtin import (BuiltinDataReader, BuiltinTopicDcpsPublication,
                                BuiltinTopicDcpsSubscription)
from cyclonedds.core import Policy
from cyclonedds.internal import InvalidSample
from procs import Proc

REPO = Path(__file__).resolve().parents[2]
PARAMS = REPO / "config" / "node.yaml"

# DDS topic -> ROS type of the node's writers and readers (/clock: use_sim_time).
WRITERS = {
    "rt/ride/comfort": "ride_msgs/msg/RideComfort",
    "rt/ride/rms": "ride_msgs/msg/RideRms",
    "rt/ride/advice": "ride_msgs/msg/RideAdvice",
    "rt/ride/exposure": "ride_msgs/msg/RideExposure",
    "rt/ride/modes": "ride_msgs/msg/RideModes",
    "rt/ride/measured": "ride_msgs/msg/RideMeasured",
    "rt/ride/en12299": "ride_msgs/msg/RideComfortEn12299",
    "rt/ride/tyres": "ride_msgs/msg/RideTyres",
    "rt/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "rt/rosout": "rcl_interfaces/msg/Log",
}
READERS = {
    "rt/train/speed": "std_msgs/msg/Float64",
    "rt/train/load": "std_msgs/msg/Float64",
    "rt/ride/measured/imu": "sensor_msgs/msg/Imu",
    "rt/ride/measured/bogie_front/imu": "sensor_msgs/msg/Imu",
    "rt/ride/measured/bogie_rear/imu": "sensor_msgs/msg/Imu",
    "rt/clock": "rosgraph_msgs/msg/Clock",
}


def test_cyclone_reads_the_rihs01_type_hash_of_every_topic_endpoint(domain_id, bin_dir):
    store = rt.typestore()
    want = {("pub", topic, rt.dds_typename(ros)): store.hash_rihs01(ros)
            for topic, ros in WRITERS.items()}
    want.update({("sub", topic, rt.dds_typename(ros)): store.hash_rihs01(ros)
                 for topic, ros in READERS.items()})
    seen: dict = {}
    argv = [bin_dir / "metro_ride_node", "--ros-args", "--params-file", PARAMS,
            "-p", "use_sim_time:=true"]
    with Peer() as peer:
        readers = {"pub": BuiltinDataReader(peer.participant, BuiltinTopicDcpsPublication),
                   "sub": BuiltinDataReader(peer.participant, BuiltinTopicDcpsSubscription)}
        with Proc(argv, lifetime=60) as node:
            deadline = time.monotonic() + 30
            while not set(want) <= set(seen) and time.monotonic() < deadline:
                for kind, reader in readers.items():
                    for s in reader.take(N=100):
                        if not isinstance(s, InvalidSample):
                            seen[(kind, s.topic_name, s.type_name)] = s.qos
                time.sleep(0.05)
            assert node.p.poll() is None
    missing = sorted(set(want) - set(seen))
    assert not missing, (missing, sorted(seen))
    for key, hash_ in want.items():
        user_data = seen[key][Policy.Userdata]
        assert user_data is not None, key
        assert user_data.data == f"typehash={hash_};".encode(), (key, user_data.data)
