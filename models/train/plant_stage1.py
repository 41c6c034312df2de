"""Step `plant-stage1`: Stage I for the plant (issue 11, items 3 and 4).

The benchmark classifier needs 102 samples (5.1 s at the robots' 20 Hz) for its first image,
and its levels are the benchmark's generating classes, which a robot's position does not
have. Here Stage I is rebuilt for the plant:

- **Frames at the plant's rate.** M = 12 samples, L = 6 (a new image every 6 samples, as
  with the paper's frames, so `classifier_steps` keeps its range 1–6), c' = 2 frames per
  image, ζ = 16: an image spans 18 samples (0.9 s), so the first classification is
  complete at sample 20 (1.0 s) with the FMU's default `classifier_steps` = 3. The scales
  follow the same MATLAB rule at M = 12.
- **Levels that mean something for this plant: the base model that wins the window in
  hindsight.** In an alarm the forecaster runs free, at most `max_mitigation` (2 s) by
  default when these labels were made (5 s now). For each trusted window the label is the one of three free runs with the
  lowest RMS error over the next 2 s: persistence (level 1: holding still), the straight
  line of the newest 20 samples (level 2: steady motion) and the plant-trained
  Xception-LSTM (level 3: the departures from the line a network learned: stops coming,
  turns, speed changes). The classifier thus learns a selector, and eq 3.12 then assigns
  each level the base model with the best score on the validation windows it classifies
  as that level.
- **Eq 3.13 live.** τ_c per level: the smallest threshold of a grid from 0.35 to 0.99 at
  which the validation windows classified as that level with at least that confidence are
  right at least a precision P of the time (0.99 when none is). P (0.40 to 0.95) and the
  fallback (the mean of every base model, as the paper's, of the five networks and the
  line, or of the two best networks and/or the line: FALLBACKS) are chosen together: the
  pair with the lowest eq 3.13 free-run RMSE on the validation windows among the fallbacks
  within the real-time budget (at most two network inferences per step). The paper's P = 0.95 with the mean of every base model is reported
  beside it. The share of windows that fall back to the mean is reported on the test
  windows.

Measured on test windows (open loop, 2 s free runs): every single candidate, the eq 3.13
selection, the selection without thresholds, and the per-window oracle among the base
models; `results.json` section `stage1`.

Images: `target/release/stage1 images` (the online stack's own Stage I, streamed), so the
training images are bit for bit the FMU's. Networks run in onnxruntime on the committed
ONNX files, batch 1, in two processes.

Writes models/plant/onnx/classifier_plant.onnx, tensors/classifier_plant_*.npy and the
section `stage1` of models/plant/results.json; `plant-select` turns it into selection.json.
"""

import argparse
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from . import baselines, data
from .common import REPO, SEED, WINDOW, load_json, save_json
from .plant import DATA, PLANT, SELECT_HORIZON, WORK, cut, ensure_data, line, sample_positions, series

FRAME_LEN, OVERLAP, CHANNELS, ZETA = 12, 6, 2, 16
SPAN = FRAME_LEN + (CHANNELS - 1) * (FRAME_LEN - OVERLAP)
NAME = "classifier_plant"
LABELS = ("persistence", "line", "xception_lstm")
LEVELS = ("holding still: persistence wins the next 2 s",
          "steady motion: the straight line wins the next 2 s",
          "maneuvering: the Xception-LSTM wins the next 2 s")
NETWORK_NAMES = ("gru", "lstm", "cnn_lstm", "resnet50_lstm", "xception_lstm")
TAU_GRID = np.round(np.arange(0.35, 0.991, 0.01), 2)
TAU_PRECISION = 0.95
PARITY_IMAGES = 6
CANDIDATES = list(NETWORK_NAMES) + ["ar", "persistence", "line"]
# Eq 3.13's fallback, the mean of these models' predictions: every base model (the paper's),
# the networks and the line (without the two that err most alone), or the two networks with
# the lowest validation free-run error (plant.py, `results.json` models) with or without the
# line, or the best one with the line. Chosen on validation among those within the real-time
# budget: at most FALLBACK_NETWORKS network inferences per step (the fallback runs on most
# steps; `cargo xtask bench-steps` measured the mean of the five networks and the line at a
# p99 of 2.45 ms and a worst step of 6.7 ms, over the 2 ms and 5 ms the stack must keep).
FALLBACKS = {"every base model": "+".join(CANDIDATES),
             "the five networks and the line": "+".join(list(NETWORK_NAMES) + ["line"]),
             "Xception-LSTM, GRU and the line": "xception_lstm+gru+line",
             "Xception-LSTM and GRU": "xception_lstm+gru",
             "Xception-LSTM and the line": "xception_lstm+line"}
FALLBACK_NETWORKS = 2


def affordable(fallback: str) -> bool:
    return sum(n in NETWORK_NAMES for n in FALLBACKS[fallback].split("+")) <= FALLBACK_NETWORKS
PRECISION_GRID = np.round(np.arange(0.40, 0.951, 0.05), 2)


def _classical_steps(ar_order: int) -> dict:
    return {"persistence": baselines.persistence, "line": line,
            "ar": lambda x: baselines.least_squares_ar(x, ar_order)}


def _mean_free_run(args):
    """The free run of the mean of the named models' predictions (one model: its own)."""
    import onnxruntime as ort

    names, windows, horizon, ar_order = args
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    classical = _classical_steps(ar_order)
    sessions = [ort.InferenceSession(str(PLANT / "onnx" / f"{n}.onnx"), options, providers=["CPUExecutionProvider"])
                for n in names if n not in classical]

    def network(session, w):
        x, mean, spread = data.standardise(w)
        x = x[:, :, None].astype(np.float32)
        key = session.get_inputs()[0].name
        p = np.array([session.run(None, {key: x[i:i + 1]})[0][0, 0] for i in range(len(x))], dtype=np.float64)
        return mean + spread * p

    w = windows.copy()
    out = np.empty((len(w), horizon))
    for h in range(horizon):
        preds = [classical[n](w) for n in names if n in classical] + [network(s, w) for s in sessions]
        out[:, h] = np.mean(preds, axis=0)
        w = np.concatenate([w[:, 1:], out[:, h:h + 1]], axis=1)
    return out


def mean_free_run(names, windows: np.ndarray, horizon: int, ar_order: int, workers: int = 2) -> np.ndarray:
    if all(n in _classical_steps(ar_order) for n in names):
        return _mean_free_run((names, windows, horizon, ar_order))
    chunks = np.array_split(windows, workers)
    with ProcessPoolExecutor(workers) as pool:
        parts = list(pool.map(_mean_free_run, [(names, c, horizon, ar_order) for c in chunks]))
    return np.concatenate(parts)


def free_run_errors(names, windows, future, ar_order, cache: str) -> dict:
    """Per window, the RMS error of each named model's free run over `future`."""
    path = WORK / f"stage1_free_runs_{cache}.npz"
    key = f"{len(windows)}-{float(windows.sum()):.9e}"
    stored = dict(np.load(path)) if path.exists() else {}
    if stored.get("key", np.array("")).item() != key:
        stored = {"key": np.array(key)}
    horizon = future.shape[1]
    for n in names:
        if n in stored:
            continue
        start = time.perf_counter()
        models = n.split("+")  # "a+b+…": the mean of those models (eq 3.13's fallback)
        run = mean_free_run(models, windows, horizon, ar_order)
        stored[n] = np.sqrt(np.mean((run - future) ** 2, axis=1))
        print(f"  free runs {n:15s} {cache}: {time.perf_counter() - start:.1f} s", flush=True)
        WORK.mkdir(parents=True, exist_ok=True)
        np.savez(path, **stored)
    return {n: stored[n] for n in names}


def images(windows: np.ndarray, part: str) -> np.ndarray:
    WORK.mkdir(parents=True, exist_ok=True)
    src, dst = WORK / f"stage1_{part}_windows.npy", WORK / f"stage1_{part}_images.npy"
    np.save(src, np.ascontiguousarray(windows[:, -SPAN:], dtype=np.float64))
    subprocess.run(["cargo", "run", "--release", "--quiet", "-p", "fdi-tools", "--bin", "stage1", "--", "images",
                    "--windows", str(src), "--out", str(dst), "--frame-len", str(FRAME_LEN), "--overlap",
                    str(OVERLAP), "--channels", str(CHANNELS), "--zeta", str(ZETA)], cwd=REPO, check=True)
    return np.load(dst)


def fit_tau(conf: np.ndarray, label: np.ndarray, precision: float) -> list:
    """The benchmark's rule (select.fit_tau) on this grid, with at least 20 windows behind
    a threshold. Imports torch (select's module): call it after the free runs."""
    from .select import fit_tau as fit

    return fit(conf, label, precision, min_images=20, grid=TAU_GRID)


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--train", type=int, default=24_000, help="training windows")
    parser.add_argument("--validation", type=int, default=6_000)
    parser.add_argument("--test", type=int, default=6_000)
    parser.add_argument("--epochs", type=int, default=10)
    parser.add_argument("--batch", type=int, default=128)
    parser.add_argument("--lr", type=float, default=1e-3)
    args = parser.parse_args(argv)
    ensure_data()
    results = load_json(PLANT / "results.json")
    ar_order = results["models"]["ar"]["order"]
    rng = np.random.default_rng(SEED + 1)
    parts = {"train": series("train"), "validation": series("validation"), "test": series("test")}
    sizes = {"train": args.train, "validation": args.validation, "test": args.test}
    candidates = CANDIDATES
    windows, errors, labels, imgs = {}, {}, {}, {}
    for part, n in sizes.items():
        w, t = sample_positions(parts[part], n, WINDOW, SELECT_HORIZON, rng)
        windows[part] = cut(parts[part], w, t, -WINDOW, 0)
        future = cut(parts[part], w, t, 0, SELECT_HORIZON)
        names = LABELS if part == "train" else candidates + list(FALLBACKS.values())
        errors[part] = free_run_errors(names, windows[part], future, ar_order, part)
        labels[part] = np.stack([errors[part][n] for n in LABELS]).argmin(axis=0)
        imgs[part] = images(windows[part], part)
        print(f"{part}: {n} windows, label shares {np.bincount(labels[part], minlength=3) / n}", flush=True)

    # torch after the free runs' worker processes (forked) have ended.
    import torch
    from torch import nn
    from . import export
    from .classifier import ComplexityClassifier, WithSoftmax
    from .common import seed_everything
    from .fit import predict, train
    from .forecasters import parameter_count
    from .train_classifier import confusion

    offset, scale = float(imgs["train"].mean()), float(imgs["train"].std())
    norm = {p: ((imgs[p] - offset) / scale).astype(np.float32) for p in imgs}
    seed_everything(SEED)
    torch.set_num_threads(2)
    net = ComplexityClassifier(ZETA, in_channels=CHANNELS, classes=len(LABELS))
    info = train(net, "plant classifier", norm["train"], labels["train"], norm["validation"], labels["validation"],
                 nn.CrossEntropyLoss(), args.epochs, args.batch, args.lr, SEED)
    net.cpu()
    exported = WithSoftmax(net).eval()
    conf = {p: predict(exported, norm[p], batch=512) for p in ("validation", "test")}

    # Eq 3.12's R per level: each candidate's 2 s free-run RMSE over the validation windows
    # the classifier puts in that level.
    top_va, top_te = conf["validation"].argmax(axis=1), conf["test"].argmax(axis=1)
    per_level = {}
    for i in range(len(LABELS)):
        m = top_va == i
        per_level[str(i + 1)] = {n: rms(errors["validation"][n][m]) if m.any() else float("inf")
                                 for n in candidates}
    greedy = [min(per_level[str(i + 1)], key=per_level[str(i + 1)].get) for i in range(len(LABELS))]

    def selection(part, taus, fallback):
        """Per window: eq 3.13's free-run error, and whether it fell back."""
        e, c = errors[part], conf[part]
        top, top_conf = c.argmax(axis=1), c.max(axis=1)
        confident = top_conf >= np.asarray(taus)[top]
        chosen = np.array([e[greedy[level]][k] for k, level in enumerate(top)])
        return np.where(confident, chosen, e[FALLBACKS[fallback]]), ~confident

    # τ_c: the validation precision they stand for, and the fallback, chosen together as the
    # pair with the lowest eq 3.13 free-run RMSE on the validation windows.
    search = []
    for fallback in FALLBACKS:
        for precision in PRECISION_GRID:
            taus = fit_tau(conf["validation"], labels["validation"], precision)
            err, fell = selection("validation", taus, fallback)
            search.append({"fallback": fallback, "precision": float(precision), "tau_c": taus,
                           "validation_rmse": rms(err), "validation_fallback_share": float(fell.mean())})
    best = min((r for r in search if affordable(r["fallback"])), key=lambda r: r["validation_rmse"])
    taus, fallback = best["tau_c"], best["fallback"]

    # Open loop on the test windows: every candidate alone, the fallbacks, the selection, the oracle.
    e = errors["test"]
    evaluation = {n: rms(e[n]) for n in candidates}
    for name, key in FALLBACKS.items():
        evaluation[f"mean of {name}"] = rms(e[key])
    evaluation["oracle (best base model per window)"] = rms(np.stack([e[n] for n in candidates]).min(axis=0))
    evaluation["selection without tau_c (assigned model of the top level)"] = rms(selection("test", [0.0] * 3, fallback)[0])
    paper_taus = fit_tau(conf["validation"], labels["validation"], TAU_PRECISION)
    err, fell = selection("test", paper_taus, "every base model")
    evaluation[f"eq 3.13, tau_c at precision {TAU_PRECISION}, mean of every base model"] = rms(err)
    paper_share = float(fell.mean())
    err, fell = selection("test", taus, fallback)
    evaluation[f"eq 3.13 as configured (precision {best['precision']}, mean of {fallback})"] = rms(err)
    section = {
        "frame_len": FRAME_LEN, "overlap": OVERLAP, "channels": CHANNELS, "zeta": ZETA, "span": SPAN,
        "first_classification_samples": SPAN + 2, "labels": list(LABELS), "levels": list(LEVELS),
        "windows": sizes, "label_shares": {p: (np.bincount(labels[p], minlength=3) / sizes[p]).tolist() for p in sizes},
        "train": {k: v for k, v in info.items() if k != "history"},
        "epoch_seconds": [h["seconds"] for h in info.get("history", [])],
        "validation_accuracy": float((top_va == labels["validation"]).mean() * 100),
        "test_accuracy": float((top_te == labels["test"]).mean() * 100),
        "test_confusion": confusion(top_te, labels["test"]),
        "tau_c": taus, "tau_precision": best["precision"], "fallback": fallback,
        "fallback_models": FALLBACKS[fallback].split("+"),
        "tau_grid": [float(TAU_GRID[0]), float(TAU_GRID[-1])],
        "tau_search": search, "fallback_networks_at_most": FALLBACK_NETWORKS,
        "test_fallback_share": float(fell.mean()),
        f"test_fallback_share_at_precision_{TAU_PRECISION}": paper_share,
        "assignment_on_validation": greedy,
        "validation_rmse_by_level": per_level,
        "normalisation": {"offset": offset, "scale": scale},
        "parameters": parameter_count(net),
        "test_free_run_rmse_2s": evaluation,
        "confident_test_windows": int((~fell).sum()),
    }
    section["onnx"] = export.export(exported, torch.zeros(1, CHANNELS, ZETA, ZETA), NAME, "image", "confidence",
                                    directory=PLANT / "onnx")
    pick = np.sort(np.argsort(conf["test"].max(axis=1), kind="stable")[:PARITY_IMAGES])
    section["tensors"] = export.store_tensors(NAME, imgs["test"][pick].astype(np.float32),
                                              conf["test"][pick].astype(np.float32), directory=PLANT / "tensors")
    np.savez(WORK / "stage1_test_confidence.npz", confidence=conf["test"], label=labels["test"])
    results["stage1"] = section
    save_json(PLANT / "results.json", results)
    print(f"accuracy validation {section['validation_accuracy']:.1f} %, test {section['test_accuracy']:.1f} %; "
          f"tau_c {taus} (precision {best['precision']}, fallback: mean of {fallback}); test fallback share "
          f"{section['test_fallback_share']:.3f} ({paper_share:.3f} at precision {TAU_PRECISION}); "
          f"assignment on validation {greedy}")
    for k, v in evaluation.items():
        print(f"  {k:60s} {v:.4f}")


if __name__ == "__main__":
    main()
