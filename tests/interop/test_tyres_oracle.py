"""`metro_ride tyres` against an order tracking of our own in numpy, on held-out synthetic runs.

The oracle shares no code with ours. It reads the bags with the Python `mcap` library and
`mcap-ros2-support`. It then builds the order tracking its own way:
* the distance run is the exact integral of straight lines between the /train/speed samples
  (docs/tyres.md states the same reading of a speed feed);
* the nominal wheel's angle is that distance over 2π·r₀ (r₀ read from config/mr73.yaml);
* each IMU's vertical channel is interpolated linearly onto 64 points per revolution;
* one zero-padded FFT over the whole run gives the order spectrum.
Ours integrates each revolution against e^{-i2πkρ} instead, with no resampling.

Two records share a seed, so they share the tyres' radii and angles. One has tyre 4 (axle 2
right) at 4x its out-of-roundness; the other is healthy. The oracle checks:
* the radius: the strongest line near order 2, summed over the three vertical channels, is the
  planted tyre's harmonic 2, at order 2·(1 + e). Our line for the tyre we name must sit at the
  same e within half the oracle's resolution. That is r₀·|Δe| < 0.1 mm on the radius;
* the tyre: the line is larger on the front bogie's vertical than on the rear's, so it comes
  from the front bogie. We must name axle 2 right, a front-bogie tyre;
* the amplitude: the line's amplitude on the defective record over the healthy one, at the
  same order. Our harmonic-2 ratio must lie within 25 % of the oracle's (issue 32's
  tolerance). The oracle's ratio is below the planted factor, 3.5 for 4x on this seed,
  because at its bin the healthy record also holds the other tyres' sidelobes and the track.
  The two records differ only by the planted tyre's extra lines, so the difference must peak
  at the oracle's line too.

Run: `cargo build --release` first, then
`.venv/bin/python -m pytest tests/interop/test_tyres_oracle.py`.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

REPO = Path(__file__).resolve().parents[2]
SEED = "77"
FACTOR = 4.0
WHEEL_CLI = "4"  # 1-8 as `synth --defect-wheel` counts: axle 2 right
PLANTED = 3  # the same tyre in the model's 0-based order
SAMPLES_PER_REV = 64
PAD = 8
TOPICS = {
    "floor": "/ride/measured/imu",
    "front": "/ride/measured/bogie_front/imu",
    "rear": "/ride/measured/bogie_rear/imu",
}


def radius_m() -> float:
    text = (REPO / "config" / "mr73.yaml").read_text()
    return float(re.search(r"^\s+radius_m:\s*([0-9.]+)", text, re.M).group(1))


def synth(bin_dir: Path, out: Path, defect: bool) -> Path:
    args = [str(bin_dir / "metro_ride"), "synth", "--speed-kmh", "45", "--duration", "100",
            "--then", "65:150", "--then", "54:100", "--load", "0.6", "--rate", "100",
            "--radius-spread", "0.005", "--seed", SEED, "--bogie-imus", "--out", str(out)]
    if defect:
        args += ["--defect-wheel", WHEEL_CLI, "--defect-factor", str(FACTOR)]
    subprocess.run(args, check=True, capture_output=True)
    return out


def read(bag: Path) -> dict[str, np.ndarray]:
    (path,) = bag.glob("*.mcap")
    speed, imu = [], {k: [] for k in TOPICS}
    by_topic = {v: k for k, v in TOPICS.items()}
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            if channel.topic == "/train/speed":
                speed.append((message.log_time * 1e-9, decoded.data))
            elif channel.topic in by_topic:
                stamp = decoded.header.stamp.sec + decoded.header.stamp.nanosec * 1e-9
                imu[by_topic[channel.topic]].append((stamp, decoded.linear_acceleration.z))
    out = {"speed": np.array(speed)}
    out.update({k: np.array(v) for k, v in imu.items()})
    return out


def distance(speed: np.ndarray, t: np.ndarray) -> np.ndarray:
    ts, v = speed[:, 0], speed[:, 1]
    at_samples = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(ts))])
    k = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    tau = t - ts[k]
    slope = (v[k + 1] - v[k]) / (ts[k + 1] - ts[k])
    return at_samples[k] + v[k] * tau + 0.5 * slope * tau * tau


def order_spectrum(record: dict[str, np.ndarray], site: str, r0: float):
    t, x = record[site][:, 0], record[site][:, 1]
    rho = distance(record["speed"], t) / (2 * np.pi * r0)
    start, end = np.ceil(rho[0]), np.floor(rho[-1])
    grid = np.arange(start, end, 1.0 / SAMPLES_PER_REV)
    y = np.interp(grid, rho, x)
    y -= y.mean()
    n = len(y) * PAD
    complex_spectrum = 2.0 * np.fft.rfft(y, n) / len(y)
    orders = np.fft.rfftfreq(n, 1.0 / SAMPLES_PER_REV)
    return orders, np.abs(complex_spectrum), end - start, complex_spectrum


@pytest.fixture(scope="module")
def runs(bin_dir: Path, tmp_path_factory: pytest.TempPathFactory):
    base = tmp_path_factory.mktemp("tyres")
    defective = synth(bin_dir, base / "defective", True)
    healthy = synth(bin_dir, base / "healthy", False)
    ours = subprocess.run([str(bin_dir / "metro_ride"), "tyres", str(defective), "--json"],
                          check=True, capture_output=True, text=True)
    return read(defective), read(healthy), json.loads(ours.stdout)


def test_the_named_tyre_its_radius_and_size_agree_with_an_independent_order_tracking(runs):
    defective, healthy, ours = runs
    r0 = radius_m()
    spectra = {s: order_spectrum(defective, s, r0) for s in TOPICS}
    orders, _, revolutions, _ = spectra["floor"]
    band = (orders > 2 * 0.97) & (orders < 2 * 1.03)
    power = sum(spectra[s][1][band] ** 2 for s in TOPICS)
    peak = np.flatnonzero(band)[np.argmax(power)]
    e_oracle = orders[peak] / 2 - 1
    resolution = 1.0 / revolutions

    named = ours["worst_tyre"]
    assert named == PLANTED, ours["tyres"][named]["position"]
    assert ours["tyres"][named]["position"] == "axle 2 right"
    e_ours = ours["lines"][ours["tyres"][named]["line"]]["order_offset"]
    assert abs(e_ours - e_oracle) < 0.5 * resolution, (e_ours, e_oracle, resolution)
    assert r0 * abs(e_ours - e_oracle) < 1e-4

    front, rear = spectra["front"][1][peak], spectra["rear"][1][peak]
    assert front > 2 * rear, (front, rear)

    healthy_spectra = {s: order_spectrum(healthy, s, r0) for s in TOPICS}
    ratios = []
    for s in ("floor", "front"):
        x_def, x_ok = spectra[s][3], healthy_spectra[s][3]
        # The records differ only by the planted tyre's extra lines: the difference peaks at
        # the oracle's line.
        extra = np.abs(x_def - x_ok)[band]
        assert abs(int(np.argmax(extra)) - int(np.argmax(power))) <= 1, s
        ratios.append(abs(x_def[peak]) / abs(x_ok[peak]))
    ratio_oracle = float(np.mean(ratios))
    ratio_ours = ours["tyres"][named]["ratio"][1]
    print(f"e ours {e_ours:.6f} oracle {e_oracle:.6f}; ratio ours {ratio_ours:.3f} oracle "
          f"{ratio_oracle:.3f}; front/rear {front / rear:.1f}")
    assert abs(ratio_ours / ratio_oracle - 1) < 0.25, (ratio_ours, ratio_oracle)
