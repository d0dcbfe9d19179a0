"""centrode against pylinkage on equal work, in one run (pylinkage is an optional benchmark
dependency: `pip install pylinkage numba`; the tests never need it).

The crank-rocker of problems/crank_rocker.toml (ground 40, crank 10, coupler point P) built in
both, swept over 360 inputs of one degree (pylinkage's `step_fast` reports the inputs 1 to 360
degrees from the initial pose, so centrode is given the same). Both are first checked to give
the same points (and, with kinematics, the same velocities) to 1e-9 mm; then, best of
`--rounds` rounds:

- one linkage: pylinkage `step_fast` (positions) against `Mechanism.analyze` (positions and
  velocities); pylinkage `step_fast_with_kinematics` (positions, velocities, accelerations)
  against `Mechanism.analyze(accelerations=True)`;
- a batch of `--designs` designs (coordinates moved by up to 0.5 mm, the same designs for
  both): pylinkage `simulate_batch` against `Mechanism.paths` on 1 and 2 threads.

    python python/benches/bench_pylinkage.py [--designs 10000] [--rounds 5]
"""

import argparse
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
import pylinkage as pl
from pylinkage.population._batch_sim import simulate_batch

import centrode

ROOT = Path(__file__).resolve().parents[2]
TOL = 1e-9


def best(rounds, f, reps=1):
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(reps):
            f()
        times.append((time.perf_counter() - t) / reps)
    return min(times)


def pylinkage_crank_rocker(x):
    """The crank-rocker with points x = [A, D, B, C, P] (the file's order) in pylinkage."""
    (ax, ay), (dx, dy), (bx, by), (cx, cy), (px, py) = x
    ground_a = pl.Ground(ax, ay, name="A")
    ground_d = pl.Ground(dx, dy, name="D")
    crank = pl.Crank(
        anchor=ground_a,
        radius=math.hypot(bx - ax, by - ay),
        angular_velocity=math.tau / 360,
        initial_angle=math.atan2(by - ay, bx - ax),
        name="B",
    )
    c = pl.RRRDyad(
        anchor1=crank.output,
        anchor2=ground_d,
        distance1=math.hypot(cx - bx, cy - by),
        distance2=math.hypot(cx - dx, cy - dy),
        x=cx,
        y=cy,
        name="C",
    )
    p = pl.FixedDyad(
        anchor1=crank.output,
        anchor2=c,
        distance=math.hypot(px - bx, py - by),
        angle=math.atan2(py - by, px - bx) - math.atan2(cy - by, cx - bx),
        name="P",
    )
    return pl.Linkage([ground_a, ground_d, crank, c, p], name="crank-rocker"), crank


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--designs", type=int, default=10_000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    m = centrode.Problem.load(ROOT / "problems" / "crank_rocker.toml").mechanism()
    assert m.points == ["A", "D", "B", "C", "P"], m.points
    x0 = m.initial_coordinates()
    phi = np.arange(1.0, 361.0, 1.0)
    lk, crank = pylinkage_crank_rocker(x0)

    # The same answers first.
    ours = m.analyze(phi, accelerations=True)
    theirs = lk.step_fast(iterations=360)
    d = np.abs(ours["positions"] - theirs).max()
    assert d <= TOL, f"positions differ by {d}"
    lk.set_input_velocity(crank, omega=1.0)
    pos, vel, acc = lk.step_fast_with_kinematics(iterations=360)
    dv = np.abs(ours["velocities"][:, 2:] - vel[:, 2:]).max()
    da = np.abs(ours["accelerations"][:, 2:] - acc[:, 2:]).max()
    assert dv <= TOL and da <= TOL, f"velocities differ by {dv}, accelerations by {da}"
    print(f"same answers: positions to {d:.1e}, velocities to {dv:.1e}, accelerations to {da:.1e} mm")

    n = 360
    reps = 200
    rows = [
        ("pylinkage step_fast (positions)", best(args.rounds, lambda: lk.step_fast(iterations=n), reps)),
        ("centrode analyze (positions, velocities)", best(args.rounds, lambda: m.analyze(phi), reps)),
        (
            "pylinkage step_fast_with_kinematics",
            best(args.rounds, lambda: lk.step_fast_with_kinematics(iterations=n), reps),
        ),
        (
            "centrode analyze(accelerations=True)",
            best(args.rounds, lambda: m.analyze(phi, accelerations=True), reps),
        ),
    ]
    print(f"\none linkage, {n} steps ({platform.processor() or platform.machine()}, {os.cpu_count()} cores)")
    for what, t in rows:
        print(f"| {what} | {t * 1e6:.1f} us | {t / n * 1e9:.0f} ns per step |")
    print(f"ratio pylinkage / centrode, positions: {rows[0][1] / rows[1][1]:.2f}x; with kinematics: {rows[2][1] / rows[3][1]:.2f}x")

    # A batch of designs: the same coordinates for both.
    rng = np.random.default_rng(1)
    designs = x0 + rng.uniform(-0.5, 0.5, size=(args.designs, *x0.shape))
    designs[:, :2] = x0[:2]  # the pivots stay (pylinkage's constraint vector holds lengths)
    template = lk._solver_data
    constraints, positions = [], []
    for x in designs:
        lkd, _ = pylinkage_crank_rocker(x)
        constraints.append(lkd.get_constraints())
        lkd.compile()
        positions.append(lkd._solver_data.positions.copy())
    constraints = np.array(constraints)
    positions = np.array(positions)
    theirs = simulate_batch(template, constraints, positions, n)
    ours = m.paths(designs, phi, threads=1)
    ok = np.isfinite(theirs).all(axis=(2, 3)) & ours["assembled"]
    d = np.abs(np.where(ok[..., None, None], ours["positions"] - theirs, 0.0)).max()
    assert d <= 1e-6, f"batch positions differ by {d}"
    print(f"\nbatch of {args.designs} designs x {n} steps (same points to {d:.1e} mm where both assemble, "
          f"{ok.mean() * 100:.1f} % of design-steps)")
    t_pl = best(args.rounds, lambda: simulate_batch(template, constraints, positions, n))
    t1 = best(args.rounds, lambda: m.paths(designs, phi, threads=1))
    t2 = best(args.rounds, lambda: m.paths(designs, phi, threads=2))
    print(f"| pylinkage simulate_batch | {t_pl:.3f} s |")
    print(f"| centrode paths, 1 thread | {t1:.3f} s ({t_pl / t1:.2f}x faster) |")
    print(f"| centrode paths, 2 threads | {t2:.3f} s ({t_pl / t2:.2f}x faster; {t1 / t2:.2f}x over 1 thread) |")


if __name__ == "__main__":
    main()
