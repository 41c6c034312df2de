//! With the rate: whether the rate agrees with the measurement, judged on trusted motion.
//!
//! The gate with the rate assumes the rate is the measured quantity's derivative. A rate
//! with a scale error (a wheel radius off by 1 %) breaks that: the drift test raises false
//! alarms, and an alarm's dead reckoning carries the error and never clears (README, "With
//! odometry, a rate with a scale error"). This check fits the rate's gain, the
//! least-squares slope of the measured motion over `n` samples against the rate integrated
//! over them, on pairs of trusted measurements, and calls the rate miscalibrated once the
//! fit is off 1 by more than the tolerance (`rate_tolerance`, default [`TOLERANCE`]) and by more than [`SE_FACTOR`] of its standard
//! error, over at least [`MIN_MOTION`] of motion. The mitigator then hands over to its
//! signal-only twin for the rest of the run.

use serde::{Deserialize, Serialize};

use super::history::History;

/// A gain off 1 by less than this is taken as calibrated (the default `rate_tolerance`).
pub const TOLERANCE: f64 = 0.005;
/// … and by less than this many standard errors of the fit.
pub const SE_FACTOR: f64 = 4.0;
/// The fit judges once the rate-integrated motion squared of its pairs sums to this [m²].
pub const MIN_MOTION: f64 = 10.0;
/// The fit forgets over this many pairs (5 minutes at 20 Hz).
pub const HORIZON: f64 = 6000.0;
/// A pair's residual against the fit counts up to this many times its spread.
pub const CLIP: f64 = 3.0;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RateCheck {
    sxx: f64,
    sxy: f64,
    /// Latched: the rate was found miscalibrated.
    pub miscalibrated: bool,
}

impl RateCheck {
    /// The fitted gain (1 before any motion).
    pub fn gain(&self) -> f64 {
        if self.sxx > 0.0 {
            self.sxy / self.sxx
        } else {
            1.0
        }
    }

    /// Adds the pair of samples `n` and `2n` back in `h` (`rate_gain`: signal units per unit
    /// of the rate and sample) when the gate with the rate trusted every sample between
    /// them, its residual clipped at [`CLIP`] times √2·`sigma`; then judges.
    pub fn update(&mut self, h: &History, n: usize, rate_gain: f64, sigma: f64, tolerance: f64) {
        let n = n.max(1);
        if self.miscalibrated || h.len() <= 2 * n || !(n..=2 * n).all(|b| h.get(b).measured) {
            return;
        }
        let moved = h.get(n).raw - h.get(2 * n).raw;
        let integrated = rate_gain * (n..2 * n).map(|b| h.get(b).u).sum::<f64>();
        if !(moved.is_finite() && integrated.is_finite() && sigma.is_finite()) {
            return;
        }
        let fit = self.gain() * integrated;
        let spread = CLIP * std::f64::consts::SQRT_2 * sigma;
        let moved = fit + (moved - fit).clamp(-spread, spread);
        let keep = 1.0 - 1.0 / HORIZON;
        self.sxx = keep * self.sxx + integrated * integrated;
        self.sxy = keep * self.sxy + integrated * moved;
        if self.sxx >= MIN_MOTION {
            let se = std::f64::consts::SQRT_2 * sigma / self.sxx.sqrt();
            let off = (self.gain() - 1.0).abs();
            self.miscalibrated = off > tolerance && off > SE_FACTOR * se;
        }
    }

    /// The largest relative gain error of the rate the check has not excluded: the fit's
    /// distance from 1 plus [`SE_FACTOR`] standard errors, at least `tolerance` (1 before
    /// any motion).
    pub fn gain_bound(&self, sigma: f64, tolerance: f64) -> f64 {
        if self.sxx <= 0.0 {
            return 1.0;
        }
        let se = std::f64::consts::SQRT_2 * sigma / self.sxx.sqrt();
        ((self.gain() - 1.0).abs() + SE_FACTOR * se).clamp(tolerance, 1.0)
    }

    pub fn is_finite(&self) -> bool {
        self.sxx.is_finite() && self.sxy.is_finite() && self.sxx >= 0.0
    }
}
