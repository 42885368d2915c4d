//! The node's `~/get_type_description` service end to end: a ros2-client client in this process
//! calls `/car7/metro_ride/get_type_description` of the running `metro_ride_node` (started with
//! `__ns:=/car7`) and gets the description of the types it uses, with their sources when asked,
//! and `successful: false` with a reason for a wrong hash or a type it does not have.
//!
//! Network safety: the test runs only in a network namespace holding only `lo` (it re-runs
//! itself through `tests/interop/peers/netns.sh` otherwise), and both participants use
//! loopback-only discovery.

use std::net::Ipv4Addr;
use std::time::Duration;

use metro_ride::msg::{
    Float64, GetTypeDescriptionRequest, GetTypeDescriptionResponse, RideComfort, RosMessage,
};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::log::Log;
use ros2_client::{
    Client, Context, Name, Node, NodeName, NodeOptions, QosProfile, ServiceMapping, ServiceTypeName,
};

#[path = "common/lo_only.rs"]
mod lo_only;
#[path = "common/node_process.rs"]
mod node_process;

use lo_only::in_lo_only_namespace;
use node_process::{domain_id, NodeProcess};

const INSIDE: &str = "METRO_RIDE_TYPE_DESCRIPTION_TEST_IN_NETNS";

/// Longest wait for the service to be matched.
const MATCH_TIMEOUT: Duration = Duration::from_secs(40);
/// Longest wait for one response; a call is tried this many times.
const CALL_TIMEOUT: Duration = Duration::from_secs(3);
const CALL_TRIES: usize = 5;

type TypeClient = Client<GetTypeDescriptionRequest, GetTypeDescriptionResponse>;

fn request(type_name: &str, type_hash: &str, sources: bool) -> GetTypeDescriptionRequest {
    GetTypeDescriptionRequest {
        type_name: type_name.into(),
        type_hash: type_hash.into(),
        include_type_sources: sources,
    }
}

/// Calls the service, trying again when a response does not come (a request sent while the
/// server's writer has not matched this client's reader yet gets no answer).
async fn call(
    client: &TypeClient,
    req: GetTypeDescriptionRequest,
    node: &NodeProcess,
) -> GetTypeDescriptionResponse {
    for _ in 0..CALL_TRIES {
        if let Ok(Ok(r)) =
            tokio::time::timeout(CALL_TIMEOUT, client.async_call_service(req.clone())).await
        {
            return r;
        }
    }
    panic!(
        "no response to {req:?} in {CALL_TRIES} tries; node stderr:\n{}",
        node.stderr()
    );
}

#[test]
fn the_node_describes_its_types_and_refuses_wrong_hashes() {
    in_lo_only_namespace(
        "the_node_describes_its_types_and_refuses_wrong_hashes",
        INSIDE,
        || {
            let runtime = tokio::runtime::Runtime::new().expect("runtime");
            runtime.block_on(scenario());
        },
    );
}

async fn scenario() {
    let domain = domain_id();
    let node_process = NodeProcess::start("type_description", &["-r", "__ns:=/car7"], domain);
    let participant = DomainParticipantBuilder::new(domain)
        .with_only_networks([Ipv4Addr::LOCALHOST])
        .build()
        .expect("participant");
    let context = Context::from_domain_participant(participant).expect("context");
    let mut node: Node = context
        .new_node(
            NodeName::new("/", "type_probe").expect("name"),
            NodeOptions::new().enable_rosout(false),
        )
        .expect("node");
    let qos = QosProfile::publisher_default();
    let client: TypeClient = node
        .create_client(
            ServiceMapping::Enhanced,
            &Name::new("/car7/metro_ride", "get_type_description").expect("name"),
            &ServiceTypeName::new("type_description_interfaces", "GetTypeDescription"),
            qos.clone(),
            qos,
        )
        .expect("client");
    let spinner = node.spinner().expect("spinner");
    tokio::spawn(async move {
        let _ = spinner.spin().await;
    });
    assert!(
        tokio::time::timeout(MATCH_TIMEOUT, client.wait_for_service(&node))
            .await
            .is_ok(),
        "the service was not matched in {MATCH_TIMEOUT:?}; node stderr:\n{}",
        node_process.stderr()
    );

    // An output type, with its sources: the text of msg/msg/RideComfort.msg and the types it
    // refers to.
    let r = call(
        &client,
        request(RideComfort::TYPE_NAME, RideComfort::TYPE_HASH, true),
        &node_process,
    )
    .await;
    assert!(r.successful, "{}", r.failure_reason);
    let td = &r.type_description;
    assert_eq!(td.type_description.type_name, RideComfort::TYPE_NAME);
    let referenced: Vec<&str> = td
        .referenced_type_descriptions
        .iter()
        .map(|t| t.type_name.as_str())
        .collect();
    assert_eq!(
        referenced,
        ["builtin_interfaces/msg/Time", "std_msgs/msg/Header"]
    );
    let file = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/msg/msg/RideComfort.msg"
    ))
    .expect("RideComfort.msg");
    assert_eq!(r.type_sources.len(), 3);
    assert_eq!(
        (
            r.type_sources[0].type_name.as_str(),
            r.type_sources[0].encoding.as_str()
        ),
        (RideComfort::TYPE_NAME, "msg")
    );
    // rosidl keeps a source without its final newline.
    assert_eq!(
        r.type_sources[0].raw_file_contents,
        file.strip_suffix('\n').unwrap_or(&file)
    );

    // `/rosout`'s type, without sources.
    let r = call(
        &client,
        request(Log::TYPE_NAME, Log::TYPE_HASH, false),
        &node_process,
    )
    .await;
    assert!(r.successful, "{}", r.failure_reason);
    assert_eq!(
        r.type_description.type_description.type_name,
        Log::TYPE_NAME
    );
    assert!(r.type_sources.is_empty());

    // A hash of another type, and a type the node does not have.
    let r = call(
        &client,
        request(RideComfort::TYPE_NAME, Float64::TYPE_HASH, true),
        &node_process,
    )
    .await;
    assert!(!r.successful);
    assert!(
        r.failure_reason
            .contains("is that of std_msgs/msg/Float64, not of ride_msgs/msg/RideComfort"),
        "{}",
        r.failure_reason
    );
    let zeros = format!("RIHS01_{}", "0".repeat(64));
    let r = call(
        &client,
        request("ride_msgs/msg/Nope", &zeros, true),
        &node_process,
    )
    .await;
    assert!(!r.successful);
    assert_eq!(r.failure_reason, "Type not currently in use by this node");
    assert!(r.type_sources.is_empty());
    drop(client);
    drop(node);
    drop(context);
}
