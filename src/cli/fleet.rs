//! `metro_ride fleet`: a thin layer over [`crate::fleet::centre`] (the router, the state, the
//! page and the recording live in the library); this starts the centre, waits for SIGINT or
//! SIGTERM, stops it and prints what it did.

use super::args::FleetArgs;
use super::CliError;
use crate::fleet::centre::{Centre, CentreOptions, DEFAULT_LISTEN, DEFAULT_LISTEN_TLS};
use crate::shutdown::Shutdown;

/// Runs `metro_ride fleet` until SIGINT or SIGTERM.
pub fn run(args: FleetArgs) -> Result<(), CliError> {
    let runtime = tokio::runtime::Runtime::new().map_err(|source| CliError::Io {
        path: "tokio runtime".into(),
        source,
    })?;
    runtime.block_on(serve(args))
}

async fn serve(args: FleetArgs) -> Result<(), CliError> {
    let mut shutdown = Shutdown::install().map_err(|source| CliError::Io {
        path: "signal handlers".into(),
        source,
    })?;
    let listen = match (args.listen.is_empty(), &args.keystore) {
        (false, _) => args.listen,
        (true, None) => vec![DEFAULT_LISTEN.to_string()],
        (true, Some(_)) => vec![DEFAULT_LISTEN_TLS.to_string()],
    };
    let options = CentreOptions {
        listen,
        connect: args.connect,
        http: args.http,
        record: args.record,
        keystore: args.keystore,
        roster: args.roster,
        http_hosts: args.http_host,
        http_remote: args.http_remote,
        https: args.https,
    };
    let roster = options.roster_path();
    let centre = Centre::start(options).await?;
    // Read back from the configuration the router was opened with, not from the options.
    eprintln!("fleet: router {}", centre.in_force());
    if let Some(roster) = roster {
        eprintln!("fleet: roster {}", roster.display());
    }
    if let Some(addr) = centre.http_addr() {
        eprintln!("fleet: fleet page on http://{addr}/");
    }
    if let Some(addr) = centre.https_addr() {
        eprintln!("fleet: fleet page on https://{addr}/ (console certificate required)");
    }
    let signal = shutdown.recv().await;
    eprintln!("fleet: {}, stopping", signal.name());
    let report = centre.stop().await?;
    eprintln!(
        "fleet: {} samples taken, {} dropped (bad payload), {} summaries published",
        report.samples, report.bad_samples, report.summaries
    );
    if let Some(bag) = &report.recording {
        let total: u64 = bag.counts.values().sum();
        eprintln!(
            "fleet: recorded {total} messages on {} topics to {}",
            bag.counts.len(),
            bag.mcap_path.display()
        );
    }
    match report.recording_error {
        Some(e) => Err(CliError::Usage(format!("--record: {e}"))),
        None => Ok(()),
    }
}
