"""The fleet page in a real browser (issue 20): headless Chromium (Debian's ``chromium``, driven
by Playwright, peers/page_watch.py) in the control-centre namespace of a multi-host topology
(fleet_net.py: the centre and three car hosts, each a real metro_ride_node on its own veth link
fed by the Cyclone feeder). The browser opens ``/`` once and is never reloaded: it sees the three
cars in the table, online; a click on the speed header sorts them by speed (again: the other
way); a click on a row draws that car's weighted rms over the last hour; then, live, car 1 goes
offline after its node is SIGKILLed (its row shows no values, only when it was last seen),
while the other two stay online.

Skipped (with the reason) while the binaries have no fleet features, or chromium is missing
outside CI (under CI=true a missing chromium is a failure: .ci/run installs it).
"""

from __future__ import annotations

import os
import sys
import time

import fleet_harness as fh
import pytest
from fleet_net import FleetNet, NetnsUnavailable

HTTP_PORT = 8080
CARS = [("green", "car10", 10.0), ("green", "car11", 12.0), ("orange", "car12", 14.0)]
CHROMIUM = "/usr/bin/chromium"


def rows_by_car(watch) -> list[tuple[int, dict[str, str]]]:
    """(t_ns, {car_id: the row's text, lower case}) of every table read by the browser."""
    out = []
    for e in fh.events(watch, "rows"):
        cars = {}
        for row in e["rows"]:
            text = " | ".join(row)
            for _, car_id, _ in CARS:
                if car_id in row or car_id in text.split():
                    cars[car_id] = text.lower()
        out.append((e["t_ns"], cars))
    return out


def offline(text: str) -> bool:
    return "offline" in text


def test_the_page_shows_the_cars_and_one_going_offline(bin_dir):
    fh.require(*fh.centre_has_fleet(bin_dir))
    fh.require(*fh.node_has_fleet(bin_dir))
    if not os.path.exists(CHROMIUM):
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} is missing (.ci/run installs Debian's chromium)")
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium)")
    env = dict(os.environ, ROS_DOMAIN_ID="0", PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD="1")
    try:
        net = FleetNet(cars=len(CARS)).__enter__()
    except NetnsUnavailable as e:
        pytest.skip(f"named network namespaces are not available here: {e}")
    try:
        _watch_the_page(net, bin_dir, env)
    finally:
        net.close()


def _watch_the_page(net, bin_dir, env):
    centre = net.proc(net.centre, fh.centre_argv(bin_dir, HTTP_PORT), lifetime=150)
    centre.__enter__()
    fh.wait_until("the centre's HTTP", lambda: _answers(net), 20,
                  explain=lambda: centre.stderr_text()[-3000:])
    nodes = []
    for car, (line, car_id, speed) in zip(net.cars, CARS):
        nodes.append(net.proc(car.ns, fh.node_argv(bin_dir, line, car_id,
                                                   car.router_endpoint),
                              lifetime=150, env=env).__enter__())
        net.proc(car.ns, fh.feeder_argv(0) + ["--speed", str(speed)], lifetime=150,
                 env=env).__enter__()
    watch = net.proc(net.centre, [sys.executable, fh.PEERS / "page_watch.py",
                                  f"http://127.0.0.1:{HTTP_PORT}/", "--interact"],
                     lifetime=120, env=env).__enter__()

    def explain():
        last = (fh.events(watch, "rows") or [{}])[-1]
        return (f"last table: {last.get('rows')}; console: {fh.events(watch, 'console')}; "
                f"browser stderr: {watch.stderr_text()[-1500:]}; /api/cars: "
                f"{fh.http_get(net, net.centre, f'http://127.0.0.1:{HTTP_PORT}/api/cars')}; "
                f"centre stderr: {centre.stderr_text()[-1500:]}; node 0 stderr: "
                f"{nodes[0].stderr_text()[-1500:]}")

    fh.wait_until("the page opened", lambda: fh.events(watch, "opened"), 30, explain=explain)
    # All three cars in the table, online: the page shows what the centre learnt from
    # the cars over their links (they appear on the centre within 5 s, the bound;
    # the page adds its own live update, so 15 s).
    fh.wait_until("the three cars online in the table", lambda: any(
        len(cars) == 3 and not any(offline(t) for t in cars.values())
        for _, cars in rows_by_car(watch)), 15, explain=explain)

    # Sorting and the per-car plot, clicked in the browser.
    fh.wait_until("the plot drawn after the clicks", lambda: fh.events(watch, "plot"), 20,
                  explain=explain)
    by_speed = [f"{line}/{car_id}" for line, car_id, _ in sorted(CARS, key=lambda c: c[2])]
    sorts = fh.events(watch, "sorted")
    assert [(s["dir"], s["cars"]) for s in sorts] == \
        [("asc", by_speed), ("desc", by_speed[::-1])], sorts
    plot = fh.events(watch, "plot")[0]
    # The first row after the descending sort; its history has at least the bucket of the
    # samples so far (10 s buckets, the centre's fleet::history).
    assert plot["clicked"] == plot["car"] == by_speed[-1] and plot["points"] >= 1, plot

    nodes[1].sigkill()
    t_kill = time.time_ns()
    # Offline within the liveliness timeout (Zenoh's lease, 10 s; a killed process's
    # connection closes at once) plus 2 s for the page's live update and the 0.2 s read.
    fh.wait_until("car11 offline on the page", lambda: any(
        t >= t_kill and offline(cars.get("car11", "")) for t, cars in rows_by_car(watch)),
        fh.ZENOH_LEASE_S + 2.0, explain=explain)
    t_off = next(t for t, cars in rows_by_car(watch)
                 if t >= t_kill and offline(cars.get("car11", "")))
    print(f"page: car11 offline {(t_off - t_kill) / 1e9:.2f} s after SIGKILL")
    time.sleep(1.0)
    _, cars = rows_by_car(watch)[-1]
    assert offline(cars["car11"]) and not offline(cars["car10"]) \
        and not offline(cars["car12"]), cars
    # No stale value in the offline row: comfort, speed, load, A(8) and a_w all show the dash.
    row = cars["car11"].split(" | ")
    assert row[2:7] == ["–"] * 5, row
    assert not [c for c in fh.events(watch, "console") if c["type"] == "pageerror"], \
        fh.events(watch, "console")
    assert watch.p.poll() is None, watch.stderr_text()


def _answers(net) -> bool:
    try:
        fh.http_get(net, net.centre, f"http://127.0.0.1:{HTTP_PORT}/api/cars")
        return True
    except AssertionError:
        return False
