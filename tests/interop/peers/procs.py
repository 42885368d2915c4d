"""Bounded subprocesses for the interop tests: the Fast DDS peer, and later metro_ride_node.

Everything is started through tests/interop/peers/netns.sh (:func:`netns.launcher_argv`): inside the
test's lo-only namespace it runs in place, so it shares the namespace with the test's own
Cyclone participants. Every process has a hard lifetime and is killed at the end of its
``with`` block at the latest.

    with Proc([fdds_peer, "sub", "RideComfort", "10", "--count", "5"], lifetime=20) as p:
        p.wait_stderr("reader ready", timeout=10)
        ...
        rc = p.wait(timeout=15)
        msgs = p.json_lines()
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import threading
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import netns

FDDS_DIR = netns.PEERS_DIR / "fastdds"


def fdds_build_dir() -> Path:
    return Path(os.environ.get("FDDS_BUILD_DIR", FDDS_DIR / "build"))


def fdds_peer_path() -> Path:
    """Where fdds_peer is: $FDDS_PEER, else $FDDS_BUILD_DIR/fdds_peer, else
    tests/interop/peers/fastdds/build/fdds_peer."""
    if os.environ.get("FDDS_PEER"):
        return Path(os.environ["FDDS_PEER"])
    return fdds_build_dir() / "fdds_peer"


def build_fdds_peer(timeout: float = 300) -> Path:
    """Run tests/interop/peers/fastdds/build.sh (idempotent, fast when up to date); return the binary."""
    subprocess.run([str(FDDS_DIR / "build.sh")], check=True, timeout=timeout,
                   stdout=subprocess.DEVNULL)
    return fdds_peer_path()


class Proc:
    """A subprocess started via netns.sh, with stdout/stderr collected by threads.

    ``lifetime``: seconds after which it is killed regardless (SIGTERM, then SIGKILL 3 s
    later). Leaving the ``with`` block terminates it too. ``launcher``: what prefixes ``argv``
    (default :func:`netns.launcher_argv`; the fleet topology, fleet_net.py, passes its own, which
    runs it in one of the namespaces the test made). ``stdin``: give the process a pipe that
    :meth:`send` writes lines to (default: /dev/null).
    """

    def __init__(self, argv: list, lifetime: float = 60.0, env: dict | None = None,
                 cwd: str | os.PathLike | None = None, launcher=None, stdin: bool = False):
        self.argv = [str(a) for a in argv]
        self.lifetime = lifetime
        self.env = env
        self.cwd = cwd
        self.launcher = launcher or netns.launcher_argv
        self.stdin = stdin
        self.stdout: list[str] = []
        self.stderr: list[str] = []
        self._cond = threading.Condition()
        self.p: subprocess.Popen | None = None
        self._threads: list[threading.Thread] = []
        self._timer: threading.Timer | None = None

    def __enter__(self) -> "Proc":
        self.p = subprocess.Popen(
            self.launcher(self.argv),
            stdin=subprocess.PIPE if self.stdin else subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=self.env,
            cwd=self.cwd,
            start_new_session=True,  # its own process group: kill() reaches its children too
        )
        for stream, sink in ((self.p.stdout, self.stdout), (self.p.stderr, self.stderr)):
            t = threading.Thread(target=self._pump, args=(stream, sink), daemon=True)
            t.start()
            self._threads.append(t)
        self._timer = threading.Timer(self.lifetime, self.kill)
        self._timer.daemon = True
        self._timer.start()
        return self

    def __exit__(self, *exc) -> None:
        self.kill()

    def _pump(self, stream, sink: list[str]) -> None:
        for line in stream:
            with self._cond:
                sink.append(line.rstrip("\n"))
                self._cond.notify_all()
        with self._cond:
            self._cond.notify_all()

    def _signal(self, sig: int) -> None:
        try:
            os.killpg(self.p.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    def send(self, line: str) -> None:
        """Write ``line`` and a newline to the process's stdin (``stdin=True``)."""
        self.p.stdin.write(line + "\n")
        self.p.stdin.flush()

    def sigkill(self) -> None:
        """SIGKILL the process group at once (a crash, as opposed to :meth:`kill`'s SIGTERM)."""
        self._signal(signal.SIGKILL)
        self.p.wait(timeout=5)

    def kill(self) -> None:
        """SIGTERM the process group, SIGKILL after 3 s; reap it (idempotent)."""
        if self.p is None:
            return
        if self.p.poll() is None:
            self._signal(signal.SIGTERM)
            try:
                self.p.wait(timeout=3)
            except subprocess.TimeoutExpired:
                self._signal(signal.SIGKILL)
                self.p.wait(timeout=5)
        if self._timer is not None:
            self._timer.cancel()
        for t in self._threads:
            t.join(timeout=2)

    def wait(self, timeout: float) -> int:
        """Wait for exit (killing it if still running after ``timeout``); the exit code."""
        try:
            rc = self.p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError(
                f"{self.argv[0]} still running after {timeout} s; stderr:\n{self.stderr_text()}"
            ) from None
        for t in self._threads:
            t.join(timeout=2)
        return rc

    def wait_stderr(self, text: str, timeout: float) -> str:
        """Wait for a stderr line containing ``text``; return it."""
        return self._wait_line(self.stderr, text, timeout)

    def wait_stdout(self, text: str, timeout: float) -> str:
        return self._wait_line(self.stdout, text, timeout)

    def _wait_line(self, sink: list[str], text: str, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for line in sink:
                    if text in line:
                        return line
                left = deadline - time.monotonic()
                if left <= 0 or (self.p.poll() is not None and not any(
                        t.is_alive() for t in self._threads)):
                    raise LineTimeout(
                        text,
                        f"no line with {text!r} from {self.argv[0]} within {timeout} s "
                        f"(exit code {self.p.poll()}); stderr:\n{self.stderr_text()}"
                    )
                self._cond.wait(min(left, 0.2))

    def json_lines(self) -> list:
        """stdout lines parsed as JSON (NaN/Infinity accepted), skipping blank lines."""
        with self._cond:
            return [json.loads(line) for line in self.stdout if line.strip()]

    def stderr_text(self) -> str:
        with self._cond:
            return "\n".join(self.stderr)


class LineTimeout(AssertionError):
    """No output line containing ``text`` came within the wait."""

    def __init__(self, text: str, msg: str):
        super().__init__(msg)
        self.text = text


def udp_sockets() -> str:
    """The namespace's UDP sockets and their processes (``ss -uanp``): which participant holds
    which RTPS port (7400 + 250·domain + 10 + 2·participant for discovery)."""
    if shutil.which("ss") is None:
        return "(ss not found)"
    out = subprocess.run(["ss", "-uanp"], capture_output=True, text=True, timeout=10)
    return out.stdout or out.stderr


@contextmanager
def explained(**procs: "Proc") -> Iterator[None]:
    """Re-raise a failure inside the block with what each named process wrote to stderr and the
    UDP sockets of the namespace appended: a discovery failure then says which participant
    matched what, and on which port."""
    try:
        yield
    except Exception as e:
        parts = [f"--- {name} stderr:\n{p.stderr_text()[-4000:]}" for name, p in procs.items()]
        parts.append(f"--- UDP sockets:\n{udp_sockets()}")
        raise AssertionError(f"{e}\n" + "\n".join(parts)) from e


class NothingArrived(AssertionError):
    """A peer exchange in which not one sample or match arrived before the deadline: the
    participants never discovered each other (as opposed to data that arrived wrong)."""


def _is_discovery_failure(e: BaseException | None) -> bool:
    while e is not None:
        if isinstance(e, NothingArrived):
            return True
        if type(e).__name__ == "WaitTimeout" and not getattr(e, "samples", None):
            return True
        if isinstance(e, LineTimeout) and e.text.startswith("matched"):
            return True
        e = e.__cause__
    return False


class _Attempt:
    def __init__(self, last: bool):
        self.last = last
        self.failure: BaseException | None = None

    def __enter__(self) -> "_Attempt":
        return self

    def __exit__(self, typ, e, tb) -> bool:
        if e is None or self.last or not _is_discovery_failure(e):
            return False
        self.failure = e
        return True


def discovery_attempts(what: str, tries: int = 2) -> Iterator[_Attempt]:
    """``for attempt in discovery_attempts(...): with attempt: <exchange>``: runs the exchange
    again, with fresh peer processes, only when it failed because nothing was discovered at
    all (:class:`NothingArrived`, an empty :class:`WaitTimeout`, no "matched" line), and says
    so with a warning that carries the first failure's report. Wrong data fails at once, and
    so does the last attempt.

    Why: twice in about seven fresh-clone CI runs (never in some 400 local runs) a Fast DDS
    exchange delivered nothing for 20-25 s. One was the node's: RustDDS announced a port it did
    not own (fixed, src/ros/port_guard.rs; its warning and the failure of the second attempt,
    which keeps the same node, are what found it). The other, Fast DDS to Cyclone with no node
    involved, was most likely the volatile reader that matched late. Both are fixed; the retry
    stays as a guard whose warning carries the evidence (stderr of every process, the UDP
    sockets) if a stall of another kind shows up.
    """
    for i in range(tries):
        attempt = _Attempt(last=i == tries - 1)
        yield attempt
        if attempt.failure is None:
            return
        warnings.warn(f"{what}: nothing discovered on attempt {i + 1} of {tries}, "
                      f"trying again with fresh peers:\n{attempt.failure}", stacklevel=2)
