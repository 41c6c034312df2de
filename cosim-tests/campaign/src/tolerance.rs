//! The named tolerances under which the smoke campaign's figures are compared with the
//! committed reference figures (`reference/`). One place defines them.
//!
//! A figure that gets worse than its reference by more than [`WORSE`] (relative) plus the
//! absolute floor of its unit fails; a better figure passes (and is worth committing as the
//! new reference with `cargo xtask campaign --smoke --out cosim-tests/campaign/reference`).

/// Relative worsening allowed: 20 %, as the no-harm issue asks.
pub const WORSE: f64 = 0.20;
/// Absolute floor for distances [m]: below a centimetre, noise seeds move the figures.
pub const FLOOR_M: f64 = 0.005;
/// Absolute floor for times [s]: one sample period.
pub const FLOOR_S: f64 = 0.05;
/// Absolute floor for sample counts.
pub const FLOOR_SAMPLES: f64 = 2.0;

/// Whether `measured` is no worse than `reference` (larger = worse) under the tolerance
/// for its unit's `floor`. NaN means "never" (an alarm never raised or never cleared) and
/// counts as infinitely large.
pub fn no_worse(measured: f64, reference: f64, floor: f64) -> bool {
    let never = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
    never(measured) <= never(reference) * (1.0 + WORSE) + floor
}
