"""The non-learned base models of the heterogeneous stack, in numpy for the evaluation.

The runtime versions are Rust: the least-squares AR(p) of `pipeline/src/estimator/ar.rs`
(signal-only form) and persistence. Both are computed here on the same windows, by the
same rules, so the assignment weighs them against the networks fairly.
"""

import numpy as np

MAX_ORDER = 8  # pipeline::estimator::MAX_ORDER


def persistence(x: np.ndarray) -> np.ndarray:
    """ŷ_t = z_{t-1}."""
    return x[:, -1].copy()


def least_squares_ar(x: np.ndarray, order: int) -> np.ndarray:
    """AR(p) on increments, refitted on each window as the Rust estimator does.

    Δz_t = c + Σ_{i=1..p} a_i Δz_{t-i}, fitted by least squares over every row the
    window holds, and ŷ_t = z_{t-1} + Δ̂z_t.
    """
    if not 0 <= order <= MAX_ORDER:
        raise ValueError(f"Expected order <= {MAX_ORDER}, got {order}")
    dz = np.diff(x, axis=1)  # (n, k-1)
    n, m = dz.shape
    rows = m - order
    target = dz[:, order:]  # (n, rows)
    design = np.ones((n, rows, order + 1))
    for i in range(1, order + 1):
        design[:, :, i] = dz[:, order - i : m - i]
    latest = np.ones((n, order + 1))
    for i in range(1, order + 1):
        latest[:, i] = dz[:, m - i]
    gram = design.transpose(0, 2, 1) @ design
    rhs = design.transpose(0, 2, 1) @ target[:, :, None]
    # The Rust estimator's ridge, 1e-9 of the mean diagonal: it settles collinear
    # regressors (flat windows) and is far below any fitted effect.
    scale = np.trace(gram, axis1=1, axis2=2)[:, None, None] / (order + 1)
    coef = np.linalg.solve(gram + 1e-9 * scale * np.eye(order + 1), rhs)[:, :, 0]
    return x[:, -1] + (coef * latest).sum(axis=1)
