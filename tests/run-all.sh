#!/usr/bin/env bash
# The whole test suite: the Rust tests, then the HTML viewer in a real browser (headless
# Chromium driven by Playwright; tests/browser/setup.sh installs both when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked
cargo test --release --locked
bash tests/browser/setup.sh
CENTRODE_BIN="$PWD/target/release/centrode" target/venv/bin/python -m pytest -q tests/browser
