"""An independent Zenoh peer for the fleet tests (PyPI eclipse-zenoh, not the crate's zenoh).

Run inside one of fleet_net.py's namespaces (FleetNet.proc); writes one JSON object per line on
stdout, each with ``t_ns`` (wall clock at the event, ns since the UNIX epoch: every namespace
shares the machine's clock, so it compares with a car's attachment timestamps):

    zenoh_probe.py --mode router --listen tcp/0.0.0.0:7447 [--sub 'metro/**'] ...
    zenoh_probe.py --mode client --connect tcp/10.77.0.1:7447 --sub KEYEXPR --liveliness KEYEXPR
    zenoh_probe.py --mode client --connect ... --pub KEY --rate 10 [--advanced] --token KEY
    zenoh_probe.py --mode client --connect tls/10.77.0.1:7447 --tls CA CERT KEY --sub KEYEXPR

  {"ev": "ready"}                                     after everything was declared
  {"ev": "sample", "key", "payload" (hex), "attachment" (hex or null), "kind"}   --sub
  {"ev": "history", ...same fields}                   --advanced-sub (history, recovery)
  {"ev": "miss", "source", "nb"}                      --advanced-sub's sample-miss listener
  {"ev": "alive", "key", "kind": "put"|"delete"}      --liveliness (with history)
  {"ev": "put", "key", "n"}                           --pub: n = 1, 2, ... (payload: n as text)
  {"ev": "peers", "peers": [zid], "routers": [zid]}   --report-peers: every 0.2 s, the sessions
                                                      this one has

--advanced makes every --pub a zenoh-ext AdvancedPublisher (cache of 1, sample-miss detection
with a 0.5 s heartbeat, publisher detection), as the contract's car side is. --lease-ms sets the
transport lease (Zenoh's default: 10 000 ms): how long a silent link is kept before the session
closes and liveliness tokens behind it are dropped. --tls gives the CA to trust and this
client's certificate and key: mutual TLS, the router's name checked against its certificate.

Multicast and gossip scouting are off in every mode: peers only meet through the endpoints
given; --gossip leaves gossip at Zenoh's defaults (on, a router tells its peers of the others,
a peer connects to what it is told of), for the tests that a car does not follow it. It runs
until killed, or for --duration seconds.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time

import zenoh

_lock = threading.Lock()


def emit(**fields) -> None:
    fields.setdefault("t_ns", time.time_ns())
    line = json.dumps(fields)
    with _lock:
        sys.stdout.write(line + "\n")
        sys.stdout.flush()


def config(mode: str, connect: list[str], listen: list[str], lease_ms: int | None,
           tls: list[str] | None = None, gossip: bool = False) -> zenoh.Config:
    c = zenoh.Config()
    if tls:
        ca, cert, key = tls
        for k, v in (("root_ca_certificate", ca), ("connect_certificate", cert),
                     ("connect_private_key", key), ("listen_certificate", cert),
                     ("listen_private_key", key)):
            c.insert_json5(f"transport/link/tls/{k}", json.dumps(str(v)))
        c.insert_json5("transport/link/tls/enable_mtls", "true")
        c.insert_json5("transport/link/tls/verify_name_on_connect", "true")
    if lease_ms is not None:
        c.insert_json5("transport/link/tx/lease", str(lease_ms))
    c.insert_json5("mode", json.dumps(mode))
    c.insert_json5("scouting/multicast/enabled", "false")
    if not gossip:
        c.insert_json5("scouting/gossip/enabled", "false")
    if connect:
        c.insert_json5("connect/endpoints", json.dumps(connect))
    if listen:
        c.insert_json5("listen/endpoints", json.dumps(listen))
    # A client whose router is gone keeps trying to reconnect (the link-down tests).
    if mode == "client":
        c.insert_json5("connect/timeout_ms", "-1")
        c.insert_json5("connect/exit_on_failure", "false")
    return c


def sample_fields(s: zenoh.Sample) -> dict:
    att = s.attachment
    return {
        "key": str(s.key_expr),
        "payload": s.payload.to_bytes().hex(),
        "attachment": att.to_bytes().hex() if att is not None else None,
        "kind": "put" if s.kind == zenoh.SampleKind.PUT else "delete",
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mode", choices=("router", "peer", "client"), default="client")
    ap.add_argument("--connect", action="append", default=[])
    ap.add_argument("--listen", action="append", default=[])
    ap.add_argument("--sub", action="append", default=[])
    ap.add_argument("--advanced-sub", action="append", default=[])
    ap.add_argument("--liveliness", action="append", default=[])
    ap.add_argument("--token", action="append", default=[])
    ap.add_argument("--pub", action="append", default=[])
    ap.add_argument("--rate", type=float, default=10.0, help="--pub rate, Hz")
    ap.add_argument("--advanced", action="store_true", help="--pub as AdvancedPublishers")
    ap.add_argument("--lease-ms", type=int, default=None)
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--tls", nargs=3, metavar=("CA", "CERT", "KEY"), default=None)
    ap.add_argument("--gossip", action="store_true", help="gossip at Zenoh's defaults")
    ap.add_argument("--report-peers", action="store_true")
    a = ap.parse_args()

    session = zenoh.open(config(a.mode, a.connect, a.listen, a.lease_ms, a.tls, a.gossip))
    keep = []
    for k in a.sub:
        keep.append(session.declare_subscriber(k, lambda s: emit(ev="sample", **sample_fields(s))))
    for k in a.advanced_sub:
        import zenoh.ext as zext
        sub = zext.declare_advanced_subscriber(
            session, k, lambda s: emit(ev="history", **sample_fields(s)),
            history=zext.HistoryConfig(detect_late_publishers=True),
            recovery=zext.RecoveryConfig(periodic_queries=None, heartbeat=True),
            subscriber_detection=True)
        keep.append(sub)
        keep.append(sub.sample_miss_listener(
            lambda m: emit(ev="miss", source=str(m.source), nb=int(m.nb))))
    liv = session.liveliness()
    for k in a.liveliness:
        keep.append(liv.declare_subscriber(
            k, lambda s: emit(ev="alive", key=str(s.key_expr),
                              kind="put" if s.kind == zenoh.SampleKind.PUT else "delete"),
            history=True))
    for k in a.token:
        keep.append(liv.declare_token(k))
    pubs = {}
    for k in a.pub:
        if a.advanced:
            import zenoh.ext as zext
            pubs[k] = zext.declare_advanced_publisher(
                session, k, cache=zext.CacheConfig(1),
                sample_miss_detection=zext.MissDetectionConfig(heartbeat=0.5,
                                                               sporadic_heartbeat=None),
                publisher_detection=True)
        else:
            pubs[k] = session.declare_publisher(k)
    emit(ev="ready", zid=str(session.info.zid()))

    deadline = time.monotonic() + a.duration
    n = 0
    period = 1.0 / a.rate
    next_t = time.monotonic()
    while time.monotonic() < deadline:
        if pubs:
            n += 1
            for k, pub in pubs.items():
                pub.put(str(n).encode(), attachment=n.to_bytes(8, "little"))
                emit(ev="put", key=k, n=n)
            next_t += period
            time.sleep(max(0.0, next_t - time.monotonic()))
        else:
            time.sleep(0.2)
        if a.report_peers:
            emit(ev="peers", peers=sorted(str(z) for z in session.info.peers_zid()),
                 routers=sorted(str(z) for z in session.info.routers_zid()))
    session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
