//! Whether this process runs in a network namespace that holds only `lo`: the Zenoh tests and
//! benches re-run themselves through `tests/interop/peers/netns.sh` when it does not.

use std::path::Path;
use std::process::Command;

/// Reads `/proc/net/dev`, which is this process's namespace's (`/sys/class/net` stays the
/// host's after `unshare -n`): two header lines, then one line per interface.
pub fn only_lo() -> bool {
    let dev = std::fs::read_to_string("/proc/net/dev").unwrap_or_default();
    let names: Vec<&str> = dev
        .lines()
        .skip(2)
        .filter_map(|l| l.split(':').next())
        .map(str::trim)
        .collect();
    names == ["lo"]
}

/// Runs `test` here when this namespace holds only lo; otherwise re-runs this test binary's
/// test `name` through netns.sh (with the variable `inside` set, so that a namespace with more
/// than lo fails instead of looping) and checks that it passed there.
#[allow(dead_code)]
pub fn in_lo_only_namespace(name: &str, inside: &str, test: impl FnOnce()) {
    if only_lo() {
        return test();
    }
    assert!(
        std::env::var_os(inside).is_none(),
        "netns.sh gave a namespace with more than lo"
    );
    let exe = std::env::current_exe().expect("test binary");
    let netns = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/peers/netns.sh");
    let status = Command::new(netns)
        .arg(exe)
        .args(["--exact", name, "--nocapture", "--test-threads=1"])
        .env(inside, "1")
        .status()
        .expect("netns.sh runs");
    assert!(status.success(), "{name} inside netns.sh: {status}");
}
