#!/usr/bin/env bash
# Everything a fresh Debian machine needs: libclang (bindgen in the `fmi` crate, used by the
# Rust importer test), libtbb12 (linked by ecospy's bundled ecos, a third-party master of
# cosim-tests/test_third_party_masters.py) and a Python virtual environment with pinned
# versions in .venv/ (fmpy, libcosimpy, ecospy, ...).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES="libclang-dev libtbb12"
if ! dpkg -s $PACKAGES >/dev/null 2>&1; then
  echo "== installing Debian packages ($PACKAGES)"
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq $PACKAGES >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "== creating .venv"
  python3 -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r cosim-tests/requirements.txt
