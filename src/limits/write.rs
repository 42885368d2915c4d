//! Output files that never lose the last good copy: every file the tool writes (the
//! validation report, the study's tables and figures, the CLI's CSV and SVG outputs, a bag's
//! `metadata.yaml`) goes through [`replace`].
//!
//! The new contents go to a temporary file beside the target (same directory, so the rename
//! cannot cross a file system), are synced, and only then renamed over the target. A full
//! disk, a read-only directory or a crash leaves the previous file whole, and the temporary
//! file is removed on every error path. The directory is synced after the rename so the new
//! name survives a power cut; a file system that cannot sync a directory (some network and
//! FUSE mounts refuse it) does not make the write fail, since the data itself was synced.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through a synced temporary file renamed into place. Errors are
/// `std::io::Error`s, so each caller's "cannot write FILE: ..." error carries them unchanged.
pub fn replace(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = temporary_beside(path)?;
    let written = write_synced(&tmp, bytes).and_then(|()| fs::rename(&tmp, path));
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    if let Some(dir) = parent(path) {
        // Durability of the name only; the data is already on disk (see the module doc).
        let _ = File::open(dir).and_then(|d| d.sync_all());
    }
    Ok(())
}

fn write_synced(tmp: &Path, bytes: &[u8]) -> io::Result<()> {
    // A leftover of a crashed run of the same pid; anything else by that name stays.
    let _ = fs::remove_file(tmp);
    let mut file = OpenOptions::new().write(true).create_new(true).open(tmp)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// `DIR/.NAME.tmp-PID`: hidden, beside the target, one per process.
fn temporary_beside(path: &Path) -> io::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} names no file", path.display()),
        )
    })?;
    let tmp_name = format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id());
    Ok(match parent(path) {
        Some(dir) => dir.join(tmp_name),
        None => PathBuf::from(tmp_name),
    })
}

fn parent(path: &Path) -> Option<&Path> {
    path.parent().filter(|p| !p.as_os_str().is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("metro-ride-write-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("scratch dir");
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = scratch("replace");
        let path = dir.join("report.md");
        fs::write(&path, "old").expect("old copy");
        replace(&path, b"new").expect("replace");
        assert_eq!(fs::read_to_string(&path).expect("read"), "new");
        assert_eq!(entries(&dir), vec!["report.md"]);
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_failed_replace_keeps_the_last_good_copy() {
        // The temporary cannot be made (a directory holds its name): the write fails and
        // the target keeps its contents. tests/hardening.rs does it on a full disk.
        let dir = scratch("full");
        let path = dir.join("validation.md");
        fs::write(&path, "last good copy").expect("old copy");
        let tmp = temporary_beside(&path).expect("tmp name");
        fs::create_dir(&tmp).expect("block the temporary");
        assert!(replace(&path, b"new").is_err());
        assert_eq!(fs::read_to_string(&path).expect("read"), "last good copy");
        fs::remove_dir(&tmp).expect("unblock");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_failed_write_removes_its_temporary() {
        let dir = scratch("unwritable");
        let path = dir.join("missing-dir").join("out.csv");
        assert!(replace(&path, b"x").is_err());
        assert_eq!(entries(&dir), Vec::<String>::new());
        let _ = fs::remove_dir_all(&dir);
    }
}
