//! Whether this process runs in a network namespace that holds only `lo`: the Zenoh tests and
//! benches re-run themselves through `tests/interop/peers/netns.sh` when it does not.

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
