"""Training loops: seeded, progress bars, GPU when present, best validation epoch kept."""

import copy
import time

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from .common import device, seed_everything


def batches(n: int, size: int, shuffle: bool, generator: np.random.Generator):
    order = generator.permutation(n) if shuffle else np.arange(n)
    for start in range(0, n, size):
        yield order[start : start + size]


@torch.no_grad()
def predict(model: nn.Module, x: np.ndarray, batch: int = 1024) -> np.ndarray:
    model.eval()
    dev = next(model.parameters()).device  # wherever the model is (exports run on CPU)
    out = [model(torch.as_tensor(x[i : i + batch], device=dev)).cpu().numpy()
           for i in range(0, len(x), batch)]
    return np.concatenate(out)


def train(model: nn.Module, name: str, x_train, y_train, x_val, y_val, loss_fn,
          epochs: int, batch: int, lr: float, seed: int, val_batch: int = 512, score=None) -> dict:
    """Adam with a one-cycle schedule; returns the timing and the loss history.

    The weights of the epoch with the lowest validation loss are loaded at the end, or,
    with `score` (a function of the model in eval mode, lower is better), of the epoch
    with the lowest score.
    `val_batch` only bounds the memory of the validation pass (eval mode: the loss does
    not depend on it beyond float rounding).
    """
    seed_everything(seed)
    dev = device()
    model.to(dev)
    optimiser = torch.optim.Adam(model.parameters(), lr=lr)
    steps = epochs * ((len(x_train) + batch - 1) // batch)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=lr, total_steps=steps)
    generator = np.random.default_rng(seed)
    xv = torch.as_tensor(x_val, device=dev)
    yv = torch.as_tensor(y_val, device=dev)
    best = (float("inf"), None, -1)
    history = []
    start = time.perf_counter()
    bar = tqdm(range(epochs), desc=name, unit="epoch")
    for epoch in bar:
        model.train()
        total = 0.0
        for idx in batches(len(x_train), batch, True, generator):
            xb = torch.as_tensor(x_train[idx], device=dev)
            yb = torch.as_tensor(y_train[idx], device=dev)
            optimiser.zero_grad()
            loss = loss_fn(model(xb), yb)
            loss.backward()
            optimiser.step()
            schedule.step()
            total += loss.item() * len(idx)
        model.eval()
        with torch.no_grad():
            val = sum(loss_fn(model(xv[i : i + val_batch]), yv[i : i + val_batch]).item()
                      * len(yv[i : i + val_batch]) for i in range(0, len(xv), val_batch)) / len(xv)
        entry = {"epoch": epoch + 1, "train_loss": total / len(x_train), "val_loss": val}
        if score is not None:
            model.eval()
            entry["score"] = float(score(model))
            model.to(dev)
        entry["seconds"] = round(time.perf_counter() - start, 1)
        history.append(entry)
        bar.set_postfix(train=f"{total / len(x_train):.4f}", val=f"{val:.4f}",
                        **({"score": f"{entry['score']:.4f}"} if score is not None else {}))
        chosen = entry.get("score", val)
        if chosen < best[0]:
            best = (chosen, copy.deepcopy(model.state_dict()), epoch + 1)
    seconds = time.perf_counter() - start
    model.load_state_dict(best[1])
    model.eval()
    return {"train_seconds": round(seconds, 1), "device": str(dev), "threads": torch.get_num_threads(),
            "epochs": epochs, "best_epoch": best[2], "best_" + ("score" if score else "val_loss"): best[0],
            "history": history}
