//! The type hashes the node announces in discovery: a plain RustDDS participant discovers the
//! running `metro_ride_node` and reads each of its publishers' and subscriptions' USER_DATA from
//! their SEDP announcements. Each must be `typehash=RIHS01_<64 hex>;` (rmw_dds_common's encoding,
//! what rmw_fastrtps and rmw_cyclonedds send and rcl reads) with the hash rosidl computes for the
//! endpoint's type. Stock RustDDS 0.15.1 sends no USER_DATA for its own endpoints: this needs the
//! USER_DATA part of `patches/rustdds-0.15.1.patch`.
//!
//! Network safety: the test runs only in a network namespace holding only `lo` (it re-runs
//! itself through `tests/interop/peers/netns.sh` otherwise), and both participants use
//! loopback-only discovery.

use std::net::Ipv4Addr;
use std::time::{Duration, Instant};

use metro_ride::msg::{
    Clock, DiagnosticArray, Float64, Imu, RideAdvice, RideComfort, RideComfortEn12299,
    RideExposure, RideMeasured, RideModes, RideRms, RideTyres, RosMessage,
};
use ros2_client::dds::rustdds::discovery::{DiscoveredReaderData, DiscoveredWriterData};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::log::Log;

#[path = "common/lo_only.rs"]
mod lo_only;
#[path = "common/node_process.rs"]
mod node_process;

use lo_only::in_lo_only_namespace;
use node_process::{domain_id, NodeProcess};

const INSIDE: &str = "METRO_RIDE_TYPE_HASH_TEST_IN_NETNS";

/// Longest wait for the node's endpoints to be discovered.
const DISCOVERY_TIMEOUT: Duration = Duration::from_secs(40);

fn announced(hash: &str) -> Vec<u8> {
    format!("typehash={hash};").into_bytes()
}

#[test]
fn every_topic_endpoint_of_the_node_announces_its_rihs01_type_hash_in_user_data() {
    in_lo_only_namespace(
        "every_topic_endpoint_of_the_node_announces_its_rihs01_type_hash_in_user_data",
        INSIDE,
        scenario,
    );
}

fn scenario() {
    let domain = domain_id();
    let node = NodeProcess::start("type_hash_wire", &["-p", "use_sim_time:=true"], domain);
    let participant = DomainParticipantBuilder::new(domain)
        .with_only_networks([Ipv4Addr::LOCALHOST])
        .build()
        .expect("participant");

    // (DDS topic, end of the DDS type name, hash) of the node's writers and readers; `/clock`
    // (rosgraph_msgs/Clock) is read because of use_sim_time. ros2-client's spinner has a reader
    // of its own on `rt/clock` (of builtin_interfaces/Time): endpoints are told apart by type.
    let writers = [
        ("rt/ride/comfort", "RideComfort_", RideComfort::TYPE_HASH),
        ("rt/ride/rms", "RideRms_", RideRms::TYPE_HASH),
        ("rt/ride/advice", "RideAdvice_", RideAdvice::TYPE_HASH),
        ("rt/ride/exposure", "RideExposure_", RideExposure::TYPE_HASH),
        ("rt/ride/modes", "RideModes_", RideModes::TYPE_HASH),
        ("rt/ride/measured", "RideMeasured_", RideMeasured::TYPE_HASH),
        (
            "rt/ride/en12299",
            "RideComfortEn12299_",
            RideComfortEn12299::TYPE_HASH,
        ),
        ("rt/ride/tyres", "RideTyres_", RideTyres::TYPE_HASH),
        (
            "rt/diagnostics",
            "DiagnosticArray_",
            DiagnosticArray::TYPE_HASH,
        ),
        ("rt/rosout", "Log_", Log::TYPE_HASH),
    ];
    let readers = [
        ("rt/train/speed", "Float64_", Float64::TYPE_HASH),
        ("rt/train/load", "Float64_", Float64::TYPE_HASH),
        ("rt/ride/measured/imu", "Imu_", Imu::TYPE_HASH),
        ("rt/ride/measured/bogie_front/imu", "Imu_", Imu::TYPE_HASH),
        ("rt/ride/measured/bogie_rear/imu", "Imu_", Imu::TYPE_HASH),
        ("rt/clock", "Clock_", Clock::TYPE_HASH),
    ];

    let is_writer = |d: &DiscoveredWriterData, topic: &str, ty: &str| {
        d.publication_topic_data.topic_name == topic
            && d.publication_topic_data.type_name.ends_with(ty)
    };
    let is_reader = |d: &DiscoveredReaderData, topic: &str, ty: &str| {
        d.subscription_topic_data.topic_name() == topic
            && d.subscription_topic_data.type_name().ends_with(ty)
    };
    let deadline = Instant::now() + DISCOVERY_TIMEOUT;
    let (found_writers, found_readers) = loop {
        let w = participant.discovered_writers();
        let r = participant.discovered_readers();
        let all = writers
            .iter()
            .all(|(topic, ty, _)| w.iter().any(|d| is_writer(d, topic, ty)))
            && readers
                .iter()
                .all(|(topic, ty, _)| r.iter().any(|d| is_reader(d, topic, ty)));
        if all {
            break (w, r);
        }
        assert!(
            Instant::now() < deadline,
            "not all endpoints discovered in {DISCOVERY_TIMEOUT:?}: writers {:?}, readers {:?}; \
             node stderr:\n{}",
            w.iter()
                .map(|d| &d.publication_topic_data.topic_name)
                .collect::<Vec<_>>(),
            r.iter()
                .map(|d| d.subscription_topic_data.topic_name())
                .collect::<Vec<_>>(),
            node.stderr()
        );
        std::thread::sleep(Duration::from_millis(100));
    };

    for (topic, ty, hash) in writers {
        let d = found_writers
            .iter()
            .find(|d| is_writer(d, topic, ty))
            .expect("found above");
        assert_eq!(
            String::from_utf8_lossy(&d.user_data),
            String::from_utf8_lossy(&announced(hash)),
            "writer {topic}"
        );
    }
    for (topic, ty, hash) in readers {
        let d = found_readers
            .iter()
            .find(|d| is_reader(d, topic, ty))
            .expect("found above");
        assert_eq!(
            String::from_utf8_lossy(&d.user_data),
            String::from_utf8_lossy(&announced(hash)),
            "reader {topic}"
        );
    }
    drop(participant);
    drop(node);
}
