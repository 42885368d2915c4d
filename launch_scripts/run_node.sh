#!/bin/sh
# Starts metro_ride_node on the default parameters (config/node.yaml), building it first if
# needed.
#
#   launch_scripts/run_node.sh [--demo] [node flags] [--ros-args -p name:=value -r from:=to ...]
#
#   --demo   the node also feeds itself a bundled run between two stations and prints one line
#            per evaluation (speed, load, weighted rms, comfort class, wheel frequency, nearest
#            mode), so it can be seen working without any telemetry.
#   --secure SROS2 (DDS Security, docs/security.md): ROS_SECURITY_ENABLE=true with
#            ROS_SECURITY_STRATEGY=Enforce (unless set), the keystore
#            ROS_SECURITY_KEYSTORE, else $METRO_RIDE_KEYSTORE, else
#            ${XDG_STATE_HOME:-~/.local/state}/metro_ride/keystore (made by
#            launch_scripts/make_keystore.sh when missing) and the enclave /metro_ride (unless
#            ROS_SECURITY_ENCLAVE_OVERRIDE or --enclave says otherwise). Not with --demo.
#
# Network: unless METRO_RIDE_NETWORK=host is set, the script re-executes itself inside a private
# network namespace holding only the loopback interface (unshare -n, plus -r when not root), so
# DDS discovery cannot leave the machine. Set METRO_RIDE_NETWORK=host only on a machine where
# DDS multicast on the real network is allowed and wanted. ROS_AUTOMATIC_DISCOVERY_RANGE
# defaults to LOCALHOST unless already set. Other variables: ROS_DOMAIN_ID, CARGO_TARGET_DIR (where
# cargo builds), METRO_RIDE_NO_BUILD=1 (skip the build and run the existing release binary).
set -eu

here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
target=${CARGO_TARGET_DIR:-$repo/target}
node=$target/release/metro_ride_node

die() {
    echo "run_node.sh: error: $*" >&2
    exit 2
}

# Interfaces of the current network namespace (/proc/net follows the namespace; /sys may not).
interfaces() {
    awk 'NR > 2 { sub(/:.*/, "", $1); print $1 }' /proc/net/dev
}

in_loopback_only_namespace() {
    [ "$(interfaces | tr '\n' ' ')" = "lo " ]
}

case "${METRO_RIDE_NETWORK:-}" in
    "" | host) ;;
    *) die "METRO_RIDE_NETWORK=$METRO_RIDE_NETWORK: expected host, or unset for a loopback-only namespace" ;;
esac

# --secure: the SROS2 environment (before the namespace: the re-executed script inherits it).
secure=
enclave_arg=
in_ros_args=
for a in "$@"; do
    case "$a" in
        --ros-args) in_ros_args=1 ;;
        --secure) [ -n "$in_ros_args" ] || secure=1 ;;
        -e | --enclave) enclave_arg=1 ;;
    esac
done
if [ -n "$secure" ] && [ -z "${METRO_RIDE_IN_NETNS:-}" ]; then
    ks=${ROS_SECURITY_KEYSTORE:-${METRO_RIDE_KEYSTORE:-${XDG_STATE_HOME:-$HOME/.local/state}/metro_ride/keystore}}
    if [ ! -d "$ks/enclaves" ]; then
        echo "run_node.sh: no keystore in $ks: creating one" >&2
        "$here/make_keystore.sh" "$ks" >&2 || die "make_keystore.sh $ks failed"
    fi
    ROS_SECURITY_KEYSTORE=$ks
    ROS_SECURITY_ENABLE=true
    ROS_SECURITY_STRATEGY=${ROS_SECURITY_STRATEGY:-Enforce}
    export ROS_SECURITY_KEYSTORE ROS_SECURITY_ENABLE ROS_SECURITY_STRATEGY
    if [ -z "$enclave_arg" ] && [ -z "${ROS_SECURITY_ENCLAVE_OVERRIDE:-}" ]; then
        ROS_SECURITY_ENCLAVE_OVERRIDE=/metro_ride
        export ROS_SECURITY_ENCLAVE_OVERRIDE
    fi
fi

# 1. Build (before entering the namespace: cargo may need the package registry).
if [ -z "${METRO_RIDE_IN_NETNS:-}" ] && [ -z "${METRO_RIDE_NO_BUILD:-}" ]; then
    if command -v cargo >/dev/null 2>&1; then
        launch_scripts=$here
        # shellcheck source=launch_scripts/build_env.sh
        . "$here/build_env.sh" || die "build environment (launch_scripts/build_env.sh) failed"
        (cd "$repo" && cargo build --release --bin metro_ride_node) || die "build failed"
    elif [ ! -x "$node" ]; then
        die "$node does not exist and cargo is not installed"
    fi
fi

# 2. The network namespace.
case "${METRO_RIDE_NETWORK:-}" in
    host)
        echo "run_node.sh: METRO_RIDE_NETWORK=host: using the host network (DDS multicast may leave this machine)" >&2
        ;;
    "")
        if ! in_loopback_only_namespace; then
            [ -z "${METRO_RIDE_IN_NETNS:-}" ] || die "still not in a loopback-only network namespace"
            command -v unshare >/dev/null 2>&1 || die "unshare (util-linux) is needed; or set METRO_RIDE_NETWORK=host where DDS multicast is allowed"
            if [ "$(id -u)" -eq 0 ]; then flags=-n; else flags=-rn; fi
            METRO_RIDE_IN_NETNS=1
            export METRO_RIDE_IN_NETNS
            # shellcheck disable=SC2016 # "$0" "$@" are the inner sh's, expanded there.
            exec unshare $flags sh -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
        fi
        echo "run_node.sh: in a private network namespace (interfaces: lo only)" >&2
        ;;
esac

# 3. Discovery stays on this host unless the user chose otherwise.
ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export ROS_AUTOMATIC_DISCOVERY_RANGE

[ -x "$node" ] || die "$node is missing"
# A -p given by the user wins over config/node.yaml (params files rank below -p).
# --secure is this script's flag, not the node's.
if [ -n "$secure" ]; then
    for a in "$@"; do
        shift
        [ "$a" = "--secure" ] || set -- "$@" "$a"
    done
fi
exec "$node" "$@" --ros-args --params-file "$repo/config/node.yaml"
