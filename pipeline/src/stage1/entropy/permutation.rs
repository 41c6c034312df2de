//! Plain permutation entropy (Bandt and Pompe 2002).
//!
//! Each embedding vector `(x_j, x_{j+τ}, …, x_{j+(D−1)τ})` is replaced by the
//! permutation that sorts it (ties keep their order of occurrence, as a stable
//! argsort, which is what ordpy's `argsort` does on short rows), and the
//! Shannon entropy of the permutations is normalised by `ln D!`.

use super::pattern_entropy;

/// Largest embedding dimension: `D!` must fit the u64 pattern key.
pub const MAX_DIM: usize = 20;

/// Permutation entropy planned for a dimension, delay and maximum length.
#[derive(Clone, Debug)]
pub struct PermutationEntropy {
    dim: usize,
    delay: usize,
    keys: Vec<u64>,
}

impl PermutationEntropy {
    /// # Panics
    /// Panics unless `2 ≤ dim ≤ 20` and `delay ≥ 1`.
    pub fn new(dim: usize, delay: usize, max_len: usize) -> Self {
        assert!(
            (2..=MAX_DIM).contains(&dim),
            "Expected 2 <= dim <= {MAX_DIM}, got dim = {dim}"
        );
        assert!(delay >= 1, "Expected delay >= 1, got delay = 0");
        Self {
            dim,
            delay,
            keys: Vec::with_capacity(max_len),
        }
    }

    /// Normalised permutation entropy of `x`; 0 for constant input.
    ///
    /// # Panics
    /// Panics if `x` is longer than the planned `max_len` (that would allocate),
    /// or shorter than one embedding vector, `(D−1)τ + 1`.
    pub fn compute(&mut self, x: &[f64]) -> f64 {
        let span = (self.dim - 1) * self.delay + 1;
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
        let mut order = [0usize; MAX_DIM];
        for j in 0..=x.len() - span {
            let order = &mut order[..self.dim];
            for (k, o) in order.iter_mut().enumerate() {
                *o = k;
            }
            // Stable insertion sort of the indices by value.
            for a in 1..self.dim {
                let mut b = a;
                while b > 0 && x[j + order[b - 1] * self.delay] > x[j + order[b] * self.delay] {
                    order.swap(b - 1, b);
                    b -= 1;
                }
            }
            self.keys.push(lehmer_code(order));
        }
        let ln_norm = (2..=self.dim).map(|k| (k as f64).ln()).sum::<f64>();
        pattern_entropy(&mut self.keys, ln_norm)
    }
}

/// Index of a permutation in `0..D!` (its Lehmer code in the factorial base).
fn lehmer_code(perm: &[usize]) -> u64 {
    let mut code = 0u64;
    for i in 0..perm.len() {
        let smaller = perm[i + 1..].iter().filter(|&&p| p < perm[i]).count() as u64;
        code = code * (perm.len() - i) as u64 + smaller;
    }
    code
}

/// Normalised permutation entropy of `x` with dimension `dim` and delay `delay`.
///
/// Convenience form that allocates; use [`PermutationEntropy`] in a hot path.
///
/// # Panics
/// As [`PermutationEntropy::new`] and [`PermutationEntropy::compute`].
pub fn permutation_entropy(x: &[f64], dim: usize, delay: usize) -> f64 {
    PermutationEntropy::new(dim, delay, x.len()).compute(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lehmer_codes_are_a_bijection() {
        let mut seen = std::collections::HashSet::new();
        let mut p = [0usize, 1, 2, 3];
        // All 24 permutations by Heap's algorithm.
        fn heap(k: usize, p: &mut [usize; 4], seen: &mut std::collections::HashSet<u64>) {
            if k == 1 {
                assert!(lehmer_code(p) < 24);
                seen.insert(lehmer_code(p));
                return;
            }
            for i in 0..k {
                heap(k - 1, p, seen);
                if k & 1 == 0 {
                    p.swap(i, k - 1);
                } else {
                    p.swap(0, k - 1);
                }
            }
        }
        heap(4, &mut p, &mut seen);
        assert_eq!(seen.len(), 24);
    }

    #[test]
    fn hand_computed_case() {
        // x = [4, 7, 9, 10, 6, 11, 3], D = 3 (Bandt–Pompe's example):
        // patterns 012, 012, 201 (9,10,6 -> order 2,0,1), 102, 201 (11,3 ...).
        // Vectors: (4,7,9) (7,9,10) (9,10,6) (10,6,11) (6,11,3)
        // argsorts: 012, 012, 201, 102, 201 -> p = 2/5, 2/5, 1/5.
        let x = [4.0, 7.0, 9.0, 10.0, 6.0, 11.0, 3.0];
        let h = -(2.0 * 0.4 * 0.4f64.ln() + 0.2 * 0.2f64.ln()) / 6f64.ln();
        assert!((permutation_entropy(&x, 3, 1) - h).abs() < 1e-15);
    }

    #[test]
    fn constant_and_monotone_series_give_zero() {
        assert_eq!(permutation_entropy(&[3.0; 50], 4, 1), 0.0);
        let ramp: Vec<f64> = (0..50).map(|i| i as f64).collect();
        assert_eq!(permutation_entropy(&ramp, 5, 2), 0.0);
    }
}
