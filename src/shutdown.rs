//! Shutdown on SIGINT (Ctrl-C) or SIGTERM (`kill`, `ros2 launch` stopping a node, systemd).
//!
//! How it fits: `metro_ride_node` installs [`Shutdown`] before it creates its DDS participant
//! and selects on [`Shutdown::recv`] in its main loop; on a signal it leaves the loop, finishes
//! its outputs (a recording is closed) and drops its DDS entities, well within a second. The
//! handlers are tokio's, so they must be installed inside a tokio runtime.

use tokio::signal::unix::{signal, Signal, SignalKind};

/// The signal that asked for shutdown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSignal {
    /// SIGINT.
    Interrupt,
    /// SIGTERM.
    Terminate,
}

impl StopSignal {
    /// `SIGINT` or `SIGTERM`.
    pub fn name(self) -> &'static str {
        match self {
            StopSignal::Interrupt => "SIGINT",
            StopSignal::Terminate => "SIGTERM",
        }
    }
}

/// Linux's SIGXFSZ (25 on x86-64 and aarch64): a write beyond `ulimit -f`.
const SIGXFSZ: i32 = 25;

/// Catches SIGXFSZ for the rest of the process (keep the returned stream): a write past the
/// file size limit (`ulimit -f`) then fails with EFBIG, and the recorder stops with that error
/// instead of the process dying. Must be called inside a tokio runtime.
pub fn catch_file_size_limit() -> std::io::Result<Signal> {
    signal(SignalKind::from_raw(SIGXFSZ))
}

/// Listens for SIGINT and SIGTERM.
pub struct Shutdown {
    interrupt: Signal,
    terminate: Signal,
}

impl Shutdown {
    /// Installs the handlers (from then on the signals no longer kill the process).
    pub fn install() -> std::io::Result<Shutdown> {
        Ok(Shutdown {
            interrupt: signal(SignalKind::interrupt())?,
            terminate: signal(SignalKind::terminate())?,
        })
    }

    /// Waits for the next SIGINT or SIGTERM.
    pub async fn recv(&mut self) -> StopSignal {
        tokio::select! {
            _ = self.interrupt.recv() => StopSignal::Interrupt,
            _ = self.terminate.recv() => StopSignal::Terminate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigterm_is_received() {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        let got = rt.block_on(async {
            let mut s = Shutdown::install().expect("install");
            // Raise SIGTERM at ourselves through the `kill` utility.
            let pid = std::process::id().to_string();
            let status = std::process::Command::new("kill")
                .args(["-TERM", &pid])
                .status()
                .expect("run kill");
            assert!(status.success());
            tokio::time::timeout(std::time::Duration::from_secs(5), s.recv()).await
        });
        assert_eq!(got.ok(), Some(StopSignal::Terminate));
        assert_eq!(StopSignal::Interrupt.name(), "SIGINT");
    }
}
