"""Our ISO 2631-1 / ISO 8041-1 meter (`metro_ride meter-csv`) against an independent oracle.

The oracle is `phonometry.vibration.human_vibration`: it weights a whole record in the
frequency domain with the exact analog ISO 8041-1 response (no discretisation, no causality),
and computes the weighted rms, running rms (linear and exponential), MTVV, VDV, MSDV and crest
factor from the weighted signal. Ours runs causal biquads at the sample rate, on the vertical
acceleration with gravity and on roll rates it differentiates itself.

Signals are periodic in the record (sinusoids at bin frequencies k/T), so the oracle's circular
weighting is the exact steady state; the first `SETTLE_S` seconds are a separate window in ours
and cut from the oracle's, which removes our filters' start-up.

Tolerances, relative (docs/meter.md, "Oracle"):
* energy metrics (weighted rms, MTVV, VDV, MSDV): the design's gain bound against |W(f)| is
  1e-5 at 1 kHz and 2e-2 below; a broadband signal also weighs the fit's residual between the
  one-third-octave centres the bound is stated at, so 10x at 1 kHz (1e-4) and the bound itself
  at 200 Hz, where it is already 40x the measured deviation.
* crest factor: both peaks are of sampled signals, and the slight phase difference between the
  digital and the analog weighting moves the sampled peak by up to 1 - cos(pi*f/fs) for the
  peak's frequency content; with the weighted content up to ~16 Hz: 1.3e-3 at 1 kHz, 3.1e-2 at
  200 Hz; allowed 2e-3 and 4e-2.

What phonometry cannot do: it takes a complete, uniformly sampled record, so jitter, drops,
gaps, out-of-order stamps and rate changes are checked by tests/meter.rs only; its weighting is
non-causal, so it is a reference, never a live meter.

Run: `cargo build --release` first (the `bin_dir` fixture finds `metro_ride`), then
`.venv/bin/python -m pytest tests/interop/test_meter_oracle.py`. phonometry is installed by
.ci/run from requirements-no-deps.txt (its wheel declares Python >= 3.13; the functions used
here run on the machine's 3.11 with numpy and scipy from requirements.txt).
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

try:
    from phonometry.vibration import human_vibration as hv
except ImportError:
    # Under CI (.ci/run installs it) a missing oracle is a failure, never a silent skip.
    if os.environ.get("CI"):
        raise
    pytest.skip(
        "phonometry missing: .venv/bin/pip install --no-deps --ignore-requires-python "
        "-r tests/interop/requirements-no-deps.txt",
        allow_module_level=True,
    )

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

G = 9.81
RECORD_S = 160.0
SETTLE_S = 60.0

ENERGY_TOL = {1000.0: 1e-4, 200.0: 2e-2}
CREST_TOL = {1000.0: 2e-3, 200.0: 4e-2}


def bins(fs: float) -> np.ndarray:
    """Bin indices k (f = k/T) from 0.5 Hz to min(80 Hz, 0.8 Nyquist), the guaranteed band."""
    top = min(80.0, 0.8 * fs / 2)
    return np.arange(int(np.ceil(0.5 * RECORD_S)), int(top * RECORD_S) + 1)


def periodic(n: int, k: np.ndarray, amp: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """sum_k amp*sin(2 pi k t/T + phase) on n samples of the record, by an inverse FFT."""
    spectrum = np.zeros(n // 2 + 1, complex)
    spectrum[k] = n / 2 * amp * np.exp(1j * (phase - np.pi / 2))
    return np.fft.irfft(spectrum, n)


def broadband(fs: float, seed: int) -> dict[str, np.ndarray]:
    """Vertical (0.6 m/s^2 rms) and roll acceleration (0.3 rad/s^2 rms), random amplitudes and
    phases on every bin of the band; the roll rate is the analytic integral plus a gyro bias."""
    rng = np.random.default_rng(seed)
    n = int(RECORD_S * fs)
    k = bins(fs)
    f = k / RECORD_S

    def draw(rms: float) -> tuple[np.ndarray, np.ndarray]:
        a = rng.rayleigh(1.0, len(k))
        return a * rms / np.sqrt(np.sum(a**2) / 2), rng.uniform(0, 2 * np.pi, len(k))

    (az, pz), (ar, pr) = draw(0.6), draw(0.3)
    return {
        "t": np.arange(n) / fs,
        "vertical": periodic(n, k, az, pz),
        "roll_acc": periodic(n, k, ar, pr),
        "roll_rate": periodic(n, k, ar / (2 * np.pi * f), pr - np.pi / 2) + 0.01,
    }


def run_meter(
    bin_dir: Path, tmp_path: Path, sig: dict[str, np.ndarray], lines_hz: list[float] = ()
) -> dict:
    csv = tmp_path / "samples.csv"
    pitch = np.zeros_like(sig["t"])
    table = np.column_stack([sig["t"], G + sig["vertical"], sig["roll_rate"], pitch])
    header = "stamp_s,vertical_m_per_s2,roll_rate_rad_per_s,pitch_rate_rad_per_s"
    np.savetxt(csv, table, fmt="%.17g", delimiter=",", header=header, comments="")
    cmd = [str(bin_dir / "metro_ride"), "meter-csv", str(csv), "--settle-s", str(SETTLE_S)]
    if lines_hz:
        cmd += ["--lines-hz", ",".join(str(f) for f in lines_hz)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=120)
    return json.loads(out.stdout)["window"]


def oracle(x: np.ndarray, fs: float, weighting: str, sickness: bool) -> dict[str, float]:
    i0 = int(SETTLE_S * fs)
    aw = hv.apply_weighting(x, fs, weighting)
    ref = {
        "weighted_rms": float(np.sqrt(np.mean(aw[i0:] ** 2))),
        "vdv": hv.vibration_dose_value(aw[i0:], fs),
        # The running rms over the whole record, its maximum in the window: ours carries the
        # settling window's last second into the measured one in the same way.
        "mtvv": float(np.max(hv.running_rms(aw, fs)[i0:])),
        "mtvv_exponential": float(np.max(hv.running_rms(aw, fs, method="exponential")[i0:])),
        "crest_factor": hv.crest_factor(aw[i0:]),
    }
    if sickness:
        ref["msdv"] = hv.motion_sickness_dose_value(hv.apply_weighting(x, fs, "Wf")[i0:], fs)
    return ref


@pytest.mark.parametrize("fs", [1000.0, 200.0])
def test_broadband_metrics_agree_with_phonometry(bin_dir: Path, tmp_path: Path, fs: float):
    sig = broadband(fs, seed=19)
    window = run_meter(bin_dir, tmp_path, sig)
    n = int((RECORD_S - SETTLE_S) * fs)
    for axis, x, weighting in [
        ("vertical", sig["vertical"], "Wk"),
        ("roll", sig["roll_acc"], "We"),
    ]:
        ours = window[axis]["metrics"]
        assert ours["sample_count"] == n
        # A sum of n periods: rounding of n*eps, 2e-11 for 1e5 samples.
        assert ours["duration_s"] == pytest.approx(RECORD_S - SETTLE_S, rel=1e-10)
        for name, expected in oracle(x, fs, weighting, axis == "vertical").items():
            tol = CREST_TOL[fs] if name == "crest_factor" else ENERGY_TOL[fs]
            got = ours[name]
            assert abs(got / expected - 1) <= tol, f"{axis} {name} at {fs} Hz: {got} vs {expected}"
    # The pitch rate was a constant 0: measured, and its weighted rms is 0.
    assert window["pitch"]["metrics"]["weighted_rms"] == 0.0


def test_line_mean_squares_agree_with_the_weighted_sinusoids(bin_dir: Path, tmp_path: Path):
    """Two vertical sinusoids on bins of the measured window (whole periods there): the line
    probes read (|W(f)| A)^2/2 of each, |W| from phonometry, to the gain bound (1e-5 at 1 kHz,
    2e-5 in mean square) plus the other line's leakage, zero on whole periods: 1e-4."""
    fs = 1000.0
    n = int(RECORD_S * fs)
    t = np.arange(n) / fs
    lines = {7.3: 0.5, 21.7: 0.2}
    x = sum(a * np.sin(2 * np.pi * f * t) for f, a in lines.items())
    sig = {"t": t, "vertical": x, "roll_acc": 0 * t, "roll_rate": 0 * t}
    window = run_meter(bin_dir, tmp_path, sig, list(lines))
    got = {ln["freq_hz"]: ln["mean_square"] for ln in window["vertical"]["lines"]}
    for f, a in lines.items():
        expected = (hv.weighting_factors("Wk", [f])[0] * a) ** 2 / 2
        assert abs(got[f] / expected - 1) <= 1e-4, f"{f} Hz: {got[f]} vs {expected}"
