//! The least-squares AR(p) one-step forecaster, ARX when an auxiliary rate is used.
//!
//! Signal only, it models increments, `Δz_t = c + Σ_{i=1..p} a_i·Δz_{t−i}`, and predicts
//! `ŷ_t = z_{t−1} + Δ̂z_t`. Increments make a constant or steadily moving signal (a robot
//! at cruise speed) the model's fixed point, so a free run extrapolates the motion instead
//! of decaying to a mean.
//!
//! With an auxiliary rate `u` (the rate of the measured quantity from an independent
//! source, e.g. wheel odometry, in signal units per second) the rate is dead-reckoned
//! with its known gain, the sample period `g = T_s`, and the AR part models only what the
//! rate does not explain: `Δz_t − g·u_t = Σ a_i·(Δz_{t−i} − g·u_{t−i})`, without an
//! intercept. Learning the gain instead (`Δz = b·u + …`) lets the sensor noise in a short
//! window bias `b` by a few per cent, which a 7 s free run at 0.5 m/s turns into several
//! centimetres; with the gain known, a free run is exact dead reckoning.
//!
//! The fit uses only rows whose samples are all accepted measurements, over the newest
//! `window` rows, and is redone after every trusted sample (`O(window · n²)`, n ≤ 9).

use super::history::History;
use super::least_squares::{NormalEquations, MAX_DIM};

pub const MAX_ORDER: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArConfig {
    /// `p`, the number of past increments (0 ..= [`MAX_ORDER`]).
    pub order: usize,
    /// How many of the newest rows the fit uses (the paper's window k = 60).
    pub window: usize,
    /// Whether the auxiliary rate drives the forecast (dead reckoning plus AR remainder).
    pub use_aux: bool,
    /// Signal change per unit of the auxiliary rate and sample: the sample period in
    /// seconds when the rate is per second.
    pub rate_gain: f64,
}

impl ArConfig {
    fn n_regressors(&self) -> usize {
        self.order + usize::from(!self.use_aux)
    }

    /// Samples of history needed to form one prediction.
    pub fn context(&self) -> usize {
        self.order + 1
    }

    /// Rows needed for a (re)fit: half the window, and at least twice the regressors and 8.
    /// Fewer rows (right after a long alarm) keep the previous fit, since σ̂ from a handful
    /// of rows can come out several times too small and turn noise into alarms.
    pub fn min_rows(&self) -> usize {
        (2 * self.n_regressors()).max(8).max(self.window / 2)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ArForecaster {
    cfg: ArConfig,
    coef: [f64; MAX_DIM],
    /// RMS of the fit residuals (degrees of freedom corrected).
    sigma: f64,
    fitted: bool,
}

impl ArForecaster {
    pub fn new(cfg: ArConfig) -> Self {
        ArForecaster {
            cfg,
            coef: [0.0; MAX_DIM],
            sigma: 0.0,
            fitted: false,
        }
    }

    pub fn is_fitted(&self) -> bool {
        self.fitted
    }

    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    pub fn coefficients(&self) -> &[f64] {
        &self.coef[..self.cfg.n_regressors()]
    }

    /// What the model regresses on: the increment ending at back-index `i` of `s`, less the
    /// dead-reckoned part when the rate is used.
    fn remainder(&self, s: &impl Fn(usize) -> (f64, f64), i: usize) -> f64 {
        let (z, u) = s(i);
        let d = z - s(i + 1).0;
        if self.cfg.use_aux {
            d - self.cfg.rate_gain * u
        } else {
            d
        }
    }

    /// Regressors for the increment ending just after back-index `newest` of `s`.
    fn regressors(&self, s: &impl Fn(usize) -> (f64, f64), newest: usize, phi: &mut [f64; MAX_DIM]) {
        let lag0 = usize::from(!self.cfg.use_aux);
        if lag0 == 1 {
            phi[0] = 1.0;
        }
        for i in 0..self.cfg.order {
            phi[lag0 + i] = self.remainder(s, newest + i);
        }
    }

    /// The one-step prediction of the sample after back-index 0 of `s`, whose rate is `u`;
    /// `s(i)` gives (value, rate) at back-index `i` and must reach back-index `order`.
    pub fn predict(&self, s: impl Fn(usize) -> (f64, f64), u: f64) -> f64 {
        let mut phi = [0.0; MAX_DIM];
        self.regressors(&s, 0, &mut phi);
        let n = self.cfg.n_regressors();
        let modelled: f64 = (0..n).map(|k| self.coef[k] * phi[k]).sum();
        let reckoned = if self.cfg.use_aux { self.cfg.rate_gain * u } else { 0.0 };
        s(0).0 + reckoned + modelled
    }

    /// Refits on the measured rows of `h`. Keeps the previous fit when too few rows exist.
    pub fn fit(&mut self, h: &History) {
        let n = self.cfg.n_regressors();
        let p = self.cfg.order;
        let s = |i: usize| {
            let x = h.get(i);
            (x.z, x.u)
        };
        let mut ne = NormalEquations::new(n);
        let mut phi = [0.0; MAX_DIM];
        let mut b = 0;
        // The row with its target at back-index b needs samples b ..= b + p + 1.
        while b + p + 1 < h.len() && ne.rows() < self.cfg.window {
            if (b..=b + p + 1).all(|i| h.get(i).measured) {
                self.regressors(&s, b + 1, &mut phi);
                ne.add_row(&phi[..n], self.remainder(&s, b));
            }
            b += 1;
        }
        if ne.rows() < self.cfg.min_rows() {
            return;
        }
        let mut coef = [0.0; MAX_DIM];
        if let Some(rss) = ne.solve(&mut coef[..n]) {
            self.coef = coef;
            self.sigma = (rss / (ne.rows() - n).max(1) as f64).sqrt();
            self.fitted = true;
        }
    }

    pub fn restore(&mut self, coef: &[f64], sigma: f64, fitted: bool) {
        self.coef = [0.0; MAX_DIM];
        let n = coef.len().min(MAX_DIM);
        self.coef[..n].copy_from_slice(&coef[..n]);
        self.sigma = sigma;
        self.fitted = fitted;
    }
}

#[cfg(test)]
mod tests {
    use super::super::history::Sample;
    use super::*;

    fn history_of(values: &[f64], u: impl Fn(usize) -> f64) -> History {
        let mut h = History::with_capacity(values.len());
        for (k, &z) in values.iter().enumerate() {
            h.push(Sample {
                z,
                u: u(k),
                measured: true,
                raw: z,
            });
        }
        h
    }

    fn cfg(order: usize, use_aux: bool) -> ArConfig {
        ArConfig {
            order,
            window: 60,
            use_aux,
            rate_gain: 0.05,
        }
    }

    fn next(ar: &ArForecaster, h: &History, u: f64) -> f64 {
        ar.predict(|i| (h.get(i).z, h.get(i).u), u)
    }

    #[test]
    fn extrapolates_a_ramp_exactly() {
        let v: Vec<f64> = (0..80).map(|k| 3.0 + 0.25 * k as f64).collect();
        let h = history_of(&v, |_| 0.0);
        let mut ar = ArForecaster::new(cfg(2, false));
        ar.fit(&h);
        assert!(ar.is_fitted());
        assert!((next(&ar, &h, 0.0) - (3.0 + 0.25 * 80.0)).abs() < 1e-6);
    }

    #[test]
    fn predicts_a_sinusoid_from_its_increments() {
        let f = |k: usize| (0.3 * k as f64).sin();
        let v: Vec<f64> = (0..100).map(f).collect();
        let h = history_of(&v, |_| 0.0);
        let mut ar = ArForecaster::new(cfg(3, false));
        ar.fit(&h);
        let got = next(&ar, &h, 0.0);
        assert!((got - f(100)).abs() < 1e-5, "{got} vs {}", f(100));
    }

    #[test]
    fn dead_reckons_with_the_rate() {
        // z_t = z_{t-1} + 0.05 u_t, with a varying rate.
        let u = |k: usize| 1.0 + (0.1 * k as f64).cos();
        let mut z = vec![0.0];
        for k in 1..90 {
            z.push(z[k - 1] + 0.05 * u(k));
        }
        let h = history_of(&z, u);
        for order in [0, 2] {
            let mut ar = ArForecaster::new(cfg(order, true));
            ar.fit(&h);
            assert!(ar.is_fitted());
            assert!(ar.sigma() < 1e-12, "order {order}: {}", ar.sigma());
            assert!((next(&ar, &h, u(90)) - (z[89] + 0.05 * u(90))).abs() < 1e-9);
        }
    }

    #[test]
    fn too_few_rows_leave_it_unfitted() {
        let h = history_of(&[1.0, 2.0, 3.0], |_| 0.0);
        let mut ar = ArForecaster::new(cfg(2, false));
        ar.fit(&h);
        assert!(!ar.is_fitted());
    }
}
