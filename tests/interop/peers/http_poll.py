"""GET a URL every --period seconds and write each answer as a JSON line (fleet tests).

    http_poll.py URL [--period 0.1]
    {"ev": "http", "t_ns": ..., "status": 200, "body": <the JSON answer>}    (or "error": "...")

Runs inside the control-centre namespace (fleet_net.py), so the pytest process opens no socket;
t_ns is the wall clock when the answer was complete.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import urllib.error
import urllib.request


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("url")
    ap.add_argument("--period", type=float, default=0.1)
    ap.add_argument("--duration", type=float, default=600.0)
    a = ap.parse_args()
    end = time.monotonic() + a.duration
    while time.monotonic() < end:
        out = {"ev": "http"}
        try:
            with urllib.request.urlopen(a.url, timeout=5) as r:
                out.update(status=r.status, body=json.loads(r.read().decode()))
        except (OSError, ValueError, urllib.error.URLError) as e:
            out.update(error=str(e))
        out["t_ns"] = time.time_ns()
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()
        time.sleep(a.period)
    return 0


if __name__ == "__main__":
    sys.exit(main())
