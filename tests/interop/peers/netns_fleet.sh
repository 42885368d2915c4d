#!/usr/bin/env bash
# netns_fleet.sh NETNS CMD ARGS...
#
# netns.sh's counterpart for the fleet tests' multi-host topology (tests/interop/peers/fleet_net.py):
# runs CMD inside the named network namespace NETNS, one that the test itself made (a control
# centre or a car host, linked to each other by veth pairs and to nothing else), with the same
# loopback-only DDS discovery configuration netns.sh exports:
#   CYCLONEDDS_URI                  -> launch_scripts/cyclonedds-loopback.xml
#   FASTRTPS_DEFAULT_PROFILES_FILE  -> tests/interop/peers/fastdds_loopback.xml (and the 3.x name)
#   ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, ROS_LOCALHOST_ONLY and ROS_STATIC_PEERS unset.
# A car's DDS graph so stays on its own lo; only Zenoh crosses its veth link.
#
# netns.sh refuses any namespace holding more than lo; this one accepts exactly the namespaces
# fleet_net.py registered, and refuses (exit 97) unless all of these hold:
#   * NETNS is named like ours (mrfl<pid>...), and /run/metro_ride_fleet/NETNS exists (written by
#     fleet_net.py when it made the namespace; it lists the interfaces allowed besides lo);
#   * after `ip netns exec NETNS`, `ip netns identify` names NETNS (we are really inside it);
#   * every interface in it is lo or one listed in the registry file.
# It never runs CMD in the namespace it was started from.
set -euo pipefail

if [ "$#" -lt 2 ]; then
    echo "usage: $0 NETNS CMD [ARGS...]" >&2
    exit 2
fi
ns="$1"
shift

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
self="$here/$(basename "${BASH_SOURCE[0]}")"
registry="/run/metro_ride_fleet/$ns"

refuse() {
    echo "netns_fleet.sh: refusing to run '$1': $2" >&2
    exit 97
}

case "$ns" in
    mrfl[0-9]*) ;;
    *) refuse "$1" "namespace '$ns' is not one of the fleet harness's (mrfl<pid>...)" ;;
esac
[ -r "$registry" ] || refuse "$1" "namespace '$ns' is not registered in $registry"

if [ "${METRO_RIDE_FLEET_NETNS:-}" != "$ns" ]; then
    # Enter it (ip netns exec execs, so the pid, and so signals and timeouts, stay the same).
    export METRO_RIDE_FLEET_NETNS="$ns"
    exec ip netns exec "$ns" "${BASH:-bash}" "$self" "$ns" "$@"
fi

[ "$(ip netns identify 2>/dev/null)" = "$ns" ] \
    || refuse "$1" "not inside namespace '$ns' (ip netns identify: '$(ip netns identify 2>&1)')"
while read -r ifname; do
    [ "$ifname" = "lo" ] && continue
    grep -qxF "$ifname" "$registry" \
        || refuse "$1" "interface '$ifname' in '$ns' is not one the harness made"
done < <(ip -o link show | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }')

ip link set lo up
export CYCLONEDDS_URI="file://$root/launch_scripts/cyclonedds-loopback.xml"
export FASTRTPS_DEFAULT_PROFILES_FILE="$here/fastdds_loopback.xml"
export FASTDDS_DEFAULT_PROFILES_FILE="$FASTRTPS_DEFAULT_PROFILES_FILE"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
unset ROS_LOCALHOST_ONLY ROS_STATIC_PEERS
export METRO_RIDE_NETNS=1
exec "$@"
