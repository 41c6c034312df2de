#!/usr/bin/env bash
# The no-harm issue's targets (issue 8, item 3) at the defaults: runs the four sets of the
# campaign (presets, held-out seeds, drawn routes, second draw) and the two working days
# into their default folders under out/, then prints one table of targets for the four
# sets and one for the days (cosim-tests/scorecard.py). About 5 minutes on two cores.
#   --draws   also runs further draws 3-14 and prints their table (about 7 minutes more)
#   --no-run  only prints the tables, from the folders already there
set -euo pipefail
cd "$(dirname "$0")/.."
run=1 draws=0
for a in "$@"; do
  case "$a" in
    --draws) draws=1 ;;
    --no-run) run=0 ;;
    *) echo "unknown argument $a (--draws, --no-run)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh
sets=(out/campaign out/campaign-held-out out/campaign-drawn-routes out/campaign-drawn-held-out)
days=(out/working-day out/working-day-held-out)
further=()
for k in $(seq 3 14); do further+=("out/campaign-draw-$k"); done
if [ "$run" = 1 ]; then
  cargo build --release -p xtask
  x=target/release/xtask
  $x campaign
  $x campaign --held-out
  $x campaign --drawn-routes
  $x campaign --drawn-routes --held-out
  $x working-day
  $x working-day --held-out
  if [ "$draws" = 1 ]; then
    for k in $(seq 3 14); do $x campaign --draw "$k"; done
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
