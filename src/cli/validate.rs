//! `metro_ride validate`: a thin layer over [`crate::validate`] (the comparisons and the
//! Markdown live in the library); this loads the configuration, writes the report and prints
//! where it went and how long it took.

use super::{load_config, CliError};
use std::path::Path;
use std::time::Instant;

/// Runs `metro_ride validate`: writes `out/validation.md`.
pub fn run(config: Option<&Path>, out: &Path) -> Result<(), CliError> {
    let base = load_config(config)?;
    let start = Instant::now();
    let path = crate::validate::write_report(&base, out).map_err(Box::new)?;
    println!(
        "wrote {} ({:.1} s)",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
