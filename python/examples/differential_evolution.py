"""A derivative-free optimizer from another package, scipy's differential evolution, driven
by centrode's parallel batch evaluation: each generation is one `objectives(Z)` call, which
evaluates the candidates on every core with the GIL released.

    python python/examples/differential_evolution.py
"""

import time
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution

import centrode

ROOT = Path(__file__).resolve().parents[2]
sp = centrode.Problem.load(ROOT / "problems" / "knee_fourbar.toml").synthesis()
lo, hi = sp.bounds
evaluations = 0


def batch(zt):
    # scipy passes the population as columns.
    global evaluations
    evaluations += zt.shape[1]
    return sp.objectives(np.ascontiguousarray(zt.T))


start = time.perf_counter()
r = differential_evolution(
    batch,
    list(zip(lo, hi)),
    vectorized=True,
    updating="deferred",
    popsize=30,
    maxiter=400,
    tol=1e-10,
    seed=1,
    polish=False,
)
seconds = time.perf_counter() - start
print(f"scipy differential_evolution: F = {r.fun:.6f} after {evaluations} evaluations in {seconds:.1f} s")
print(f"  ({evaluations / seconds:.0f} evaluations per second through objectives(Z))")
print(f"  scipy's nfev {r.nfev}; x = {' '.join(f'{v:.17g}' for v in r.x)}")
