//! The node's parameter services, as an rclcpp node has them: `~/list_parameters`,
//! `~/get_parameters`, `~/get_parameter_types`, `~/describe_parameters`, `~/set_parameters` and
//! `~/set_parameters_atomically` (rcl_interfaces), answered from the engine's settings.
//!
//! How it fits: ros2-client's own services keep their values in a store the engine cannot
//! reach and describe nothing, so the node starts its own. The select loop of
//! [`crate::dds::node`] takes each request from [`ParameterServices::requests`] and answers it
//! with [`ParameterServices::answer`]: reads from the engine's [`NodeSettings`] values, a
//! descriptor from [`crate::node_config::descriptor`], and a set through
//! [`Engine::set_parameters`] (the start-up checks; all or nothing for the atomic service). An
//! accepted value is then stored in the ros2-client node, which publishes it on
//! `/parameter_events` as a changed parameter.

use futures::stream::{select_all, LocalBoxStream, Stream, StreamExt};
use ros2_client::parameters::raw::{self, SetParametersResult};
use ros2_client::parameters::Parameter;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};
use ros2_client::{
    Message, Name, Node, ParameterValue, RmwRequestId, Server, ServiceMapping, ServiceTypeName,
};

use crate::engine::logging::site;
use crate::engine::Engine;
use crate::node_config::descriptor::descriptor;
use crate::node_config::qos;
use crate::node_config::settings::NodeSettings;

/// The six servers.
pub struct ParameterServices {
    list: Server<ListParametersRequest, ListParametersResponse>,
    get: Server<GetParametersRequest, GetParametersResponse>,
    types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomically: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
}

/// One request to one of the services, or why a request could not be read.
pub enum Request {
    /// `list_parameters`.
    List(RmwRequestId, ListParametersRequest),
    /// `get_parameters`.
    Get(RmwRequestId, GetParametersRequest),
    /// `get_parameter_types`.
    Types(RmwRequestId, GetParameterTypesRequest),
    /// `describe_parameters`.
    Describe(RmwRequestId, DescribeParametersRequest),
    /// `set_parameters`.
    Set(RmwRequestId, SetParametersRequest),
    /// `set_parameters_atomically`.
    SetAtomically(RmwRequestId, SetParametersRequest),
    /// An undecodable request, named by its service.
    Unreadable(&'static str, String),
}

fn server<Req, Resp>(
    node: &mut Node,
    service: &str,
    type_name: &str,
) -> Result<Server<Req, Resp>, String>
where
    Req: Message + Clone + 'static,
    Resp: Message + 'static,
{
    let fqn = node.fully_qualified_name();
    let name = Name::new(&fqn, service).map_err(|e| format!("service {fqn}/{service}: {e}"))?;
    node.create_server(
        ServiceMapping::Enhanced,
        &name,
        &ServiceTypeName::new("rcl_interfaces", type_name),
        qos::service(),
        qos::service(),
    )
    .map_err(|e| format!("service {fqn}/{service}: {e}"))
}

fn requests_of<'a, Req, Resp>(
    server: &'a Server<Req, Resp>,
    service: &'static str,
    wrap: fn(RmwRequestId, Req) -> Request,
) -> LocalBoxStream<'a, Request>
where
    Req: Message + Clone + 'static,
    Resp: Message + 'static,
{
    server
        .receive_request_stream()
        .map(move |r| match r {
            Ok((id, req)) => wrap(id, req),
            Err(e) => Request::Unreadable(service, e.to_string()),
        })
        .boxed_local()
}

impl ParameterServices {
    /// The servers under the node's name.
    pub fn new(node: &mut Node) -> Result<ParameterServices, String> {
        Ok(ParameterServices {
            list: server(node, "list_parameters", "ListParameters")?,
            get: server(node, "get_parameters", "GetParameters")?,
            types: server(node, "get_parameter_types", "GetParameterTypes")?,
            describe: server(node, "describe_parameters", "DescribeParameters")?,
            set: server(node, "set_parameters", "SetParameters")?,
            set_atomically: server(node, "set_parameters_atomically", "SetParametersAtomically")?,
        })
    }

    /// Every request to any of the services, as it comes.
    pub fn requests(&self) -> impl Stream<Item = Request> + Unpin + '_ {
        select_all([
            requests_of(&self.list, "list_parameters", Request::List),
            requests_of(&self.get, "get_parameters", Request::Get),
            requests_of(&self.types, "get_parameter_types", Request::Types),
            requests_of(&self.describe, "describe_parameters", Request::Describe),
            requests_of(&self.set, "set_parameters", Request::Set),
            requests_of(
                &self.set_atomically,
                "set_parameters_atomically",
                Request::SetAtomically,
            ),
        ])
    }

    /// Answers `request`; a set goes through the engine and, once accepted, into `node` (which
    /// announces it on `/parameter_events`). Send failures are logged (throttled).
    pub fn answer(&self, request: Request, engine: &mut Engine, node: &Node) {
        let sent = match request {
            Request::List(id, req) => {
                let result = list(engine.settings(), &req.prefixes, req.depth);
                send(&self.list, id, ListParametersResponse { result })
            }
            Request::Get(id, req) => {
                let values = values(engine.settings(), &req.names)
                    .into_iter()
                    .map(raw::ParameterValue::from)
                    .collect();
                send(&self.get, id, GetParametersResponse { values })
            }
            Request::Types(id, req) => {
                let values = values(engine.settings(), &req.names)
                    .iter()
                    .map(ParameterValue::to_parameter_type_raw)
                    .collect();
                send(&self.types, id, GetParameterTypesResponse { values })
            }
            Request::Describe(id, req) => {
                let values = describe(engine.settings(), &req.names);
                send(&self.describe, id, DescribeParametersResponse { values })
            }
            Request::Set(id, req) => {
                let results = req
                    .parameter
                    .into_iter()
                    .map(|p| set(engine, node, vec![change_of(p)]))
                    .collect();
                send(&self.set, id, SetParametersResponse { results })
            }
            Request::SetAtomically(id, req) => {
                let changes = req.parameter.into_iter().map(change_of).collect();
                let result = set(engine, node, changes);
                send(
                    &self.set_atomically,
                    id,
                    SetParametersAtomicallyResponse { result },
                )
            }
            Request::Unreadable(service, e) => Err(format!("{service}: unreadable request: {e}")),
        };
        if let Err(e) = sent {
            engine.warn_throttled(site!(), &format!("parameter service {e}"));
        }
    }
}

fn send<Req, Resp>(server: &Server<Req, Resp>, id: RmwRequestId, resp: Resp) -> Result<(), String>
where
    Req: Message + 'static,
    Resp: Message + 'static,
{
    server
        .send_response(id, resp)
        .map_err(|e| format!("response: {e}"))
}

fn change_of(p: raw::Parameter) -> (String, ParameterValue) {
    let Parameter { name, value } = Parameter::from(p);
    (name, value)
}

/// Applies `changes` all or nothing; on success stores each in the ros2-client node, which
/// publishes the change on `/parameter_events`.
fn set(
    engine: &mut Engine,
    node: &Node,
    changes: Vec<(String, ParameterValue)>,
) -> SetParametersResult {
    match engine.set_parameters(&changes) {
        Ok(()) => {
            for (name, _) in &changes {
                // The engine's value: an integer given for a double is stored as the double.
                let value = engine.settings().values.get(name).cloned();
                if let Some(value) = value {
                    if let Err(e) = node.set_parameter(name, value) {
                        engine
                            .warn_throttled(site!(), &format!("/parameter_events for {name}: {e}"));
                    }
                }
            }
            SetParametersResult {
                successful: true,
                reason: String::new(),
            }
        }
        Err(e) => SetParametersResult {
            successful: false,
            reason: e.to_string(),
        },
    }
}

/// The values of `names` (not set for a name the node does not have).
fn values(s: &NodeSettings, names: &[String]) -> Vec<ParameterValue> {
    names
        .iter()
        .map(|n| s.values.get(n).cloned().unwrap_or(ParameterValue::NotSet))
        .collect()
}

/// The descriptors of `names`; an unknown name gets an empty descriptor of type not set, as
/// rclcpp answers it.
fn describe(s: &NodeSettings, names: &[String]) -> Vec<raw::ParameterDescriptor> {
    names
        .iter()
        .map(|n| {
            s.values
                .get(n)
                .and_then(|v| descriptor(n, v))
                .unwrap_or_else(|| raw::ParameterDescriptor {
                    name: n.clone(),
                    r#type: 0,
                    description: String::new(),
                    additional_constraints: String::new(),
                    read_only: false,
                    dynamic_typing: false,
                    floating_point_range: Vec::new(),
                    integer_range: Vec::new(),
                })
        })
        .collect()
}

/// `list_parameters` as rclcpp answers it: with no prefixes, the names with fewer than
/// `depth` dots (0: any); else the names equal to a prefix or under `prefix.` within `depth`
/// more levels; and the distinct prefixes (up to the last dot) of the names listed.
fn list(s: &NodeSettings, prefixes: &[String], depth: u64) -> ListParametersResult {
    let within = |rest: &str| depth == 0 || (rest.matches('.').count() as u64) < depth;
    let names: Vec<String> = s
        .values
        .keys()
        .filter(|name| {
            (prefixes.is_empty() && within(name))
                || prefixes.iter().any(|p| {
                    name.as_str() == p
                        || name
                            .strip_prefix(p.as_str())
                            .and_then(|rest| rest.strip_prefix('.'))
                            .is_some_and(within)
                })
        })
        .cloned()
        .collect();
    let mut found: Vec<String> = Vec::new();
    for (prefix, _) in names.iter().filter_map(|n| n.rsplit_once('.')) {
        if !found.iter().any(|p| p == prefix) {
            found.push(prefix.to_string());
        }
    }
    ListParametersResult {
        names,
        prefixes: found,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn settings() -> NodeSettings {
        NodeSettings::from_parameters(&BTreeMap::new(), false, str::to_string)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn list_follows_rclcpp_prefixes_and_depth() {
        let s = settings();
        let all = list(&s, &[], 0);
        assert_eq!(all.names.len(), s.values.len());
        assert_eq!(all.prefixes, ["fleet", "tyres"]);
        // Depth 1: the names without a dot only.
        let top = list(&s, &[], 1);
        assert!(
            top.names.iter().all(|n| !n.contains('.')),
            "{:?}",
            top.names
        );
        assert!(top.names.contains(&"measured_margin".to_string()));
        let fleet = list(&s, &["fleet".to_string()], 1);
        assert!(!fleet.names.is_empty());
        assert!(
            fleet.names.iter().all(|n| n.starts_with("fleet.")),
            "{:?}",
            fleet.names
        );
    }

    #[test]
    fn get_and_describe_name_what_the_node_has() {
        let s = settings();
        let names = vec!["measured_margin".to_string(), "no_such".to_string()];
        assert_eq!(
            values(&s, &names),
            vec![ParameterValue::Double(0.25), ParameterValue::NotSet]
        );
        let d = describe(&s, &names);
        assert!(!d[0].read_only && d[0].description.contains("worst case"));
        assert_eq!(d[1].r#type, 0);
    }
}
