//! `metro_ride bag recover`: a thin layer over [`crate::bag::recover()`], which copies the
//! readable messages of a damaged or unfinished bag into a new, finished one; this prints what
//! was saved and where the source stopped being readable.

use std::fmt::Write as _;
use std::path::Path;

use super::{print, CliError};

/// Runs `metro_ride bag recover DAMAGED OUT_DIR`.
pub fn recover(damaged: &Path, out_dir: &Path) -> Result<(), CliError> {
    let r = crate::bag::recover(damaged, out_dir).map_err(|e| {
        CliError::RecoverFailed(format!("cannot recover {}: {e}", damaged.display()))
    })?;
    let mut text = match &r.damage {
        Some(d) => format!(
            "{} is damaged {d}; copied the messages before it\n",
            damaged.display()
        ),
        None => format!("{} read to its end, no damage found\n", damaged.display()),
    };
    let _ = writeln!(
        text,
        "recovered {} messages into {}",
        r.messages,
        r.summary.mcap_path.display()
    );
    for (topic, count) in &r.summary.counts {
        let _ = writeln!(text, "  {topic}: {count}");
    }
    print(&text);
    Ok(())
}
