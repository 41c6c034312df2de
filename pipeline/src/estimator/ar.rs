//! The least-squares AR(p) one-step forecaster, ARX when an auxiliary rate is used.
//!
//! It models increments, `Δz_t = c + Σ_{i=1..p} a_i·Δz_{t−i} (+ b·u_t)`, and predicts
//! `ŷ_t = z_{t−1} + Δ̂z_t`. Increments make a constant or steadily moving signal (a robot
//! at cruise speed) the model's fixed point, so a free run extrapolates the motion instead
//! of decaying to a mean. With the auxiliary rate `u` (e.g. wheel odometry), `b ≈ T_s` is
//! learnt and the intercept is dropped: the rate then explains the motion, and dead
//! reckoning keeps a free run honest when the motion changes.
//!
//! The fit uses only rows whose samples are all accepted measurements, over the newest
//! `window` rows, and is redone after every trusted sample (`O(window · n²)`, n ≤ 10).

use super::history::History;
use super::least_squares::{NormalEquations, MAX_DIM};

pub const MAX_ORDER: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArConfig {
    /// `p`, the number of past increments (0 ..= [`MAX_ORDER`]).
    pub order: usize,
    /// How many of the newest rows the fit uses (the paper's window k = 60).
    pub window: usize,
    /// Whether the auxiliary rate is a regressor (and the intercept dropped).
    pub use_aux: bool,
}

impl ArConfig {
    fn n_regressors(&self) -> usize {
        self.order + 1
    }

    /// Samples of history needed to form one prediction.
    pub fn context(&self) -> usize {
        self.order + 1
    }

    /// Rows needed for a fit: twice the regressors, at least 8.
    pub fn min_rows(&self) -> usize {
        (2 * self.n_regressors()).max(8)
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

    /// Regressors for predicting the increment that ends at back-index `b`, with the value
    /// at back-index `i` given by `z(i)` and the rate by `u`.
    fn regressors(&self, z: impl Fn(usize) -> f64, b_plus_1: usize, u: f64, phi: &mut [f64; MAX_DIM]) {
        phi[0] = if self.cfg.use_aux { u } else { 1.0 };
        for i in 0..self.cfg.order {
            let newer = b_plus_1 + i;
            phi[1 + i] = z(newer) - z(newer + 1);
        }
    }

    /// The one-step prediction of the sample after back-index 0 of `z`, whose rate is `u`.
    /// `z` must reach back-index `order`.
    pub fn predict(&self, z: impl Fn(usize) -> f64, u: f64) -> f64 {
        // The value at back-index `i` of the history *after* the new sample is `z(i − 1)`;
        // the new increment is predicted from increments ending at back-indices 0, 1, ….
        let mut phi = [0.0; MAX_DIM];
        phi[0] = if self.cfg.use_aux { u } else { 1.0 };
        for i in 0..self.cfg.order {
            phi[1 + i] = z(i) - z(i + 1);
        }
        let n = self.cfg.n_regressors();
        z(0) + (0..n).map(|k| self.coef[k] * phi[k]).sum::<f64>()
    }

    /// Refits on the measured rows of `h`. Keeps the previous fit when too few rows exist.
    pub fn fit(&mut self, h: &History) {
        let n = self.cfg.n_regressors();
        let p = self.cfg.order;
        let mut ne = NormalEquations::new(n);
        let mut phi = [0.0; MAX_DIM];
        let mut b = 0;
        // Row with target at back-index b needs samples b ..= b + p + 1.
        while b + p + 1 < h.len() && ne.rows() < self.cfg.window {
            if (b..=b + p + 1).all(|i| h.get(i).measured) {
                let target = h.get(b).z - h.get(b + 1).z;
                self.regressors(|i| h.get(i).z, b + 1, h.get(b).u, &mut phi);
                ne.add_row(&phi[..n], target);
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
        self.coef[..coef.len().min(MAX_DIM)].copy_from_slice(&coef[..coef.len().min(MAX_DIM)]);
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

    #[test]
    fn extrapolates_a_ramp_exactly() {
        let v: Vec<f64> = (0..80).map(|k| 3.0 + 0.25 * k as f64).collect();
        let h = history_of(&v, |_| 0.0);
        let mut ar = ArForecaster::new(ArConfig {
            order: 2,
            window: 60,
            use_aux: false,
        });
        ar.fit(&h);
        assert!(ar.is_fitted());
        let next = ar.predict(|i| h.get(i).z, 0.0);
        assert!((next - (3.0 + 0.25 * 80.0)).abs() < 1e-6, "{next}");
    }

    #[test]
    fn predicts_a_sinusoid_from_its_increments() {
        let f = |k: usize| (0.3 * k as f64).sin();
        let v: Vec<f64> = (0..100).map(f).collect();
        let h = history_of(&v, |_| 0.0);
        let mut ar = ArForecaster::new(ArConfig {
            order: 3,
            window: 60,
            use_aux: false,
        });
        ar.fit(&h);
        let next = ar.predict(|i| h.get(i).z, 0.0);
        assert!((next - f(100)).abs() < 1e-5, "{next} vs {}", f(100));
    }

    #[test]
    fn learns_the_rate_gain_with_aux() {
        // z_t = z_{t-1} + 0.05 u_t, with a varying rate.
        let u = |k: usize| 1.0 + (0.1 * k as f64).cos();
        let mut z = vec![0.0];
        for k in 1..90 {
            z.push(z[k - 1] + 0.05 * u(k));
        }
        let h = history_of(&z, u);
        let mut ar = ArForecaster::new(ArConfig {
            order: 1,
            window: 60,
            use_aux: true,
        });
        ar.fit(&h);
        assert!((ar.coefficients()[0] - 0.05).abs() < 1e-6, "{:?}", ar.coefficients());
        let next = ar.predict(|i| h.get(i).z, u(90));
        assert!((next - (z[89] + 0.05 * u(90))).abs() < 1e-6);
    }

    #[test]
    fn too_few_rows_leave_it_unfitted() {
        let h = history_of(&[1.0, 2.0, 3.0], |_| 0.0);
        let mut ar = ArForecaster::new(ArConfig {
            order: 2,
            window: 60,
            use_aux: false,
        });
        ar.fit(&h);
        assert!(!ar.is_fitted());
    }
}
