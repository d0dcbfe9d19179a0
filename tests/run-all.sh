#!/usr/bin/env bash
# The whole test suite: the Rust tests, then the Python package's tests and the HTML viewer
# in a real browser (headless Chromium driven by Playwright), then a campaign on a one-node
# Slurm cluster. tests/setup.sh installs what the Python side needs when it is missing,
# tests/slurm/cluster.sh Debian's slurm-wlm and munge (both need root or sudo).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked
cargo test --release --locked
bash tests/setup.sh
CENTRODE_BIN="$PWD/target/release/centrode" target/venv/bin/python -m pytest -q python/tests tests/browser
bash tests/slurm/run.sh
