#!/usr/bin/env bash
# What the browser tests need, installed when missing: Debian's Chromium (Playwright drives it
# through its executable path; Playwright's own browser download is not used) and a Python
# environment in target/venv with the packages of tests/browser/requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/../.."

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
if ! target/venv/bin/python -c "import playwright, pytest" >/dev/null 2>&1; then
    target/venv/bin/python -m pip install -q --disable-pip-version-check -r tests/browser/requirements.txt
fi
