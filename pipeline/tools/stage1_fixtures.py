#!/usr/bin/env python3
"""Writes the external reference fixtures of Stage I (pipeline/tests/fixtures/stage1).

Run from the repository root with the pinned environment:

    python3 -m venv .venv-fixtures
    .venv-fixtures/bin/pip install -r pipeline/tools/requirements-fixtures.txt
    .venv-fixtures/bin/python pipeline/tools/stage1_fixtures.py
    .venv-fixtures/bin/python pipeline/tools/stage1_fixtures.py --colormap   # viridis.rs

CI does not run this; the Rust tests read what it wrote. Every reference here
is computed by code that shares nothing with the Rust implementation:

- cwt_*.json: ssqueezepy's generalized Morse CWT (gamma 3, beta 20, L1
  "bandpass" norm, padtype='symmetric', float64), on the scales computed here
  from MATLAB's documented rule with scipy (brentq for the 50 % cut-off,
  quad for the time spread), so the fixture also checks the Rust scale rule.
- pe.json: ordpy's permutation entropy (normalised).
- ipe.json: improved permutation entropy and the per-series K-fold error,
  written below in numpy directly from the paper's eqs 20-26.
"""
import argparse
import json
import os
import sys

import numpy as np
from scipy import integrate, optimize

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "fixtures", "stage1")
GAMMA, BETA = 3.0, 20.0


# ---------------------------------------------------------------- scales
def morse_bandpass(w, g=GAMMA, b=BETA):
    wp = (b / g) ** (1 / g)
    w = np.asarray(w, dtype=float)
    out = np.zeros_like(w)
    pos = w > 0
    out[pos] = 2 * np.exp(b * np.log(w[pos] / wp) - w[pos] ** g + wp ** g)
    return out


def scale_bounds(n, g=GAMMA, b=BETA, cutoff=0.5, nsd=2.0):
    wp = (b / g) ** (1 / g)
    f = lambda w: morse_bandpass(np.array([w]), g, b)[0] / 2 - cutoff
    wc = optimize.brentq(f, wp, 20 * wp, xtol=1e-15, rtol=1e-15)
    # sigma_t^2 = int |Psi'|^2 / int |Psi|^2 (Parseval), Psi = w^b exp(-w^g)
    psi = lambda w: w ** b * np.exp(-w ** g)
    dpsi = lambda w: (b * w ** (b - 1) - g * w ** (b + g - 1)) * np.exp(-w ** g)
    num = integrate.quad(lambda w: dpsi(w) ** 2, 0, 10 * wp, epsabs=0, epsrel=1e-13, limit=500)[0]
    den = integrate.quad(lambda w: psi(w) ** 2, 0, 10 * wp, epsabs=0, epsrel=1e-13, limit=500)[0]
    sigma_t = np.sqrt(num / den)
    return wc / np.pi, n / (2 * nsd * sigma_t), sigma_t


def matlab_scales(n, voices=10):
    lo, hi, _ = scale_bounds(n)
    hi = max(hi, lo * 2 ** (1 / voices))
    count = int(np.floor(voices * np.log2(hi / lo) + 1e-9)) + 1
    return lo * 2.0 ** (np.arange(count) / voices)


def log_uniform_scales(n, count):
    lo, hi, _ = scale_bounds(n)
    return lo * np.exp(np.log(hi / lo) * np.arange(count) / (count - 1))


# ---------------------------------------------------------------- CWT
def ssq_cwt(x, scales):
    from ssqueezepy import Wavelet, cwt
    wav = Wavelet(("gmw", {"gamma": GAMMA, "beta": BETA, "norm": "bandpass", "dtype": "float64"}))
    W, _ = cwt(x, wavelet=wav, scales=np.asarray(scales, dtype=np.float64),
               padtype="symmetric", l1_norm=True, astensor=False)
    W = np.asarray(W)
    assert W.dtype == np.complex128, W.dtype
    return W


def write_cwt():
    rng = np.random.default_rng(20240601)
    n = 60
    t = np.arange(n)
    cases = {
        "noise": rng.standard_normal(n),
        "tones": 3 * np.sin(2 * np.pi * 0.05 * t + 0.3) + np.cos(2 * np.pi * 0.21 * t),
    }
    for rule, scales in (("matlab10", matlab_scales(n)), ("log92", log_uniform_scales(n, 92))):
        for name, x in cases.items():
            if rule == "log92" and name == "tones":
                continue  # keep the fixtures small: one signal at 92 scales
            W = ssq_cwt(x, scales)
            doc = {
                "source": "ssqueezepy %s cwt(gmw gamma=3 beta=20 bandpass, padtype=symmetric, l1_norm)"
                % __import__("ssqueezepy").__version__,
                "rule": rule,
                "x": x.tolist(),
                "scales": scales.tolist(),
                "re": W.real.ravel().tolist(),
                "im": W.imag.ravel().tolist(),
            }
            with open(os.path.join(OUT, f"cwt_{rule}_{name}.json"), "w") as f:
                json.dump(doc, f)


# ---------------------------------------------------------------- PE
def write_pe():
    import ordpy
    rng = np.random.default_rng(7)
    cases = []
    for n in (60, 100, 227):
        x = rng.standard_normal(n)
        for d in (3, 4, 5):
            for tau in (1, 2):
                cases.append({"x": x.tolist(), "dim": d, "delay": tau,
                              "value": float(ordpy.permutation_entropy(x, dx=d, taux=tau))})
    with open(os.path.join(OUT, "pe.json"), "w") as f:
        json.dump({"source": "ordpy %s permutation_entropy(normalized=True)" % __import__("importlib.metadata").metadata.version("ordpy"),
                   "cases": cases}, f)


# ---------------------------------------------------------------- IPE (eqs 20-26)
def ipe_symbols(x, d, tau, h):
    x = np.asarray(x, dtype=float)
    nd = len(x) - (d - 1) * tau
    E = np.stack([x[k * tau: k * tau + nd] for k in range(d)], axis=1)  # eqs 20-21
    ymin, ymax = x.min(), x.max()
    if not ymax > ymin:
        return np.zeros((nd, d), dtype=np.int64)
    delta = (ymax - ymin) / h
    q1 = np.minimum(np.floor((E[:, 0] - ymin) / delta), h - 1)           # eq 22
    Q = q1[:, None] + np.floor((E - E[:, [0]]) / delta)                  # eq 23
    Q[:, 0] = q1
    return Q.astype(np.int64)


def entropy_of_rows(Q, d, h):
    if len(Q) == 0:
        return 0.0
    _, counts = np.unique(Q, axis=0, return_counts=True)
    p = counts / counts.sum()
    return float(max(0.0, -(p * np.log(p)).sum() / np.log(float(h) ** d)))  # eq 24


def ipe(x, d, tau, h):
    return entropy_of_rows(ipe_symbols(x, d, tau, h), d, h)


def cv_error(x, d, tau, h, k):
    Q = ipe_symbols(x, d, tau, h)
    n = len(Q)
    err = 0.0
    for i in range(k):                                                     # eq 25
        a, b = i * n // k, (i + 1) * n // k
        tr = np.concatenate([Q[:a], Q[b:]])
        err += abs(entropy_of_rows(tr, d, h) - entropy_of_rows(Q[a:b], d, h))
    return err / k


def write_ipe():
    rng = np.random.default_rng(11)
    series = {
        "normal227": rng.standard_normal(227),
        "plateaus227": np.repeat(rng.integers(0, 20, 60), 4)[:227].astype(float) ** 2,
        "fusedlike227": np.prod(rng.integers(0, 8, (3, 227)), axis=0).astype(float),
        "short40": rng.uniform(-1, 1, 40),
    }
    cases = []
    for name, x in series.items():
        for d in (3, 4):
            for tau in (1, 2):
                for h in (2, 5, 16, 32):
                    cases.append({"name": name, "x": x.tolist(), "dim": d, "delay": tau,
                                  "levels": h, "value": ipe(x, d, tau, h)})
    cv = []
    for name in ("normal227", "fusedlike227"):
        x = series[name]
        errs = [cv_error(x, 4, 1, h, 10) for h in range(2, 33)]
        cv.append({"name": name, "x": x.tolist(), "dim": 4, "delay": 1, "folds": 10,
                   "h_min": 2, "errors": errs, "h_star": int(2 + int(np.argmin(errs)))})
    with open(os.path.join(OUT, "ipe.json"), "w") as f:
        json.dump({"source": "numpy reference from eqs 20-26 (pipeline/tools/stage1_fixtures.py)",
                   "cases": cases, "cv": cv}, f)


def write_colormap():
    import matplotlib
    from matplotlib import _cm_listed
    d = np.array(_cm_listed._viridis_data)
    lines = [
        "//! matplotlib's `viridis` colormap, 256 RGB entries in [0, 1].",
        "//!",
        f"//! Source: `matplotlib._cm_listed._viridis_data` (matplotlib {matplotlib.__version__}),",
        "//! by Nathaniel Smith and Stefan van der Walt, released under CC0. Written by",
        "//! `pipeline/tools/stage1_fixtures.py --colormap`; do not edit by hand.",
        "",
        "/// The 256 viridis entries, dark blue (index 0) to yellow (index 255).",
        "#[rustfmt::skip]",
        "pub const VIRIDIS: [[f64; 3]; 256] = [",
    ]
    lines += ["    [%r, %r, %r]," % tuple(float(v) for v in r) for r in d]
    lines.append("];")
    path = os.path.join(HERE, "..", "src", "stage1", "scalogram", "viridis.rs")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--colormap", action="store_true", help="write viridis.rs instead")
    args = ap.parse_args()
    if args.colormap:
        write_colormap()
        return 0
    os.makedirs(OUT, exist_ok=True)
    write_cwt()
    write_pe()
    write_ipe()
    lo, hi, st = scale_bounds(60)
    print(f"s_min {lo:.6f}  s_max {hi:.6f}  sigma_t {st:.6f}  matlab10 count {len(matlab_scales(60))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
