#!/usr/bin/env bash
# The demo: set-up, packaging, then Scenarios I and II (no attack / attacked / mitigated),
# Scenario II once more through the zenoh field bridge in real time,
# a table of deviations on stdout, CSV and PNG files in out/ (or the folder given).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo xtask package
.venv/bin/python cosim-tests/run_scenarios.py --dist dist --out "${1:-out}"
# Scenario II again, the attacked link through the zenoh field bridge in real time.
cargo build --release -p fdi-bridge
.venv/bin/python cosim-tests/field_sim.py --dist dist
# And relative to robot 2's own sensor, on the bridge's reference key.
.venv/bin/python cosim-tests/field_sim.py --dist dist --relative
