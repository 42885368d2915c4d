#!/usr/bin/env bash
# tests/interop/peers/rustdds_part1_check.sh [SECONDS]
#
# The one-off check behind docs/security.md's "without part 1 / patched" table: is part 1 of
# patches/rustdds-0.15.1.patch what lets a second RustDDS process decode the node's protected
# RideComfort samples (test_sros2.py::test_second_rustdds_process_decodes_unaligned_protected_payloads)?
#
# 1. copies HEAD (git archive) to a scratch folder, patches RustDDS there as every build does,
#    then puts back the published crypto_transform.rs (part 1 of the patch is all of that file's
#    change; parts 2-3, the user data metro_ride needs to build, stay) and builds
#    examples/secure_listener (CARGO_TARGET_DIR=$STOCK_TARGET_DIR, default a folder beside the
#    copy; seed it with a copy of target/ to build only rustdds, ros2-client and metro_ride);
# 2. in the lo-only namespace (netns.sh), with a fresh keystore, runs the patched node
#    ($CARGO_TARGET_DIR/release or target/release, as test_all.sh built it) and, one after the
#    other, the listener without part 1 and the patched listener for SECONDS (default 20) each;
# 3. prints "without part 1: N samples, patched: M samples" with the payload sizes seen; exits 0 only when
#    the listener without part 1 received none and the patched one some.
#
# Not part of test_all.sh (its build takes 10-20 minutes on a 2-core machine).
set -euo pipefail

secs="${1:-20}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
netns="$root/tests/interop/peers/netns.sh"
patched_bin="${CARGO_TARGET_DIR:-$root/target}/release"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
copy="$scratch/metro_ride"
stock_target="${STOCK_TARGET_DIR:-$scratch/target}"

for f in "$patched_bin/metro_ride_node" "$patched_bin/examples/secure_listener"; do
    [ -x "$f" ] || { echo "rustdds_part1_check: $f missing: build with --all-targets first" >&2; exit 1; }
done

mkdir -p "$copy"
git -C "$root" archive HEAD | tar -x -C "$copy"
launch_scripts="$copy/launch_scripts"   # the same build variables as test_all.sh's build
# shellcheck source=launch_scripts/build_env.sh
. "$launch_scripts/build_env.sh"        # unpacks and patches RustDDS in $copy/target/patched
transform=src/security/cryptographic/cryptographic_builtin/crypto_transform.rs
crate=$(find "${CARGO_HOME:-$HOME/.cargo}"/registry/cache -mindepth 2 -maxdepth 2 \
    -name rustdds-0.15.1.crate | head -n 1)
[ -n "$crate" ] || { echo "rustdds_part1_check: rustdds-0.15.1.crate not in cargo's cache" >&2; exit 1; }
# Part 1 of the patch is all of its change to crypto_transform.rs: put the published file back.
tar -xzf "$crate" -O "rustdds-0.15.1/$transform" >"$copy/target/patched/rustdds-0.15.1/$transform"
echo "== building secure_listener with the published $transform in $stock_target"
(cd "$copy" && CARGO_TARGET_DIR="$stock_target" cargo build --release --example secure_listener)
stock_bin="$stock_target/release/examples/secure_listener"

"$root/launch_scripts/make_keystore.sh" "$scratch/keystore" >/dev/null
export ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce \
    ROS_SECURITY_KEYSTORE="$scratch/keystore" ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-7}"
monitor="$scratch/keystore/enclaves/peers/monitor"

run_pair() {   # run_pair LISTENER OUT: the node and LISTENER in one lo-only namespace
    # shellcheck disable=SC2016 # the inner script expands its own positional arguments
    "$netns" bash -c '
        "$1/metro_ride_node" --ros-args --params-file "$2/config/node.yaml" \
            -p evaluation_rate_hz:=4.0 --enclave /metro_ride >/dev/null 2>&1 &
        node=$!
        "$3" "$4" "$5" >"$6" 2>/dev/null || true
        kill -INT "$node"; wait "$node" || true
    ' run_pair "$patched_bin" "$root" "$1" "$monitor" "$secs" "$2"
}

run_pair "$stock_bin" "$scratch/stock.jsonl"
run_pair "$patched_bin/examples/secure_listener" "$scratch/patched.jsonl"
stock_n=$(grep -c '^{' "$scratch/stock.jsonl" || true)
patched_n=$(grep -c '^{' "$scratch/patched.jsonl" || true)
sizes=$(grep -o '"cdr_octets":[0-9]*' "$scratch/patched.jsonl" | sort -u | tr '\n' ' ' || true)
echo "without part 1: $stock_n samples, patched: $patched_n samples in $secs s each (patched payloads: $sizes)"
[ "$stock_n" -eq 0 ] && [ "$patched_n" -gt 0 ]
