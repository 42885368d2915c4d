"""The README's two commands, exactly as printed, and every shell script through shellcheck.

The README promises that on a fresh machine one command runs the node with the default config
and one runs all tests. The first is run here as the README prints it, from the repository
root, so the script's own interpreter (its shebang: POSIX ``sh``, dash on Debian) runs it: it
builds the node if needed and must print an evaluation line carrying both the prediction and
the measured window (``--demo`` feeds the synthetic IMU). The second is the command ``.ci/run``
itself runs, so CI running it is its test; here it is checked that ``.ci/run`` runs it exactly
as printed. Runs in the lo-only namespace (conftest.py), where run_node.sh starts the node in
place.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

from procs import Proc

REPO = Path(__file__).resolve().parents[2]


def readme_commands() -> list[str]:
    """The ```sh blocks of the README's "The two commands" section, one command each."""
    text = (REPO / "README.md").read_text()
    section = text.split("## The two commands", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```sh\n(.*?)```", section, flags=re.S)
    return [b.strip() for b in blocks]


def test_the_readme_prints_two_commands():
    assert readme_commands() == ["launch_scripts/run_node.sh --demo", "launch_scripts/test_all.sh"]


def test_ci_runs_the_readme_test_command_as_printed():
    test_command = readme_commands()[1]
    ci = (REPO / ".ci" / "run").read_text()
    run_lines = [ln.strip() for ln in ci.splitlines()
                 if ln.strip().startswith(test_command)]
    assert run_lines, f".ci/run never runs {test_command!r}"
    # Run by its path (its shebang's interpreter), not through `bash x` or `sh x`.
    assert all(shlex.split(ln)[0] == test_command for ln in run_lines), run_lines


def test_the_readme_run_command_prints_predicted_and_measured(domain_id):
    argv = shlex.split(readme_commands()[0])
    # Exactly as printed: by its path from the repository root, so the kernel picks the
    # interpreter from the shebang (the failure this guards against: `sh` choking on a bash-only
    # line in a file it sources).
    with Proc(argv, lifetime=150, cwd=REPO, launcher=list) as p:
        # The build step is a no-op after test_all.sh's build (same profile), but may take a
        # minute on a machine that has not built yet. The first measured window closes 10 s
        # (measured_window_s) after the IMU starts; its line carries "| measured a_w".
        line = p.wait_stdout("| measured a_w", timeout=140)
        p._signal(signal.SIGINT)
        rc = p.wait(timeout=15)
    # "[   12.0 s] speed  33.1 km/h  load 0.60  a_w 0.265 m/s² ... | measured a_w 0.27 m/s² (x1.02 predicted, 10 s window)"
    m = re.search(r"a_w (\d+\.\d+) m/s².*\| measured a_w (\d+\.\d+) m/s² \(x(\d+\.\d+) predicted", line)
    assert m, line
    predicted, measured, ratio = (float(g) for g in m.groups())
    assert predicted > 0 and measured > 0, line
    # The demo's IMU is the model's own synthetic record: measured over predicted near 1 (the
    # 10 s window's sampling spread of a Gaussian rms is well under ±50 %).
    assert 0.5 < ratio < 2.0, line
    assert rc == 0, p.stderr_text()
    assert "Bad substitution" not in p.stderr_text()


def shell_scripts() -> list[Path]:
    """Every tracked file that is a shell script: by extension or by its shebang."""
    listed = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                            check=True).stdout.split()
    scripts = []
    for name in listed:
        path = REPO / name
        if not path.is_file():
            continue
        if name.endswith(".sh"):
            scripts.append(path)
            continue
        with path.open("rb") as f:
            first = f.readline(200)
        if re.match(rb"#!\s*(/usr/bin/env\s+)?(/bin/)?(ba)?sh\b", first):
            scripts.append(path)
    return scripts


def test_every_shell_script_passes_shellcheck():
    if shutil.which("shellcheck") is None:
        if os.environ.get("CI"):
            pytest.fail("shellcheck is missing (.ci/run installs Debian's shellcheck)")
        pytest.skip("shellcheck is not installed (Debian package shellcheck)")
    scripts = shell_scripts()
    names = {p.relative_to(REPO).as_posix() for p in scripts}
    # The set the check must cover at least: a script dropped from it would go unchecked.
    assert {"launch_scripts/run_node.sh", "launch_scripts/build_env.sh",
            "launch_scripts/test_all.sh", ".ci/run"} <= names, names
    r = subprocess.run(["shellcheck", "-x", *[p.relative_to(REPO) for p in scripts]],
                       cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
