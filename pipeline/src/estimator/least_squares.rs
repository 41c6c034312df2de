//! Small dense least squares by the normal equations and a Cholesky factorisation, on
//! fixed-size arrays so that refitting online allocates nothing.

/// The most regressors a problem may have.
pub const MAX_DIM: usize = 12;

/// Accumulates `Σ φφᵀ` and `Σ φ·y` row by row, then solves for the coefficients.
#[derive(Clone, Debug)]
pub struct NormalEquations {
    n: usize,
    ata: [[f64; MAX_DIM]; MAX_DIM],
    atb: [f64; MAX_DIM],
    btb: f64,
    rows: usize,
}

impl NormalEquations {
    /// # Panics
    /// When `n > MAX_DIM` (`Expected n <= 12, got n = 13`).
    pub fn new(n: usize) -> Self {
        assert!(n <= MAX_DIM, "Expected n <= {MAX_DIM}, got n = {n}");
        NormalEquations {
            n,
            ata: [[0.0; MAX_DIM]; MAX_DIM],
            atb: [0.0; MAX_DIM],
            btb: 0.0,
            rows: 0,
        }
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn add_row(&mut self, phi: &[f64], y: f64) {
        for i in 0..self.n {
            for j in 0..=i {
                self.ata[i][j] += phi[i] * phi[j];
            }
            self.atb[i] += phi[i] * y;
        }
        self.btb += y * y;
        self.rows += 1;
    }

    /// Solves the ridge-regularised system into `coef` and returns the residual sum of
    /// squares, or `None` when the system is not positive definite even with the ridge.
    ///
    /// The ridge `λ = 1e-9 · mean diagonal` only settles collinear regressors (e.g. a
    /// constant aux input beside the mean); it is far below any fitted effect.
    pub fn solve(&self, coef: &mut [f64]) -> Option<f64> {
        let n = self.n;
        if n == 0 {
            return Some(self.btb);
        }
        let mean_diag = (0..n).map(|i| self.ata[i][i]).sum::<f64>() / n as f64;
        if mean_diag.is_nan() || mean_diag <= 0.0 {
            return None;
        }
        let ridge = 1e-9 * mean_diag;
        let mut l = [[0.0; MAX_DIM]; MAX_DIM];
        for i in 0..n {
            for j in 0..=i {
                let mut s = self.ata[i][j] + if i == j { ridge } else { 0.0 };
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                if i == j {
                    if s <= 0.0 || !s.is_finite() {
                        return None;
                    }
                    l[i][i] = s.sqrt();
                } else {
                    l[i][j] = s / l[j][j];
                }
            }
        }
        let mut z = [0.0; MAX_DIM];
        for i in 0..n {
            let s = self.atb[i] - (0..i).map(|k| l[i][k] * z[k]).sum::<f64>();
            z[i] = s / l[i][i];
        }
        for i in (0..n).rev() {
            let s = z[i] - (i + 1..n).map(|k| l[k][i] * coef[k]).sum::<f64>();
            coef[i] = s / l[i][i];
        }
        // RSS = yᵀy − 2 cᵀAᵀy + cᵀAᵀAc, from the stored sums.
        let mut rss = self.btb;
        for i in 0..n {
            rss -= 2.0 * coef[i] * self.atb[i];
            for j in 0..n {
                let a = if j <= i { self.ata[i][j] } else { self.ata[j][i] };
                rss += coef[i] * a * coef[j];
            }
        }
        Some(rss.max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_linear_model() {
        let mut ne = NormalEquations::new(3);
        for k in 0..50 {
            let x = k as f64 * 0.1;
            let phi = [1.0, x, (x * 3.0).sin()];
            ne.add_row(&phi, 2.0 - 0.5 * x + 0.25 * phi[2]);
        }
        let mut c = [0.0; 3];
        let rss = ne.solve(&mut c).unwrap();
        for (got, want) in c.iter().zip([2.0, -0.5, 0.25]) {
            assert!((got - want).abs() < 1e-6, "{c:?}");
        }
        assert!(rss < 1e-9, "rss {rss}");
    }

    #[test]
    fn empty_system_is_not_solvable() {
        let ne = NormalEquations::new(2);
        assert!(ne.solve(&mut [0.0; 2]).is_none());
    }
}
