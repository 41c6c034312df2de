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
//!
//! A second, long fit on pairs [`LONG_PAIR`] samples apart (5 s, the same trusted samples)
//! does not judge: its gain error not excluded ([`RateCheck::long_bound`]) sizes the
//! reckoning test's allowance where it is tighter than the judging fit's, which it is
//! once the robot has driven a few of its pairs (each spans five times the motion, so its
//! standard error over the same samples is about a fifth).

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
/// The samples between the pairs of the long fit, the one the reckoning test's allowance
/// is sized by ([`RateCheck::long_bound`]): 5 s at 20 Hz, five times the judging fit's
/// 1 s, so that a pair spans five times the motion and the fit's standard error is about a
/// fifth over the same trusted samples.
pub const LONG_PAIR: usize = 100;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RateCheck {
    sxx: f64,
    sxy: f64,
    /// Latched: the rate was found miscalibrated.
    pub miscalibrated: bool,
    /// The long fit's sums, over pairs [`LONG_PAIR`] samples apart.
    #[serde(default)]
    long_sxx: f64,
    #[serde(default)]
    long_sxy: f64,
}

/// The measured motion and the rate integrated between samples `n` and `2n` back in `h`,
/// when the gate with the rate trusted every sample between them.
fn pair(h: &History, n: usize, rate_gain: f64) -> Option<(f64, f64)> {
    if h.len() <= 2 * n || !(n..=2 * n).all(|b| h.get(b).measured) {
        return None;
    }
    let moved = h.get(n).raw - h.get(2 * n).raw;
    let integrated = rate_gain * (n..2 * n).map(|b| h.get(b).u).sum::<f64>();
    (moved.is_finite() && integrated.is_finite()).then_some((moved, integrated))
}

/// Adds the pair `(moved, integrated)` to the sums of a fit of gain `gain`, its residual
/// clipped at `spread`, forgetting over [`HORIZON`] pairs.
fn add(sxx: &mut f64, sxy: &mut f64, gain: f64, (moved, integrated): (f64, f64), spread: f64) {
    let fit = gain * integrated;
    let moved = fit + (moved - fit).clamp(-spread, spread);
    let keep = 1.0 - 1.0 / HORIZON;
    *sxx = keep * *sxx + integrated * integrated;
    *sxy = keep * *sxy + integrated * moved;
}

impl RateCheck {
    /// The fitted gain (1 before any motion).
    pub fn gain(&self) -> f64 {
        ratio(self.sxy, self.sxx)
    }

    /// Adds the pair of samples `n` and `2n` back in `h` (`rate_gain`: signal units per unit
    /// of the rate and sample) when the gate with the rate trusted every sample between
    /// them, its residual clipped at [`CLIP`] times √2·`sigma`, and the long fit's pair
    /// [`LONG_PAIR`] and twice that back likewise; then judges on the first.
    pub fn update(&mut self, h: &History, n: usize, rate_gain: f64, sigma: f64, tolerance: f64) {
        if self.miscalibrated || !sigma.is_finite() {
            return;
        }
        let spread = CLIP * std::f64::consts::SQRT_2 * sigma;
        if let Some(p) = pair(h, LONG_PAIR, rate_gain) {
            let gain = ratio(self.long_sxy, self.long_sxx);
            add(&mut self.long_sxx, &mut self.long_sxy, gain, p, spread);
        }
        let Some(p) = pair(h, n.max(1), rate_gain) else {
            return;
        };
        let gain = self.gain();
        add(&mut self.sxx, &mut self.sxy, gain, p, spread);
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

    /// The largest relative gain error of the rate the long fit has not excluded: its
    /// distance from 1 plus [`SE_FACTOR`] of its standard errors (1 before its first pair).
    /// Its pairs span five times the motion of the judging fit's, so it is the tighter of
    /// the two once the robot has driven a few pairs; it has no floor: it sizes the
    /// reckoning test's allowance, which the check's tolerance need not widen where the
    /// fit knows the gain better. (Not the gain band's: README, "The gain band".)
    pub fn long_bound(&self, sigma: f64) -> f64 {
        if self.long_sxx <= 0.0 {
            return 1.0;
        }
        let se = std::f64::consts::SQRT_2 * sigma / self.long_sxx.sqrt();
        ((ratio(self.long_sxy, self.long_sxx) - 1.0).abs() + SE_FACTOR * se).min(1.0)
    }

    pub fn is_finite(&self) -> bool {
        [self.sxx, self.sxy, self.long_sxx, self.long_sxy]
            .iter()
            .all(|x| x.is_finite())
            && self.sxx >= 0.0
            && self.long_sxx >= 0.0
    }
}

/// A fit's gain from its sums (1 before any motion).
fn ratio(sxy: f64, sxx: f64) -> f64 {
    if sxx > 0.0 {
        sxy / sxx
    } else {
        1.0
    }
}
