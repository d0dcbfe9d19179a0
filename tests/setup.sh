#!/usr/bin/env bash
# What the Python side of the suite needs, installed when missing: Debian's Chromium for the
# browser tests (Playwright drives it through its executable path; Playwright's own browser
# download is not used), a Python environment in target/venv with tests/requirements.txt, and
# the centrode package built from python/ by pip (maturin comes from PyPI).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v chromium >/dev/null 2>&1; then
    echo "installing Debian's chromium"
    sudo_or_not=""
    if [ "$(id -u)" != "0" ]; then sudo_or_not="sudo"; fi
    $sudo_or_not apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo_or_not apt-get install -y -qq chromium >/dev/null
fi

if [ ! -x target/venv/bin/python ]; then
    python3 -m venv target/venv
fi
pip="target/venv/bin/python -m pip -q --disable-pip-version-check"
if ! target/venv/bin/python -c "import playwright, pytest, numpy, scipy" >/dev/null 2>&1; then
    $pip install -r tests/requirements.txt
fi
echo "building and installing the Python package (pip install ./python)"
$pip install --force-reinstall --no-deps ./python
