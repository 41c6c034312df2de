"""Step `select`: model assignment (eq 3.12), thresholds τ_c, selection (eq 3.13) and the
evaluation of the stacked framework on the switching test series; writes
models/selection.json and the section `selection` of models/results.json.

Inputs: out/models/predictions.npz and classifier_zeta<Z>.npz (the training steps),
models/times.json (`cargo run --release -p fdi-tools --bin measure-times`).

Eq 3.12 normalisation. For level i, R̃_l = (RMSE_l − min_m RMSE_m) / (max_m RMSE_m −
min_m RMSE_m) over the candidate base models m, and T̃_l the same min-max rescaling of
the measured mean inference times. Both terms then run from 0 (the best candidate) to
1 (the worst), and ε is the weight of accuracy against speed on that common scale: ε = 1
picks the most accurate model, ε = 0 the fastest.
"""

import argparse

import numpy as np

from .common import (CLASSES, RESULTS, SELECTION, TIMES, WINDOW, HORIZON, WORK,
                     load_json, save_json, update_results)
from . import data
from .forecasters import NETWORKS
from .train_forecasters import rmse

EPSILON = 0.4
HOP = 6  # M − L: a new classification every 6 samples
SAMPLE_PERIOD_MS = 50.0  # the robots' T_s, the real-time budget the classifier must fit
TAU_GRID = np.round(np.arange(0.35, 0.991, 0.01), 2)
TAU_PRECISION = 0.95
PAPER_SUBSET = ("gru", "cnn_lstm", "xception_lstm")  # Table 4.7, n = 3


def model_names(results) -> list:
    return list(NETWORKS) + ["ar", "persistence"]


def time_key(name: str, results) -> str:
    return f"ar{results['forecasters']['ar']['order']}" if name == "ar" else name


def assign(names, rmse_by_level: dict, times: dict, epsilon: float) -> list:
    t = np.array([times[n] for n in names])
    t_n = (t - t.min()) / (t.max() - t.min())
    out = []
    for level in (1, 2, 3):
        r = np.array([rmse_by_level[n][str(level)] for n in names])
        r_n = (r - r.min()) / (r.max() - r.min())
        score = epsilon * r_n + (1 - epsilon) * t_n
        best = int(np.argmin(score))
        out.append({"level": level, "model": names[best], "rmse": float(r[best]), "time_us": float(t[best]),
                    "scores": {n: {"rmse": float(r[i]), "rmse_norm": float(r_n[i]), "time_norm": float(t_n[i]),
                                   "score": float(score[i])} for i, n in enumerate(names)}})
    return out


def fit_tau(conf: np.ndarray, label: np.ndarray, precision: float = TAU_PRECISION, min_images: int = 5,
            grid: np.ndarray = TAU_GRID) -> list:
    """τ_c^i: the smallest threshold of `grid` at which the validation images classified as
    level i with confidence >= τ (at least `min_images` of them) are right at least
    `precision` of the time (eq 3.13); the grid's last when none is."""
    top = conf.argmax(axis=1)
    top_conf = conf.max(axis=1)
    taus = []
    for i in range(conf.shape[1]):
        chosen = float(grid[-1])
        for tau in grid:
            m = (top == i) & (top_conf >= tau)
            if m.sum() >= min_images and (label[m] == i).mean() >= precision:
                chosen = float(tau)
                break
        taus.append(chosen)
    return taus


def latest_image(t: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Index of the newest image complete before target t (−1 when none).

    `ends` are the generator's exclusive span ends: an image is ready once sample
    end − 1 is in, so it serves every target t >= end.
    """
    return np.searchsorted(ends, t, side="right") - 1


def stacked(preds: dict, part: str, names, assignment, conf, ends, label, taus, times, t_cls, min_target=0):
    """The stacked framework on a part's windows whose target t has an image before it
    (and t >= min_target)."""
    t = preds[f"{part}/t"]
    y = preds[f"{part}/y"]
    img = latest_image(t, ends)
    ok = (img >= 0) & (t >= min_target)
    t, y, img = t[ok], y[ok], img[ok]
    pure = preds[f"{part}/pure"][ok].astype(bool)
    base = np.stack([preds[f"{part}/{n}"][ok] for n in names])  # (models, windows)
    c = conf[img]
    top = c.argmax(axis=1)
    top_conf = c.max(axis=1)
    confident = top_conf >= np.asarray(taus)[top]
    assigned = np.array([names.index(a["model"]) for a in assignment])
    pick = base[assigned[top], np.arange(len(t))]
    mean_all = base.mean(axis=0)
    framework = np.where(confident, pick, mean_all)
    # Perfect classifier: the image's generating class picks the assigned model.
    true_pick = base[assigned[label[img]], np.arange(len(t))]
    # Oracles: best base model per sample, and per classification hop, in hindsight.
    err = (base - y[None, :]) ** 2
    oracle_sample = base[err.argmin(axis=0), np.arange(len(t))]
    oracle_hop = np.empty_like(y)
    for k in np.unique(img):
        m = img == k
        oracle_hop[m] = base[err[:, m].mean(axis=1).argmin(), m]
    tm = np.array([times[n] for n in names])
    per_step = np.where(confident, tm[assigned[top]], tm.sum()) + t_cls / HOP
    out = {
        "windows": int(len(t)),
        "first_target": int(t[0]),
        "confident_fraction": float(confident.mean()),
        "stacked_rmse": rmse(framework, y),
        "stacked_time_us": float(per_step.mean()),
        "stacked_worst_step_us": float(tm.sum() + t_cls),
        "perfect_classifier_rmse": rmse(true_pick, y),
        "oracle_sample_rmse": rmse(oracle_sample, y),
        "oracle_hop_rmse": rmse(oracle_hop, y),
        "base_rmse": {n: rmse(base[i], y) for i, n in enumerate(names)},
        "mean_all_rmse": rmse(mean_all, y),
        "mean_all_time_us": float(tm.sum()),
        "mean_nets_rmse": rmse(base[[names.index(n) for n in NETWORKS]].mean(axis=0), y),
        "mean_nets_time_us": float(sum(times[n] for n in NETWORKS)),
        "mean_subset_rmse": rmse(base[[names.index(n) for n in PAPER_SUBSET]].mean(axis=0), y),
        "mean_subset_time_us": float(sum(times[n] for n in PAPER_SUBSET)),
        "selected_counts": {n: int(((assigned[top] == i) & confident).sum()) for i, n in enumerate(names)},
        "fallback_count": int((~confident).sum()),
    }
    # The same on the windows whose span and target share one generating class: what is
    # left when the class switches (and their jumps) are taken out.
    out["pure_windows"] = int(pure.sum())
    out["pure_rmse"] = {"stacked": rmse(framework[pure], y[pure]), "mean_all": rmse(mean_all[pure], y[pure]),
                        "oracle_hop": rmse(oracle_hop[pure], y[pure]),
                        **{n: rmse(base[i][pure], y[pure]) for i, n in enumerate(names)}}
    # Per generating class of the target (what each class costs the whole-series RMSE).
    level = preds[f"{part}/level"][ok]
    out["level_rmse"] = {str(c): {"targets": int((level == c).sum()),
                                  "stacked": rmse(framework[level == c], y[level == c]),
                                  **{n: rmse(base[i][level == c], y[level == c]) for i, n in enumerate(names)}}
                         for c in (1, 2, 3)}
    s = out["stacked_rmse"]
    # Eq 4.10 takes |·|, which hides whether the framework is better or worse; we keep the
    # sign: positive = the stacked framework has the lower RMSE.
    out["imp"] = {n: (r - s) / r * 100 for n, r in out["base_rmse"].items()}
    return out


def choose_zeta(classifiers: dict, times: dict) -> int:
    """The smallest ζ whose validation accuracy is within one point of the best trained
    one and whose tract time stays under a tenth of the robots' sample period."""
    best = max(c["validation_accuracy"] for c in classifiers.values())
    fits = [int(z) for z, c in classifiers.items()
            if c["validation_accuracy"] >= best - 1.0 and times[f"classifier_zeta{z}"] <= SAMPLE_PERIOD_MS * 100]
    return min(fits) if fits else min(int(z) for z in classifiers)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epsilon", type=float, default=EPSILON)
    parser.add_argument("--zeta", type=int, help="default classifier (chosen from the sweep when absent)")
    args = parser.parse_args(argv)

    results = load_json(RESULTS)
    measured = load_json(TIMES)["models"]
    names = model_names(results)
    times = {n: measured[time_key(n, results)]["mean_us"] for n in names}
    classifiers = {z: c for z, c in results["classifier"].items() if f"classifier_zeta{z}" in measured}
    cls_times = {f"classifier_zeta{z}": measured[f"classifier_zeta{z}"]["mean_us"] for z in classifiers}
    zeta = args.zeta or choose_zeta(classifiers, cls_times)
    preds = dict(np.load(WORK / "predictions.npz"))

    rmse_val = {n: results["forecasters"][n]["validation_rmse_pure"] for n in names}
    assignment = assign(names, rmse_val, times, args.epsilon)
    cls = dict(np.load(WORK / f"classifier_zeta{zeta}.npz"))
    taus = fit_tau(cls["validation/confidence"], cls["validation/label"])
    t_cls = cls_times[f"classifier_zeta{zeta}"]
    evaluation = {
        part: stacked(preds, part, names, assignment, cls[f"{part}/confidence"], cls[f"{part}/end"],
                      cls[f"{part}/label"], taus, times, t_cls)
        for part in ("validation", "test")
    }

    # The same evaluation with the assignment made on accuracy alone (ε = 1).
    accuracy_only = assign(names, rmse_val, times, 1.0)
    evaluation["test_accuracy_only"] = {
        "assignment": [a["model"] for a in accuracy_only],
        **stacked(preds, "test", names, accuracy_only, cls["test/confidence"], cls["test/end"],
                  cls["test/label"], taus, times, t_cls),
    }

    forecasters = []
    for n in names:
        info = results["forecasters"][n]
        spec = {"name": n, "inputs": ["signal"], "time_us": times[n]}
        if n in NETWORKS:
            o = info["onnx"]
            spec.update({"kind": "onnx",
                         "onnx": {"file": o["file"], "sha256": o["sha256"], "input_shape": o["input"]["shape"],
                                  "output_shape": o["output"]["shape"]},
                         "normalisation": {"std_floor": 1e-6}, "tensors": info["tensors"]})
        elif n == "ar":
            spec.update({"kind": "least_squares_ar", "order": info["order"]})
        else:
            spec.update({"kind": "persistence"})
        forecasters.append(spec)
    config = {
        "format_version": 1,
        "generated_by": "python -m models.train select",
        "data": {"generator": "cargo run --release -p fdi-tools --bin stage1 -- generate"
                              + ("" if data.BENCHMARK == "segments" else f" --variant {data.BENCHMARK}"),
                 "variant": data.BENCHMARK,
                 "seed": data.manifest(zeta)["seed"], "code_version": data.manifest(zeta)["code_version"]},
        "window": WINDOW,
        "horizon": HORIZON,
        "levels": [{"level": i + 1, "name": c} for i, c in enumerate(CLASSES)],
        "classifier": f"classifier_zeta{zeta}",
        "classifiers": [
            {"name": f"classifier_zeta{z}",
             "onnx": {"file": c["onnx"]["file"], "sha256": c["onnx"]["sha256"],
                      "input_shape": c["onnx"]["input"]["shape"], "output_shape": c["onnx"]["output"]["shape"]},
             "zeta": c["zeta"], "channels": c["channels"], "normalisation": c["normalisation"],
             "tensors": c["tensors"], "time_us": cls_times[f"classifier_zeta{z}"]}
            for z, c in sorted(classifiers.items(), key=lambda kv: int(kv[0]))
        ],
        "forecasters": forecasters,
        "assignment": {
            "epsilon": args.epsilon,
            "normalisation": "per level, RMSE and T each min-max rescaled over the candidate base models "
                             "(0 = best candidate, 1 = worst); RMSE on the pure validation windows of the level, "
                             "T the mean single-call time measured by measure-times",
            "per_level": [{"level": a["level"], "model": a["model"], "rmse": a["rmse"]} for a in assignment],
        },
        "selection": {"tau_c": taus, "fallback": names,
                      "rule": f"tau_c^i: smallest threshold with validation precision >= {TAU_PRECISION} "
                              "for images classified as level i (eq 3.13)"},
        "times": {"command": "cargo run --release -p fdi-tools --bin measure-times", "unit": "us"},
    }
    save_json(SELECTION, config)
    update_results("selection", {"zeta": zeta, "epsilon": args.epsilon, "assignment": assignment, "tau_c": taus,
                                 "times_us": times, "classifier_times_us": cls_times, "evaluation": evaluation})
    ev = evaluation["test"]
    print(f"ζ = {zeta}; assignment {[a['model'] for a in assignment]}; τ_c {taus}")
    print(f"test: stacked {ev['stacked_rmse']:.4f}, oracle/sample {ev['oracle_sample_rmse']:.4f}, "
          f"oracle/hop {ev['oracle_hop_rmse']:.4f}, mean all {ev['mean_all_rmse']:.4f}")


if __name__ == "__main__":
    main()
