"""Watch the fleet page in a real browser (fleet tests): Debian's chromium, headless, driven by
Playwright (its own browser builds are never downloaded: executable_path=/usr/bin/chromium).

    page_watch.py URL [--period 0.2] [--duration 120] [--chromium /usr/bin/chromium]

Runs inside the control-centre namespace (fleet_net.py; the page is on its 127.0.0.1). Opens
URL once, never reloads it (so what changes is the page's own live updates), and writes JSON
lines: {"ev": "opened", "title", "version"}, then every --period {"ev": "rows", "rows": [[cell
text, ...], ...]} with the text of every table row (header rows included), and {"ev":
"console", "type", "text"} for the page's console errors.

With --interact, once the table holds at least 3 cars with a speed, it also clicks the speed
column's header twice and then the first car's row, as a person would, and writes {"ev":
"sorted", "dir", "cars": [car ids in table order]} after each header click and {"ev": "plot",
"clicked", "car", "points"} once the per-car plot is drawn.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ROWS_JS = """() => Array.from(document.querySelectorAll('table tr')).map(
    tr => Array.from(tr.querySelectorAll('th,td')).map(c => c.innerText.trim()))"""
SPEED_COLUMN = 3


def ready_to_interact(rows) -> bool:
    data = [r for r in rows if len(r) > SPEED_COLUMN and r[0] != "car"]
    return len(data) >= 3 and all(r[SPEED_COLUMN] not in ("", "–") for r in data)


def interact(page) -> None:
    order = "() => Array.from(document.querySelectorAll('#cars tbody tr')).map(tr => tr.dataset.car)"
    header = page.locator('#cars th[data-key="speed"]')
    for _ in range(2):
        header.click()
        emit(ev="sorted", dir=header.get_attribute("data-dir"), cars=page.evaluate(order))
    first = page.locator("#cars tbody tr").first
    clicked = first.get_attribute("data-car")
    first.click()
    svg = page.locator("#plot svg")
    svg.wait_for(timeout=10_000)
    emit(ev="plot", clicked=clicked, car=svg.get_attribute("data-car"),
         points=int(svg.get_attribute("data-points") or 0))


def emit(**fields) -> None:
    fields.setdefault("t_ns", time.time_ns())
    sys.stdout.write(json.dumps(fields) + "\n")
    sys.stdout.flush()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("url")
    ap.add_argument("--period", type=float, default=0.2)
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--interact", action="store_true")
    a = ap.parse_args()
    os.environ["PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD"] = "1"
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="fleet-page-") as profile, sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            profile, executable_path=a.chromium, headless=True, args=FLAGS)
        try:
            page = ctx.new_page()
            page.on("console", lambda m: m.type == "error" and emit(
                ev="console", type=m.type, text=m.text))
            page.on("pageerror", lambda e: emit(ev="console", type="pageerror", text=str(e)))
            page.goto(a.url, wait_until="load", timeout=20_000)
            emit(ev="opened", title=page.title(), version=ctx.browser.version if ctx.browser
                 else "")
            end = time.monotonic() + a.duration
            pending = a.interact
            while time.monotonic() < end:
                rows = page.evaluate(ROWS_JS)
                emit(ev="rows", rows=rows)
                if pending and ready_to_interact(rows):
                    interact(page)
                    pending = False
                time.sleep(a.period)
        finally:
            ctx.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
