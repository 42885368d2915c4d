"""metro_ride_node under SROS2 (DDS Security) against the secure Fast DDS C++ peer (issue 21).

The keystore comes from launch_scripts/make_keystore.sh (enclaves /metro_ride for the node,
/peers/telemetry, /peers/monitor, /peers/no_speed, and /peers/foreign whose identity certificate
comes from another CA). The node runs with ROS_SECURITY_ENABLE=true and Enforce; every peer is
the Fast DDS peer (rmw_fastrtps's DDS), with `--enclave` or without credentials. Expected values
come from the library through the CLI, never from the node.

The refused cases check what the node *uses* or *sends*: a refused speed must never become the
operating point of a comfort message the authorised monitor reads, and a refused reader must
receive nothing. Every participant runs in the lo-only namespace conftest.py guarantees; the
confidentiality check captures lo with an AF_PACKET socket inside that namespace.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import struct
import subprocess
import threading
import time
from pathlib import Path

import pytest

from procs import NothingArrived, Proc, discovery_attempts, explained
from test_node_interop import close, expected, node_argv

REPO = Path(__file__).resolve().parents[2]
MAKE_KEYSTORE = REPO / "launch_scripts" / "make_keystore.sh"
NODE_ENCLAVE = "/metro_ride"
# The speed the peers send: a value the node never takes on its own (initial speed 0 m/s).
SPEED = 13.5
# The DDS Security handshake plus SEDP over encrypted discovery takes a few seconds per pair
# (measured 2-4 s on this 2-core machine); the refused cases watch for three times that.
WATCH_S = 12.0


@pytest.fixture(scope="module")
def keystore(tmp_path_factory) -> Path:
    ks = tmp_path_factory.mktemp("sros2") / "keystore"
    subprocess.run(["sh", str(MAKE_KEYSTORE), str(ks)], check=True, capture_output=True,
                   timeout=120)
    return ks


def enclave(ks: Path, name: str) -> Path:
    return ks / "enclaves" / name.lstrip("/")


def secure_env(ks: Path, strategy: str = "Enforce", **extra: str) -> dict:
    env = dict(os.environ)
    env.update(ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY=strategy,
               ROS_SECURITY_KEYSTORE=str(ks))
    env.update(extra)
    return env


def secure_node(bin_dir: Path, ks: Path, *params: str, lifetime: float = 90) -> Proc:
    argv = node_argv(bin_dir, "evaluation_rate_hz:=4.0", *params) + ["--enclave", NODE_ENCLAVE]
    return Proc(argv, lifetime=lifetime, env=secure_env(ks))


def comfort_lines(sub: Proc) -> list:
    return [json.loads(line) for line in list(sub.stdout) if line.startswith("{")]


def wait_comfort(sub: Proc, predicate, timeout: float) -> list:
    """Comfort messages seen by `sub` until one satisfies `predicate` (or the timeout)."""
    deadline = time.monotonic() + timeout
    seen: list = []
    while time.monotonic() < deadline:
        seen = comfort_lines(sub)
        if any(predicate(s) for s in seen):
            break
        time.sleep(0.2)
    return seen


def check_against_library(bin_dir: Path, sample: dict) -> None:
    lib = expected(bin_dir, SPEED, 1.0)
    # rel 1e-9: the node and the CLI run the same evaluation on the same doubles.
    assert close(sample["governing_weighted_rms"], lib["point_vibration_total_value_m_per_s2"])
    assert sample["comfort_label"] == lib["comfort"]["class"].replace("_", " ")


def test_secure_fast_dds_peer_feeds_speed_and_reads_comfort(domain_id, bin_dir, fdds_peer,
                                                              keystore):
    tele = enclave(keystore, "/peers/telemetry")
    with secure_node(bin_dir, keystore) as node:
        for attempt in discovery_attempts("secure node <-> secure fdds_peer"):
            with attempt, \
                    Proc([fdds_peer, "pub", "30", "10", str(SPEED), "--wait-match",
                          "--enclave", tele], lifetime=40) as pub, \
                    Proc([fdds_peer, "sub", "RideComfort", "35", "--enclave", tele],
                         lifetime=40) as sub, \
                    explained(node=node, fdds_pub=pub, fdds_sub=sub):
                seen = wait_comfort(sub, lambda s: s["speed"] == SPEED, 30)
                if not seen:
                    raise NothingArrived("the secure Fast DDS peer saw no comfort message")
                hits = [s for s in seen if s["speed"] == SPEED]
                assert hits, f"{len(seen)} comfort messages, none at {SPEED} m/s"
                check_against_library(bin_dir, hits[-1])


def test_second_rustdds_process_decodes_unaligned_protected_payloads(domain_id, bin_dir,
                                                                     keystore):
    """RustDDS to RustDDS under ENCRYPT: examples/secure_listener (ros2-client's own
    `enable_security`, /peers/monitor) hears the secure node. RideComfort carries a string, so
    its CDR payload is not a multiple of 4 octets and the sender pads the submessage: the case
    part 1 of patches/rustdds-0.15.1.patch fixes (docs/security.md). With part 1 reverted the
    listener receives none of these samples (tests/interop/peers/rustdds_part1_check.sh); the
    test asserts the payloads really were unaligned, or it would prove nothing about the patch."""
    listener = bin_dir / "examples" / "secure_listener"
    monitor = enclave(keystore, "/peers/monitor")
    listen_s = 20.0
    with secure_node(bin_dir, keystore) as node:
        for attempt in discovery_attempts("secure node -> secure_listener"):
            with attempt, \
                    Proc([listener, str(monitor), str(listen_s)], lifetime=listen_s + 15) as sub, \
                    explained(node=node, secure_listener=sub):
                assert sub.wait(timeout=listen_s + 10) == 0, "secure_listener failed"
                seen = sub.json_lines()
                if not seen:
                    raise NothingArrived("secure_listener received no comfort message")
                unaligned = [s for s in seen if s["cdr_octets"] % 4 != 0]
                assert len(unaligned) == len(seen), \
                    f"payload sizes {sorted({s['cdr_octets'] for s in seen})}: some aligned"
                # 4 Hz for 20 s is 80 samples; the handshake and SEDP take 2-4 s here (WATCH_S),
                # so at least half of them must arrive.
                assert len(seen) >= 40, f"only {len(seen)} of about 80 samples arrived"


def refused_speed_never_used(bin_dir, fdds_peer, keystore, pub_argv: list) -> Proc:
    """Runs the secure node, the authorised monitor and the publisher `pub_argv`; asserts the
    monitor hears the node (at its initial 0 m/s) but never a comfort message at SPEED.
    Returns the finished publisher for further checks."""
    monitor = enclave(keystore, "/peers/monitor")
    with secure_node(bin_dir, keystore) as node, \
            Proc([fdds_peer, "sub", "RideComfort", str(WATCH_S + 20), "--enclave", monitor],
                 lifetime=WATCH_S + 30) as sub, \
            explained(node=node, monitor=sub):
        seen = wait_comfort(sub, lambda s: True, 25)
        if not seen:
            raise NothingArrived("the authorised monitor saw no comfort message")
        before = len(seen)
        with Proc(pub_argv, lifetime=WATCH_S + 5) as pub, explained(refused_pub=pub):
            seen = wait_comfort(sub, lambda s: s["speed"] == SPEED, WATCH_S)
            assert [s for s in seen if s["speed"] == SPEED] == [], \
                "the node took a speed from a refused publisher"
            # At 4 Hz with a stale-speed diagnostic the node keeps publishing: the monitor must
            # still hear it, or "no speed at SPEED" would prove nothing.
            assert len(seen) > before, "the monitor stopped hearing the node"
            pub.wait(timeout=WATCH_S + 5)
            return pub


def test_peer_without_credentials_sees_nothing_and_is_not_used(domain_id, bin_dir, fdds_peer,
                                                                 keystore):
    refused_speed_never_used(bin_dir, fdds_peer, keystore,
                             [fdds_peer, "pub", str(WATCH_S), "10", str(SPEED)])
    with secure_node(bin_dir, keystore) as node, \
            Proc([fdds_peer, "sub", "RideComfort", str(WATCH_S), "--count", "1"],
                 lifetime=WATCH_S + 10) as plain_sub, \
            explained(node=node, plain_sub=plain_sub):
        node.wait_stderr("DDS Security", timeout=20)
        # Exit 3: --count not reached, i.e. not a single comfort message in WATCH_S.
        assert plain_sub.wait(timeout=WATCH_S + 5) == 3, plain_sub.stdout


def test_certificate_from_another_ca_is_not_authenticated(domain_id, bin_dir, fdds_peer,
                                                            keystore):
    foreign = enclave(keystore, "/peers/foreign")
    pub = refused_speed_never_used(
        bin_dir, fdds_peer, keystore,
        [fdds_peer, "pub", str(WATCH_S), "10", str(SPEED), "--wait-match", "--enclave", foreign])
    assert pub.wait(timeout=1) == 3, "the foreign-CA writer matched a reader"


def test_permissions_without_speed_cannot_change_the_operating_point(domain_id, bin_dir,
                                                                      fdds_peer, keystore):
    no_speed = enclave(keystore, "/peers/no_speed")
    pub = refused_speed_never_used(
        bin_dir, fdds_peer, keystore,
        [fdds_peer, "pub", str(WATCH_S), "10", str(SPEED), "--wait-match", "--enclave", no_speed])
    assert pub.wait(timeout=1) != 0
    assert "create_datawriter failed" in pub.stderr_text()


def test_monitor_reads_comfort_but_not_load(domain_id, bin_dir, fdds_peer, keystore):
    monitor = enclave(keystore, "/peers/monitor")
    tele = enclave(keystore, "/peers/telemetry")
    with secure_node(bin_dir, keystore) as node, \
            Proc([fdds_peer, "pub", str(WATCH_S + 10), "10", "0.5", "--topic", "/train/load",
                  "--enclave", tele], lifetime=WATCH_S + 20) as load_pub, \
            Proc([fdds_peer, "sub", "RideComfort", "25", "--count", "1", "--enclave", monitor],
                 lifetime=30) as comfort_sub, \
            Proc([fdds_peer, "sub", "Float64", str(WATCH_S), "--topic", "/train/load",
                  "--enclave", monitor], lifetime=WATCH_S + 10) as load_sub, \
            explained(node=node, load_pub=load_pub, comfort_sub=comfort_sub, load_sub=load_sub):
        assert comfort_sub.wait(timeout=28) == 0, "the monitor did not read /ride/comfort"
        load_sub.wait(timeout=WATCH_S + 5)
        assert [line for line in load_sub.stdout if line.startswith("{")] == []
        assert "create_datareader failed" in load_sub.stderr_text()


def test_tampered_permissions_make_enforce_refuse_to_start(domain_id, bin_dir, keystore,
                                                           tmp_path):
    ks = tmp_path / "keystore"
    shutil.copytree(keystore, ks)
    p7s = enclave(ks, NODE_ENCLAVE) / "permissions.p7s"
    text = p7s.read_text()
    assert "<topic>rt/train/*</topic>" in text
    p7s.write_text(text.replace("<topic>rt/train/*</topic>", "<topic>*</topic>"))
    argv = node_argv(bin_dir) + ["--enclave", NODE_ENCLAVE]
    with Proc(argv, lifetime=30, env=secure_env(ks)) as node:
        assert node.wait(timeout=25) != 0
        errors = [line for line in node.stderr if "error" in line]
        assert len(errors) == 1, node.stderr_text()
        assert "permissions" in errors[0], errors[0]


def test_enforce_names_a_missing_file_and_permissive_warns(domain_id, bin_dir, keystore,
                                                          tmp_path):
    ks = tmp_path / "keystore"
    shutil.copytree(keystore, ks)
    (enclave(ks, NODE_ENCLAVE) / "key.pem").unlink()
    argv = node_argv(bin_dir) + ["--enclave", NODE_ENCLAVE]
    with Proc(argv, lifetime=30, env=secure_env(ks)) as node:
        assert node.wait(timeout=25) != 0
        assert len(node.stderr) == 1, node.stderr_text()
        assert "metro_ride/key.pem is missing" in node.stderr[0]
    with Proc(argv, lifetime=30, env=secure_env(ks, "Permissive")) as node:
        line = node.wait_stderr("WARN", timeout=20)
        assert "DDS security OFF" in line and "key.pem" in line
        node.wait_stderr("DDS domain", timeout=20)


# --------------------------------------------------------------------------- confidentiality

ETH_P_ALL = 0x0003


class LoCapture:
    """Every frame on lo while active (an AF_PACKET socket; the namespace is the test's own)."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
        self.sock.bind(("lo", 0))
        self.sock.settimeout(0.2)
        self.frames: list[bytes] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        while not self._stop.is_set():
            try:
                self.frames.append(self.sock.recv(65535))
            except socket.timeout:
                continue

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=2)
        self.sock.close()

    def rtps(self) -> list[bytes]:
        return [f for f in self.frames if b"RTPS" in f]


def captured_run(bin_dir, fdds_peer, node_env, enclave_args: list, node_extra: list) -> tuple:
    """The node fed SPEED by the Fast DDS peer while lo is captured; returns (frames, comfort
    messages the peer read)."""
    argv = node_argv(bin_dir, "evaluation_rate_hz:=4.0") + node_extra
    with LoCapture() as cap, Proc(argv, lifetime=60, env=node_env) as node, \
            Proc([fdds_peer, "pub", "25", "10", str(SPEED), "--wait-match", *enclave_args],
                 lifetime=30) as pub, \
            Proc([fdds_peer, "sub", "RideComfort", "25", *enclave_args], lifetime=30) as sub, \
            explained(node=node, fdds_pub=pub, fdds_sub=sub):
        seen = wait_comfort(sub, lambda s: s["speed"] == SPEED, 25)
        time.sleep(1.0)  # a few more samples on the wire
    return cap.rtps(), [s for s in seen if s["speed"] == SPEED]


def test_capture_has_no_plaintext_under_security(domain_id, bin_dir, fdds_peer, keystore):
    speed_bytes = struct.pack("<d", SPEED)  # the Float64's CDR body (little-endian)
    label = expected(bin_dir, SPEED, 1.0)["comfort"]["class"].replace("_", " ").encode()
    plain_frames, plain_hits = captured_run(bin_dir, fdds_peer, dict(os.environ), [], [])
    assert plain_hits, "plain run: no comfort message at the speed"
    assert any(speed_bytes in f for f in plain_frames), "plain run: speed bytes not seen on lo"
    assert any(label in f for f in plain_frames), "plain run: comfort label not seen on lo"

    tele = str(enclave(keystore, "/peers/telemetry"))
    secure_frames, secure_hits = captured_run(
        bin_dir, fdds_peer, secure_env(keystore), ["--enclave", tele],
        ["--enclave", NODE_ENCLAVE])
    assert secure_hits, "secure run: no comfort message at the speed"
    assert len(secure_frames) > 50, f"secure run: only {len(secure_frames)} RTPS frames captured"
    assert not any(speed_bytes in f for f in secure_frames), "speed bytes in clear under SROS2"
    assert not any(label in f for f in secure_frames), "comfort label in clear under SROS2"
