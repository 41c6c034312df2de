"""Step `plant`: the base forecasters trained on the plant's own signals (issue 11).

Data: `cargo xtask plant-data` (run here when `out/plant-data/` is missing): every robot's
position sensor from random routes and the campaign's presets at four noise levels, split
by route and noise seed (`xtask/src/plant_data.rs`).

Training is one-step, as the paper's: a 60-sample window standardised by its own mean and
spread (the runtime's convention), the next sample as target. A window that starts from
rest has a spread of the noise alone, so its standardised target can be hundreds; targets
are clipped to ±TARGET_CLIP in training (a straight ramp's next sample sits at 1.76).

Judged as used: in an alarm a forecaster runs free on its own predictions, at most
`max_mitigation` (2 s, 40 samples, by default when this set was trained; 5 s now). Validation therefore measures the free-run
error at 1, 2 and 3 s (20, 40, 60 samples) from random starting points of the validation
series, besides the one-step error, for the five networks, persistence, the least-squares
AR(p) on the window (p chosen by the 2 s free-run error) and the straight line the gate
extrapolates by default (the least-squares slope of the newest 20 samples).

Writes models/plant/: onnx/<name>.onnx, tensors/<name>_{input,output}.npy and
results.json; `python -m models.train plant-select` turns them into selection.json.
"""

import argparse
import json
import time

import numpy as np
import torch
from torch import nn

from . import baselines, data, export
from .common import REPO, SEED, WINDOW, load_json, save_json, seed_everything
from .fit import predict, train
from .forecasters import NETWORKS, PaddedGru, parameter_count

# The plant set and the benchmark classifier it copies, whatever FDI_BENCHMARK says.
MODELS = REPO / "models"
PLANT = MODELS / "plant"
DATA = REPO / "out" / "plant-data"
# Checkpoints and per-start free-run errors: reproducible, ignored by git.
WORK = REPO / "out" / "plant-models"
TARGET_CLIP = 10.0
HORIZONS = (20, 40, 60)  # samples of 50 ms: 1, 2, 3 s
SELECT_HORIZON = 40  # the default max_mitigation when this set was trained, 2 s
LINE_WINDOW = 20  # the gate's trend_window
PARITY_WINDOWS = 16
SCORE_STARTS = 500  # validation starts of the per-epoch free-run score


def ensure_data():
    if not (DATA / "manifest.json").exists():
        import subprocess

        cmd = ["cargo", "xtask", "plant-data", "--out", str(DATA)]
        print("$", " ".join(cmd), flush=True)
        subprocess.run(cmd, cwd=REPO, check=True)


def series(part: str):
    s = np.load(DATA / f"{part}_series.npy")
    o = np.load(DATA / f"{part}_offsets.npy")
    return [s[o[i]:o[i + 1]] for i in range(len(o) - 1)]


def sample_positions(parts, n: int, before: int, after: int, rng):
    """n (series, t) pairs with `before` samples before t and `after` from t on."""
    lengths = np.array([len(s) for s in parts])
    room = np.maximum(lengths - before - after + 1, 0)
    p = room / room.sum()
    which = rng.choice(len(parts), size=n, p=p)
    t = before + (rng.random(n) * room[which]).astype(np.int64)
    return which, t


def cut(parts, which, t, start: int, stop: int):
    """Rows parts[which][t + start : t + stop]."""
    return np.stack([parts[w][i + start:i + stop] for w, i in zip(which, t)])


class LineSkip(nn.Module):
    """A network with a skip connection to the straight line: the prediction is the
    newest sample plus the least-squares slope of the newest LINE_WINDOW samples (the
    gate's default free run) plus the network's output, all in the window's standardised
    units. The network learns the departure from the line (a stop coming, a turn), and
    starts as the line. The wrapper is part of the exported graph; the runtime sees a
    window-to-prediction model as before.
    """

    def __init__(self, net: nn.Module):
        super().__init__()
        self.net = net
        i = torch.arange(LINE_WINDOW, dtype=torch.float32) - (LINE_WINDOW - 1) / 2
        self.register_buffer("slope", i / (i * i).sum())

    def forward(self, x):
        tail = x[:, -LINE_WINDOW:, 0]
        line = x[:, -1, 0] + (tail * self.slope).sum(dim=1)
        return line[:, None] + self.net(x)


def rollout_finetune(model, name, windows, targets, epochs, batch, lr, score, seed=SEED) -> dict:
    """Trains `model` as it is used in an alarm: each window runs free for
    targets.shape[1] samples on its own predictions (standardised by its current window,
    as the runtime does, differentiably), the loss is the mean squared free-run error in
    metres, the measure of the free-run score (every plant signal is a position in metres;
    in units of the window's spread, a noise-free window at rest would weigh 10^12 times
    more than a moving one). Keeps the state with the lowest `score`, the state it starts
    from included."""
    from tqdm import tqdm

    seed_everything(seed)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    gen = np.random.default_rng(seed)
    w_all = torch.as_tensor(windows, dtype=torch.float32)
    y_all = torch.as_tensor(targets, dtype=torch.float32)
    model.eval()
    best = (float(score(model)), {k: v.clone() for k, v in model.state_dict().items()}, 0)
    history = [{"epoch": 0, "score": best[0]}]
    start = time.perf_counter()
    for epoch in tqdm(range(1, epochs + 1), desc=f"{name} free run", unit="epoch"):
        model.train()
        total = 0.0
        for idx in np.array_split(gen.permutation(len(w_all)), max(1, len(w_all) // batch)):
            w, y = w_all[idx], y_all[idx]
            errs = []
            for h in range(y.shape[1]):
                mean = w.mean(dim=1, keepdim=True)
                spread = w.std(dim=1, unbiased=False, keepdim=True).clamp_min(data.STD_FLOOR)
                p = (mean + spread * model(((w - mean) / spread)[:, :, None]))[:, 0]
                errs.append(p - y[:, h])
                w = torch.cat([w[:, 1:], p[:, None]], dim=1)
            loss = torch.stack(errs, dim=1).pow(2).mean()
            opt.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            total += loss.item() * len(idx)
        model.eval()
        entry = {"epoch": epoch, "train_loss": total / len(w_all), "score": float(score(model)),
                 "seconds": round(time.perf_counter() - start, 1)}
        history.append(entry)
        print(f"{name} free-run epoch {epoch}: loss {entry['train_loss']:.4f} score {entry['score']:.4f}", flush=True)
        if entry["score"] < best[0]:
            best = (entry["score"], {k: v.clone() for k, v in model.state_dict().items()}, epoch)
    model.load_state_dict(best[1])
    model.eval()
    return {"epochs": epochs, "unrolled": int(targets.shape[1]), "windows": len(windows), "lr": lr,
            "best_epoch": best[2], "best_score": best[0], "seconds": round(time.perf_counter() - start, 1),
            "history": history}


def net_input(x):
    z, mean, spread = data.standardise(x)
    return z[:, :, None].astype(np.float32), mean, spread


def line(x):
    """The straight line of the gate's free run: least-squares slope of the newest 20."""
    n = LINE_WINDOW
    tail = x[:, -n:]
    i = np.arange(n) - (n - 1) / 2
    slope = ((tail - tail.mean(axis=1, keepdims=True)) * i).sum(axis=1) / (i * i).sum()
    return x[:, -1] + slope


def free_run(step, windows: np.ndarray, horizon: int) -> np.ndarray:
    """Predictions 1..horizon ahead, each fed back as the newest sample: (n, horizon)."""
    w = windows.copy()
    out = np.empty((len(w), horizon))
    for h in range(horizon):
        p = step(w)
        out[:, h] = p
        w = np.concatenate([w[:, 1:], p[:, None]], axis=1)
    return out


def network_step(model):
    def step(w):
        x, mean, spread = net_input(w)
        return mean + spread * predict(model, x, batch=4096)[:, 0].astype(np.float64)
    return step


def scores(step, one_x, one_y, runs_x, runs_y, keep=None) -> dict:
    """One-step and free-run errors; `keep` (a dict) receives the per-start free-run
    errors, for the per-start oracle."""
    one = step(one_x)
    runs = free_run(step, runs_x, max(HORIZONS))
    err = runs - runs_y
    if keep is not None:
        keep.update({h: np.sqrt(np.mean(err[:, :h] ** 2, axis=1)) for h in HORIZONS})
    out = {"one_step_rmse": float(np.sqrt(np.mean((one - one_y) ** 2)))}
    for h in HORIZONS:
        out[f"free_run_rmse_{h}"] = float(np.sqrt(np.mean(err[:, :h] ** 2)))
        out[f"free_run_end_error_{h}"] = float(np.sqrt(np.mean(err[:, h - 1] ** 2)))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--windows", type=int, default=40_000, help="training windows drawn")
    parser.add_argument("--validation", type=int, default=20_000, help="one-step validation windows")
    parser.add_argument("--runs", type=int, default=2_000, help="free-run starts per part")
    parser.add_argument("--only", nargs="*", default=list(NETWORKS))
    parser.add_argument("--rollout-epochs", type=int, default=2, help="free-run fine-tuning epochs")
    parser.add_argument("--rollout-windows", type=int, default=6_000)
    parser.add_argument("--rollout-steps", type=int, default=20, help="samples unrolled (1 s)")
    parser.add_argument("--rollout-lr", type=float, default=3e-4)
    args = parser.parse_args(argv)

    ensure_data()
    rng = np.random.default_rng(SEED)
    tr, va, te = series("train"), series("validation"), series("test")
    w, t = sample_positions(tr, args.windows, WINDOW, 1, rng)
    x_tr, y_tr = cut(tr, w, t, -WINDOW, 0), cut(tr, w, t, 0, 1)[:, 0]
    w, t = sample_positions(va, args.validation, WINDOW, 1, rng)
    x_va, y_va = cut(va, w, t, -WINDOW, 0), cut(va, w, t, 0, 1)[:, 0]
    horizon = max(HORIZONS)
    w, t = sample_positions(va, args.runs, WINDOW, horizon, rng)
    rx_va, ry_va = cut(va, w, t, -WINDOW, 0), cut(va, w, t, 0, horizon)
    w, t = sample_positions(te, args.runs, WINDOW, horizon, rng)
    rx_te, ry_te = cut(te, w, t, -WINDOW, 0), cut(te, w, t, 0, horizon)
    w, t = sample_positions(te, args.validation, WINDOW, 1, rng)
    x_te, y_te = cut(te, w, t, -WINDOW, 0), cut(te, w, t, 0, 1)[:, 0]
    w, t = sample_positions(tr, args.rollout_windows, WINDOW, args.rollout_steps, rng)
    rw_tr, rt_tr = cut(tr, w, t, -WINDOW, 0), cut(tr, w, t, 0, args.rollout_steps)

    xt, mt, st = net_input(x_tr)
    yt = np.clip((y_tr - mt) / st, -TARGET_CLIP, TARGET_CLIP).astype(np.float32)[:, None]
    xv, mv, sv = net_input(x_va)
    yv = np.clip((y_va - mv) / sv, -TARGET_CLIP, TARGET_CLIP).astype(np.float32)[:, None]

    results_path = PLANT / "results.json"
    results = json.loads(results_path.read_text()) if results_path.exists() else {}
    results["data"] = {"generator": "cargo xtask plant-data", "train_windows": len(x_tr),
                       "validation_windows": len(x_va), "free_run_starts": args.runs,
                       "horizons_samples": list(HORIZONS), "target_clip": TARGET_CLIP, "seed": SEED}
    models = results.setdefault("models", {})
    onnx_dir, tensor_dir = PLANT / "onnx", PLANT / "tensors"
    for name in args.only:
        cls, paper_name = NETWORKS[name]
        seed_everything(SEED)
        net = cls()
        model = LineSkip(net)
        # The epoch kept is the one with the lowest 2 s free-run error on validation starts.
        score = lambda m: scores(network_step(m), x_va[:1], y_va[:1], rx_va[:SCORE_STARTS],
                                 ry_va[:SCORE_STARTS])[f"free_run_rmse_{SELECT_HORIZON}"]
        info = train(model, name, xt, yt, xv, yv, nn.MSELoss(), args.epochs, args.batch, args.lr, SEED,
                     score=score)
        model.cpu()
        if args.rollout_epochs > 0:
            info["free_run_training"] = rollout_finetune(model, name, rw_tr, rt_tr, args.rollout_epochs,
                                                         args.batch, args.rollout_lr, score)
        info["parameters"] = parameter_count(model)
        info["paper_name"] = paper_name
        step = network_step(model)
        info["validation"] = scores(step, x_va, y_va, rx_va, ry_va)
        per_start = {}
        info["test"] = scores(step, x_te, y_te, rx_te, ry_te, per_start)
        WORK.mkdir(parents=True, exist_ok=True)
        torch.save(model.state_dict(), WORK / f"{name}.pt")
        np.savez(WORK / f"free_run_{name}.npz", **{str(h): v for h, v in per_start.items()})
        exported = LineSkip(PaddedGru(net)) if name == "gru" else model
        if name == "gru":
            info["padded_gru_max_abs_diff"] = export.check_padded_gru(model, exported, xv[:512])
        info["onnx"] = export.export(exported, torch.zeros(1, WINDOW, 1), name, "window", "prediction",
                                     directory=onnx_dir)
        pick = np.linspace(0, len(x_te) - 1, PARITY_WINDOWS).astype(int)
        info["tensors"] = export.store_tensors(name, x_te[pick], step(x_te[pick]), directory=tensor_dir)
        models[name] = info
        print(f"{name:15s} one-step {info['validation']['one_step_rmse']:.4f} free run 2 s "
              f"{info['validation'][f'free_run_rmse_{SELECT_HORIZON}']:.4f} ({info['train_seconds']} s)", flush=True)
        save_json(results_path, results)

    # The classical candidates, by the same measures.
    orders = {}
    for p in range(0, baselines.MAX_ORDER + 1):
        step = lambda x, p=p: baselines.least_squares_ar(x, p)
        orders[p] = scores(step, x_va, y_va, rx_va, ry_va)[f"free_run_rmse_{SELECT_HORIZON}"]
    order = min(orders, key=orders.get)
    classical = {
        "ar": (lambda x: baselines.least_squares_ar(x, order), f"least-squares AR({order}) on the window"),
        "persistence": (baselines.persistence, "persistence"),
        "line": (line, f"straight line, slope of the newest {LINE_WINDOW} (the gate's default free run)"),
    }
    WORK.mkdir(parents=True, exist_ok=True)
    for name, (step, label) in classical.items():
        start = time.perf_counter()
        per_start = {}
        models[name] = {"paper_name": label, "parameters": 0, "train_seconds": 0.0,
                        "validation": scores(step, x_va, y_va, rx_va, ry_va),
                        "test": scores(step, x_te, y_te, rx_te, ry_te, per_start),
                        "eval_seconds": round(time.perf_counter() - start, 1)}
        np.savez(WORK / f"free_run_{name}.npz", **{str(h): v for h, v in per_start.items()})
    # The per-start oracle on the test starts: the best candidate of each start in
    # hindsight, the bound on any selection among them.
    candidates = [n for n in models if (WORK / f"free_run_{n}.npz").exists()]
    errors = {n: np.load(WORK / f"free_run_{n}.npz") for n in candidates}
    results["oracle"] = {"candidates": candidates}
    for h in HORIZONS:
        stack = np.stack([errors[n][str(h)] for n in candidates])
        best = stack.argmin(axis=0)
        results["oracle"][f"free_run_rmse_{h}"] = float(np.sqrt(np.mean(stack.min(axis=0) ** 2)))
        results["oracle"][f"wins_{h}"] = {n: int((best == i).sum()) for i, n in enumerate(candidates)}
    models["ar"]["order"] = order
    models["ar"]["free_run_rmse_by_order"] = orders
    save_json(results_path, results)
    print(f"\n{'model':15s} " + " ".join(f"{k:>16s}" for k in models["line"]["validation"]))
    for name, info in models.items():
        print(f"{name:15s} " + " ".join(f"{v:16.4f}" for v in info["validation"].values()))


if __name__ == "__main__":
    main()


def select_main(argv=None):
    """Step `plant-select`: models/plant/selection.json from models/plant/results.json (the
    sections of `plant` and `plant-stage1`) and models/plant/times.json (`measure-times
    --models models/plant`).

    Eq 3.12 with R = the free-run RMSE over 2 s on the validation windows the plant
    classifier puts in each level (`plant-stage1`) and T the measured single-call time,
    min-max rescaled over the candidates as in `select`. ε defaults to 1 here: at the
    robots' 50 ms period every candidate fits the step many times over, so accuracy
    decides. τ_c per level from validation precision (`plant-stage1`).
    """
    from .plant_stage1 import NAME, TAU_GRID
    from .select import assign

    parser = argparse.ArgumentParser(description=select_main.__doc__)
    parser.add_argument("--epsilon", type=float, default=1.0)
    args = parser.parse_args(argv)
    results = load_json(PLANT / "results.json")
    stage1 = results["stage1"]
    measured = load_json(PLANT / "times.json")["models"]
    names = list(NETWORKS) + ["ar", "persistence", "line"]
    order = results["models"]["ar"]["order"]
    key = lambda n: f"ar{max(order, 1)}" if n == "ar" else n
    times = {n: measured[key(n)]["mean_us"] for n in names}
    score = stage1["validation_rmse_by_level"]
    score = {n: {level: score[level][n] for level in score} for n in names}
    assignment = assign(names, score, times, args.epsilon)
    o = stage1["onnx"]
    cls = {"name": NAME,
           "onnx": {"file": o["file"], "sha256": o["sha256"], "input_shape": o["input"]["shape"],
                    "output_shape": o["output"]["shape"]},
           "zeta": stage1["zeta"], "channels": stage1["channels"], "frame_len": stage1["frame_len"],
           "overlap": stage1["overlap"], "normalisation": stage1["normalisation"], "tensors": stage1["tensors"],
           "time_us": measured[NAME]["mean_us"]}
    forecasters = []
    for n in names:
        info = results["models"][n]
        spec = {"name": n, "inputs": ["signal"], "time_us": times[n]}
        if n in NETWORKS:
            o = info["onnx"]
            spec.update({"kind": "onnx",
                         "onnx": {"file": o["file"], "sha256": o["sha256"], "input_shape": o["input"]["shape"],
                                  "output_shape": o["output"]["shape"]},
                         "normalisation": {"std_floor": data.STD_FLOOR}, "tensors": info["tensors"]})
        elif n == "ar":
            spec.update({"kind": "least_squares_ar", "order": order})
        elif n == "line":
            spec.update({"kind": "line", "window": LINE_WINDOW})
        else:
            spec.update({"kind": "persistence"})
        forecasters.append(spec)
    config = {
        "format_version": 1,
        "generated_by": "python -m models.train plant-select",
        "data": {"generator": "cargo xtask plant-data", "seed": SEED},
        "window": WINDOW,
        "horizon": 1,
        "levels": [{"level": i + 1, "name": n} for i, n in enumerate(stage1["levels"])],
        "classifier": NAME,
        "classifiers": [cls],
        "forecasters": forecasters,
        "assignment": {
            "epsilon": args.epsilon,
            "normalisation": "RMSE = free-run RMSE over 2 s (40 samples) on the validation windows the plant "
                             "classifier puts in the level; RMSE and T min-max rescaled over the candidates",
            "per_level": [{"level": a["level"], "model": a["model"], "rmse": a["rmse"]} for a in assignment],
        },
        "selection": {"tau_c": stage1["tau_c"], "fallback": stage1["fallback_models"],
                      "rule": f"tau_c^i: smallest threshold in {TAU_GRID[0]}..{TAU_GRID[-1]} with validation "
                              f"precision >= {stage1['tau_precision']} on the windows classified i "
                              f"({TAU_GRID[-1]} when none reaches it); below it the mean of "
                              f"{stage1['fallback']}; the precision and the fallback chosen together by "
                              f"the validation free-run RMSE of eq 3.13 (`plant-stage1`)"},
        "times": {"command": "cargo run --release -p fdi-tools --bin measure-times -- --models models/plant",
                  "unit": "us"},
    }
    save_json(PLANT / "selection.json", config)
    results["selection"] = {"epsilon": args.epsilon, "assignment": assignment, "times_us": times}
    save_json(PLANT / "results.json", results)
    print(f"assignment {[a['model'] for a in assignment]}; tau_c {stage1['tau_c']}; wrote {PLANT / 'selection.json'}")
