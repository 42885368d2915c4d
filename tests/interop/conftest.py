"""pytest session setup for metro_ride's Python tests.

Before anything else, :func:`netns.ensure_private_netns` makes sure the whole session runs in a
private network namespace holding only ``lo``, with loopback-only DDS discovery configured
(it re-executes pytest through tests/interop/peers/netns.sh when needed), so ``pytest tests/interop/`` is safe
from anywhere. Every DDS participant a test starts, in-process or as a subprocess, lives there.
"""

from __future__ import annotations

import itertools
import os
import sys
from pathlib import Path

import pytest

PEERS = Path(__file__).resolve().parent / "peers"
if str(PEERS) not in sys.path:
    sys.path.insert(0, str(PEERS))

import netns  # noqa: E402

REPO_ROOT = netns.REPO_ROOT


def pytest_configure(config: pytest.Config) -> None:
    if netns.is_safe():
        return
    # Restore the real stdout/stderr (pytest captures fds while loading conftests), then re-exec.
    capman = config.pluginmanager.getplugin("capturemanager")
    if capman is not None:
        capman.suspend_global_capture(in_=True)
    netns.ensure_private_netns()  # does not return


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """Under CI (CI set, as .ci/run sets it) a skipped test is a failed one, whatever the
    reason: a machine without what .ci/run installs, or a namespace that cannot be made, must
    not pass by skipping (issue 31). Outside CI a skip stays a skip, with its reason."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("CI") and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
        report.outcome = "failed"
        report.longrepr = f"skipped under CI, which counts as a failure: {reason}"


def pytest_report_header(config: pytest.Config) -> str:
    return f"network namespace interfaces: {netns.interfaces()} (loopback-only DDS config)"


_domains = itertools.count()
_DOMAIN_BASE = int(os.environ.get("METRO_RIDE_TEST_DOMAIN_BASE", "20"))


@pytest.fixture
def domain_id(monkeypatch: pytest.MonkeyPatch) -> int:
    """A DDS domain id of its own for each test (exported as ROS_DOMAIN_ID for subprocesses),
    so participants lingering from an earlier test cannot interfere. Ids 20..199, reused in
    turn after 180 tests (valid DDS domain ids are 0..232)."""
    d = _DOMAIN_BASE + next(_domains) % 180
    monkeypatch.setenv("ROS_DOMAIN_ID", str(d))
    return d


@pytest.fixture(scope="session")
def bin_dir() -> Path:
    """Where the Rust binaries are (target/release, or $METRO_RIDE_BIN_DIR, or
    $CARGO_TARGET_DIR/release)."""
    if os.environ.get("METRO_RIDE_BIN_DIR"):
        return Path(os.environ["METRO_RIDE_BIN_DIR"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO_ROOT / "target"))
    if not target.is_absolute():
        target = REPO_ROOT / target
    return target / "release"


@pytest.fixture(scope="session")
def fdds_peer() -> Path:
    """The Fast DDS peer binary, built (idempotently) by tests/interop/peers/fastdds/build.sh.

    Skipped only outside CI when the build tools are missing; under CI (CI=true) a missing tool
    is a failure, so a machine without the .ci/run installs cannot pass silently."""
    import shutil

    import procs

    missing = [t for t in ("cmake", "g++", "fastddsgen") if shutil.which(t) is None]
    if missing:
        msg = f"Fast DDS peer needs {missing} (installed by .ci/run)"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return procs.build_fdds_peer()
