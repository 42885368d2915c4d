//! The node's `~/get_type_description` service (`type_description_interfaces/srv/GetTypeDescription`,
//! ROS 2 Jazzy and later), as rcl offers it on every node: given a type's name and RIHS01 hash,
//! it returns the type's description (its fields and those of every type it refers to) and,
//! when asked, their source texts; `ros2 interface` tools and bag recorders use it to learn
//! types they have no definition of.
//!
//! How it fits: [`crate::dds::node::run`] calls [`spawn`] once the node exists; the service runs
//! in its own tokio task and ends with the runtime. The answers
//! come from [`crate::msg::description::answer`] (the build-time descriptions of every shipped
//! type); this module only receives requests and sends responses. Service mapping and QoS are
//! those of ros2-client's parameter services and rmw's service default: the enhanced mapping
//! (Fast DDS's and RustDDS's request identity), reliable, volatile, keep last 10.

use ros2_client::{CreateError, Name, Node, Server, ServiceMapping, ServiceTypeName};

use crate::msg::description::answer;
use crate::msg::{GetTypeDescriptionRequest, GetTypeDescriptionResponse};
use crate::node_config::qos;

/// The service's name under the node's fully qualified name.
pub const SERVICE_NAME: &str = "get_type_description";

/// Creates `<node fqn>/get_type_description` on `node` and answers it from a spawned task.
pub fn spawn(node: &mut Node) -> Result<(), CreateError> {
    let name = Name::new(&node.fully_qualified_name(), SERVICE_NAME).map_err(|e| {
        CreateError::BadParameter {
            reason: format!("service name {SERVICE_NAME}: {e}"),
        }
    })?;
    let server: Server<GetTypeDescriptionRequest, GetTypeDescriptionResponse> = node
        .create_server(
            ServiceMapping::Enhanced,
            &name,
            &ServiceTypeName::new("type_description_interfaces", "GetTypeDescription"),
            qos::service(),
            qos::service(),
        )?;
    tokio::spawn(async move { serve(&server).await });
    Ok(())
}

/// Answers every request until the request stream ends. A request that cannot be read or a
/// response that cannot be sent is skipped: the client times out and may ask again.
async fn serve(server: &Server<GetTypeDescriptionRequest, GetTypeDescriptionResponse>) {
    use futures::StreamExt as _;
    let requests = server.receive_request_stream();
    futures::pin_mut!(requests);
    while let Some(request) = requests.next().await {
        if let Ok((id, request)) = request {
            let _ = server.async_send_response(id, answer(&request)).await;
        }
    }
}
