#!/usr/bin/env bash
# The no-harm campaign (issue 8): 5 routes x 4 links x 22 attacks x 2 timings x 3 seeds,
# mitigated and unmitigated, on both cores. Writes out/campaign/{attacked,clean}.csv,
# summary.md (printed) and heatmap.png, then prints the issue's targets against it
# (cosim-tests/scorecard.py; scripts/scorecard.sh runs every set). Arguments go to `cargo xtask campaign`
# (e.g. --smoke, --out DIR, --set max_mitigation=10).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out=out/campaign
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --out) out="${args[$((i + 1))]}" ;;
    --smoke) [ "$out" = out/campaign ] && out=out/campaign-smoke ;;
  esac
done
cargo xtask campaign "$@"
.venv/bin/python cosim-tests/plot_campaign.py "$out"
.venv/bin/python cosim-tests/scorecard.py "$out"
