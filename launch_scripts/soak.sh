#!/usr/bin/env bash
# The soak of metro_ride_node (issue 23): 1 kHz speed + 100 Hz load with 20 % garbage for
# 30 minutes by default; prints the node's RSS after the warm-up and at the end, the growth
# (pass: under 1 MB) and the speed-to-comfort delay (p50, p99, max). A script, not a test.
#
#   launch_scripts/soak.sh [--duration-s 1800] [--warmup-s 60] [--speed-hz 1000]
#                          [--load-hz 100] [--garbage 0.2] [--seed 1] [--rss-csv FILE]
#                          [--imu-hz 1000]
#
# Needs the release binaries (cargo build --release --bins; not built here) and .venv
# (python3 -m venv .venv && .venv/bin/pip install -r tests/interop/requirements.txt).
# Everything, the Python driver (tests/interop/soak.py, its Cyclone DDS peer) and the node it
# starts, runs inside one private network namespace holding only lo, entered through
# tests/interop/peers/netns.sh. Exit status: the driver's (0 pass, 1 fail).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
python="${PYTHON:-$root/.venv/bin/python}"
[ -x "$python" ] || { echo "soak.sh: $python missing (see the header of $0)" >&2; exit 1; }
cd "$root"
exec "$root/tests/interop/peers/netns.sh" "$python" "$root/tests/interop/soak.py" "$@"
