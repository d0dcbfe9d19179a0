"""Frames per second of the HTML viewer while it plays the paper's six-bar, in headless
Chromium (Debian's, driven by Playwright): a benchmark, not a test (a loaded machine paints
fewer frames).

    CENTRODE_BIN=target/release/centrode target/venv/bin/python benches/viewer_fps.py
"""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
BINARY = Path(os.environ.get("CENTRODE_BIN", ROOT / "target" / "release" / "centrode"))
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def main():
    with tempfile.TemporaryDirectory() as out, tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [str(BINARY), "analyze", str(ROOT / "problems" / "paper_sixbar.toml"), "--out", out, "--html"],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        with sync_playwright() as p:
            context = p.chromium.launch_persistent_context(
                profile,
                executable_path=os.environ.get("CHROMIUM", "/usr/bin/chromium"),
                headless=True,
                args=FLAGS,
                viewport={"width": 1280, "height": 800},
            )
            page = context.new_page()
            page.goto((Path(out) / "analysis.html").as_uri())
            page.wait_for_function("window.centrodeViewer !== undefined")
            page.click("#play")
            # Frames drawn (the frame index changed) and animation callbacks per second, over
            # two seconds.
            drawn, ticks = page.evaluate(
                """() => new Promise(done => {
                     let ticks = 0, drawn = 0, last = window.centrodeViewer.frame();
                     const t0 = performance.now();
                     function tick(now) {
                       ticks++;
                       const f = window.centrodeViewer.frame();
                       if (f !== last) { drawn++; last = f; }
                       if (now - t0 < 2000) requestAnimationFrame(tick);
                       else done([drawn * 1000 / (now - t0), ticks * 1000 / (now - t0)]);
                     }
                     requestAnimationFrame(tick);
                   })"""
            )
            context.close()
    print(f"paper six-bar while playing: {drawn:.1f} frames drawn per second, {ticks:.1f} animation callbacks per second")


if __name__ == "__main__":
    sys.exit(main())
