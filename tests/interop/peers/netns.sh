#!/usr/bin/env bash
# netns.sh CMD ARGS...
#
# The one way this repo's harness starts anything that opens a DDS participant (the Cyclone DDS
# Python peer, the Fast DDS peer, metro_ride_node). It runs CMD:
#   * inside a private network namespace that holds only `lo` (brought up): if the current
#     namespace already holds only lo, CMD runs in it (so processes started from a test share
#     the test's namespace and can talk to each other); otherwise the script re-executes itself
#     under `unshare -n` (a fresh, empty namespace) and checks again;
#   * with loopback-only discovery configured for every DDS implementation we use:
#       CYCLONEDDS_URI                  -> launch_scripts/cyclonedds-loopback.xml
#       FASTRTPS_DEFAULT_PROFILES_FILE  -> tests/interop/peers/fastdds_loopback.xml (Fast DDS 2.9 name;
#                                          FASTDDS_DEFAULT_PROFILES_FILE, the 3.x name, too)
#       ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (metro_ride_node maps it to loopback only)
#       ROS_LOCALHOST_ONLY unset (deprecated; must not override the range above).
# It refuses (exit 97) to run CMD in a namespace that has any interface besides lo, and never
# falls back to the host namespace if `unshare -n` fails.
#
# Default DDS discovery multicasts out of the host's external interface; that traffic is not
# allowed on these machines. Do not start DDS processes any other way.
set -euo pipefail

if [ "$#" -lt 1 ]; then
    echo "usage: $0 CMD [ARGS...]" >&2
    exit 2
fi

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
self="$here/$(basename "${BASH_SOURCE[0]}")"

# Interface names in this namespace, one per line ("v1@v0" -> "v1").
interfaces() {
    ip -o link show | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }'
}

only_lo() {
    local ifs
    ifs="$(interfaces)" || return 1
    [ "$ifs" = "lo" ]
}

if ! command -v ip >/dev/null 2>&1; then
    echo "netns.sh: 'ip' (iproute2) is missing; refusing to start $1" >&2
    exit 97
fi

if ! only_lo; then
    if [ "${METRO_RIDE_NETNS_REEXEC:-}" = "1" ]; then
        echo "netns.sh: refusing to run '$1': this network namespace has interfaces besides lo:" \
             "$(interfaces | tr '\n' ' ')" >&2
        exit 97
    fi
    if ! command -v unshare >/dev/null 2>&1; then
        echo "netns.sh: 'unshare' (util-linux) is missing; refusing to start $1" >&2
        exit 97
    fi
    # unshare -n execs (no fork): the pid, and so signals and timeouts, stay the same.
    export METRO_RIDE_NETNS_REEXEC=1
    exec unshare -n -- "${BASH:-bash}" "$self" "$@"
fi

# Holding only lo from here on.
ip link set lo up

export CYCLONEDDS_URI="file://$root/launch_scripts/cyclonedds-loopback.xml"
export FASTRTPS_DEFAULT_PROFILES_FILE="$here/fastdds_loopback.xml"
export FASTDDS_DEFAULT_PROFILES_FILE="$FASTRTPS_DEFAULT_PROFILES_FILE"   # the Fast DDS 3.x name
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_LOCALHOST_ONLY ROS_STATIC_PEERS
export METRO_RIDE_NETNS=1

for f in "$root/launch_scripts/cyclonedds-loopback.xml" "$here/fastdds_loopback.xml"; do
    if [ ! -r "$f" ]; then
        echo "netns.sh: loopback config $f is missing; refusing to start $1" >&2
        exit 97
    fi
done

exec "$@"
