"""Exact solutions as starts: path_case3 (18 points, equal 20 deg crank steps from a free
start) seeded from the four-bars through five of its points at their crank rotations.

For each subset of five targets, `centrode exact` gives every four-bar through them at their
rotations; each defect-free one inside the problem's bounds is written as the start design
of path_case3 (its offset the crank's angle at the first target) and polished by
Levenberg-Marquardt alone (`--optimizer lm --starts 1`). Run from the repository root after
`cargo build --release`:

    python3 docs/exact_starts.py
"""
import json
import math
import re
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CENTRODE = ROOT / "target" / "release" / "centrode"
BASE = (ROOT / "problems" / "path_case3.toml").read_text()
DATA = ROOT / "problems" / "data" / "path_case3_points.csv"
POINTS = [
    tuple(map(float, line.split(",")))
    for line in DATA.read_text().splitlines()
    if line.strip() and not line.startswith(("#", "x"))
]
SUBSETS = [
    [0, 4, 8, 12, 16],
    [1, 5, 9, 13, 17],
    [0, 3, 7, 11, 14],
    [2, 6, 10, 13, 17],
    [0, 4, 9, 13, 17],
    [3, 7, 10, 14, 17],
]


def run(*args):
    r = subprocess.run([str(CENTRODE), *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def main():
    mechanism = BASE[BASE.index("[points]"):BASE.index("[synthesis]")]
    total, best = 0, math.inf
    print("| targets (from 1) | real cranks | four-bars | defect-free | in bounds | LM from each: objective (evaluations) |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n, idx in enumerate(SUBSETS):
            rows = ",\n".join(f"  [{POINTS[i][0]}, {POINTS[i][1]}, {20.0 * i}]" for i in idx)
            sub = tmp / f"sub{n}.toml"
            sub.write_text(
                f'title = "five targets of path_case3"\n{mechanism}[synthesis]\n'
                'free = ["A", "B", "P1", "P2", "C"]\nbounds = [-50.0, 50.0]\n\n'
                '[[synthesis.target]]\nkind = "path"\npoint = "C"\ntiming = "prescribed"\n'
                f'columns = ["x", "y", "crank_deg"]\npoints = [\n{rows}\n]\n'
            )
            rc, _, err = run("exact", sub, "--out", tmp / f"exact{n}")
            assert rc == 0, err
            found = json.loads((tmp / f"exact{n}" / "solutions.json").read_text())
            free = [s for s in found["solutions"] if s["defect_free"]]
            results, inside = [], 0
            for k, s in enumerate(free):
                a, d, b, c = s["A"], s["D"], s["B"], s["C"]
                if max(abs(v) for v in a + d + b + c) > 50.0:
                    continue
                inside += 1
                p = POINTS[idx[0]]
                theta1 = (math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) - 20.0 * idx[0]) % 360.0
                points = (
                    f"[points]\nA  = {{ x = {a[0]}, y = {a[1]}, fixed = true }}\n"
                    f"B  = {{ x = {d[0]}, y = {d[1]}, fixed = true }}\n"
                    f"P1 = {{ x = {b[0]}, y = {b[1]} }}\nP2 = {{ x = {c[0]}, y = {c[1]} }}\n"
                    f"C  = {{ x = {p[0]}, y = {p[1]} }}\n\n"
                )
                start = BASE.replace(BASE[BASE.index("[points]"):BASE.index("[bodies]")], points)
                start = start.replace(
                    "offset_bounds = [0.0, 360.0]", f"offset = {theta1}\noffset_bounds = [0.0, 360.0]"
                ).replace('file = "data/', f'file = "{ROOT}/problems/data/')
                f = tmp / f"start{n}_{k}.toml"
                f.write_text(start)
                rc, out, err = run("synth", f, "--optimizer", "lm", "--starts", "1", "--quiet", "--out", tmp / f"lm{n}_{k}")
                assert rc == 0, err
                m = re.search(r"objective ([0-9.e+-]+) after (\d+) evaluations", out)
                value, evals = float(m.group(1)), int(m.group(2))
                total += evals
                best = min(best, value)
                results.append(f"{value:.6e} ({evals})")
            print(
                f"| {', '.join(str(i + 1) for i in idx)} | {found['real_cranks']} | {found['four_bars']} "
                f"| {len(free)} | {inside} | {', '.join(results) or '-'} |"
            )
    print(f"\nLM evaluations from every start: {total}; best objective {best:.6e}")
    rc, out, _ = run("synth", ROOT / "problems" / "path_case3.toml", "--quiet", "--out", Path(tempfile.mkdtemp()))
    print("auto on path_case3 (seed 1):", re.search(r"objective .*? in [0-9.]+ s", out).group(0))


if __name__ == "__main__":
    main()
