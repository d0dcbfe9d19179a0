"""The cost of calling centrode from Python, measured against the Rust it calls, in one run:

- the overhead of one `objective(z)` call beyond the Rust evaluation: a Python loop of single
  calls against the same evaluation inside one batch call on one thread (the batch adds no
  Python per candidate);
- the batch `objectives(Z)` of 1024 candidates on 1 and 2 threads, against `centrode bench`'s
  batch rows for the same problem and candidates' kind (run in the same session).

    python python/benches/bench_python.py [--problem knee_fourbar] [--rounds 5]
"""

import argparse
import os
import re
import subprocess
import time
from pathlib import Path

import numpy as np

import centrode

ROOT = Path(__file__).resolve().parents[2]


def best_of(rounds, f):
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--problem", default="knee_fourbar")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    sp = centrode.Problem.load(ROOT / "problems" / f"{args.problem}.toml").synthesis()
    z = sp.x0
    n = 20000
    same = np.tile(z, (n, 1))
    single = best_of(args.rounds, lambda: [sp.objective(z) for _ in range(n)]) / n
    batch_same = best_of(args.rounds, lambda: sp.objectives(same, threads=1)) / n
    print(f"{args.problem}: objective(z) from Python {single * 1e6:.2f} us per call, "
          f"the same evaluation in a batch {batch_same * 1e6:.2f} us: overhead {(single - batch_same) * 1e6:.2f} us")
    # The 1024 candidates `centrode bench` evaluates (2 % of each range around the design).
    Z = sp.perturbed_designs(1024, 0.02, 0x2545F4914F6CDD1D)
    t1 = best_of(args.rounds, lambda: sp.objectives(Z, threads=1)) / 1024
    t2 = best_of(args.rounds, lambda: sp.objectives(Z, threads=2)) / 1024
    print(f"objectives(Z), 1024 candidates: 1 thread {t1 * 1e6:.2f} us, 2 threads {t2 * 1e6:.2f} us per candidate "
          f"(speed-up {t1 / t2:.2f}x)")
    binary = Path(os.environ.get("CENTRODE_BIN", ROOT / "target" / "release" / "centrode"))
    if binary.exists():
        out = subprocess.run([str(binary), "bench", "--seconds", "0.5", "--problems", str(ROOT / "problems")],
                             capture_output=True, text=True, check=True).stdout
        for threads in (1, 2):
            m = re.search(rf"batch of 1024 candidates, {args.problem}, {threads} thread\(s\) \| ([0-9.]+) us", out)
            if m:
                rust = float(m.group(1))
                py = (t1 if threads == 1 else t2) * 1e6
                print(f"  centrode bench, {threads} thread(s): {rust:.2f} us per candidate; Python batch at {py / rust:.2f}x of it")


if __name__ == "__main__":
    main()
