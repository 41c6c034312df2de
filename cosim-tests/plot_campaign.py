"""The campaign's heat map: per attack (rows) and link (columns), the median over routes,
timings and seeds of the attacked robot's largest deviation mitigated / unmitigated, with
the number of runs that do harm (mitigated > unmitigated + 0.02 m) written in red.

Usage: python cosim-tests/plot_campaign.py [DIR]   (DIR: the campaign's output, default
out/campaign; writes DIR/heatmap.png)
"""

import csv
import os
import sys

import numpy as np


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "campaign")
    with open(os.path.join(folder, "attacked.csv")) as f:
        rows = list(csv.DictReader(f))
    attacks = list(dict.fromkeys(r["attack"] for r in rows))
    links = list(dict.fromkeys(r["link"] for r in rows))
    ratio = np.full((len(attacks), len(links)), np.nan)
    harm = np.zeros((len(attacks), len(links)), int)
    for i, a in enumerate(attacks):
        for j, l in enumerate(links):
            sel = [r for r in rows if r["attack"] == a and r["link"] == l]
            m = np.array([float(r["max_mitigated"]) for r in sel])
            u = np.array([float(r["max_unmitigated"]) for r in sel])
            ratio[i, j] = np.median(m / np.maximum(u, 1e-3))
            harm[i, j] = sum(r["no_harm"] == "false" for r in sel)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 9))
    im = ax.imshow(ratio, cmap="viridis", vmin=0.0, vmax=1.2, aspect="auto")
    ax.set_xticks(range(len(links)), links, rotation=20, ha="right", fontsize=8)
    ax.set_yticks(range(len(attacks)), attacks, fontsize=8)
    for i in range(len(attacks)):
        for j in range(len(links)):
            text = f"{ratio[i, j]:.2f}" + (f"\n{harm[i, j]} harm" if harm[i, j] else "")
            ax.text(j, i, text, ha="center", va="center", fontsize=7, color="red" if harm[i, j] else "white")
    fig.colorbar(im, ax=ax, label="median max deviation, mitigated / unmitigated")
    ax.set_title(f"No-harm campaign: {len(rows)} attacked runs", fontsize=10)
    fig.tight_layout()
    path = os.path.join(folder, "heatmap.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
