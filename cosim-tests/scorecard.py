"""The no-harm issue's targets against campaign folders: one row per target, what it asks,
what the folders give and whether that meets it. Folders of `cargo xtask campaign`
(`attacked.csv`, `clean.csv`) and of `cargo xtask working-day` (`episodes.csv`,
`clean.csv`), in any mix; each figure is taken over all of them.

    .venv/bin/python cosim-tests/scorecard.py DIR [DIR ...]

Prints a Markdown table. Needs the standard library only."""

import csv
import math
import os
import statistics
import sys

from harm_counts import AWAY_M

# The targets, as the issue states them.
CORRECTION_M = 0.1  # |y_corrected - y| without attack, at every sample
EPISODES_PER_10_MIN = 1.0  # false-alarm episodes per link without attack
EPISODE_S = 1.0  # each false alarm cleared within
ODOMETRY_M = 0.05  # largest deviation under any attack, with odometry
ABRUPT_M = 0.15  # largest deviation under an abrupt attack, signal only
# A run under attack with odometry that deviates no more than the same route and seed with
# a noise-free sensor in the link (and no mitigation), plus this, is removed as well as a
# perfect sensor would remove it.
NOISE_FREE_SLACK_M = 0.005


def read(folder, name):
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def load(folders):
    """(attacked rows, clean rows) over the folders; each row keeps its folder, and a clean
    row has its duration in seconds."""
    attacked, clean = [], []
    for folder in folders:
        runs = read(folder, "attacked.csv")
        if runs is None:
            runs = read(folder, "episodes.csv")
        rows = read(folder, "clean.csv")
        if runs is None or rows is None:
            raise SystemExit(f"{folder}: neither a campaign's nor a working day's folder")
        for r in runs:
            r["folder"] = folder
        for r in rows:
            r["folder"] = folder
            r["seconds"] = float(r["duration"]) if "duration" in r else 3600.0 * float(r["hours"])
        attacked += runs
        clean += rows
    return attacked, clean


def share(n, of):
    """n / of in percent, rounded down to 0.1 %: 100.0 % only when every run counts."""
    return f"{math.floor(1000 * n / of) / 10:.1f} %" if of else "—"


def odometry(row):
    return "odometry" in row["link"]


def noise_free_deviation(clean):
    """The noise-free sensor's deviation by (folder, route, link, seed); a working day has no
    route. A run without its clean twin counts as beyond it."""
    return {(r["folder"], r.get("route"), r["link"], r["seed"]): float(r["max_deviation_noise_free"]) for r in clean}


def scorecard(attacked, clean):
    """The rows: (target, what it asks, what was measured, met: True, False or None where
    the target has no figure to meet)."""
    rows = []
    harm = [r for r in attacked if r["no_harm"] == "false"]
    worst_harm = max((float(r["harm"]) for r in harm), default=0.0)
    rows.append((
        "no harm",
        "mitigated largest deviation ≤ unmitigated + 0.02 m in every attacked run",
        f"{len(attacked) - len(harm)} of {len(attacked)} ({share(len(attacked) - len(harm), len(attacked))})"
        + (f"; {len(harm)} with harm, worst {worst_harm:.3f} m" if harm else ""),
        not harm,
    ))
    hours = sum(r["seconds"] for r in clean) / 3600.0
    correction = max((float(r["max_correction"]) for r in clean), default=0.0)
    rows.append((
        "no false correction",
        f"without attack, \\|y_corrected − y\\| ≤ {CORRECTION_M:g} m at every sample",
        f"worst {correction:.3f} m over {len(clean)} runs ({hours:.1f} h)",
        correction <= CORRECTION_M,
    ))
    # A run shorter than 10 minutes is counted as 10 minutes: one episode in it is one in
    # those 10 minutes.
    rate = max((int(r["false_alarm_episodes"]) / (max(r["seconds"], 600.0) / 600.0) for r in clean), default=0.0)
    alarmed = sum(int(r["false_alarm_episodes"]) > 0 for r in clean)
    rows.append((
        "false alarms",
        f"without attack, ≤ {EPISODES_PER_10_MIN:g} episode per 10 minutes per link (a shorter run counted as 10 minutes)",
        f"worst {rate:.2f} per 10 minutes; {alarmed} of {len(clean)} runs have one",
        rate <= EPISODES_PER_10_MIN,
    ))
    longest = max((float(r["longest_episode"]) for r in clean), default=0.0)
    rows.append((
        "false alarms cleared",
        f"each cleared within {EPISODE_S:g} s",
        f"longest {longest:.2f} s",
        longest <= EPISODE_S,
    ))
    odo = [r for r in attacked if odometry(r)]
    over = [r for r in odo if float(r["max_mitigated"]) > ODOMETRY_M]
    reference = noise_free_deviation(clean)
    as_perfect = sum(
        float(r["max_mitigated"])
        <= reference.get((r["folder"], r.get("route"), r["link"], r["seed"]), -math.inf) + NOISE_FREE_SLACK_M
        for r in over
    )
    rows.append((
        "with odometry",
        f"every attack ≤ {ODOMETRY_M:g} m largest deviation",
        f"{len(over)} of {len(odo)} runs over, worst {max((float(r['max_mitigated']) for r in odo), default=0.0):.3f} m; "
        f"{as_perfect} of them within {NOISE_FREE_SLACK_M:g} m of the noise-free sensor's deviation",
        not over,
    ))
    abrupt = [r for r in attacked if not odometry(r) and r["class"] == "Abrupt"]
    over = [r for r in abrupt if float(r["max_mitigated"]) > ABRUPT_M]
    ratios = [
        float(r["max_mitigated"]) / float(r["max_unmitigated"]) for r in abrupt if float(r["max_unmitigated"]) > 0
    ]
    rows.append((
        "signal only, abrupt",
        f"chirps, biases ≥ 0.3 m, noise, sums, squares, replay ≤ {ABRUPT_M:g} m largest deviation",
        f"{len(over)} of {len(abrupt)} runs over, worst {max((float(r['max_mitigated']) for r in abrupt), default=0.0):.3f} m; "
        f"median mitigated / unmitigated {statistics.median(ratios) if ratios else float('nan'):.2f}",
        not over,
    ))
    subtle = [r for r in attacked if not odometry(r) and r["class"] == "Subtle"]
    detected = sum(r["detection_delay"] != "" for r in subtle)
    subtle_harm = sum(r["no_harm"] == "false" for r in subtle)
    rows.append((
        "signal only, subtle",
        "ramps and the 0.1 m bias: reported as not detected where they are not, and no harm",
        f"{detected} of {len(subtle)} detected; {subtle_harm} with harm",
        subtle_harm == 0,
    ))
    outside = max((float(r["max_error_outside"]) for r in attacked), default=0.0)
    away = sum(float(r["max_mitigated"]) > AWAY_M for r in attacked)
    away_unmitigated = sum(float(r["max_unmitigated"]) > AWAY_M for r in attacked)
    bounded = sum(int(r["degraded_samples"]) > 0 for r in attacked)
    rows.append((
        "a free run never runs away",
        "the FMU bounds how long and how far it extrapolates, and says so on `status`",
        f"{bounded} attacked runs reach the bound (`status` = 2); largest \\|y_corrected − y\\| outside attacks "
        f"{outside:.3f} m; more than {AWAY_M:g} m from the twin: {away} mitigated, {away_unmitigated} unmitigated",
        None,
    ))
    return rows


def table(rows):
    mark = {True: "met", False: "**not met**", None: "—"}
    lines = ["| target | asks | measured | |", "|---|---|---|---|"]
    lines += [f"| {name} | {asks} | {measured} | {mark[met]} |" for name, asks, measured, met in rows]
    return "\n".join(lines)


def main(folders):
    print(table(scorecard(*load(folders))))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
