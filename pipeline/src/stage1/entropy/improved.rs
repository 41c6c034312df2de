//! Improved permutation entropy, exactly as eqs 20–24 of the paper.
//!
//! - Embedding (eqs 20–21): rows `e(j) = (e_j, e_{j+τ}, …, e_{j+(D−1)τ})`,
//!   `j = 1..N_D`, `N_D = N − (D−1)τ`.
//! - First column (eq 22): uniform quantisation over `[y_min, y_max]` of the
//!   whole series into `H` levels, `Q(j,1) = min(H−1, ⌊(e_j − y_min)/Δ⌋)`,
//!   `Δ = (y_max − y_min)/H` (the top edge `y_max` belongs to level `H−1`).
//! - Other columns (eq 23): relative to the first,
//!   `Q(j,k) = Q(j,1) + ⌊(E(j,k) − E(j,1))/Δ⌋`, so `Q(j,k) ∈ [−H, 2H−1]`.
//! - Entropy (eq 24) of the distinct rows of `Q` (symbolic patterns),
//!   normalised by `ln(H^D) = D ln H`.
//!
//! This is not EntropyHub's `uniquant` variant, which sorts each row first.
//! A zero-range series has `Δ = 0`; every row is then the single pattern
//! `(0, …, 0)` and the entropy is 0.

use super::pattern_entropy;

/// IPE planned for a dimension, delay and maximum series length.
#[derive(Clone, Debug)]
pub struct ImprovedPermutationEntropy {
    dim: usize,
    delay: usize,
    keys: Vec<u64>,
}

impl ImprovedPermutationEntropy {
    /// # Panics
    /// Panics unless `dim ≥ 1` and `delay ≥ 1`.
    pub fn new(dim: usize, delay: usize, max_len: usize) -> Self {
        assert!(dim >= 1, "Expected dim >= 1, got dim = 0");
        assert!(delay >= 1, "Expected delay >= 1, got delay = 0");
        Self {
            dim,
            delay,
            keys: Vec::with_capacity(max_len),
        }
    }

    /// Embedding dimension `D`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of embedding vectors `N_D` for a series of `len` samples.
    pub fn num_vectors(&self, len: usize) -> usize {
        (len + 1).saturating_sub((self.dim - 1) * self.delay + 1)
    }

    /// Pattern keys (one per embedding vector, in order) of `x` at `levels`
    /// into the internal buffer, returned as a slice.
    ///
    /// # Panics
    /// As [`Self::compute`].
    pub fn symbolize(&mut self, x: &[f64], levels: usize) -> &[u64] {
        let span = (self.dim - 1) * self.delay + 1;
        assert!(levels >= 2, "Expected levels >= 2, got levels = {levels}");
        assert!(
            (self.dim as f64) * ((3 * levels) as f64).log2() < 63.0,
            "Expected (3H)^D < 2^63, got dim = {}, levels = {levels}",
            self.dim
        );
        assert!(
            x.len() >= span,
            "Expected len >= {span} for dim = {}, delay = {}, got len = {}",
            self.dim,
            self.delay,
            x.len()
        );
        assert!(
            x.len() <= self.keys.capacity(),
            "Expected len <= {} (planned), got len = {}",
            self.keys.capacity(),
            x.len()
        );
        self.keys.clear();
        let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
        let n_vec = x.len() - span + 1;
        if hi.is_nan() || lo.is_nan() || hi <= lo {
            self.keys.resize(n_vec, 0);
            return &self.keys;
        }
        let delta = (hi - lo) / levels as f64;
        let h = levels as i64;
        let base = 3 * levels as u64;
        for j in 0..n_vec {
            let first = x[j];
            let q1 = (((first - lo) / delta).floor() as i64).min(h - 1);
            let mut key = 0u64;
            for k in 0..self.dim {
                let q = if k == 0 {
                    q1
                } else {
                    q1 + ((x[j + k * self.delay] - first) / delta).floor() as i64
                };
                // q ∈ [−H, 2H−1]: shifting by H makes it a digit in base 3H.
                key = key * base + (q + h) as u64;
            }
            self.keys.push(key);
        }
        &self.keys
    }

    /// Normalised IPE of `x` with `levels` quantisation levels `H` (eq 24).
    ///
    /// # Panics
    /// Panics if `levels < 2`, if `(3H)^D` does not fit a u64 key, if `x` is
    /// shorter than one embedding vector or longer than the planned length.
    pub fn compute(&mut self, x: &[f64], levels: usize) -> f64 {
        self.symbolize(x, levels);
        let ln_norm = self.dim as f64 * (levels as f64).ln();
        pattern_entropy(&mut self.keys, ln_norm)
    }
}

/// Normalised improved permutation entropy of `x` (eqs 20–24).
///
/// Convenience form that allocates; use [`ImprovedPermutationEntropy`] in a hot path.
///
/// # Panics
/// As [`ImprovedPermutationEntropy::compute`].
pub fn improved_permutation_entropy(x: &[f64], dim: usize, delay: usize, levels: usize) -> f64 {
    ImprovedPermutationEntropy::new(dim, delay, x.len()).compute(x, levels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_case() {
        // x = [0, 1, 2, 3, 0, 3], D = 2, τ = 1, H = 3: y_min 0, y_max 3, Δ = 1.
        // Rows (0,1) (1,2) (2,3) (3,0) (0,3).
        // Q1 = 0, 1, 2, min(2, 3) = 2, 0.
        // Q2 = Q1 + ⌊diff⌋ = 0+1, 1+1, 2+1, 2−3, 0+3 = 1, 2, 3, −1, 3.
        // Patterns (0,1) (1,2) (2,3) (2,−1) (0,3): all distinct, p = 1/5 each.
        let x = [0.0, 1.0, 2.0, 3.0, 0.0, 3.0];
        let expect = 5f64.ln() / (2.0 * 3f64.ln());
        assert!((improved_permutation_entropy(&x, 2, 1, 3) - expect).abs() < 1e-15);
        // With H = 2 (Δ = 1.5): Q1 = 0, 0, 1, 1, 0; Q2 = 0+0, 0+0, 1+0, 1−2, 0+2
        // patterns (0,0) ×2, (1,1), (1,−1), (0,2): p = 2/5, 1/5 ×3.
        let expect = -(0.4 * 0.4f64.ln() + 3.0 * 0.2 * 0.2f64.ln()) / (2.0 * 2f64.ln());
        assert!((improved_permutation_entropy(&x, 2, 1, 2) - expect).abs() < 1e-15);
    }

    #[test]
    fn constant_series_gives_zero_not_nan() {
        let e = improved_permutation_entropy(&[5.0; 40], 4, 1, 32);
        assert_eq!(e, 0.0);
        let z = improved_permutation_entropy(&[0.0; 40], 4, 1, 2);
        assert_eq!(z, 0.0);
    }
}
