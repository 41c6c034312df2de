"""Named tolerance levels for comparing co-simulation figures with committed references;
the Rust campaign uses the same levels (`cosim-tests/campaign/src/tolerance.rs`).

A figure may be worse than its reference by `WORSE` (relative) plus an absolute floor;
better always passes (then commit the better figure as the new reference)."""

# Relative worsening allowed: 20 %.
WORSE = 0.20
# Absolute floor for distances [m]: below half a centimetre noise seeds move the figures.
FLOOR_M = 0.005
# For figures that depend on nothing but the deterministic plant and attack [m].
EXACT_M = 1e-3


def no_worse(measured, reference, floor=FLOOR_M):
    """Whether `measured` (larger = worse) is within the tolerance of `reference`."""
    return measured <= reference * (1.0 + WORSE) + floor
