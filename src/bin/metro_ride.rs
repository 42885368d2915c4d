//! `metro_ride`: the command line. Parses arguments, runs the library, prints one clear line
//! on error and exits non-zero (1: `replay --check` found deviations or `bag recover` failed,
//! 2: any other error).

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = metro_ride::cli::args::Cli::parse();
    match metro_ride::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("metro_ride: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
