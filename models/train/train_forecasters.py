"""Step `forecasters`: trains the five networks, evaluates them with AR(p) and
persistence on validation and test windows, exports the networks to ONNX.

Writes out/models/predictions.npz (every base model's one-step predictions),
models/onnx/<name>.onnx, models/tensors/<name>_{input,output}.npy and the section
`forecasters` of models/results.json.
"""

import argparse

import numpy as np
import torch
from torch import nn

from . import baselines, data, export
from .common import RESULTS, SEED, WINDOW, WORK, load_json, seed_everything, update_results
from .forecasters import NETWORKS, PaddedGru, parameter_count
from .fit import predict, train

ZETA_FOR_SERIES = 32  # the series do not depend on ζ; any generated set serves
PARITY_WINDOWS = 16


def rmse(a, b) -> float:
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


def per_level(pred, w: data.Windows, mask) -> dict:
    out = {"all": rmse(pred[mask], w.y[mask])}
    for level in (1, 2, 3):
        m = mask & (w.level == level)
        out[str(level)] = rmse(pred[m], w.y[m])
    return out


def net_input(w: data.Windows):
    z, mean, spread = data.standardise(w.x)
    return z[:, :, None].astype(np.float32), mean, spread


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epochs", type=int, default=25)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--only", nargs="*", default=list(NETWORKS))
    args = parser.parse_args(argv)

    data.generate(ZETA_FOR_SERIES)
    parts = {p: data.series_windows(ZETA_FOR_SERIES, p) for p in data.PARTS}
    tr, va, te = parts["train"], parts["validation"], parts["test"]
    # Train on windows that stay within one generating class (the partitions are
    # concatenated, so a few windows straddle two); evaluate on every window.
    x_tr, m_tr, s_tr = net_input(tr)
    y_tr = ((tr.y - m_tr) / s_tr).astype(np.float32)[:, None]
    x_va, m_va, s_va = net_input(va)
    y_va = ((va.y - m_va) / s_va).astype(np.float32)[:, None]
    x_te, m_te, s_te = net_input(te)
    keep = tr.pure

    WORK.mkdir(parents=True, exist_ok=True)
    pred_path = WORK / "predictions.npz"
    preds = dict(np.load(pred_path)) if pred_path.exists() else {}
    results = {}
    prior = load_json(RESULTS, default={}).get("forecasters", {})

    for name in args.only:
        cls, paper_name = NETWORKS[name]
        seed_everything(SEED)
        model = cls()
        info = train(model, name, x_tr[keep], y_tr[keep], x_va, y_va, nn.MSELoss(),
                     args.epochs, args.batch, args.lr, SEED)
        info["parameters"] = parameter_count(model)
        info["paper_name"] = paper_name
        model.cpu()
        (WORK / "checkpoints").mkdir(parents=True, exist_ok=True)
        torch.save(model.state_dict(), WORK / "checkpoints" / f"{name}.pt")
        for part, x, m, s in (("validation", x_va, m_va, s_va), ("test", x_te, m_te, s_te)):
            preds[f"{part}/{name}"] = m + s * predict(model, x)[:, 0].astype(np.float64)
        exported = PaddedGru(model) if name == "gru" else model
        if name == "gru":
            info["padded_gru_max_abs_diff"] = export.check_padded_gru(model, exported, x_va[:512])
        info["onnx"] = export.export(exported, torch.zeros(1, WINDOW, 1), name, "window", "prediction")
        # Parity tensors: test windows spread over the switching series, in signal units.
        pick = np.linspace(0, len(te.y) - 1, PARITY_WINDOWS).astype(int)
        info["tensors"] = export.store_tensors(name, te.x[pick], preds[f"test/{name}"][pick])
        prior[name] = info

    # The non-learned base models: persistence and AR(p), p chosen on validation.
    for part, w in (("validation", va), ("test", te)):
        preds[f"{part}/persistence"] = baselines.persistence(w.x)
    orders = {p: rmse(baselines.least_squares_ar(va.x, p), va.y) for p in range(1, baselines.MAX_ORDER + 1)}
    order = min(orders, key=orders.get)
    for part, w in (("validation", va), ("test", te)):
        preds[f"{part}/ar"] = baselines.least_squares_ar(w.x, order)
    prior["ar"] = {"paper_name": f"least-squares AR({order})", "order": order,
                   "validation_rmse_by_order": orders, "parameters": 0, "train_seconds": 0.0}
    prior["persistence"] = {"paper_name": "persistence", "parameters": 0, "train_seconds": 0.0}

    for name in prior:
        prior[name]["validation_rmse"] = per_level(preds[f"validation/{name}"], va, np.ones_like(va.pure))
        prior[name]["validation_rmse_pure"] = per_level(preds[f"validation/{name}"], va, va.pure)
        prior[name]["test_rmse"] = per_level(preds[f"test/{name}"], te, np.ones_like(te.pure))
    for p, w in parts.items():
        preds.update({f"{p}/y": w.y, f"{p}/t": w.t, f"{p}/level": w.level, f"{p}/pure": w.pure})
    np.savez(pred_path, **preds)
    update_results("forecasters", prior)
    for name, info in prior.items():
        v = info["validation_rmse"]
        print(f"{name:15s} val RMSE all {v['all']:.4f} | 1 {v['1']:.4f} 2 {v['2']:.4f} 3 {v['3']:.4f}"
              f" | test {info['test_rmse']['all']:.4f} | {info['train_seconds']} s")


if __name__ == "__main__":
    main()
