#!/usr/bin/env bash
# The test command: set-up, formatting, packaging, Rust tests (release, then the pure-Rust
# crates once in debug), then the co-simulation tests with fmpy and the hostile suite
# (ctypes, each case in a child process) against the freshly packaged FMUs in dist/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== packaging FMUs into dist/"
cargo xtask package
echo "== cargo test"
cargo test --release --workspace
echo "== cargo test, debug build of the pure-Rust crates (debug_assert! and overflow checks run)"
cargo test -p fmi-export -p plant -p fdi-pipeline
echo "== co-simulation tests (pytest + fmpy)"
.venv/bin/python -m pytest -q cosim-tests --ignore=cosim-tests/test_third_party_masters.py
# libcosim and ecos bring their own native libraries (FMI Library, TBB): they run in a
# process of their own, apart from the FMUs the other tests load into pytest.
echo "== third-party masters (libcosim, ecos)"
.venv/bin/python -m pytest -q cosim-tests/test_third_party_masters.py
