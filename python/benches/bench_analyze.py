"""The cost of `Mechanism.analyze` from Python: the crank-rocker over 360 inputs of one degree,
positions and velocities, then with the coupler's centre; best of 7 rounds of 2000 calls. Then
10 000 designs around it over the same inputs by one `paths` call on 1 and 2 threads (best of
3).

    python python/benches/bench_analyze.py
"""

import time
from pathlib import Path

import numpy as np

import centrode

ROOT = Path(__file__).resolve().parents[2]


def best(f, rounds=7, reps=2000):
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(reps):
            f()
        times.append((time.perf_counter() - t) / reps)
    return min(times)


def main():
    m = centrode.Problem.load(ROOT / "problems" / "crank_rocker.toml").mechanism()
    phi = np.arange(0.0, 360.0, 1.0)
    plain = best(lambda: m.analyze(phi))
    centre = best(lambda: m.analyze(phi, centres=[("coupler", "ground")]))
    for what, t in [("positions and velocities", plain), ("with the coupler's centre", centre)]:
        print(f"{what}: {t * 1e6:.1f} us per call ({t / 360 * 1e9:.0f} ns per input)")
    rng = np.random.default_rng(1)
    x0 = m.initial_coordinates()
    designs = x0 + rng.uniform(-0.5, 0.5, size=(10_000, *x0.shape))
    for threads in (1, 2):
        t = best(lambda: m.paths(designs, phi, threads=threads), rounds=3, reps=1)
        print(f"10 000 designs by paths on {threads} thread(s): {t:.3f} s ({t / 3.6e6 * 1e9:.0f} ns per design-input)")


if __name__ == "__main__":
    main()
