"""Counts the runs with harm in campaign folders (`cargo xtask campaign ... --out DIR`),
from their `attacked.csv`: how many, the worst harm, and how they split by link, attack,
timing and route; how many outlast the bound (`degraded_samples` > 0); and how many runs
end more than 10 m from their no-attack twin, mitigated and unmitigated (a robot driven
away, not a worse deviation).

    .venv/bin/python cosim-tests/harm_counts.py [--together] [--without-link LINK] DIR [DIR ...]

`--together` counts the folders as one set (e.g. the four sets, or draws 3-14).
`--without-link LINK` leaves that link's runs out (its name as in `attacked.csv`, e.g.
"leader sensor (signal only)"; repeatable): the links a deployment wires otherwise.

Needs the standard library only."""

import csv
import os
import sys
from collections import Counter

# A run this far from its twin has left the formation altogether [m].
AWAY_M = 10.0


def counts(folder, without=()):
    with open(os.path.join(folder, "attacked.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["link"] not in without]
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


def together(folders, without=()):
    """The counts of several folders as one set."""
    parts = [counts(f, without) for f in folders]
    c = {key: sum((p[key] for p in parts), Counter()) if isinstance(parts[0][key], Counter) else sum(p[key] for p in parts)
         for key in parts[0]}
    c["worst"] = max(p["worst"] for p in parts)
    return c


def split(counter):
    return ", ".join(f"{k} {n}" for k, n in sorted(counter.items(), key=lambda kv: (-kv[1], kv[0])))


def main(args):
    without, folders, joined = [], [], False
    rest = iter(args)
    for a in rest:
        if a == "--together":
            joined = True
        elif a == "--without-link":
            without.append(next(rest, None) or sys.exit("--without-link needs a link's name"))
        else:
            folders.append(a)
    if not folders:
        sys.exit(__doc__)
    if joined:
        sets = [(f"{len(folders)} folders together", together(folders, without))]
    else:
        sets = [(folder, counts(folder, without)) for folder in folders]
    if without:
        print("without the links " + ", ".join(without))
    for folder, c in sets:
        print(f"{folder}: {c['harm']} of {c['runs']} attacked runs do harm, worst {c['worst']:.3f} m; "
              f"{c['outlast_bound']} of them outlast the bound; more than {AWAY_M:g} m from the twin: "
              f"{c['away_mitigated']} mitigated, {c['away_unmitigated']} unmitigated")
        for key in ("link", "attack", "timing", "route"):
            if c[key]:
                print(f"  by {key}: {split(c[key])}")


if __name__ == "__main__":
    main(sys.argv[1:])
