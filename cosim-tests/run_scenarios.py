"""The demo: Scenarios I and II of the paper (§4.B) co-simulated through fmpy.

For each scenario it runs no attack / chirp attack unmitigated / chirp attack mitigated
(and Scenario I again without the odometry input, and no attack with the learned stack
in the loop), prints a table of the attacked robot's
deviation from the no-attack run, writes one CSV per run and PNG plots like the paper's
Fig. 6 and Fig. 8 (paths) and the attacked link over time. A second table reports slow
ramp attacks, which a residual test finds hard; a third compares every `forecaster` in
the loop: the least-squares AR, the learned stack, and each of its base models alone.

Usage: python cosim-tests/run_scenarios.py [--dist dist] [--out out]
"""

import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cosim.scenario import N, Setup, attacked_robot, deviation, run  # noqa: E402

RAMP = {"kind": 2, "t_start": 3.0, "t_stop": 10.0}
# The paper's straight line has no maneuver during the attack, so a free run may last the
# whole 7 s chirp; the default bound (max_mitigation = 5 s) is chosen from the campaign.
LONG_FREE_RUN = {"max_mitigation": 10.0}
# The same without the plausibility envelope: the output is the free run itself, as the
# paper's setting of a straight line with nothing maneuvering allows.
LONG_FREE_RUN_NO_ENVELOPE = {"max_mitigation": 10.0, "accel_limit": 0.0}
# `forecaster` values of FdiMitigation (the numbers `selected_model` reports).
FORECASTERS = {
    "least-squares AR(2) (default)": 0,
    "learned stack (eq 3.13)": 1,
    "GRU": 2,
    "LSTM": 3,
    "CNN-LSTM": 4,
    "ResNet-50-LSTM": 5,
    "Xception-LSTM": 6,
    "AR(1) on the window": 7,
    "persistence": 8,
    "straight line of the newest 20": 9,
}


def write_csv(path, r):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        head = ["time"] + [f"robot{i}_{c}" for i in range(1, N + 1) for c in ("x", "y", "theta")] + list(r.link)
        w.writerow(head)
        for k, t in enumerate(r.time):
            row = [f"{t:.4f}"] + [f"{v:.9g}" for v in r.pose[k].ravel()] + [f"{r.link[c][k]:.9g}" for c in r.link]
            w.writerow(row)


def plot_paths(path, scenario, clean, attacked, mitigated):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.plot(clean.reference[:, 0, 0], clean.reference[:, 0, 1], "k:", lw=1, label="leader reference")
    colors = ["C0", "C1", "C2", "C3"]
    for i in range(N):
        ax.plot(clean.pose[:, i, 0], clean.pose[:, i, 1], color=colors[i], lw=1, ls="--", label=f"robot {i + 1}, no attack")
        ax.plot(attacked.pose[:, i, 0], attacked.pose[:, i, 1], color=colors[i], lw=0.8, alpha=0.5, label=f"robot {i + 1}, attacked")
        ax.plot(mitigated.pose[:, i, 0], mitigated.pose[:, i, 1], color=colors[i], lw=1.6, label=f"robot {i + 1}, mitigated")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Scenario {'I' if scenario == 1 else 'II'}: chirp on link[{1},{1 if scenario == 1 else 2}].x")
    ax.axis("equal")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_link(path, scenario, r):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    L = r.link
    a1.plot(r.time, L["y_attacked"], color="C3", lw=0.8, label="y_attacked (received)")
    a1.plot(r.time, L["y"], "k", lw=1.2, label="y (genuine measurement)")
    a1.plot(r.time, L["y_corrected"], "C0--", lw=1.2, label="y_corrected")
    a1.set_ylabel("x [m]")
    a1.legend(fontsize=7)
    a2.plot(r.time, L["a"], "k", lw=1.2, label="a (injected)")
    a2.plot(r.time, L["attack_estimate"], "C1--", lw=1.2, label="attack_estimate")
    a2.fill_between(r.time, -4.5, 4.5, where=L["alarm"] > 0.5, color="C3", alpha=0.1, label="alarm")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("a [m]")
    a2.legend(fontsize=7)
    a1.set_title(f"Scenario {'I' if scenario == 1 else 'II'}: the attacked link with FdiMitigation")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def stats(d):
    return d.max(), float(np.sqrt(np.mean(d**2)))


def first_alarm(r, t0=3.0):
    on = np.nonzero((r.link["alarm"] > 0.5) & (r.time >= t0))[0]
    return r.time[on[0]] - t0 if on.size else float("nan")


def cleared_after(r, t_end=10.0):
    """Seconds from the attack's end to the last alarm edge (NaN if it never clears)."""
    alarm = r.link["alarm"] > 0.5
    if alarm[-1]:
        return float("nan")
    on = np.nonzero(alarm)[0]
    return r.time[on[-1] + 1] - t_end if on.size else float("nan")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--dist", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "dist"))
    p.add_argument("--out", default="out")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)

    print("Chirp attack (amplitude 4 m, 0.2 -> 2 Hz, 3 s to 10 s), sensor noise 0.02 m, 15 s.")
    print("Deviation of the attacked robot's true path from the no-attack run [m]:\n")
    print(f"{'scenario':<10} {'run':<44} {'max':>8} {'rms':>8} {'alarm after':>12} {'clears after end':>17}")
    rows = []
    for sc in (1, 2):
        clean = run(Setup(scenario=sc, attack=False, mitigation=False), args.dist)
        runs = {
            "no attack": clean,
            "attack, unmitigated": run(Setup(scenario=sc, attack=True, mitigation=False), args.dist),
            "attack, mitigated": run(Setup(scenario=sc, attack=True, mitigation=True), args.dist),
            "attack, mitigated, free run up to 10 s": run(Setup(scenario=sc, attack=True, mitigation=True, mitigation_parameters=LONG_FREE_RUN), args.dist),
            "attack, mitigated, up to 10 s, no envelope": run(Setup(scenario=sc, attack=True, mitigation=True, mitigation_parameters=LONG_FREE_RUN_NO_ENVELOPE), args.dist),
            "no attack, mitigation in the loop": run(Setup(scenario=sc, attack=False, mitigation=True), args.dist),
        }
        if sc == 2:
            # Robot 2's own sensor as y_reference (README, "Relative links").
            runs["attack, mitigated, relative to robot 2"] = run(Setup(scenario=2, attack=True, mitigation=True, relative=True), args.dist)
        if sc == 1:
            runs["attack, mitigated, no odometry"] = run(Setup(scenario=1, attack=True, mitigation=True, use_aux=False), args.dist)
            runs["attack, mitigated, no odometry, up to 10 s"] = run(Setup(scenario=1, attack=True, mitigation=True, use_aux=False, mitigation_parameters=LONG_FREE_RUN), args.dist)
        stack = {"forecaster": 1}
        runs["no attack, learned stack in the loop"] = run(Setup(scenario=sc, attack=False, use_aux=False, mitigation_parameters=stack), args.dist)
        name = "I" if sc == 1 else "II"
        for label, r in runs.items():
            mx, rms = stats(deviation(r, clean, attacked_robot(sc)))
            attacked_mitigated = "mitigat" in label and "attack," in label
            alarm = first_alarm(r) if attacked_mitigated else float("nan")
            clear = cleared_after(r) if attacked_mitigated else float("nan")
            alarm_s = f"{alarm:.2f} s" if np.isfinite(alarm) else "-"
            clear_s = f"{clear:.2f} s" if np.isfinite(clear) else "-"
            print(f"{name:<10} {label:<44} {mx:8.3f} {rms:8.3f} {alarm_s:>12} {clear_s:>17}")
            rows.append((name, label, mx, rms))
            write_csv(os.path.join(args.out, f"scenario{sc}_{label.replace(', ', '_').replace(' ', '-')}.csv"), r)
        plot_paths(os.path.join(args.out, f"scenario{sc}_paths.png"), sc, clean, runs["attack, unmitigated"], runs["attack, mitigated"])
        plot_link(os.path.join(args.out, f"scenario{sc}_link.png"), sc, runs["attack, mitigated"])

    print("\nSlow ramp attacks (rate in m/s from 3 s to 10 s), mitigated; deviation [m] and detection delay:\n")
    print(f"{'scenario':<10} {'forecaster':<18} {'rate':>6} {'max':>8} {'rms':>8} {'unmitigated max':>16} {'alarm after':>12}")
    for sc, aux in ((1, True), (1, False), (2, False)):
        clean = run(Setup(scenario=sc, attack=False, mitigation=False), args.dist)
        for rate in (0.05, 0.1, 0.2):
            params = dict(RAMP, ramp_rate=rate)
            m = run(Setup(scenario=sc, attack=True, mitigation=True, use_aux=aux, attack_parameters=params), args.dist)
            u = run(Setup(scenario=sc, attack=True, mitigation=False, attack_parameters=params), args.dist)
            mx, rms = stats(deviation(m, clean, attacked_robot(sc)))
            umx, _ = stats(deviation(u, clean, attacked_robot(sc)))
            alarm = first_alarm(m)
            alarm_s = f"{alarm:.2f} s" if np.isfinite(alarm) else "never"
            kind = "ARX + odometry" if aux else "AR, signal only"
            print(f"{'I' if sc == 1 else 'II':<10} {kind:<18} {rate:6.2f} {mx:8.3f} {rms:8.3f} {umx:16.3f} {alarm_s:>12}")

    print("\nEach forecaster alone in the loop, chirp attack, signal only; deviation [m]:\n")
    print("(Stage I: share of the samples at each complexity level, 0 = not classified yet; model: the")
    print("selected_model that served the most samples during the attack, 0 = eq 3.13 fallback mean;")
    print("fallback: the learned stack's share of the classified samples on the eq 3.13 fallback mean)\n")
    print(f"{'scenario':<10} {'forecaster':<32} {'max':>8} {'rms':>8} {'clears after end':>17}  {'Stage I levels 0/1/2/3 %':<26} {'model in attack':>15} {'fallback':>9}")
    for sc in (1, 2):
        clean = run(Setup(scenario=sc, attack=False, mitigation=False), args.dist)
        for label, number in FORECASTERS.items():
            r = run(Setup(scenario=sc, use_aux=False, mitigation_parameters={"forecaster": number}), args.dist)
            mx, rms = stats(deviation(r, clean, attacked_robot(sc)))
            clear = cleared_after(r)
            clear_s = f"{clear:.2f} s" if np.isfinite(clear) else "never"
            levels = "/".join(f"{100 * np.mean(r.link['complexity_level'] == lv):.0f}" for lv in range(4))
            during = r.link["selected_model"][(r.time >= 3.0) & (r.time < 10.0)].astype(int)
            model = np.bincount(during).argmax()
            classified = r.link["complexity_level"] > 0
            fallback = f"{100 * np.mean(r.link['selected_model'][classified] == 0):.0f} %" if number == 1 else "-"
            print(f"{'I' if sc == 1 else 'II':<10} {label:<32} {mx:8.3f} {rms:8.3f} {clear_s:>17}  {levels:<26} {model:>15} {fallback:>9}")
    print(f"\nCSV files and plots: {os.path.abspath(args.out)}")


if __name__ == "__main__":
    main()
