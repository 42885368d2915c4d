#!/usr/bin/env bash
# The test command: every Rust and Python test of metro_ride.
#
#   launch_scripts/test_all.sh [PYTEST_ARGS...]
#
# 1. cargo build --release --all-targets (once: one profile for the Rust tests and for the
#    binaries the Python tests start, target/release/metro_ride and metro_ride_node);
# 2. cargo test --release (inside the lo-only network namespace, offline);
# 3. metro_ride replay --check on every tests/data/*_expected bag, twice (counted with cargo);
# 4. .venv/bin/python -m pytest -q tests/interop/ (inside the lo-only network namespace).
# Needs what .ci/run installs (.venv, the Fast DDS peer's build tools). Honours
# CARGO_TARGET_DIR. Every DDS participant runs via tests/interop/peers/netns.sh (unshare -n, lo only,
# loopback-only discovery config). Ends with a plain "N passed, N failed[, N skipped]" line
# over both runners and exits non-zero if anything failed, did not build, or ran no test.
set -uo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root" || exit 1
netns="$root/tests/interop/peers/netns.sh"
launch_scripts="$root/launch_scripts"
# shellcheck source=launch_scripts/build_env.sh
. "$launch_scripts/build_env.sh" || { echo "test_all: launch_scripts/build_env.sh failed"; exit 1; }
python="$root/.venv/bin/python"
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT

status=0
c_pass=0 c_fail=0 c_skip=0
p_pass=0 p_fail=0 p_skip=0
t0=$SECONDS

echo "== cargo build --release --all-targets"
if cargo build --release --all-targets; then
    echo "== cargo test --release   [build took $((SECONDS - t0)) s]"
    t1=$SECONDS
    "$netns" cargo test --release --offline 2>&1 | tee "$logs/cargo.log"
    rc=${PIPESTATUS[0]}
    # Sum every "test result: ok. 12 passed; 0 failed; 1 ignored; ..." line (unit, integration
    # and doc tests).
    read -r c_pass c_fail c_skip < <(awk '
        /^test result: / {
            for (i = 1; i <= NF; i++) {
                if ($(i+1) ~ /^passed/) p += $i
                if ($(i+1) ~ /^failed/) f += $i
                if ($(i+1) ~ /^ignored/) s += $i
            }
        }
        END { print p + 0, f + 0, s + 0 }' "$logs/cargo.log")
    if [ "$rc" -ne 0 ]; then
        status=1
        if [ "$c_fail" -eq 0 ]; then c_fail=1; fi   # e.g. a test binary that did not build or crashed
        echo "test_all: cargo test failed (exit $rc)"
    fi
    echo "== cargo test took $((SECONDS - t1)) s"
else
    status=1
    c_fail=1
    echo "test_all: cargo build failed; skipping cargo test, running the Python tests anyway"
fi

echo "== replay --check on the expected bags (twice each: determinism)"
bin_dir="${CARGO_TARGET_DIR:-$root/target}/release"
case "$bin_dir" in /*) ;; *) bin_dir="$root/$bin_dir" ;; esac
for bag in "$root"/tests/data/*_expected; do
    for run in 1 2; do
        if "$bin_dir/metro_ride" replay "$bag" --check >"$logs/replay.log" 2>&1 \
            && grep -v '^replayed' "$logs/replay.log" >"$logs/replay.$run" \
            && { [ "$run" = 1 ] || cmp -s "$logs/replay.1" "$logs/replay.2"; }; then
            c_pass=$((c_pass + 1))
            echo "replay --check $(basename "$bag") (run $run): ok"
        else
            c_fail=$((c_fail + 1))
            status=1
            cat "$logs/replay.log"
            echo "test_all: replay --check $(basename "$bag") (run $run) failed"
        fi
    done
done

t2=$SECONDS
echo "== pytest"
if [ ! -x "$python" ]; then
    echo "test_all: $python is missing (create it with .ci/run)"
    status=1
    p_fail=1
else
    export METRO_RIDE_BIN_DIR="${CARGO_TARGET_DIR:-$root/target}/release"
    case "$METRO_RIDE_BIN_DIR" in /*) ;; *) METRO_RIDE_BIN_DIR="$root/$METRO_RIDE_BIN_DIR" ;; esac
    METRO_RIDE_FLEET_REQUIRED=1 "$netns" "$python" -m pytest -q -p no:cacheprovider tests/interop/ "$@" 2>&1 | tee "$logs/pytest.log"
    rc=${PIPESTATUS[0]}
    # The closing summary, e.g. "3 failed, 52 passed, 1 skipped, 2 errors in 9.81s".
    summary="$(grep -E '^(=+ )?[0-9]+ [a-z]+.* in [0-9.]+s' "$logs/pytest.log" | tail -n 1)"
    num() { sed -nE "s/(^|.*[^0-9])([0-9]+) $1.*/\2/p" <<<"$summary" | head -n 1; }
    p_pass=$(num passed); p_pass=${p_pass:-0}
    p_fail=$(num failed); p_fail=${p_fail:-0}
    p_err=$(num error);   p_err=${p_err:-0}
    p_skip=$(num skipped); p_skip=${p_skip:-0}
    p_fail=$((p_fail + p_err))
    if [ "$rc" -eq 5 ]; then
        echo "test_all: pytest collected no tests (exit 5): counted as a failure"
        status=1
        p_fail=$((p_fail + 1))
    elif [ "$rc" -ne 0 ]; then
        echo "test_all: pytest failed (exit $rc)"
        status=1
        if [ "$p_fail" -eq 0 ]; then p_fail=1; fi
    fi
fi
echo "== pytest took $((SECONDS - t2)) s; total $((SECONDS - t0)) s"

echo "cargo: $c_pass passed, $c_fail failed, $c_skip ignored; pytest: $p_pass passed, $p_fail failed, $p_skip skipped"
if [ $((c_pass + p_pass)) -eq 0 ]; then
    echo "test_all: no test ran"
    status=1
fi
echo "$((c_pass + p_pass)) passed, $((c_fail + p_fail)) failed, $((c_skip + p_skip)) skipped"
exit "$status"
