"""The HTML viewer in a real browser: Debian's Chromium, headless, driven by Playwright.

The page is loaded from disk; the test moves the slider to given inputs and checks that the
drawn joints are where the analysis CSV puts them, presses play and checks that the frame
advances to a pose drawn where the analysis puts it, and saves screenshots to
target/browser/ (the frame rate while playing is measured by benches/viewer_fps.py). It fails on any console error, page error or request leaving the page.

Run by `tests/run-all.sh` (which `.ci/run` runs) with the release binary built:
    python3 -m pytest tests/browser
"""

import csv
import math
import os
import subprocess
import tempfile
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("CENTRODE_BIN", ROOT / "target" / "release" / "centrode"))
SHOTS = ROOT / "target" / "browser"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def centrode(*args):
    done = subprocess.run([str(BINARY), *args], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.fixture(scope="module")
def browser_context():
    with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            headless=True,
            args=FLAGS,
            viewport={"width": 1280, "height": 800},
        )
        yield context
        context.close()


class Page:
    """A viewer page with every console error, page error and outside request recorded."""

    def __init__(self, context, html):
        self.problems = []
        self.page = context.new_page()
        self.page.on(
            "console",
            lambda m: m.type in ("error", "warning") and self.problems.append(f"console {m.type}: {m.text}"),
        )
        self.page.on("pageerror", lambda e: self.problems.append(f"page error: {e}"))
        self.page.on(
            "request",
            lambda r: r.url.startswith("file://") or self.problems.append(f"request: {r.url}"),
        )
        self.page.goto(html.as_uri())
        self.page.wait_for_function("window.centrodeViewer !== undefined")

    def joints(self):
        return self.page.evaluate(
            """() => Object.fromEntries([...document.querySelectorAll('circle[data-point]')]
                 .map(e => [e.dataset.point, window.centrodeViewer.worldOf(e)]))"""
        )

    def close(self):
        self.page.close()
        assert not self.problems, self.problems


def analysis(problem, out):
    centrode("analyze", str(ROOT / "problems" / problem), "--out", str(out), "--html")
    with open(out / "analysis.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return out / "analysis.html", rows


def test_the_slider_puts_the_joints_where_the_analysis_does(browser_context, tmp_path):
    html, rows = analysis("paper_sixbar.toml", tmp_path)
    assert html.stat().st_size < 1_000_000, "the 361-input page must stay under 1 MB"
    by_phi = {round(float(r["phi_deg"]), 9): r for r in rows}
    view = Page(browser_context, html)
    n = view.page.evaluate("window.centrodeViewer.frames")
    assert n == len(rows)
    scale = max(abs(float(v)) for r in rows for k, v in r.items() if k.endswith(("_x", "_y")) and v)
    for k in [0, 45, 180, 181, 300, n - 1]:
        view.page.locator("#slider").fill(str(k))
        assert view.page.evaluate("window.centrodeViewer.frame()") == k
        phi = round(view.page.evaluate(f"window.centrodeViewer.phiDeg({k})"), 9)
        row = by_phi[phi]
        joints = view.joints()
        assert joints, "no joints drawn"
        for name, (x, y) in joints.items():
            assert abs(x - float(row[f"{name}_x"])) <= 1e-6 * scale, (k, name, x, row[f"{name}_x"])
            assert abs(y - float(row[f"{name}_y"])) <= 1e-6 * scale, (k, name, y, row[f"{name}_y"])
        readout = view.page.inner_text("#readout")
        assert "deg" in readout
    SHOTS.mkdir(parents=True, exist_ok=True)
    view.page.locator("#slider").fill("60")
    view.page.screenshot(path=str(SHOTS / "viewer_paper_sixbar.png"))
    view.close()


def test_play_advances_the_frame_and_draws_the_pose_of_each_frame(browser_context, tmp_path):
    # Deterministic: the frame reached by playing (whenever the browser gets there) is drawn
    # where the analysis puts it, as is the frame it started from. The frame rate is a
    # benchmark (benches/viewer_fps.py), not a test.
    html, rows = analysis("paper_sixbar.toml", tmp_path)
    by_phi = {round(float(r["phi_deg"]), 9): r for r in rows}
    scale = max(abs(float(v)) for r in rows for k, v in r.items() if k.endswith(("_x", "_y")) and v)
    view = Page(browser_context, html)
    start = view.page.evaluate("window.centrodeViewer.frame()")
    before = view.joints()
    view.page.click("#play")
    assert view.page.evaluate("window.centrodeViewer.playing()")
    view.page.wait_for_function(f"window.centrodeViewer.frame() !== {start}")
    view.page.click("#play")
    assert not view.page.evaluate("window.centrodeViewer.playing()")
    later = view.page.evaluate("window.centrodeViewer.frame()")
    after = view.joints()
    assert later != start, "play must advance the frame"
    compared = 0
    for k, joints in [(start, before), (later, after)]:
        row = by_phi[round(view.page.evaluate(f"window.centrodeViewer.phiDeg({k})"), 9)]
        for name, (x, y) in joints.items():
            assert abs(x - float(row[f"{name}_x"])) <= 1e-6 * scale, (k, name, x)
            assert abs(y - float(row[f"{name}_y"])) <= 1e-6 * scale, (k, name, y)
            compared += 1
    assert compared >= 2 * 5, compared
    assert before != after, "the two frames are drawn at different poses"
    view.close()


def test_inputs_that_do_not_assemble_show_the_closest_configuration(browser_context, tmp_path):
    # The Watt linkage swept beyond its limit positions.
    text = (ROOT / "problems" / "watt.toml").read_text()
    text = text.replace("phi_deg = { from = -29.0, to = 57.0, step = 1.0 }", "phi_deg = { from = -60.0, to = 80.0, step = 1.0 }")
    problem = tmp_path / "watt_wide.toml"
    problem.write_text(text)
    centrode("analyze", str(problem), "--out", str(tmp_path / "out"), "--html")
    view = Page(browser_context, tmp_path / "out" / "analysis.html")
    view.page.locator("#slider").fill("0")
    assert "not assembled" in view.page.inner_text("#readout")
    assert view.page.get_attribute("#links", "class") == "closest"
    assert view.page.locator("#ticks rect").count() > 0, "non-assembled inputs marked on the slider"
    view.page.locator("#slider").fill("60")
    assert "not assembled" not in view.page.inner_text("#readout")
    SHOTS.mkdir(parents=True, exist_ok=True)
    view.page.locator("#slider").fill("2")
    view.page.screenshot(path=str(SHOTS / "viewer_not_assembled.png"))
    view.close()


def test_a_long_sweep_is_shown_thinned_with_its_gaps(browser_context, tmp_path):
    # The Watt linkage beyond its limits at 28 001 inputs: at most 4000 frames, the first and
    # last assembled input among them, and the subtitle says how many of how many.
    text = (ROOT / "problems" / "watt.toml").read_text()
    text = text.replace("phi_deg = { from = -29.0, to = 57.0, step = 1.0 }", "phi_deg = { from = -60.0, to = 80.0, step = 0.005 }")
    problem = tmp_path / "watt_long.toml"
    problem.write_text(text)
    out = tmp_path / "out"
    centrode("analyze", str(problem), "--out", str(out), "--html")
    with open(out / "analysis.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 28001
    assert (out / "analysis.html").stat().st_size < 2_000_000
    view = Page(browser_context, out / "analysis.html")
    n = view.page.evaluate("window.centrodeViewer.frames")
    assert 1000 <= n <= 4000 + 8, n
    shown = {round(view.page.evaluate(f"window.centrodeViewer.phiDeg({k})"), 6) for k in range(n)}
    assembled = [round(float(r["phi_deg"]), 6) for r in rows if r["assembled"] == "true"]
    assert assembled[0] in shown and assembled[-1] in shown, "the branch ends are frames"
    subtitle = view.page.inner_text("#subtitle")
    assert "28001 inputs" in subtitle and f"{n} of them shown" in subtitle, subtitle
    view.close()


def test_a_synthesis_page_shows_targets_and_both_centrodes(browser_context, tmp_path):
    out = tmp_path / "synth"
    centrode("synth", str(ROOT / "problems" / "knee_fourbar.toml"), "--out", str(out), "--quiet", "--html", "--budget", "3000")
    view = Page(browser_context, out / "synthesis.html")
    assert view.page.locator("#targets circle.target").count() > 0
    assert view.page.locator("#centrodes polyline.moving-centrode").count() > 0
    assert view.page.locator("#centrodes polyline.fixed-centrode").count() > 0
    legend = view.page.inner_text("#legend")
    for item in ["target point", "fixed centrode", "moving centrode"]:
        assert item in legend
    # The knee's targets write flexion = -phi (input_scale = -1): the readout gives it.
    n = view.page.evaluate("window.centrodeViewer.frames")
    for k in [0, n // 3, n - 1]:
        view.page.locator("#slider").fill(str(k))
        phi = view.page.evaluate(f"window.centrodeViewer.phiDeg({k})")
        assert view.page.evaluate(f"window.centrodeViewer.fileInput({k})") == -phi
        readout = view.page.inner_text("#readout")
        shown = view.page.evaluate(f"Number((-window.centrodeViewer.phiDeg({k})).toPrecision(6)).toString()")
        assert f"flexion\t{shown} deg" in readout, readout
    assert "(flexion " in view.page.inner_text("#subtitle")
    SHOTS.mkdir(parents=True, exist_ok=True)
    view.page.locator("#slider").fill(str(n // 2))
    view.page.screenshot(path=str(SHOTS / "viewer_knee_synthesis.png"))
    view.close()


def test_absolute_target_inputs_in_radians_are_read_out_from_the_driver_s_initial_angle(browser_context, tmp_path):
    # path_case2 gives the crank's absolute angle in radians; its crank moved to start at
    # 90 degrees makes the file's input phi + pi/2 (rad).
    text = (ROOT / "problems" / "path_case2.toml").read_text()
    text = text.replace("P1 = { x = 1.0, y = 0.0 }", "P1 = { x = 0.0, y = 1.0 }")
    text = text.replace('file = "data/path_case2_points.csv"', f'file = "{ROOT / "problems" / "data" / "path_case2_points.csv"}"')
    problem = tmp_path / "case2_turned.toml"
    problem.write_text(text)
    centrode("analyze", str(problem), "--out", str(tmp_path / "out"), "--html")
    view = Page(browser_context, tmp_path / "out" / "analysis.html")
    for k in [0, 90, 180, 270, 360]:
        phi = view.page.evaluate(f"window.centrodeViewer.phiDeg({k})")
        got = view.page.evaluate(f"window.centrodeViewer.fileInput({k})")
        assert abs(got - (math.radians(phi) + math.pi / 2)) <= 1e-12, (k, phi, got)
    view.page.locator("#slider").fill("180")
    assert "crank_angle\t1.5708 rad" in view.page.inner_text("#readout")
    view.close()


def test_a_slider_crank_page_draws_its_guide_as_a_slot(browser_context, tmp_path):
    html, rows = analysis("slider_crank.toml", tmp_path)
    view = Page(browser_context, html)
    by_phi = {round(float(r["phi_deg"]), 9): r for r in rows}
    for k in [0, 18, 40]:
        view.page.locator("#slider").fill(str(k))
        assert view.page.locator("#links polyline.slot").count() == 1
        assert view.page.locator("#links polyline.slot-inner").count() == 1
        row = by_phi[round(view.page.evaluate(f"window.centrodeViewer.phiDeg({k})"), 9)]
        joints = view.joints()
        # The pin C on the guide y = -5, where the analysis puts it.
        assert abs(joints["C"][0] - float(row["C_x"])) <= 1e-6 * 100
        assert abs(joints["C"][1] + 5.0) <= 1e-6 * 100
    legend = view.page.inner_text("#legend")
    assert "guide (a pin slides in it)" in legend and "point of the ground" in legend
    # The guide's ends are points of the ground, not pivots: two pivots' worth of symbols less.
    assert view.page.locator("#joints circle.ground-point").count() == 2
    SHOTS.mkdir(parents=True, exist_ok=True)
    view.page.screenshot(path=str(SHOTS / "viewer_slider_crank.png"))
    view.close()


def test_an_input_in_the_other_assembly_mode_is_said_as_such(browser_context, tmp_path):
    # A Grashof four-bar driven by its rocking side link: on its branch from -58 to 31 deg,
    # assembled in the rocker's other mode near +-180 deg (the CSV's other_mode column), not
    # at all in between.
    problem = tmp_path / "rocking.toml"
    problem.write_text(
        '[points]\nA = { x = 0.0, y = 0.0, fixed = true }\nD = { x = 4.0, y = 0.0, fixed = true }\n'
        'B = { x = 0.0, y = 3.0 }\nC = { x = 4.0, y = 2.0 }\n[bodies]\nground = ["A", "D"]\n'
        'crank = ["A", "B"]\ncoupler = ["B", "C"]\nrocker = ["D", "C"]\n[driver]\n'
        'body = "crank"\nrelative_to = "ground"\n'
    )
    out = tmp_path / "out"
    centrode("analyze", str(problem), "--out", str(out), "--html")
    with open(out / "analysis.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    view = Page(browser_context, out / "analysis.html")
    n = view.page.evaluate("window.centrodeViewer.frames")
    assert n == len(rows)
    said = {"other": 0, "closest": 0, "assembled": 0}
    for k in range(0, n, 7):
        row = rows[k]
        assert round(view.page.evaluate(f"window.centrodeViewer.phiDeg({k})"), 9) == round(float(row["phi_deg"]), 9)
        view.page.locator("#slider").fill(str(k))
        readout = view.page.inner_text("#readout")
        if row["other_mode"] == "true":
            assert "another assembly mode" in readout, (k, readout)
            said["other"] += 1
        elif row["assembled"] == "false":
            assert "not assembled: closest configuration shown" in readout, (k, readout)
            said["closest"] += 1
        else:
            assert "assembled\tyes" in readout, (k, readout)
            said["assembled"] += 1
    assert said["other"] >= 10 and said["closest"] >= 10 and said["assembled"] >= 10, said
    view.close()


def test_a_linear_actuator_is_drawn_as_cylinder_and_rod_along_its_points(browser_context, tmp_path):
    html, rows = analysis("knee_actuator.toml", tmp_path)
    view = Page(browser_context, html)
    n = view.page.evaluate("window.centrodeViewer.frames")
    for k in [0, n // 2, n - 1]:
        view.page.locator("#slider").fill(str(k))
        assert view.page.locator('[data-actuator="cylinder"]').count() == 1
        assert view.page.locator('[data-actuator="rod"]').count() == 1
        # The rod runs from the mount F to the moving end R, where the analysis puts them.
        ends = view.page.evaluate(
            "() => window.centrodeViewer.worldOfPoints(document.querySelector('[data-actuator=rod]'))"
        )
        # Polylines are written to a hundredth of a screen unit: that, in the world, is the
        # tolerance.
        grid = view.page.evaluate(
            "() => { const w = window.centrodeViewer.worldOfPoints({ getAttribute: () => '0,0 0.01,0' });"
            " return Math.hypot(w[1][0] - w[0][0], w[1][1] - w[0][1]); }"
        )
        tol = grid + 1e-9
        s = view.page.evaluate(f"window.centrodeViewer.phiDeg({k})")
        row = next(r for r in rows if abs(float(r["input"]) - s) <= 1e-9)
        assert 0 < grid < 0.01, grid
        assert abs(ends[0][0] + 45.0) <= tol and abs(ends[0][1] - 160.0) <= tol, (ends, tol)
        assert abs(ends[1][0] - float(row["R_x"])) <= tol, (ends, row["R_x"], tol)
        assert abs(ends[1][1] - float(row["R_y"])) <= tol, (ends, row["R_y"], tol)
        readout = view.page.inner_text("#readout")
        assert "input s" in readout and "mm" in readout, readout
    assert "linear actuator" in view.page.inner_text("#legend")
    SHOTS.mkdir(parents=True, exist_ok=True)
    view.page.screenshot(path=str(SHOTS / "viewer_knee_actuator.png"))
    view.close()
