//! OIPE: choosing the quantisation levels `H` by K-fold cross-validation (eqs 25–26).
//!
//! For each candidate `H ∈ [H_min, H_max]`, the data are split into `K` folds;
//! with fold `k` held out, `Err(H) = (1/K) Σ_k |En(Y_tr,k) − En(Y_vl,k)|`
//! (eq 25), and `H* = argmin_H Err(H)` (eq 26; the smallest `H` wins a tie).
//!
//! Two readings of "the data", both provided:
//!
//! - [`select_levels_per_series`], Algorithm 2 literally: within one fused
//!   series. The folds are `K` contiguous blocks of *embedding vectors* (rows of
//!   `E`), so no pattern straddles a removed fold; the quantisation (`y_min`,
//!   `Δ`) is that of the whole series, so only the pattern statistics differ
//!   between the subsets. Needs `N_D ≥ K`.
//! - [`select_levels_dataset`]: across series (what the paper's single reported
//!   `H = 32` suggests). Series `i` goes to fold `i mod K`, so every fold sees
//!   every class; `En(Y)` of a set is the mean IPE of its series.
//!
//! Entropies at different `H` have different normalisations `ln(H^D)`, so a
//! per-series `H*` makes entropies of different frames less comparable; the
//! dataset form gives one `H*` for all of them.

use super::improved::ImprovedPermutationEntropy;
use super::pattern_entropy;

/// Scratch for the per-series selection, planned for a maximum series length.
#[derive(Clone, Debug)]
pub struct LevelSelector {
    ipe: ImprovedPermutationEntropy,
    train: Vec<u64>,
    valid: Vec<u64>,
}

impl LevelSelector {
    /// # Panics
    /// As [`ImprovedPermutationEntropy::new`].
    pub fn new(dim: usize, delay: usize, max_len: usize) -> Self {
        Self {
            ipe: ImprovedPermutationEntropy::new(dim, delay, max_len),
            train: Vec::with_capacity(max_len),
            valid: Vec::with_capacity(max_len),
        }
    }

    /// `Err(H)` of eq 25 for one series, folds over its embedding vectors.
    ///
    /// # Panics
    /// Panics if `folds < 2` or the series has fewer than `folds` vectors.
    pub fn cv_error(&mut self, x: &[f64], levels: usize, folds: usize) -> f64 {
        assert!(folds >= 2, "Expected folds >= 2, got folds = {folds}");
        let ln_norm = self.ipe.dim() as f64 * (levels as f64).ln();
        let keys = self.ipe.symbolize(x, levels);
        let n = keys.len();
        assert!(n >= folds, "Expected at least {folds} embedding vectors, got {n}");
        let mut err = 0.0;
        for k in 0..folds {
            let (a, b) = (k * n / folds, (k + 1) * n / folds);
            self.train.clear();
            self.valid.clear();
            self.train.extend_from_slice(&keys[..a]);
            self.train.extend_from_slice(&keys[b..]);
            self.valid.extend_from_slice(&keys[a..b]);
            err += (pattern_entropy(&mut self.train, ln_norm) - pattern_entropy(&mut self.valid, ln_norm)).abs();
        }
        err / folds as f64
    }

    /// `H*` of eq 26 for one series and its entropy `En(Y)` at `H*`.
    ///
    /// # Panics
    /// Panics if `h_min < 2`, `h_min > h_max`, or as [`Self::cv_error`].
    pub fn select(&mut self, x: &[f64], h_min: usize, h_max: usize, folds: usize) -> (usize, f64) {
        assert!(
            h_min >= 2 && h_min <= h_max,
            "Expected 2 <= h_min <= h_max, got h_min = {h_min}, h_max = {h_max}"
        );
        let mut best = (h_min, f64::INFINITY);
        for h in h_min..=h_max {
            let e = self.cv_error(x, h, folds);
            if e < best.1 {
                best = (h, e);
            }
        }
        (best.0, self.ipe.compute(x, best.0))
    }
}

/// `H*` for one series (Algorithm 2 literally); allocates its scratch.
///
/// # Panics
/// As [`LevelSelector::select`].
pub fn select_levels_per_series(
    x: &[f64],
    dim: usize,
    delay: usize,
    h_min: usize,
    h_max: usize,
    folds: usize,
) -> usize {
    LevelSelector::new(dim, delay, x.len()).select(x, h_min, h_max, folds).0
}

/// `H*` and `Err(H)` for every candidate across a set of series; folds by `i mod K`.
///
/// # Panics
/// Panics if there are fewer series than folds, `folds < 2`, or `h_min < 2`.
pub fn select_levels_dataset(
    series: &[&[f64]],
    dim: usize,
    delay: usize,
    h_min: usize,
    h_max: usize,
    folds: usize,
) -> (usize, Vec<(usize, f64)>) {
    assert!(folds >= 2, "Expected folds >= 2, got folds = {folds}");
    assert!(
        series.len() >= folds,
        "Expected at least {folds} series, got {}",
        series.len()
    );
    assert!(
        h_min >= 2 && h_min <= h_max,
        "Expected 2 <= h_min <= h_max, got h_min = {h_min}, h_max = {h_max}"
    );
    let max_len = series.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut ipe = ImprovedPermutationEntropy::new(dim, delay, max_len);
    let mut errors = Vec::new();
    let mut best = (h_min, f64::INFINITY);
    for h in h_min..=h_max {
        let en: Vec<f64> = series.iter().map(|s| ipe.compute(s, h)).collect();
        let total: f64 = en.iter().sum();
        let mut err = 0.0;
        for k in 0..folds {
            let (mut vs, mut vn) = (0.0, 0usize);
            for (i, e) in en.iter().enumerate() {
                if i % folds == k {
                    vs += e;
                    vn += 1;
                }
            }
            let tn = en.len() - vn;
            err += ((total - vs) / tn as f64 - vs / vn as f64).abs();
        }
        err /= folds as f64;
        errors.push((h, err));
        if err < best.1 {
            best = (h, err);
        }
    }
    (best.0, errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_series_selection_is_in_range_and_deterministic() {
        let x: Vec<f64> = (0..227).map(|i| ((i * 37) % 101) as f64).collect();
        let h1 = select_levels_per_series(&x, 4, 1, 2, 32, 10);
        let h2 = select_levels_per_series(&x, 4, 1, 2, 32, 10);
        assert_eq!(h1, h2);
        assert!((2..=32).contains(&h1));
        // Err(H) is a mean of absolute differences of entropies in [0, 1].
        let mut sel = LevelSelector::new(4, 1, 227);
        for h in 2..=32 {
            let e = sel.cv_error(&x, h, 10);
            assert!((0.0..=1.0).contains(&e));
        }
    }

    #[test]
    fn dataset_selection_hand_case() {
        // Constant series have IPE 0 at every H, so Err(H) = 0 and the
        // smallest H wins.
        let a = [1.0; 10];
        let s: Vec<&[f64]> = (0..4).map(|_| &a[..]).collect();
        let (h, errs) = select_levels_dataset(&s, 3, 1, 2, 5, 2);
        assert_eq!(h, 2);
        assert_eq!(errs.len(), 4);
        assert!(errs.iter().all(|&(_, e)| e == 0.0));
    }
}
