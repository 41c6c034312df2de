"""Counts the runs with harm in campaign folders (`cargo xtask campaign ... --out DIR`),
from their `attacked.csv`: how many, the worst harm, and how they split by link, attack,
timing and route; how many outlast the bound (`degraded_samples` > 0); and how many runs
end more than 10 m from their no-attack twin, mitigated and unmitigated (a robot driven
away, not a worse deviation).

    .venv/bin/python cosim-tests/harm_counts.py DIR [DIR ...]

Needs the standard library only."""

import csv
import os
import sys
from collections import Counter

# A run this far from its twin has left the formation altogether [m].
AWAY_M = 10.0


def counts(folder):
    with open(os.path.join(folder, "attacked.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    harm = [r for r in rows if r["no_harm"] == "false"]
    return {
        "runs": len(rows),
        "harm": len(harm),
        "worst": max((float(r["harm"]) for r in harm), default=0.0),
        "link": Counter(r["link"] for r in harm),
        "attack": Counter(r["attack"] for r in harm),
        "timing": Counter(r["timing"] for r in harm),
        "route": Counter(r["route"] for r in harm),
        "outlast_bound": sum(int(r["degraded_samples"]) > 0 for r in harm),
        "away_mitigated": sum(float(r["max_mitigated"]) > AWAY_M for r in rows),
        "away_unmitigated": sum(float(r["max_unmitigated"]) > AWAY_M for r in rows),
    }


def split(counter):
    return ", ".join(f"{k} {n}" for k, n in sorted(counter.items(), key=lambda kv: (-kv[1], kv[0])))


def main(folders):
    for folder in folders:
        c = counts(folder)
        print(f"{folder}: {c['harm']} of {c['runs']} attacked runs do harm, worst {c['worst']:.3f} m; "
              f"{c['outlast_bound']} of them outlast the bound; more than {AWAY_M:g} m from the twin: "
              f"{c['away_mitigated']} mitigated, {c['away_unmitigated']} unmitigated")
        for key in ("link", "attack", "timing", "route"):
            if c[key]:
                print(f"  by {key}: {split(c[key])}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
