# shellcheck shell=sh
# Build environment shared by run_node.sh (POSIX sh) and test_all.sh (bash): both builds see
# the same variables, so neither rebuilds what the other built, and both build the patched
# crates (launch_scripts/patch_crates.sh: Cargo.toml's [patch.crates-io] needs them unpacked).
#
# Sourced, never run: a sourced POSIX sh file cannot find its own path, so the caller sets
# `launch_scripts` to this folder first:
#
#   launch_scripts=/path/to/launch_scripts; . "$launch_scripts/build_env.sh"
#
# zstd (the MCAP chunk compression): when pkg-config finds the system libzstd (Debian:
# libzstd-dev, which .ci/run installs), zstd-sys links it instead of compiling its bundled C
# sources, about two minutes of one core on a cold build. Without it the bundled copy is built.
if [ -z "${launch_scripts:-}" ] || [ ! -f "$launch_scripts/build_env.sh" ]; then
    echo "build_env.sh: set launch_scripts to the folder holding build_env.sh before sourcing it (got '${launch_scripts:-}')" >&2
    return 1
fi
if command -v pkg-config >/dev/null 2>&1 && pkg-config --exists libzstd 2>/dev/null; then
    ZSTD_SYS_USE_PKG_CONFIG=1
    export ZSTD_SYS_USE_PKG_CONFIG
fi

"$launch_scripts/patch_crates.sh" || return 1
