#!/usr/bin/env bash
# Build fdds_peer (idempotent; incremental after the first run).
#   tests/interop/peers/fastdds/build.sh
# Build dir: $FDDS_BUILD_DIR, default tests/interop/peers/fastdds/build (gitignored).
# Python for msg2idl.py: $PYTHON, default the repo's .venv (needs rosbags).
# Needs: cmake, g++, fastddsgen, libfastrtps-dev (Debian 12: Fast DDS 2.9). Prints the path of
# the binary as its last line.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../../.." && pwd)"
build="${FDDS_BUILD_DIR:-$here/build}"
python="${PYTHON:-$root/.venv/bin/python}"

for tool in cmake g++ fastddsgen; do
    command -v "$tool" >/dev/null || { echo "build.sh: $tool not found (see .ci/run)" >&2; exit 1; }
done
"$python" -c 'import rosbags' 2>/dev/null \
    || { echo "build.sh: $python cannot import rosbags (see .ci/run)" >&2; exit 1; }

mkdir -p "$build"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DMSG2IDL_PYTHON="$python" >"$build/configure.log" \
    || { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j"$(nproc)" >"$build/build.log" 2>&1 \
    || { cat "$build/build.log" >&2; exit 1; }
echo "$build/fdds_peer"
