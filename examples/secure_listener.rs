//! A second ros2-client process under SROS2: subscribes to `/ride/comfort` with DDS Security
//! through ros2-client's own `ContextOptions::enable_security` (not the node's code path) and
//! prints one JSON line per sample (`speed`, `comfort_label`, `cdr_octets`: the size of the CDR
//! payload the sample travelled as), then a count on stderr.
//!
//!   cargo run --release --example secure_listener -- ENCLAVE_DIR SECONDS
//!
//! It measures the RustDDS ↔ RustDDS case of docs/security.md: the node's RideComfort
//! messages carry strings, so their encoded payloads are not multiples of 4 octets, which is
//! what the vendored RustDDS fix is about. Run it like every DDS process here, inside the
//! lo-only namespace (tests/interop/peers/netns.sh); ROS_DOMAIN_ID selects the domain.

use std::time::{Duration, Instant};

use futures::StreamExt;
use metro_ride::msg::{message_type_name, to_cdr, RideComfort};
use metro_ride::node_config::qos;
use ros2_client::{Context, ContextOptions, Name, NodeName, NodeOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [enclave, secs] = args.as_slice() else {
        return Err("usage: secure_listener ENCLAVE_DIR SECONDS".into());
    };
    let secs: f64 = secs.parse().map_err(|e| format!("SECONDS {secs:?}: {e}"))?;
    let domain: u16 = std::env::var("ROS_DOMAIN_ID")
        .ok()
        .filter(|d| !d.is_empty())
        .map(|d| d.parse())
        .transpose()?
        .unwrap_or(0);
    let options = ContextOptions::new()
        .domain_id(domain)
        .enable_security(enclave, String::new());
    let context = Context::with_options(options)?;
    let name = NodeName::new("/", "secure_listener")?;
    let node_options = NodeOptions::new()
        .enable_rosout(false)
        .start_parameter_services(false);
    let mut node = context.new_node(name, node_options)?;
    let topic = node.create_topic(
        &Name::parse("/ride/comfort")?,
        message_type_name::<RideComfort>(),
        &qos::output(),
    )?;
    let sub = node.create_subscription::<RideComfort>(&topic, Some(qos::output()))?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let count = runtime.block_on(async {
        let deadline = Instant::now() + Duration::from_secs_f64(secs);
        let stream = sub.async_stream();
        futures::pin_mut!(stream);
        let mut count = 0u64;
        while let Ok(Some(sample)) = tokio::time::timeout_at(deadline.into(), stream.next()).await {
            if let Ok((m, _info)) = sample {
                count += 1;
                let cdr_octets = match to_cdr(&m) {
                    Ok(cdr) => cdr.len(),
                    Err(e) => {
                        eprintln!("secure_listener: sample {count} does not re-encode: {e}");
                        continue;
                    }
                };
                println!(
                    "{{\"speed\":{},\"comfort_label\":{:?},\"cdr_octets\":{cdr_octets}}}",
                    m.speed, m.comfort_label
                );
            }
        }
        count
    });
    eprintln!("secure_listener: received {count} samples");
    Ok(())
}
