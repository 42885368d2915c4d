"""Our EN 12299 meter (`metro_ride meter-csv --en12299`) against phonometry's Wd and Wb.

The oracle weights the whole record in the frequency domain with the exact analog ISO 8041-1
response (`phonometry.vibration.human_vibration.apply_weighting`, its own parameter table:
Wd f3 = f4 = 2 Hz, Q4 = 0.63; Wb f3 = f4 = 16 Hz, Q4 = 0.55, f5 = 2.5, Q5 = 0.9, f6 = 4,
Q6 = 0.95, K = 1.024), then takes EN 12299's values with numpy, not with ours:
* C_C at each whole second e: the rms of the weighted samples with stamps in [e - 5, e)
  (docs/en12299.md: blocks of 1 s from the run's first stamp, a reading at each block's end);
* the mean comfort's 5 s values: the readings at e = 5, 10, ...; a zone is 60 of them;
  a_P95 = numpy.percentile(values, 95) (its default, linear interpolation: the definition ours
  states); N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2).

Signals are periodic in the record (random amplitudes and phases on every bin k/T of the
guaranteed band), so the oracle's circular weighting is the exact steady state; ours starts
from rest (gravity seeded), so the compared readings start after SETTLE_S and the compared zone
is the second one (300-600 s), far from the start-up.

Phase. Our biquads match the analog magnitude (docs/meter.md); their phase leads the analog
response by about one sample (their fitted numerators answer at the sample itself, where the
analog cascade, of relative degree 2 in its low pass, starts from zero). On 100 s windows that
is nothing; on 5 s values it moves a sample's square from one window to the next: aligning the
oracle one sample earlier takes the worst deviation of a reading from 2.0e-3 to 1.7e-4 at 1 kHz
and from 7.7e-3 to 2.0e-3 at 200 Hz (this record; shifts of 0, 2 or more samples do worse). So
the oracle is compared one sample earlier, with tolerances, relative on rms values: 3e-4 at
1 kHz (the energy metrics' 1e-4 of test_meter_oracle.py plus the phase's residual beyond a pure
delay, measured 1.7e-4) and the design bound 2e-2 at 200 Hz.

Run: `cargo build --release` first, then
`.venv/bin/python -m pytest tests/interop/test_en12299_oracle.py`.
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

G = 9.80665
RECORD_S = 620.0
SETTLE_S = 60.0
TOL = {1000.0: 3e-4, 200.0: 2e-2}
# Our digital weighting's lead on the analog one, samples (see the top).
LEAD_SAMPLES = 1
AXES = ("longitudinal", "lateral", "vertical")
WEIGHTING = {"longitudinal": "Wd", "lateral": "Wd", "vertical": "Wb"}


def periodic(n: int, fs: float, rms: float, rng: np.random.Generator) -> np.ndarray:
    """Random amplitudes and phases on every bin from 0.5 Hz to min(80 Hz, 0.8 Nyquist)."""
    k = np.arange(int(np.ceil(0.5 * RECORD_S)), int(min(80.0, 0.4 * fs) * RECORD_S) + 1)
    a = rng.rayleigh(1.0, len(k))
    a *= rms / np.sqrt(np.sum(a**2) / 2)
    spectrum = np.zeros(n // 2 + 1, complex)
    spectrum[k] = n / 2 * a * np.exp(1j * (rng.uniform(0, 2 * np.pi, len(k)) - np.pi / 2))
    return np.fft.irfft(spectrum, n)


@pytest.mark.parametrize("fs", [1000.0, 200.0])
def test_en12299_against_phonometry(bin_dir: Path, tmp_path: Path, fs: float) -> None:
    rng = np.random.default_rng(12299)
    n = int(RECORD_S * fs)
    t = np.arange(n) / fs
    sig = {
        "longitudinal": periodic(n, fs, 0.2, rng),
        "lateral": periodic(n, fs, 0.3, rng),
        "vertical": periodic(n, fs, 0.5, rng),
    }
    csv = tmp_path / "xyz.csv"
    table = np.column_stack([t, sig["longitudinal"], sig["lateral"] + 0.1, sig["vertical"] + G])
    header = "stamp_s,longitudinal_m_per_s2,lateral_m_per_s2,vertical_m_per_s2"
    np.savetxt(csv, table, fmt="%.17g", delimiter=",", header=header, comments="")
    out = subprocess.run(
        [str(bin_dir / "metro_ride"), "meter-csv", "--en12299", str(csv)],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    report = json.loads(out.stdout)
    assert report["rate_hz"] == pytest.approx(fs, rel=1e-9)
    per_second = int(fs)

    # The oracle's weighted squares, summed per 1 s block of stamps.
    blocks = {}
    for axis in AXES:
        aw = np.roll(hv.apply_weighting(sig[axis], fs, WEIGHTING[axis]), -LEAD_SAMPLES)
        blocks[axis] = (aw**2).reshape(-1, per_second).sum(axis=1)

    def oracle_cc(axis: str, end: int) -> float:
        return float(np.sqrt(blocks[axis][end - 5 : end].sum() / (5 * per_second)))

    tol = TOL[fs]
    readings = report["continuous"]
    # An N s record from 0 closes N - 1 blocks: N - 5 readings, ending at 5 .. N - 1 s.
    assert len(readings) == int(RECORD_S) - 5
    worst = 0.0
    for r in readings:
        end = round(r["end_stamp_s"])
        assert r["end_stamp_s"] == end
        if end < SETTLE_S:
            continue
        for axis in AXES:
            ours = r["c_c_m_per_s2"][axis]
            ref = oracle_cc(axis, end)
            worst = max(worst, abs(ours / ref - 1))
            assert ours == pytest.approx(ref, rel=tol), (axis, end)
    print(f"{fs} Hz: C_C worst relative deviation {worst:.2e} (tolerance {tol:.0e})")

    zones = report["zones"]
    assert len(zones) == 2
    zone = zones[1]
    assert (zone["start_stamp_s"], zone["end_stamp_s"]) == (300.0, 600.0)
    p95 = {}
    for axis in AXES:
        values = [oracle_cc(axis, end) for end in range(305, 601, 5)]
        assert len(values) == 60
        p95[axis] = float(np.percentile(values, 95))
        assert zone["p95_m_per_s2"][axis] == pytest.approx(p95[axis], rel=tol), axis
    n_mv = 6 * np.sqrt(sum(v**2 for v in p95.values()))
    ours = zone["mean_comfort"]
    assert ours["n_mv"] == pytest.approx(n_mv, rel=tol)
    words = ["very_comfortable", "comfortable", "medium", "medium", "uncomfortable"]
    assert ours["scale"] == (words[int(n_mv)] if n_mv < 5 else "very_uncomfortable")
    assert zone["n_mv_lower_bound"] is None
    print(f"{fs} Hz: N_MV ours {ours['n_mv']:.5f}, oracle {n_mv:.5f}")
