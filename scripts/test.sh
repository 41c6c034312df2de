#!/usr/bin/env bash
# The test command: set-up, formatting, packaging, Rust tests, then the co-simulation
# tests with fmpy against the freshly packaged FMUs in dist/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== packaging FMUs into dist/"
cargo xtask package
echo "== cargo test"
cargo test --release --workspace
echo "== co-simulation tests (pytest + fmpy)"
.venv/bin/python -m pytest -q cosim-tests
