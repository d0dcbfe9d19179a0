"""The examples a user would run, run: scipy's least squares on centrode's residuals and
Jacobian reaching centrode's optimum, and scipy's differential evolution on the batch."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name):
    done = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_least_squares_reaches_centrodes_optimum():
    pytest.importorskip("scipy")
    out = run("least_squares_knee.py")
    scipy_f = float(re.search(r"scipy least_squares, 40 starts: F = ([0-9.]+)", out).group(1))
    ours = float(re.search(r"centrode.synthesize \(auto\): +F = ([0-9.]+)", out).group(1))
    assert abs(scipy_f - ours) <= 1e-3 * ours, out


def test_differential_evolution_runs_on_the_batch():
    pytest.importorskip("scipy")
    out = run("differential_evolution.py")
    assert re.search(r"F = [0-9.]+ after [0-9]+ evaluations", out), out
