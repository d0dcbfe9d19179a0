"""scipy.optimize.least_squares on centrode's residuals and exact Jacobian: the knee four-bar.

Starts: the 40 best of 4096 random designs, ranked by one parallel batch evaluation
(`objectives`); each is polished by scipy's trust-region reflective method. The best reaches
the optimum `centrode synth problems/knee_fourbar.toml` finds (F = 0.3224, RMS 0.1136 mm).

    python python/examples/least_squares_knee.py
"""

from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

import centrode

ROOT = Path(__file__).resolve().parents[2]
sp = centrode.Problem.load(ROOT / "problems" / "knee_fourbar.toml").synthesis()
lo, hi = sp.bounds
rng = np.random.default_rng(1)
candidates = lo + (hi - lo) * rng.random((4096, len(sp.names)))
starts = candidates[np.argsort(sp.objectives(candidates))[:40]]
runs = [least_squares(sp.residuals, z, jac=sp.jacobian, bounds=(lo, hi), x_scale="jac") for z in starts]
best = min(runs, key=lambda r: sp.objective(r.x))
print(f"scipy least_squares, 40 starts: F = {sp.objective(best.x):.6f}")
print(f"largest constraint value: {sp.constraints(best.x).max():.2e} mm (a penalty, not a bound)")
ours = centrode.synthesize(sp, seed=1)
print(f"centrode.synthesize (auto):   F = {ours.objective:.6f}, RMS {ours.rms_error:.4f} mm")
for name, v in zip(sp.names, best.x):
    print(f"  {name:5} {v:10.4f} mm")
