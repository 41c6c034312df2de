#!/usr/bin/env bash
# The no-harm issue's targets (issue 8, item 3) at the defaults: runs the four sets of the
# campaign (presets, held-out seeds, drawn routes, second draw) and the two working days
# into their default folders under out/, then prints one table of targets for the four
# sets and one for the days (cosim-tests/scorecard.py). About 5 minutes on two cores.
#   --draws     also runs further draws 3-14 and prints their table (about 7 minutes more)
#   --relative  the links between two robots relative to the receiving robot
#               (`--relative-links`: its own position sensor is y_reference), into the same
#               folders under out/relative/ (README, "Relative links")
#   --no-run    only prints the tables, from the folders already there
set -euo pipefail
cd "$(dirname "$0")/.."
run=1 draws=0 prefix=out flags=()
for a in "$@"; do
  case "$a" in
    --draws) draws=1 ;;
    --relative) prefix=out/relative flags=(--relative-links) ;;
    --no-run) run=0 ;;
    *) echo "unknown argument $a (--draws, --relative, --no-run)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh
sets=("$prefix/campaign" "$prefix/campaign-held-out" "$prefix/campaign-drawn-routes" "$prefix/campaign-drawn-held-out")
days=("$prefix/working-day" "$prefix/working-day-held-out")
further=()
for k in $(seq 3 14); do further+=("$prefix/campaign-draw-$k"); done
if [ "$run" = 1 ]; then
  cargo build --release -p xtask
  x=target/release/xtask
  $x campaign "${flags[@]}" --out "${sets[0]}"
  $x campaign --held-out "${flags[@]}" --out "${sets[1]}"
  $x campaign --drawn-routes "${flags[@]}" --out "${sets[2]}"
  $x campaign --drawn-routes --held-out "${flags[@]}" --out "${sets[3]}"
  $x working-day "${flags[@]}" --out "${days[0]}"
  $x working-day --held-out "${flags[@]}" --out "${days[1]}"
  if [ "$draws" = 1 ]; then
    for k in $(seq 3 14); do $x campaign --draw "$k" "${flags[@]}" --out "${further[$((k - 3))]}"; done
  fi
fi
echo "## The four sets: ${sets[*]}"
.venv/bin/python cosim-tests/scorecard.py "${sets[@]}"
echo
echo "## The working days: ${days[*]}"
.venv/bin/python cosim-tests/scorecard.py "${days[@]}"
if [ "$draws" = 1 ]; then
  echo
  echo "## Further draws 3-14"
  .venv/bin/python cosim-tests/scorecard.py "${further[@]}"
fi
