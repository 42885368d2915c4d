//! A `metro_ride_node` child process for the DDS integration tests: started with its own
//! domain id on loopback-only discovery, its stderr kept in a file for the failure message,
//! killed when the test ends.

use std::process::{Child, Command, Stdio};

/// The node process, killed when the test ends.
pub struct NodeProcess {
    child: Child,
    stderr: std::path::PathBuf,
}

impl NodeProcess {
    /// Starts the node with `ros_args` (after `--ros-args`) on `domain_id`; `name` tells its
    /// stderr file apart from other tests'.
    pub fn start(name: &str, ros_args: &[&str], domain_id: u16) -> NodeProcess {
        let stderr =
            std::env::temp_dir().join(format!("metro_ride_{name}_{}.stderr", std::process::id()));
        let file = std::fs::File::create(&stderr).expect("stderr file");
        let child = Command::new(env!("CARGO_BIN_EXE_metro_ride_node"))
            .arg("--ros-args")
            .args(ros_args)
            .env("ROS_DOMAIN_ID", domain_id.to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .env_remove("ROS_LOCALHOST_ONLY")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(file)
            .spawn()
            .expect("start metro_ride_node");
        NodeProcess { child, stderr }
    }

    /// What the node wrote to stderr so far.
    pub fn stderr(&self) -> String {
        std::fs::read_to_string(&self.stderr).unwrap_or_default()
    }
}

impl Drop for NodeProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_file(&self.stderr);
    }
}

/// A domain id that differs between runs (each run has its own namespace anyway).
pub fn domain_id() -> u16 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    ((nanos ^ std::process::id()) % 200 + 1) as u16
}
