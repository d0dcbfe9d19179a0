"""The cost of `Mechanism.analyze` from Python: the crank-rocker over 360 inputs of one degree,
positions and velocities, then with the coupler's centre; best of 7 rounds of 2000 calls.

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


if __name__ == "__main__":
    main()
