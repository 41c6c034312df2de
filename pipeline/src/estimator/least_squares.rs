//! Small dense least squares by the normal equations: the sums are accumulated here, the
//! system is solved by `nalgebra`'s Cholesky factorisation on a matrix of exactly the
//! problem's size (a const generic, on the stack), so that refitting online allocates
//! nothing.

use nalgebra::{Cholesky, SMatrix, SVector};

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
        let solved = match n {
            1 => self.cholesky::<1>(ridge, coef),
            2 => self.cholesky::<2>(ridge, coef),
            3 => self.cholesky::<3>(ridge, coef),
            4 => self.cholesky::<4>(ridge, coef),
            5 => self.cholesky::<5>(ridge, coef),
            6 => self.cholesky::<6>(ridge, coef),
            7 => self.cholesky::<7>(ridge, coef),
            8 => self.cholesky::<8>(ridge, coef),
            9 => self.cholesky::<9>(ridge, coef),
            10 => self.cholesky::<10>(ridge, coef),
            11 => self.cholesky::<11>(ridge, coef),
            _ => self.cholesky::<12>(ridge, coef),
        };
        if !solved {
            return None;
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

    /// Solves `(AᵀA + ridge·I) c = Aᵀb` for `N = n` regressors into `coef[..N]`; false when
    /// the matrix is not positive definite or the solution is not finite.
    fn cholesky<const N: usize>(&self, ridge: f64, coef: &mut [f64]) -> bool {
        let a = SMatrix::<f64, N, N>::from_fn(|i, j| {
            let (hi, lo) = if j <= i { (i, j) } else { (j, i) };
            self.ata[hi][lo] + if i == j { ridge } else { 0.0 }
        });
        let Some(factor) = Cholesky::new(a) else {
            return false;
        };
        let c = factor.solve(&SVector::<f64, N>::from_fn(|i, _| self.atb[i]));
        if !c.iter().all(|x| x.is_finite()) {
            return false;
        }
        coef[..N].copy_from_slice(c.as_slice());
        true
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

    /// Against an independent solution of the same least-squares problem (nalgebra's QR of
    /// the design matrix itself, not the normal equations) on well-conditioned problems of
    /// every size: the coefficients agree to 1e-6 relative.
    #[test]
    fn agrees_with_a_qr_solution_within_tolerance() {
        use nalgebra::{DMatrix, DVector};
        const TOLERANCE: f64 = 1e-6;
        for n in 1..=MAX_DIM {
            let rows = 60;
            let design = DMatrix::from_fn(rows, n, |r, c| {
                if c == 0 {
                    1.0
                } else {
                    (((r * 7919 + c * 104_729) % 1013) as f64 / 506.5 - 1.0) + 0.2 * (r as f64 * 0.05 * c as f64).sin()
                }
            });
            let truth = DVector::from_fn(n, |i, _| 1.0 - 0.3 * i as f64);
            let noise = DVector::from_fn(rows, |r, _| 1e-3 * (((r * 7919) % 101) as f64 / 50.0 - 1.0));
            let y = &design * &truth + noise;
            let mut ne = NormalEquations::new(n);
            for r in 0..rows {
                let phi: Vec<f64> = design.row(r).iter().copied().collect();
                ne.add_row(&phi, y[r]);
            }
            let mut c = vec![0.0; n];
            let rss = ne.solve(&mut c).unwrap();
            let qr = design.clone().qr();
            let reference = qr.r().solve_upper_triangular(&(qr.q().transpose() * &y)).unwrap();
            let scale = reference.amax().max(1.0);
            for (got, want) in c.iter().zip(reference.iter()) {
                assert!(
                    (got - want).abs() <= TOLERANCE * scale,
                    "n = {n}: {c:?} against {reference}"
                );
            }
            let residual = (&design * DVector::from_vec(c) - &y).norm_squared();
            assert!(
                (rss - residual).abs() <= 1e-9 + 1e-6 * residual,
                "n = {n}: rss {rss} against {residual}"
            );
        }
    }

    /// The hand-written Cholesky this module used before nalgebra, kept as the reference for
    /// "the same results as before": the solve it gave, for the system `ne` holds.
    fn previous_solve(ne: &NormalEquations, ridge: f64) -> Vec<f64> {
        let n = ne.n;
        let mut l = [[0.0; MAX_DIM]; MAX_DIM];
        for i in 0..n {
            for j in 0..=i {
                let mut s = ne.ata[i][j] + if i == j { ridge } else { 0.0 };
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = if i == j { s.sqrt() } else { s / l[j][j] };
            }
        }
        let mut z = [0.0; MAX_DIM];
        for i in 0..n {
            z[i] = (ne.atb[i] - (0..i).map(|k| l[i][k] * z[k]).sum::<f64>()) / l[i][i];
        }
        let mut c = vec![0.0; n];
        for i in (0..n).rev() {
            c[i] = (z[i] - (i + 1..n).map(|k| l[k][i] * c[k]).sum::<f64>()) / l[i][i];
        }
        c
    }

    /// On AR-like rows (lagged increments of a smooth signal with an intercept, the
    /// forecaster's own regressors, ill-conditioned as they are) the nalgebra solve and the
    /// previous one are the same factorisation summed in another order: the coefficients
    /// agree to 1e-7 relative (measured: 2e-9 at worst, n = 7) and the fitted one-step
    /// predictions, what the estimator uses, to 1e-12.
    #[test]
    fn gives_the_previous_results_within_tolerance() {
        const TOLERANCE: f64 = 1e-7;
        const PREDICTION_TOLERANCE: f64 = 1e-12;
        for n in 1..=MAX_DIM {
            let signal: Vec<f64> = (0..80)
                .map(|k| 10.0 + 2.0 * (0.05 * k as f64).sin() + 0.01 * (1.7 * k as f64).sin())
                .collect();
            let mut ne = NormalEquations::new(n);
            for t in n..signal.len() - 1 {
                let mut phi = vec![1.0];
                phi.extend((1..n).map(|lag| signal[t - lag + 1] - signal[t - lag]));
                ne.add_row(&phi, signal[t + 1] - signal[t]);
            }
            let mean_diag = (0..n).map(|i| ne.ata[i][i]).sum::<f64>() / n as f64;
            let reference = previous_solve(&ne, 1e-9 * mean_diag);
            let mut c = vec![0.0; n];
            ne.solve(&mut c).unwrap();
            let scale = reference.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            for (got, want) in c.iter().zip(&reference) {
                assert!(
                    (got - want).abs() <= TOLERANCE * scale,
                    "n = {n}: {c:?} against {reference:?}"
                );
            }
            for t in n..signal.len() - 1 {
                let mut phi = vec![1.0];
                phi.extend((1..n).map(|lag| signal[t - lag + 1] - signal[t - lag]));
                let predict = |c: &[f64]| phi.iter().zip(c).map(|(p, c)| p * c).sum::<f64>();
                let d = (predict(&c) - predict(&reference)).abs();
                assert!(d <= PREDICTION_TOLERANCE, "n = {n}, row {t}: predictions differ by {d}");
            }
        }
    }

    #[test]
    fn empty_system_is_not_solvable() {
        let ne = NormalEquations::new(2);
        assert!(ne.solve(&mut [0.0; 2]).is_none());
    }
}
