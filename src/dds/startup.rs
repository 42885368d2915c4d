//! Start-up of `metro_ride_node`: the node's own flags (`--demo`, `--help`, `--version`), the
//! settings and discovery checks, the tokio runtime, and a bounded shutdown.
//!
//! How it fits: the binary parses `--ros-args` with [`RosArgs::from_env`] and calls [`main`];
//! every start-up problem comes back as a [`NodeError`] whose message names the offending
//! argument, parameter, variable or file, and the binary prints it and exits non-zero.
//! `--record PATH` creates a [`Recorder`] (before DDS starts) and adds it to the `extra`
//! outputs of [`crate::dds::node::run`]; `fleet.enabled` starts the fleet link ([`CarLink`],
//! which never waits for its control centre) and adds its [`FleetSink`] the same way.

use std::time::Duration;

use clap::Parser;

use crate::dds::discovery::Discovery;
use crate::dds::node::{run, NodeError, RunOptions};
use crate::dds::recorder::Recorder;
use crate::engine::outputs::Outputs;
use crate::fleet::car::CarLink;
use crate::fleet::sink::FleetSink;
use crate::node_config::args::RosArgs;
use crate::node_config::parameters::parameter_help;
use crate::node_config::security::{enclave_name, SecurityConfig};
use crate::node_config::settings::NodeSettings;

/// How long the runtime may take to stop its remaining tasks after the node returned.
const RUNTIME_SHUTDOWN: Duration = Duration::from_millis(200);

/// The node's own arguments (everything outside `--ros-args`).
#[derive(Debug, Parser)]
#[command(
    name = "metro_ride_node",
    version,
    about = "ROS 2 node: ride comfort of the MR-73 metro car from speed and load",
    after_help = "ROS arguments (after --ros-args): -p name:=value, --params-file FILE, -r from:=to, \
                  -r __ns:=/ns, -r __node:=name.\n\
                  Environment: ROS_DOMAIN_ID, ROS_LOCALHOST_ONLY=1, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST|SUBNET,\n\
                  SROS2: ROS_SECURITY_ENABLE=true, ROS_SECURITY_STRATEGY=Enforce|Permissive, ROS_SECURITY_KEYSTORE,\n\
                  ROS_SECURITY_ENCLAVE_OVERRIDE or --ros-args --enclave /name (docs/security.md).\n\
                  Parameters are listed by --help-params."
)]
pub struct NodeCli {
    /// Feed the bundled run between two stations to the node's own input topics and print one
    /// line per evaluation.
    #[arg(long)]
    pub demo: bool,
    /// Record every input and output to a new rosbag2 MCAP bag directory PATH (must not exist
    /// or be empty); flushed once a second and closed on SIGINT/SIGTERM.
    #[arg(long, value_name = "PATH")]
    pub record: Option<std::path::PathBuf>,
    /// List the node's ROS parameters with their defaults and units.
    #[arg(long)]
    pub help_params: bool,
}

/// Parses the node arguments of `args`. `Err` holds clap's message; `Ok(None)` means help or
/// version was printed.
fn parse_cli(args: &RosArgs) -> Result<Option<NodeCli>, NodeError> {
    let argv =
        std::iter::once("metro_ride_node".to_string()).chain(args.node_args().iter().cloned());
    match NodeCli::try_parse_from(argv) {
        Ok(cli) => Ok(Some(cli)),
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            Ok(None)
        }
        Err(e) => Err(NodeError::Usage(
            e.render().to_string().trim_end().to_string(),
        )),
    }
}

/// The SROS2 enclave directory to secure the participant with: `None` when security is off,
/// and (with a WARN on stderr) when Permissive found no complete enclave.
fn secure_enclave(args: &RosArgs, demo: bool) -> Result<Option<std::path::PathBuf>, NodeError> {
    let security =
        SecurityConfig::from_env(args.enclave()).map_err(|e| NodeError::Security(e.to_string()))?;
    let env = |name: &str| std::env::var_os(name).map(|v| v.to_string_lossy().into_owned());
    if let Some(warning) = SecurityConfig::enable_misspelt(env) {
        eprintln!("metro_ride_node: WARN: {warning}");
    }
    if let SecurityConfig::PermissiveFallback { .. } = &security {
        eprintln!(
            "metro_ride_node: WARN: {} (set ROS_SECURITY_STRATEGY=Enforce to refuse instead)",
            security.describe()
        );
    }
    let enclave = security.enclave_dir().map(std::path::Path::to_path_buf);
    if enclave.is_some() && demo {
        return Err(NodeError::Usage(
            "--demo feeds the node from a second participant without credentials; it cannot run \
             with ROS_SECURITY_ENABLE=true"
                .into(),
        ));
    }
    Ok(enclave)
}

/// Runs the node described by `args` until SIGINT or SIGTERM.
pub fn main(args: &RosArgs) -> Result<(), NodeError> {
    let Some(cli) = parse_cli(args)? else {
        return Ok(());
    };
    if cli.help_params {
        print!("Parameters of metro_ride_node:\n{}", parameter_help());
        return Ok(());
    }
    let settings = NodeSettings::from_args(args, cli.demo)?;
    let discovery = Discovery {
        enclave_name: enclave_name(args.enclave()).to_string(),
        ..Discovery::from_env()?
    };
    let enclave = secure_enclave(args, cli.demo)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|source| NodeError::Io {
            what: "cannot start the async runtime",
            source,
        })?;
    // From here on a write past `ulimit -f` fails (EFBIG) instead of killing the node.
    let _file_size_limit = {
        let _in_runtime = runtime.enter();
        crate::shutdown::catch_file_size_limit().map_err(|source| NodeError::Io {
            what: "cannot catch SIGXFSZ",
            source,
        })?
    };
    let mut extra: Vec<Box<dyn Outputs>> = Vec::new();
    if let Some(path) = &cli.record {
        let recorder = Recorder::create(path, &settings.topics, settings.use_sim_time)
            .map_err(NodeError::Record)?;
        extra.push(Box::new(recorder));
    }
    if settings.fleet.enabled {
        let link = CarLink::start(&settings.fleet)?;
        let sink = FleetSink::new(
            link,
            &settings.fleet,
            &settings.node_name,
            &settings.hardware_id,
        );
        extra.push(Box::new(sink));
    }
    let options = RunOptions {
        demo: cli.demo,
        enclave,
    };
    let result = runtime.block_on(run(settings, discovery, options, extra));
    runtime.shutdown_timeout(RUNTIME_SHUTDOWN);
    result
}
