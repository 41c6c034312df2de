//! Complexity by entropy (eqs 17–29, Algorithm 2).
//!
//! - [`fused`]: binarisation, column sums and the fused series (eqs 17–19).
//! - [`permutation`]: plain permutation entropy (Bandt and Pompe).
//! - [`improved`]: improved permutation entropy (eqs 20–24).
//! - [`oipe`]: the K-fold choice of the quantisation levels `H` (eqs 25–26).
//! - [`levels`]: complexity levels by thresholds `τ_e` (eq 28) and their fitting.
//!
//! All entropies are normalised to `[0, 1]` and are 0, never NaN, for
//! constant or zero-range input.

pub mod fused;
pub mod improved;
pub mod levels;
pub mod oipe;
pub mod permutation;

pub use improved::{improved_permutation_entropy, ImprovedPermutationEntropy};
pub use levels::ComplexityLevels;
pub use permutation::{permutation_entropy, PermutationEntropy};

/// Normalised Shannon entropy of the patterns in `keys`, which it sorts:
/// `−Σ p ln p / ln_norm` over runs of equal keys, summed in key order so
/// the result is deterministic. Empty input or `ln_norm = 0` gives 0.
pub(crate) fn pattern_entropy(keys: &mut [u64], ln_norm: f64) -> f64 {
    if keys.is_empty() || ln_norm <= 0.0 {
        return 0.0;
    }
    keys.sort_unstable();
    let n = keys.len() as f64;
    let mut h = 0.0;
    let mut run = 1usize;
    for i in 1..=keys.len() {
        if i < keys.len() && keys[i] == keys[i - 1] {
            run += 1;
        } else {
            let p = run as f64 / n;
            h -= p * p.ln();
            run = 1;
        }
    }
    // A single pattern gives −1·ln 1 = −0.0; report +0.
    (h / ln_norm).max(0.0)
}
