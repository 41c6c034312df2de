"""Every forecaster of FdiMitigation in the closed loop, on the no-harm campaign (issue 11).

Runs `cargo xtask campaign` once per forecaster (`--set forecaster=N`, with `--models DIR`
as the FMU's resources/models/), on the signal-only links (the learned forecasters read
the signal only; the link with odometry is left out for all of them, least_squares
included, so every row covers the same runs), and prints one table:

    .venv/bin/python cosim-tests/compare_forecasters.py [--full] [--models DIR] [--label NAME]
        [--forecasters 0 1 2 ...] [--per-hop-oracle] [--out DIR] [--table-only]

Columns: attacked runs, no harm (mitigated max deviation <= unmitigated + 0.02 m), the
worst harm, the RMS over the attacked runs of the robot's RMS deviation from its no-attack
twin (mitigated; unmitigated in the header), the same over the chirps and the noise (the
attacks the signal-only gate acts on; the others pass as level shifts or are not detected,
whatever the forecaster) as mitigated / unmitigated, the median over the abrupt attacks of
mitigated / unmitigated max deviation, and, without attack, the largest correction and
the false-alarm episodes. Default: the smoke subset (two routes, one seed). With two or
more base models the table ends with their per-run oracle (the best of them in each run,
in hindsight); `--per-hop-oracle` adds the greedy per-hop oracle over the same base models,
twice (`cargo xtask campaign --oracle ... --oracle-judge output|deviation`: every 6
samples, Stage I's hop, each candidate runs in closed loop from the state so far, and the
one whose output lies nearest the genuine measurement, or whose robot lies nearest its
no-attack path, over the hop and the 2 s after it is kept), each costing about as much as
all its candidates' rows.
"""

import argparse
import csv
import math
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# The attacks the signal-only gate acts on (the others pass as level shifts or are not
# detected, whatever the forecaster): there the free run decides.
ACTED_ON = ("chirp", "noise")
NAMES = {0: "least_squares (line free run)", 1: "learned_stack (eq 3.13)", 2: "GRU", 3: "LSTM",
         4: "CNN-LSTM", 5: "ResNet-50-LSTM", 6: "Xception-LSTM", 7: "AR(p) on the window",
         8: "persistence", 9: "straight line of the newest 20 (base model alone)"}
# The per-hop oracle: samples between two choices (the plant set's Stage I hop) and the
# samples after the hop each candidate is also judged on (2 s, the default max_mitigation when the
# forecasters were compared).
ORACLE_HOP, ORACLE_LOOKAHEAD = 6, 40
NUMBERS = {"gru": 2, "lstm": 3, "cnn_lstm": 4, "resnet50_lstm": 5, "xception_lstm": 6, "ar": 7, "persistence": 8,
           "line": 9}


def set_forecasters(models: Path) -> list:
    """0, 1 and the base models the set in `models` carries."""
    import json

    names = [f["name"] for f in json.loads((models / "selection.json").read_text())["forecasters"]]
    return [0, 1] + sorted(NUMBERS[n] for n in names)


def oracle_folder(out: Path, judge: str) -> Path:
    return out / ("per-hop-oracle" if judge == "output" else f"per-hop-oracle-{judge}")


def run(forecaster, models: Path, out: Path, full: bool) -> Path:
    """One campaign with `forecaster` (a number), or the per-hop oracle (a list of them and
    the judge)."""
    if isinstance(forecaster, tuple):
        candidates, judge = forecaster
        folder = oracle_folder(out, judge)
        chosen = ["--oracle", ",".join(map(str, candidates)), "--oracle-judge", judge,
                  "--oracle-hop", str(ORACLE_HOP), "--oracle-lookahead", str(ORACLE_LOOKAHEAD)]
    else:
        folder = out / str(forecaster)
        chosen = ["--set", f"forecaster={forecaster}"]
    cmd = ["cargo", "xtask", "campaign", "--out", str(folder), "--models", str(models)] + chosen
    if not full:
        cmd.append("--smoke")
    print("$", " ".join(cmd), file=sys.stderr, flush=True)
    out = subprocess.run(cmd, cwd=REPO, check=True, stdout=subprocess.PIPE, text=True).stdout
    # The campaign's own last lines say what the oracle chose and how long the runs took.
    for line in out.splitlines():
        if line.startswith(("campaign (", "oracle: ")):
            print(line, file=sys.stderr, flush=True)
    return folder


def rows(path: Path, signal_only: bool = True):
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(f) if not (signal_only and "odometry" in r["link"])]


def rms(values):
    values = list(values)
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else float("nan")


def figures(folder: Path) -> dict:
    attacked = rows(folder / "attacked.csv")
    clean = rows(folder / "clean.csv")
    abrupt = [r for r in attacked if r["class"] == "Abrupt"]
    acted = [r for r in attacked if r["attack"].startswith(ACTED_ON)]
    harm = [float(r["harm"]) for r in attacked]
    return {
        "runs": len(attacked),
        "no_harm": sum(r["no_harm"] == "true" for r in attacked) / len(attacked),
        "worst_harm": max(harm),
        "rms_mitigated": rms(float(r["rms_mitigated"]) for r in attacked),
        "rms_unmitigated": rms(float(r["rms_unmitigated"]) for r in attacked),
        "acted_ratio": rms(float(r["rms_mitigated"]) for r in acted) / rms(float(r["rms_unmitigated"]) for r in acted),
        "median_ratio": statistics.median(
            float(r["max_mitigated"]) / max(float(r["max_unmitigated"]), 1e-9) for r in abrupt),
        "clean_correction": max(float(r["max_correction"]) for r in clean),
        "clean_episodes": sum(int(r["false_alarm_episodes"]) for r in clean),
    }


def key(r) -> tuple:
    return r["route"], r["link"], r["attack"], r["timing"], r["seed"]


def oracle(folders: dict) -> dict:
    """The per-run oracle: for each attacked run, the single base model (2..9) with the
    lowest RMS deviation in that run, chosen in hindsight. A bound no causal selector
    reaches; coarser than the per-hop oracle (one model for the whole run), and judged on
    the robot's deviation where the per-hop oracle is judged on the output's error."""
    per_model = {k: {key(r): r for r in rows(f / "attacked.csv")} for k, f in folders.items() if k >= 2}
    runs = next(iter(per_model.values()))
    best = {run: min((m[run] for m in per_model.values()), key=lambda r: float(r["rms_mitigated"])) for run in runs}
    acted = [r for r in best.values() if r["attack"].startswith(ACTED_ON)]
    return {
        "runs": len(best),
        "rms_mitigated": rms(float(r["rms_mitigated"]) for r in best.values()),
        "acted_ratio": rms(float(r["rms_mitigated"]) for r in acted) / rms(float(r["rms_unmitigated"]) for r in acted),
        "worst_harm": max(float(r["harm"]) for r in best.values()),
        "no_harm": sum(r["no_harm"] == "true" for r in best.values()) / len(best),
    }


def table(results: dict, label: str, best: dict | None = None, per_hop: dict | None = None) -> str:
    any_f = next(iter(results.values()))
    lines = [
        f"Forecasters in the loop ({label}; {any_f['runs']} attacked runs on the signal-only links, "
        f"RMS deviation unmitigated {any_f['rms_unmitigated']:.4f} m):",
        "",
        "| forecaster | no harm | worst harm [m] | RMS deviation [m] | chirps and noise: RMS deviation "
        "mitigated / unmitigated | abrupt: median mitigated / unmitigated "
        "| no attack: largest correction [m] | false-alarm episodes |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for k, f in results.items():
        lines.append(f"| {NAMES[k]} | {100 * f['no_harm']:.1f} % | {f['worst_harm']:.3f} | "
                     f"{f['rms_mitigated']:.4f} | {f['acted_ratio']:.3f} | {f['median_ratio']:.2f} | {f['clean_correction']:.3f} | "
                     f"{f['clean_episodes']} |")
    if best is not None:
        lines.append(f"| per-run oracle: the best base model of each run, in hindsight | {100 * best['no_harm']:.1f} % | "
                     f"{best['worst_harm']:.3f} | {best['rms_mitigated']:.4f} | {best['acted_ratio']:.3f} | | | |")
    what = {"output": "the output nearest the genuine measurement",
            "deviation": "the robot nearest its no-attack path"}
    for judge, f in (per_hop or {}).items():
        lines.append(f"| per-hop oracle (greedy): in each hop of {ORACLE_HOP} samples the base model with {what[judge]} "
                     f"over the hop and the {ORACLE_LOOKAHEAD * 0.05:g} s after, in hindsight | "
                     f"{100 * f['no_harm']:.1f} % | {f['worst_harm']:.3f} | "
                     f"{f['rms_mitigated']:.4f} | {f['acted_ratio']:.3f} | {f['median_ratio']:.2f} | "
                     f"{f['clean_correction']:.3f} | {f['clean_episodes']} |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--full", action="store_true", help="the full matrix instead of the smoke subset")
    p.add_argument("--models", type=Path, default=REPO / "models" / "plant",
                   help="folder with selection.json (default: the FMU's set, models/plant)")
    p.add_argument("--label", default=None, help="name of the model set in the table")
    p.add_argument("--forecasters", type=int, nargs="*", default=None,
                   help="default: 0, 1 and every base model of the set")
    p.add_argument("--per-hop-oracle", action="store_true",
                   help="add the greedy per-hop oracle over the base models among --forecasters")
    p.add_argument("--out", type=Path, default=None, help="default out/forecasters/LABEL")
    p.add_argument("--table-only", action="store_true", help="the table from the runs already in --out")
    a = p.parse_args()
    label = a.label or a.models.resolve().name
    a.forecasters = a.forecasters if a.forecasters is not None else set_forecasters(a.models)
    out = a.out or REPO / "out" / "forecasters" / label
    folders = {k: out / str(k) if a.table_only else run(k, a.models.resolve(), out, a.full) for k in a.forecasters}
    results = {k: figures(f) for k, f in folders.items()}
    # The oracle over the base models needs at least two of them.
    best = oracle(folders) if sum(k >= 2 for k in folders) >= 2 else None
    per_hop = None
    if a.per_hop_oracle:
        base = [k for k in a.forecasters if k >= 2]
        if len(base) < 2:
            p.error("--per-hop-oracle needs at least two base models (2..9) among --forecasters")
        per_hop = {}
        for judge in ("output", "deviation"):
            folder = (oracle_folder(out, judge) if a.table_only
                      else run((base, judge), a.models.resolve(), out, a.full))
            per_hop[judge] = figures(folder)
    text = table(results, f"{label}, {'full' if a.full else 'smoke'}", best, per_hop)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
