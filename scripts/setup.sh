#!/usr/bin/env bash
# Everything a fresh Debian machine needs: libclang (bindgen in the `fmi` crate, used by the
# Rust importer test) and a Python virtual environment with pinned versions in .venv/.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! dpkg -s libclang-dev >/dev/null 2>&1; then
  echo "== installing Debian packages (libclang-dev)"
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq libclang-dev >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "== creating .venv"
  python3 -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r cosim-tests/requirements.txt
