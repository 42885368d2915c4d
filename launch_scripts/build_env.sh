# Build environment shared by run_node.sh and test_all.sh (sourced by bash): both builds see
# the same variables, so neither rebuilds what the other built, and both build the patched
# crates (launch_scripts/patch_crates.sh: Cargo.toml's [patch.crates-io] needs them unpacked).
#
# zstd (the MCAP chunk compression): when pkg-config finds the system libzstd (Debian:
# libzstd-dev, which .ci/run installs), zstd-sys links it instead of compiling its bundled C
# sources, about two minutes of one core on a cold build. Without it the bundled copy is built.
if command -v pkg-config >/dev/null 2>&1 && pkg-config --exists libzstd 2>/dev/null; then
    ZSTD_SYS_USE_PKG_CONFIG=1
    export ZSTD_SYS_USE_PKG_CONFIG
fi

"$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/patch_crates.sh" || return 1
