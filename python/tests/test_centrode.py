"""The Python package against the Rust library and the command line: every function, the
exceptions, shapes and dtypes, bit-for-bit agreement with the program's results, the gradient
against finite differences, the batch against single calls, and Ctrl-C."""

import csv
import json
import os
import signal
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import centrode

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"
BINARY = Path(os.environ.get("CENTRODE_BIN", ROOT / "target" / "release" / "centrode"))


def program(*args):
    done = subprocess.run([str(BINARY), *args], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.fixture(scope="module")
def knee():
    return centrode.Problem.load(PROBLEMS / "knee_fourbar.toml")


def test_problem_loads_from_a_path_and_from_text(knee):
    assert knee.title.startswith("Knee four-bar")
    assert knee.units == "mm"
    text = (PROBLEMS / "crank_rocker.toml").read_text()
    p = centrode.Problem.from_toml(text, PROBLEMS / "crank_rocker.toml")
    assert p.mechanism().points == ["A", "D", "B", "C", "P"]
    assert p.mechanism().bodies == ["ground", "crank", "coupler", "rocker"]


def test_errors_carry_the_messages_of_the_command_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((PROBLEMS / "crank_rocker.toml").read_text().replace('"B", "C", "P"]', '"B", "C", "Q"]'))
    with pytest.raises(centrode.CentrodeError) as e:
        centrode.Problem.load(bad).mechanism()
    done = subprocess.run([str(BINARY), "check", str(bad)], capture_output=True, text=True)
    assert done.returncode != 0
    message = str(e.value)
    assert "bad.toml" in message and "[bodies].coupler" in message and '"Q"' in message
    assert message.splitlines()[0] in done.stderr
    assert issubclass(centrode.CentrodeError, ValueError)
    with pytest.raises(FileNotFoundError, match="missing.toml") as missing:
        centrode.Problem.load(tmp_path / "missing.toml")
    assert missing.value.filename == str(tmp_path / "missing.toml")
    with pytest.raises(centrode.CentrodeError, match=r"crank_rocker.toml: \[synthesis\]: the file has no \[synthesis\] section$"):
        centrode.Problem.load(PROBLEMS / "crank_rocker.toml").synthesis()


def test_an_error_is_cut_as_the_command_line_cuts_it(tmp_path):
    bad = tmp_path / "long.toml"
    long = "Q" * 100_000
    bad.write_text((PROBLEMS / "crank_rocker.toml").read_text().replace('"B", "C", "P"]', f'"B", "C", "{long}"]'))
    with pytest.raises(centrode.CentrodeError) as e:
        centrode.Problem.load(bad)
    message = str(e.value)
    assert "more characters)" in message and len(message) < 2_000
    done = subprocess.run([str(BINARY), "check", str(bad)], capture_output=True, text=True)
    assert done.returncode != 0
    assert done.stderr.strip() == "error: " + message


def test_analysis_arrays_have_their_shapes_and_match_the_program_bit_for_bit(tmp_path):
    p = centrode.Problem.load(PROBLEMS / "crank_rocker.toml")
    a = p.analyze()
    n = len(a["phi_deg"])
    assert a["phi_deg"].dtype == np.float64 and a["phi_deg"].shape == (n,)
    assert a["positions"].shape == (n, 5, 2) and a["positions"].dtype == np.float64
    assert a["velocities"].shape == (n, 5, 2)
    assert a["residual"].shape == (n,)
    assert a["assembled"].dtype == np.bool_ and a["assembled"].all()
    assert a["centres"].shape == (n, 1, 2)
    assert a["centre_names"] == ["coupler relative to ground"]
    program("analyze", str(PROBLEMS / "crank_rocker.toml"), "--out", str(tmp_path), "--velocities")
    with open(tmp_path / "analysis.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    names = a["point_names"]
    for k, row in enumerate(rows):
        assert float(row["phi_deg"]) == a["phi_deg"][k]
        for name in ["B", "C", "P"]:
            i = names.index(name)
            assert float(row[f"{name}_x"]) == a["positions"][k, i, 0]
            assert float(row[f"{name}_vy"]) == a["velocities"][k, i, 1]
        if row["icr_coupler_ground_x"]:
            assert float(row["icr_coupler_ground_x"]) == a["centres"][k, 0, 0]
        assert row["other_mode"] == ("true" if a["other_mode"][k] else "false")


def test_the_other_assembly_mode_is_flagged_as_the_program_flags_it(tmp_path):
    # A Grashof four-bar driven by its rocking side link: off its branch (-58 to 31 deg) the
    # dyad B-C-D closes in its other mode where |c - r| < |B - D| < c + r.
    points = {"A": (0.0, 0.0, True), "D": (4.0, 0.0, True), "B": (0.0, 3.0), "C": (4.0, 2.0)}
    bodies = {"ground": ["A", "D"], "crank": ["A", "B"], "coupler": ["B", "C"], "rocker": ["D", "C"]}
    m = centrode.Mechanism.from_dicts(points, bodies, {"body": "crank", "relative_to": "ground"})
    a = m.analyze(np.arange(-180.0, 181.0, 1.0))
    t = np.radians(90.0 + a["phi_deg"])
    bd = np.hypot(3.0 * np.cos(t) - 4.0, 3.0 * np.sin(t))
    c, r = np.sqrt(17.0), 2.0
    clear = (np.abs(bd - (c - r)) > 0.05) & (np.abs(bd - (c + r)) > 0.05)
    closes = (bd > c - r) & (bd < c + r)
    assert a["other_mode"].dtype == np.bool_
    assert clear.sum() >= 340
    np.testing.assert_array_equal(a["other_mode"][clear], (closes & ~a["assembled"])[clear])
    assert a["other_mode"].sum() >= 85 and not (a["other_mode"] & a["assembled"]).any()


def test_accelerations_and_centres_at_infinity():
    p = centrode.Problem.load(PROBLEMS / "hoeken.toml")
    m = p.mechanism()
    a = m.analyze(np.array([0.0, 90.0, 180.0]), centres=[("coupler", "ground")], accelerations=True)
    assert a["accelerations"].shape == (3, 5, 2)
    # At 0 deg the coupler's centre is at infinity (crank and rocker parallel).
    assert np.isinf(a["centres"][0, 0]).any()
    # The crank pin turns at unit rate about A: x'' = -(x_P1 - x_A).
    i, o = m.points.index("P1"), m.points.index("A")
    np.testing.assert_allclose(
        a["accelerations"][:, i], -(a["positions"][:, i] - a["positions"][:, o]), rtol=0, atol=1e-12
    )


def test_a_mechanism_from_dicts_matches_its_file():
    m = centrode.Mechanism.from_dicts(
        points={"A": (0.0, 0.0, True), "D": (40.0, 0.0, True), "B": (0.0, 10.0), "C": (35.0, 30.0), "P": (20.0, 35.0)},
        bodies={"ground": ["A", "D"], "crank": ["A", "B"], "coupler": ["B", "C", "P"], "rocker": ["D", "C"]},
        driver={"body": "crank", "relative_to": "ground"},
    )
    f = centrode.Problem.load(PROBLEMS / "crank_rocker.toml").mechanism()
    phi = np.arange(0.0, 361.0, 5.0)
    a, b = m.analyze(phi), f.analyze(phi)
    assert np.array_equal(a["positions"], b["positions"])
    with pytest.raises(centrode.CentrodeError, match="unknown point"):
        centrode.Mechanism.from_dicts({"A": (0, 0, 1)}, {"g": ["A", "Z"]}, {"segment": ["A", "Z"]})
    with pytest.raises(centrode.CentrodeError, match="driver"):
        centrode.Mechanism.from_dicts({"A": (0, 0, 1)}, {"g": ["A"]}, {})
    with pytest.raises(centrode.CentrodeError, match="finite"):
        f.analyze(np.array([np.nan]))


def test_the_synthesis_problem_exposes_its_design_and_bounds(knee):
    sp = knee.synthesis()
    assert sp.names == ["A.x", "A.y", "B.x", "B.y", "P1.x", "P1.y", "P2.x", "P2.y"]
    lo, hi = sp.bounds
    assert lo.shape == hi.shape == (8,) and (lo < hi).all()
    assert sp.x0.dtype == np.float64 and sp.x0.shape == (8,)
    assert len(sp.constraint_names) == sp.constraints(sp.x0).shape[0]
    with pytest.raises(centrode.CentrodeError, match="8"):
        sp.objective(np.zeros(3))
    with pytest.raises(centrode.CentrodeError, match="finite"):
        sp.objective(np.full(8, np.inf))


def test_gradient_matches_finite_differences_and_residuals_the_objective(knee):
    sp = knee.synthesis()
    rng = np.random.default_rng(3)
    for _ in range(5):
        z = sp.x0 + rng.uniform(-1.0, 1.0, 8)
        f, g = sp.objective_and_gradient(z)
        # The gradient's pass evaluates the centres with their Jacobian: the same value to
        # rounding.
        assert f == pytest.approx(sp.objective(z), rel=1e-13)
        assert np.array_equal(g, sp.gradient(z))
        for i in range(8):
            h = 1e-6 * (1.0 + abs(z[i]))
            zp, zm = z.copy(), z.copy()
            zp[i] += h
            zm[i] -= h
            fd = (sp.objective(zp) - sp.objective(zm)) / (2 * h)
            assert abs(fd - g[i]) <= 1e-4 * (1.0 + abs(fd)), (i, fd, g[i])
        r, j = sp.residuals(z), sp.jacobian(z)
        assert j.shape == (r.shape[0], 8)
        assert abs(r @ r - f) <= 1e-10 * (1.0 + f)
        assert np.allclose(2 * j.T @ r, g, rtol=1e-7, atol=1e-7)
    # The constraints' Jacobian against central differences, entry by entry.
    z = sp.x0
    g, jg = sp.constraints(z), sp.constraint_jacobian(z)
    assert g.shape[0] >= 1 and jg.shape == (g.shape[0], 8)
    compared = 0
    for i in range(8):
        h = 1e-6 * (1.0 + abs(z[i]))
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        fd = (sp.constraints(zp) - sp.constraints(zm)) / (2 * h)
        for k in range(g.shape[0]):
            assert abs(fd[k] - jg[k, i]) <= 1e-6 * (1.0 + abs(fd[k])), (k, i, fd[k], jg[k, i])
            compared += 1
    assert compared == 8 * g.shape[0]


def test_the_batch_equals_single_calls_for_any_thread_count(knee):
    sp = knee.synthesis()
    rng = np.random.default_rng(5)
    lo, hi = sp.bounds
    Z = lo + (hi - lo) * rng.random((64, 8))
    one = np.array([sp.objective(z) for z in Z])
    for threads in (1, 2, 0):
        assert np.array_equal(sp.objectives(Z, threads=threads), one)
    with pytest.raises(centrode.CentrodeError, match=r"expected shape \(rows, 8\), got \(3, 5\)"):
        sp.objectives(np.zeros((3, 5)))


def test_synthesize_gives_the_program_s_result_bit_for_bit(knee, tmp_path):
    r = centrode.synthesize(knee, optimizer="auto", seed=2, budget=20000)
    program("synth", str(PROBLEMS / "knee_fourbar.toml"), "--out", str(tmp_path), "--seed", "2", "--budget", "20000", "--quiet")
    cli = json.loads((tmp_path / "result.json").read_text())
    rep = r.report()
    assert rep["objective"] == cli["objective"] == r.objective
    assert rep["design"] == cli["design"]
    # 0.1136 mm: the minimum that scipy's least_squares reaches independently from 40 starts on
    # the same residuals (test_examples.py).
    assert r.feasible and r.rms_error == pytest.approx(0.113567, abs=1e-6)
    assert r.z.shape == (8,) and [n for n, _ in r.design] == knee.synthesis().names
    assert dict(r.design) == r.report()["design"]  # the file's units, as the report gives them
    # The inputs as the file gives them (phi = -flexion, flexion in steps of 5 degrees), not
    # with the noise of a trip through radians.
    inputs = [p["input_deg"] for p in r.report()["targets"][0]["points"]]
    assert inputs == [-5.0 * k for k in range(len(inputs))]
    toml = r.to_toml()
    assert "optimized by centrode synth" in toml
    again = centrode.Problem.from_toml(toml, PROBLEMS / "best.toml").synthesis()
    assert again.objective(again.x0) == pytest.approx(r.objective, rel=1e-9)
    assert r.mechanism().points == ["A", "B", "P1", "P2"]
    assert "SynthesisResult(objective=" in repr(r)
    with pytest.raises(centrode.CentrodeError, match="unknown optimizer"):
        centrode.synthesize(knee, optimizer="simplex")


def test_ctrl_c_interrupts_a_long_run():
    # SIGINT raised only once the run has provably started (its first progress callback),
    # by a thread that is always released and joined: no timer, nothing left behind.
    sp = centrode.Problem.load(PROBLEMS / "knee_sixbar.toml").synthesis()
    started = threading.Event()
    done = threading.Event()
    calls = []

    def raise_once_started():
        started.wait()
        if not done.is_set():
            signal.raise_signal(signal.SIGINT)

    def callback(nfev, fun):
        calls.append(nfev)
        started.set()

    # Python's own Ctrl-C handler for the test: a shell that starts a job in the background
    # (`cmd &`, nohup) hands it SIGINT ignored, and Python keeps it so; the run would then
    # rightly go on to its budget.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    raiser = threading.Thread(target=raise_once_started)
    raiser.start()
    try:
        # Delivered between callbacks it stops the run ("synthesis interrupted after ...");
        # delivered while the callback runs it is raised from the callback: either way the
        # run stops with KeyboardInterrupt.
        with pytest.raises(KeyboardInterrupt):
            sp.synthesize("de", seed=1, budget=10_000_000, seconds=600, callback=callback)
    finally:
        done.set()
        started.set()
        raiser.join()
        signal.signal(signal.SIGINT, previous)
    assert calls and calls[0] >= 1


def test_paths_of_many_designs_are_each_designs_analysis():
    text = (PROBLEMS / "crank_rocker.toml").read_text()
    m = centrode.Problem.from_toml(text).mechanism()
    x0 = m.initial_coordinates()
    phi = np.arange(-180.0, 180.0, 2.0)
    # The file's design and one with the crank pin moved: each equals its own analysis.
    moved = x0.copy()
    moved[m.points.index("B")] = [0.0, 12.0]
    designs = np.stack([x0, moved, x0])
    p = m.paths(designs, phi, threads=2)
    assert p["positions"].shape == (3, len(phi), len(m.points), 2)
    assert p["assembled"].shape == (3, len(phi))
    own = m.analyze(phi)
    moved_mech = centrode.Problem.from_toml(
        text.replace("B = { x = 0.0, y = 10.0 }", "B = { x = 0.0, y = 12.0 }")
    ).mechanism()
    other = moved_mech.analyze(phi)
    np.testing.assert_array_equal(p["positions"][0], own["positions"])
    np.testing.assert_array_equal(p["positions"][2], own["positions"])
    np.testing.assert_array_equal(p["positions"][1], other["positions"])
    np.testing.assert_array_equal(p["assembled"][1], other["assembled"])
    assert not np.array_equal(p["positions"][1], own["positions"])
    bad = designs.copy()
    bad[1, 0, 0] = np.nan
    with pytest.raises(centrode.CentrodeError, match="design 1: A.x = NaN"):
        m.paths(bad, phi)
    with pytest.raises(centrode.CentrodeError, match=r"expected \(designs, 5, 2\)"):
        m.paths(np.zeros((2, 4, 2)), phi)


def test_every_array_argument_is_read_as_numpy_asarray_reads_it(knee):
    # Lists, tuples, integer and float32 arrays, strided and reversed views, Fortran order
    # and scalars give what the float64 array of the same values gives.
    m = knee.mechanism()
    phi = np.arange(-120.0, 1.0, 1.0)
    reference = m.analyze(phi)["positions"]
    for same in [
        list(phi),
        tuple(phi),
        phi.astype(np.int64),
        phi.astype(np.float32),
        np.arange(-120.0, 1.0, 0.5)[::2],
        phi[::-1].copy()[::-1],
    ]:
        np.testing.assert_array_equal(m.analyze(same)["positions"], reference)
    one = m.analyze(-30)
    assert one["positions"].shape == (1, len(m.points), 2)
    np.testing.assert_array_equal(one["positions"][0], reference[90])

    sp = knee.synthesis()
    z = np.asarray(sp.x0)
    f = sp.objective(z)
    for same in [list(z), tuple(z), np.repeat(z, 2)[::2], z.astype(np.float32).astype(np.float64)]:
        assert sp.objective(same) == sp.objective(np.asarray(same, dtype=np.float64))
    assert sp.objective(list(z)) == f
    np.testing.assert_array_equal(sp.gradient(list(z)), sp.gradient(z))
    np.testing.assert_array_equal(sp.residuals(tuple(z)), sp.residuals(z))
    Z = np.stack([z, z * 1.01, z * 0.99])
    F = sp.objectives(Z)
    np.testing.assert_array_equal(sp.objectives(Z.tolist()), F)
    np.testing.assert_array_equal(sp.objectives(np.asfortranarray(Z)), F)
    np.testing.assert_array_equal(sp.objectives(np.repeat(Z, 2, axis=1)[:, ::2]), F)
    np.testing.assert_array_equal(sp.objectives(z), F[:1])  # one row

    designs = np.stack([m.initial_coordinates()] * 2)
    np.testing.assert_array_equal(
        m.paths(designs.tolist(), phi.tolist())["positions"], m.paths(designs, phi)["positions"]
    )
    with pytest.raises(centrode.CentrodeError, match=r"phi_deg: expected a 1-D array, got shape \(2, 3\)"):
        m.analyze(np.zeros((2, 3)))
    with pytest.raises(centrode.CentrodeError, match="phi_deg: not an array of numbers"):
        m.analyze(["a", "b"])
    with pytest.raises(
        centrode.CentrodeError, match=rf"candidates: expected shape \(rows, {len(z)}\), got \(2, 3\)"
    ):
        sp.objectives(np.zeros((2, 3)))
    with pytest.raises(ValueError):
        sp.objective(["x"] * len(z))


def test_centres_take_the_file_forms_and_frames_and_give_directions_at_infinity():
    path = PROBLEMS / "knee_fourbar.toml"
    text = path.read_text()
    phi = np.arange(-120.0, 1.0, 5.0)
    m = centrode.Problem.from_toml(text, path).mechanism()
    as_tuples = m.analyze(phi, centres=[("shank", "thigh")])
    for same in ([["shank", "thigh"]], [{"body": "shank", "relative_to": "thigh"}]):
        np.testing.assert_array_equal(m.analyze(phi, centres=same)["centres"], as_tuples["centres"])
    # A frame entry as the file writes it gives what the file's [analysis] gives.
    framed = text.replace(
        'icr = [["shank", "thigh"]]', 'icr = [{ body = "shank", relative_to = "thigh", frame = "shank" }]'
    )
    p = centrode.Problem.from_toml(framed, path)
    expected = p.analyze()
    phi_file = expected["phi_deg"]
    for moving in (
        [("shank", "thigh", "shank")],
        [{"body": "shank", "relative_to": "thigh", "frame": "shank"}],
    ):
        got = m.analyze(phi_file, centres=moving)
        np.testing.assert_array_equal(got["centres"], expected["centres"])
    assert not np.array_equal(expected["centres"], m.analyze(phi_file, centres=[("shank", "thigh")])["centres"])
    with pytest.raises(centrode.CentrodeError, match=r"centres\[0\]: unknown key `frme`"):
        m.analyze(phi, centres=[{"body": "shank", "relative_to": "thigh", "frme": "shank"}])
    with pytest.raises(centrode.CentrodeError, match=r"centres\[1\]: expected \(body, relative_to\)"):
        m.analyze(phi, centres=[("shank", "thigh"), "shank"])

    # A parallelogram: the coupler translates, its centre is at infinity along the cranks'
    # normal... as a unit direction, not (inf, inf).
    par = centrode.Mechanism.from_dicts(
        {"A": (0, 0, True), "D": (4, 0, True), "B": (1, 1), "C": (5, 1)},
        {"ground": ["A", "D"], "crank": ["A", "B"], "coupler": ["B", "C"], "rocker": ["D", "C"]},
        {"body": "crank", "relative_to": "ground"},
    )
    a = par.analyze([0.0, 30.0], centres=[("coupler", "ground")])
    assert a["centre_at_infinity"].all()
    d = a["centre_directions"][:, 0]
    np.testing.assert_allclose(np.hypot(d[:, 0], d[:, 1]), 1.0, rtol=0, atol=1e-15)
    # The coupler moves along the crank pin's velocity, perpendicular to the crank A-B: a
    # centre at infinity lies along the crank's direction (the normal to the velocity).
    for k, angle in enumerate(np.radians([45.0, 75.0])):
        assert abs(abs(d[k, 0] * np.cos(angle) + d[k, 1] * np.sin(angle)) - 1.0) <= 1e-12
    finite = m.analyze(phi, centres=[("shank", "thigh")])
    assert not finite["centre_at_infinity"].any() and np.isnan(finite["centre_directions"]).all()


def test_scipy_conventions_of_arguments_and_results(knee, tmp_path):
    sp = knee.synthesis()
    r = centrode.synthesize(sp, optimizer="lm", seed=3, budget=400)
    np.testing.assert_array_equal(r.x, r.z)
    assert r.fun == r.objective and r.seed == 3
    assert r.nfev == r.report()["evaluations"] and 0 < r.njev <= r.nfev
    assert isinstance(r.success, bool) and r.message
    assert "nfev=" in repr(r)
    # A Generator draws the seed; the seed used is reported and reproduces the run.
    g = centrode.synthesize(sp, optimizer="lm", seed=np.random.default_rng(7), budget=200)
    again = centrode.synthesize(sp, optimizer="lm", seed=g.seed, budget=200)
    np.testing.assert_array_equal(g.x, again.x)
    assert g.seed == centrode.synthesize(sp, optimizer="lm", seed=np.random.default_rng(7), budget=200).seed
    fresh = centrode.synthesize(sp, optimizer="lm", seed=None, budget=50)
    assert isinstance(fresh.seed, int)
    Z = np.stack([sp.x0] * 4)
    np.testing.assert_array_equal(sp.objectives(Z, threads=-1), sp.objectives(Z, threads=1))
    for bad, match in [
        (dict(seed=-1), "seed: expected a non-negative integer, got -1"),
        (dict(budget=-1), "budget: expected a non-negative integer, got -1"),
        (dict(threads=-2), "threads: expected a positive count, 0 or -1"),
        (dict(seed=1.5), "seed: expected a non-negative integer"),
    ]:
        with pytest.raises(ValueError, match=match):
            centrode.synthesize(sp, optimizer="lm", budget=bad.pop("budget", 10), **bad)
    with pytest.raises(FileNotFoundError):
        centrode.Problem.load(tmp_path / "missing.toml")
    assert repr(knee).startswith("Problem(") and "knee" in repr(knee)
    assert repr(knee.mechanism()).startswith("Mechanism(points=['A'")
    assert repr(sp) == (
        f"SynthesisProblem({str(PROBLEMS / 'knee_fourbar.toml')!r}, variables=8, "
        f"constraints={len(sp.constraint_names)})"
    )


def test_every_object_pickles_and_comes_back_the_same(knee):
    import pickle

    p2 = pickle.loads(pickle.dumps(knee))
    assert repr(p2) == repr(knee)
    phi = np.arange(-120.0, 1.0, 10.0)
    m = knee.mechanism()
    for m2 in (pickle.loads(pickle.dumps(m)), centrode.Mechanism.from_dicts(*m.to_dicts())):
        assert m2.to_dicts() == m.to_dicts()
        for key in ("positions", "velocities", "centres"):
            np.testing.assert_array_equal(
                m2.analyze(phi, centres=[("shank", "thigh")])[key],
                m.analyze(phi, centres=[("shank", "thigh")])[key],
            )
    points, bodies, driver, slides = m.to_dicts()
    assert slides == []
    assert list(points) == m.points and list(bodies) == m.bodies
    assert points["A"][2] is True and bodies["shank"] == ["P1", "P2"]
    sp = knee.synthesis()
    sp2 = pickle.loads(pickle.dumps(sp))
    assert sp2.names == sp.names and sp2.objective(sp.x0) == sp.objective(sp.x0)
    r = centrode.synthesize(sp, optimizer="lm", seed=2, budget=300)
    r2 = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(r2.x, r.x)
    assert (r2.fun, r2.nfev, r2.njev, r2.success, r2.message, r2.seed) == (
        r.fun, r.nfev, r.njev, r.success, r.message, r.seed
    )
    assert r2.to_toml() == r.to_toml() and r2.report() == r.report() and r2.summary == r.summary
    with pytest.raises(centrode.CentrodeError) as e:
        centrode.Problem.from_toml("[points]\nA = 1\n")
    e2 = pickle.loads(pickle.dumps(e.value))
    assert type(e2) is centrode.CentrodeError and str(e2) == str(e.value)
    assert centrode.CentrodeError.__module__ == "centrode"


def test_a_design_can_be_looked_at_without_a_run(knee):
    sp = knee.synthesis()
    rng = np.random.default_rng(4)
    lo, hi = sp.bounds
    z = np.asarray(sp.x0) + 0.02 * (hi - lo) * rng.uniform(-1, 1, len(sp.x0))
    e = sp.evaluate(z)
    assert e["objective"] == sp.objective(z)
    (t,) = e["targets"]
    n = len(t["input_deg"])
    assert t["target"].shape == t["achieved"].shape == (n, 2)
    ok = t["assembled"] & ~np.isnan(t["error"])
    assert ok.sum() > n // 2
    np.testing.assert_allclose(
        t["error"][ok], np.hypot(*(t["achieved"][ok] - t["target"][ok]).T), rtol=1e-12, atol=1e-12
    )
    assert np.isnan(t["angle_error_deg"]).all()  # a centre target has no angle
    # The design's mechanism, analysed at those inputs, has those centres.
    m = sp.mechanism(z)
    a = m.analyze(t["input_deg"], centres=[("shank", "thigh")])
    np.testing.assert_allclose(a["centres"][ok, 0], t["achieved"][ok], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(a["assembled"], t["assembled"])
    bad = np.asarray(sp.x0).copy()
    names = sp.names
    # Two points of one body at one place: named, not analysed.
    ia, ib = names.index("P1.x"), names.index("P2.x")
    bad[ia], bad[ia + 1] = bad[ib], bad[ib + 1]
    with pytest.raises(centrode.CentrodeError, match='z: points "P1" and "P2" of body "shank" coincide'):
        sp.mechanism(bad)


def test_the_residual_layout_picks_each_target_point_s_entries():
    # A path target with timing: a point's x and y entries are sqrt(w) times its error.
    sp = centrode.Problem.load(PROBLEMS / "path_case2.toml").synthesis()
    lay = sp.residual_layout()
    z = np.asarray(sp.x0)
    r = sp.residuals(z)
    assert {k: len(v) for k, v in lay.items()} == {k: len(r) for k in lay}
    assert lay["target"].dtype == np.int64
    e = sp.evaluate(z)["targets"][0]
    w = sp.targets[0]["weight"]
    for i in range(len(e["input_deg"])):
        point = (lay["target"] == 0) & (lay["point"] == i)
        assert (lay["input"][point] == i).all()
        kinds = [lay["kind"][j] for j in np.flatnonzero(point)]
        assert kinds[:2] == ["x", "y"] and set(kinds[2:]) <= {"pose_condition"}
        mask = point & np.isin(lay["kind"], ["x", "y"])
        if e["assembled"][i]:
            np.testing.assert_allclose(
                r[mask], np.sqrt(w) * (e["achieved"][i] - e["target"][i]), rtol=1e-12, atol=1e-12
            )
    # Constraints that bite: their entries are named as the constraints are.
    text = (PROBLEMS / "knee_fourbar.toml").read_text().replace(
        "tolerance = 1.0", "tolerance = 1.0\nmax_link_length = 30.0"
    )
    sp = centrode.Problem.from_toml(text, PROBLEMS / "knee_fourbar.toml").synthesis()
    lay = sp.residual_layout()
    geometric = [n for n, k in zip(lay["name"], lay["kind"]) if k == "geometric"]
    assert geometric == sp.constraint_names[: len(geometric)]
    assert any(n.startswith("max_link_length") for n in geometric)
    assert (lay["target"][np.array(lay["kind"]) == "geometric"] == -1).all()


def test_the_targets_of_a_problem_are_readable(knee):
    (t,) = knee.synthesis().targets
    assert (t["kind"], t["body"], t["relative_to"], t["frame"]) == ("icr", "shank", "thigh", None)
    rows = [
        line.split(",")
        for line in (PROBLEMS / "data" / "knee_centrode_walker1988.csv").read_text().splitlines()
        if line and not line.startswith("#")
    ][1:]
    data = np.array([[float(v) for v in r] for r in rows])  # flexion, x, y
    np.testing.assert_array_equal(t["points"], data[:, 1:3])
    np.testing.assert_array_equal(t["inputs_deg"], -data[:, 0])  # input_scale = -1
    assert t["timing"] == "prescribed" and t["weight"] == 1.0 and not t["absolute_inputs"]
    (c,) = centrode.Problem.load(PROBLEMS / "path_case3.toml").synthesis().targets
    assert c["kind"] == "path" and c["timing"] == "offset" and c["points"].shape[1] == 2
    steps = np.diff(c["inputs_deg"])
    assert np.allclose(steps, steps[0]) and "angles_deg" not in c
    (pose,) = centrode.Problem.load(PROBLEMS / "motion_fourbar.toml").synthesis().targets
    assert pose["kind"] == "pose" and pose["angles_deg"].shape == (len(pose["points"]),)


def test_a_progress_callback_sees_the_run_and_can_end_it():
    sp = centrode.Problem.load(PROBLEMS / "knee_sixbar.toml").synthesis()
    seen = []

    def stop_at_first(nfev, fun):
        seen.append((nfev, fun))
        raise StopIteration

    r = centrode.synthesize(sp, optimizer="lm", seed=1, budget=200_000, callback=stop_at_first)
    assert len(seen) == 1 and seen[0][0] > 0 and np.isfinite(seen[0][1])
    assert r.nfev < 200_000 and r.message == "interrupted" and not r.success
    assert r.fun <= seen[0][1]

    class Oops(Exception):
        pass

    def fails(nfev, fun):
        raise Oops("from the callback")

    with pytest.raises(Oops, match="from the callback"):
        centrode.synthesize(sp, optimizer="lm", seed=1, budget=200_000, callback=fails)


def test_every_public_function_and_attribute_has_a_docstring_and_every_object_a_repr(knee):
    missing = [
        f"{cls.__name__}.{name}"
        for cls in (centrode.Problem, centrode.Mechanism, centrode.SynthesisProblem, centrode.SynthesisResult)
        for name, value in vars(cls).items()
        if not name.startswith("_") and not (getattr(value, "__doc__", None) or "").strip()
    ]
    assert missing == []
    assert centrode.synthesize.__doc__ and centrode._centrode.__doc__
    for obj in (knee, knee.mechanism(), knee.synthesis()):
        assert "object at 0x" not in repr(obj)


def test_a_synthesis_problem_built_in_code_is_the_problem_of_its_file(knee):
    import pickle

    file_sp = knee.synthesis()
    (t,) = file_sp.targets
    code_sp = centrode.SynthesisProblem.build(
        knee.mechanism(),
        free=["A", "B", "P1", "P2"],
        bounds=(-60.0, 60.0),
        targets=[
            {
                "kind": "icr",
                "body": "shank",
                "relative_to": "thigh",
                "points": t["points"].tolist(),
                "inputs_deg": t["inputs_deg"],
            }
        ],
        min_link_length=10.0,
        penalty_weight=1.0,
        far_distance=100.0,
        tolerance=1.0,
    )
    assert code_sp.names == file_sp.names and code_sp.constraint_names == file_sp.constraint_names
    rng = np.random.default_rng(9)
    lo, hi = file_sp.bounds
    for z in [file_sp.x0, *(lo + (hi - lo) * rng.random((5, len(lo))))]:
        assert code_sp.objective(z) == file_sp.objective(z)
        np.testing.assert_array_equal(code_sp.gradient(z), file_sp.gradient(z))
    a = centrode.synthesize(code_sp, optimizer="lm", seed=1, budget=300)
    b = centrode.synthesize(file_sp, optimizer="lm", seed=1, budget=300)
    np.testing.assert_array_equal(a.x, b.x)
    # No file, so no best.toml; the design's mechanism all the same.
    with pytest.raises(centrode.CentrodeError, match="built in code has no problem file"):
        a.to_toml()
    assert a.mechanism().to_dicts() == b.mechanism().to_dicts()
    again = pickle.loads(pickle.dumps(code_sp))
    assert again.objective(file_sp.x0) == code_sp.objective(file_sp.x0)
    assert pickle.loads(pickle.dumps(a)).mechanism().to_dicts() == a.mechanism().to_dicts()
    assert "<built in code>" in repr(code_sp)
    # Errors name the argument in the builder's terms.
    m = knee.mechanism()
    path = {"kind": "path", "point": "P1", "points": [[0.0, 0.0]], "inputs_deg": [0.0]}
    for kwargs, match in [
        (dict(targets=[dict(path, segment=["A", "B"])]), r"targets\[0\]: unknown key `segment` for a path target"),
        (dict(targets=[{"kind": "curve"}]), r"targets\[0\].kind: unknown kind \"curve\""),
        (dict(targets=[path], min_lenght=1.0), "unknown setting `min_lenght`"),
        (dict(targets=[dict(path, timing="prescribed", inputs_deg=None)]), "needs `inputs_deg`"),
        (dict(targets=[dict(path, point="Q")]), '"Q"'),
    ]:
        kwargs = {k: v for k, v in kwargs.items()}
        for target in kwargs.get("targets", []):
            for key in [k for k, v in target.items() if v is None]:
                del target[key]
        with pytest.raises(centrode.CentrodeError, match=match):
            centrode.SynthesisProblem.build(m, free=["P1"], bounds=(-60, 60), **kwargs)


def test_a_slider_crank_with_its_slide_analyses_pickles_and_rebuilds():
    m = centrode.Problem.load(PROBLEMS / "slider_crank.toml").mechanism()
    phi = np.arange(-180.0, 181.0, 1.0)
    a = m.analyze(phi, centres=[("rod", "ground")])
    assert a["assembled"].all()
    # The slider on y = -5 at x = r cos t + sqrt(l^2 - (r sin t + e)^2), t = 90 deg + phi.
    t = np.radians(90.0 + phi)
    xc = 10 * np.cos(t) + np.sqrt(37.0**2 + 15.0**2 - (10 * np.sin(t) + 5) ** 2)
    c = m.points.index("C")
    np.testing.assert_allclose(a["positions"][:, c, 0], xc, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a["positions"][:, c, 1], -5.0, rtol=0, atol=1e-10)
    # Where the crank stands normal to the guide the rod's centre is at infinity, along y.
    inf = a["centre_at_infinity"][:, 0]
    np.testing.assert_array_equal(phi[inf], [-180.0, 0.0, 180.0])
    np.testing.assert_allclose(np.abs(a["centre_directions"][inf, 0, 1]), 1.0, atol=1e-12)
    points, bodies, driver, slides = m.to_dicts()
    assert slides == [{"point": "C", "on": ["G1", "G2"]}]
    import pickle

    for m2 in (pickle.loads(pickle.dumps(m)), centrode.Mechanism.from_dicts(*m.to_dicts())):
        assert m2.to_dicts() == m.to_dicts()
        np.testing.assert_array_equal(m2.analyze(phi)["positions"], a["positions"])
    # Without the slide the mechanism has two degrees of freedom; a malformed slide is named.
    with pytest.raises(centrode.CentrodeError, match="2 degree"):
        centrode.Mechanism.from_dicts(points, bodies, driver)
    with pytest.raises(centrode.CentrodeError, match='slide 1: `on` names "G1" twice'):
        centrode.Mechanism.from_dicts(points, bodies, driver, [{"point": "C", "on": ["G1", "G1"]}])
    with pytest.raises(centrode.CentrodeError, match='slides\\[0\\]: unknown key "stroke"'):
        centrode.Mechanism.from_dicts(
            points, bodies, driver, [{"point": "C", "on": ["G1", "G2"], "stroke": [0, 1]}]
        )
    # A travel limit round-trips; one that leaves out the initial position is refused.
    limited = [{"point": "C", "on": ["G1", "G2"], "travel": [-10.0, 5.0]}]
    ml = centrode.Mechanism.from_dicts(points, bodies, driver, limited)
    assert ml.to_dicts()[3] == limited
    assert pickle.loads(pickle.dumps(ml)).to_dicts()[3] == limited
    with pytest.raises(centrode.CentrodeError, match="leaves out the initial position"):
        centrode.Mechanism.from_dicts(points, bodies, driver, [{"point": "C", "on": ["G1", "G2"], "travel": [1.0, 5.0]}])
    # Many designs at once: one with its pin off the guide is named.
    x0 = m.initial_coordinates()
    designs = np.stack([x0, x0])
    designs[1, c, 1] += 0.5
    with pytest.raises(centrode.CentrodeError, match='design 1: "C" is 0.5 off the line through "G1" and "G2"'):
        m.paths(designs, phi)
    p = m.paths(designs[:1], phi)
    np.testing.assert_array_equal(p["positions"][0], a["positions"])


def test_a_prismatic_slider_block_round_trips_through_dicts():
    points = {
        "A": (0, 0, True), "G1": (-20, -5, True), "G2": (80, -5, True),
        "B": (0, 10), "C": (37, -5), "D": (45, -3),
    }
    bodies = {"ground": ["A", "G1", "G2"], "crank": ["A", "B"], "rod": ["B", "C"], "block": ["C", "D"]}
    driver = {"body": "crank", "relative_to": "ground"}
    slides = [{"point": "C", "on": ["G1", "G2"], "kind": "prismatic", "slider": "block"}]
    m = centrode.Mechanism.from_dicts(points, bodies, driver, slides)
    assert m.to_dicts()[3] == slides
    a = m.analyze(np.arange(0.0, 360.0, 10.0), centres=[("block", "ground")])
    d, c = m.points.index("D"), m.points.index("C")
    np.testing.assert_allclose(a["positions"][:, d] - a["positions"][:, c], [[8.0, 2.0]] * 36, atol=1e-10)
    assert a["centre_at_infinity"][a["assembled"], 0].all()
    with pytest.raises(centrode.CentrodeError, match='"slider" names the body of a prismatic pair'):
        centrode.Mechanism.from_dicts(points, bodies, driver, [{"point": "C", "on": ["G1", "G2"], "slider": "block"}])



def test_a_length_driven_knee_takes_its_inputs_in_millimetres_and_pickles():
    import pickle

    p = centrode.Problem.load(PROBLEMS / "knee_actuator.toml")
    m = p.mechanism()
    points, bodies, driver, slides = m.to_dicts()
    assert driver == {"distance": ["F", "R"]}
    s = np.arange(-99.0, 0.5, 0.5)
    a = m.analyze(inputs=s, centres=[("shank", "thigh")])
    assert "phi_deg" not in a
    np.testing.assert_array_equal(a["input"], s)
    assert a["assembled"].all()
    # The actuator's length is its initial one plus the input, at every pose.
    f, r = m.points.index("F"), m.points.index("R")
    x = a["positions"]
    l0 = np.hypot(*(np.array(points["R"][:2]) - np.array(points["F"][:2])))
    np.testing.assert_allclose(np.linalg.norm(x[:, r] - x[:, f], axis=1), l0 + s, rtol=0, atol=1e-9)
    # The problem's own analysis: the same inputs and poses.
    b = p.analyze()
    np.testing.assert_array_equal(b["input"], s)
    np.testing.assert_array_equal(b["positions"], x)
    for m2 in (pickle.loads(pickle.dumps(m)), centrode.Mechanism.from_dicts(*m.to_dicts())):
        assert m2.to_dicts() == m.to_dicts()
        np.testing.assert_array_equal(m2.analyze(inputs=s)["positions"], x)
    np.testing.assert_array_equal(m.paths(m.initial_coordinates()[None], inputs=s)["positions"][0], x)
    with pytest.raises(centrode.CentrodeError, match="phi_deg: the driver is a length"):
        m.analyze(s)
    with pytest.raises(centrode.CentrodeError, match="inputs: the driver turns"):
        centrode.Problem.load(PROBLEMS / "knee_fourbar.toml").mechanism().analyze(inputs=s)
    with pytest.raises(centrode.CentrodeError, match='driver: unknown key "stroke"'):
        centrode.Mechanism.from_dicts(points, bodies, {"distance": ["F", "R"], "stroke": 10})
    with pytest.raises(centrode.CentrodeError, match="both on body"):
        centrode.Mechanism.from_dicts(points, bodies, {"distance": ["F", "A"]})


def test_a_slide_driven_slider_crank_pickles_with_its_slide():
    import pickle

    points = {"A": (0, 0, True), "G1": (-20, -5, True), "G2": (80, -5, True), "B": (0, 10), "C": (37, -5)}
    bodies = {"ground": ["A", "G1", "G2"], "crank": ["A", "B"], "rod": ["B", "C"]}
    m = centrode.Mechanism.from_dicts(points, bodies, {"slide": "C"}, [{"point": "C", "on": ["G1", "G2"]}])
    s = np.linspace(-7.0, 12.0, 39)
    a = m.analyze(inputs=s)
    c = m.points.index("C")
    np.testing.assert_allclose(a["positions"][:, c, 0], 37.0 + s, rtol=0, atol=1e-10)
    m2 = pickle.loads(pickle.dumps(m))
    assert m2.to_dicts() == m.to_dicts()
    np.testing.assert_array_equal(m2.analyze(inputs=s)["positions"], a["positions"])
