//! Issue 30, item 4: a command that fails to write its output keeps the last good copy.
//!
//! Each test mounts a small tmpfs in a private mount namespace (`unshare -m`, so nothing is
//! mounted on the host), writes a good copy there, fills the file system, runs the same
//! command again and checks that it fails loudly, that every file of the good copy is still
//! byte for byte what it was, and that no temporary file is left behind. Before the fix
//! `validate` truncated `validation.md` and `study` left half-written files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("metro-ride-full-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("mnt")).expect("scratch dir");
    dir
}

/// Runs `args` twice in `DIR/mnt`, a `size_kib` tmpfs: once with room, then after filling
/// it; copies the first outputs to `DIR/good`. Returns the second run's exit code and stderr.
fn second_run_on_full_disk(dir: &Path, size_kib: u32, args: &str) -> (i32, String) {
    let bin = env!("CARGO_BIN_EXE_metro_ride");
    let script = format!(
        r#"set -e
mount -t tmpfs -o size={size_kib}k tmpfs "$1/mnt"
"$0" {args} "$1/mnt" >/dev/null
cp -a "$1/mnt" "$1/good"
dd if=/dev/zero of="$1/mnt/fill" bs=4096 2>/dev/null || true
set +e
"$0" {args} "$1/mnt" 2>"$1/stderr"
echo "$?" >"$1/rc"
rm -f "$1/mnt/fill"
cp -a "$1/mnt" "$1/after"
"#
    );
    let status = Command::new("unshare")
        .args(["-m", "sh", "-c", &script, bin])
        .arg(dir)
        .status()
        .expect("unshare -m (the tests run as root, as .ci/run does)");
    assert!(status.success(), "the tmpfs setup failed: {status}");
    let rc: i32 = std::fs::read_to_string(dir.join("rc"))
        .expect("rc")
        .trim()
        .parse()
        .expect("exit code");
    let stderr = std::fs::read_to_string(dir.join("stderr")).expect("stderr");
    (rc, stderr)
}

/// Every file of `good` is in `after` with the same bytes, and `after` holds nothing else.
fn assert_unchanged(good: &Path, after: &Path) {
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(after), names(good), "files left beside the good copy");
    for name in names(good) {
        let (a, b) = (good.join(&name), after.join(&name));
        if a.is_dir() {
            assert_unchanged(&a, &b);
        } else {
            assert!(
                std::fs::read(&a).expect("good") == std::fs::read(&b).expect("after"),
                "{name} changed by the failed run"
            );
        }
    }
}

#[test]
fn validate_on_a_full_disk_keeps_the_previous_report() {
    let dir = scratch("validate");
    // validation.md is about 160 KB: room for it and its temporary, not for a third copy.
    let (rc, stderr) = second_run_on_full_disk(&dir, 512, "validate --out");
    assert_eq!(rc, 2, "validate must fail on a full disk: {stderr}");
    assert!(
        stderr.contains("validation.md") && stderr.contains("No space left"),
        "the error names the file and the cause: {stderr}"
    );
    assert!(
        std::fs::metadata(dir.join("good/validation.md"))
            .expect("good")
            .len()
            > 10_000
    );
    assert_unchanged(&dir.join("good"), &dir.join("after"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn study_on_a_full_disk_keeps_every_previous_file() {
    let dir = scratch("study");
    let (rc, stderr) = second_run_on_full_disk(&dir, 4096, "study --out");
    assert_eq!(rc, 2, "study must fail on a full disk: {stderr}");
    assert!(stderr.contains("No space left"), "{stderr}");
    let good = std::fs::read_dir(dir.join("good")).expect("good").count();
    assert!(
        good >= 4,
        "the study writes its tables and figures ({good} files)"
    );
    assert_unchanged(&dir.join("good"), &dir.join("after"));
    let _ = std::fs::remove_dir_all(&dir);
}
