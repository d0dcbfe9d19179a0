"""The examples a user would run, run: scipy's least squares on centrode's residuals and
Jacobian reaching centrode's optimum, and scipy's differential evolution on the batch."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
ROOT = Path(__file__).resolve().parents[2]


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
    m = re.search(r"F = ([0-9.]+) after ([0-9]+) evaluations", out)
    assert m, out
    f, evaluations = float(m.group(1)), int(m.group(2))
    nfev = int(re.search(r"scipy's nfev ([0-9]+);", out).group(1))
    x = np.array([float(v) for v in re.search(r"x = (.*)", out).group(1).split()])
    # Every evaluation went through the batch (scipy's nfev counts the vectorized calls, each
    # a population of popsize 30 x 8 variables), and the printed F is centrode's objective at
    # the printed design, below the file's own design's.
    assert nfev > 0 and evaluations == nfev * 30 * 8
    import centrode

    sp = centrode.Problem.load(ROOT / "problems" / "knee_fourbar.toml").synthesis()
    assert x.shape == (8,)
    assert abs(sp.objective(x) - f) <= 5e-7, (sp.objective(x), f)
    assert f < sp.objective(sp.x0)


def test_the_snippets_of_docs_python_md_run_as_written():
    # Every ```python block of docs/python.md, in order, in one namespace, from the
    # repository's root (the paths they use are relative to it): the docs cannot drift from
    # the package.
    import os

    docs = (ROOT / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", docs, flags=re.S)
    assert len(blocks) >= 3
    namespace = {}
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for k, block in enumerate(blocks):
            exec(compile(block, f"docs/python.md block {k + 1}", "exec"), namespace)
    finally:
        os.chdir(cwd)
    assert namespace["r"].nfev > 0 and namespace["a"]["positions"].shape[0] == 121
