//! Complexity levels by entropy thresholds (eq 28) and how the thresholds are fitted.
//!
//! `L_c = 1` for `0 ≤ En < τ_e¹`, …, `L_c = r` for `τ_e^{r−1} ≤ En ≤ 1`.
//!
//! **Fitting procedure** ([`ComplexityLevels::fit`]). The paper chose its
//! `τ_e` (0.678, 0.892) "using the validation dataset" and says no more; those
//! values belong to its data. We fit them on labelled validation entropies, the
//! label being the generating class of each image (1 = sums of sinusoids,
//! 2 = sums of square waves, 3 = white noise in the benchmark): the `r − 1`
//! ascending thresholds are those that maximise the number of validation images
//! whose level equals their class. Among entropy values sorted ascending this
//! is an exact dynamic programme over monotone level assignments (equal values
//! always share a level); each threshold is then the midpoint between the last
//! value given level `≤ k` and the first given level `> k`. The optimum is
//! unique up to ties, which resolve to the lower level, deterministically.

/// `r` complexity levels set by `r − 1` ascending thresholds.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplexityLevels {
    thresholds: Vec<f64>,
}

impl ComplexityLevels {
    /// # Panics
    /// Panics unless the thresholds are ascending (non-strictly).
    pub fn new(thresholds: Vec<f64>) -> Self {
        assert!(
            thresholds.windows(2).all(|w| w[0] <= w[1]),
            "Expected ascending thresholds, got {thresholds:?}"
        );
        Self { thresholds }
    }

    /// The paper's thresholds for `r = 3` (§4.A), for comparison only.
    pub fn paper() -> Self {
        Self::new(vec![0.678, 0.892])
    }

    /// Thresholds `τ_e`.
    pub fn thresholds(&self) -> &[f64] {
        &self.thresholds
    }

    /// Number of levels `r`.
    pub fn count(&self) -> usize {
        self.thresholds.len() + 1
    }

    /// Level `L_c ∈ 1..=r` of entropy `en` (eq 28).
    pub fn level(&self, en: f64) -> usize {
        1 + self.thresholds.iter().filter(|&&t| en >= t).count()
    }

    /// Fits `r − 1` thresholds to `(entropy, class)` pairs, classes in `1..=r`.
    ///
    /// # Panics
    /// Panics if `r < 2`, the inputs differ in length or are empty, or a class
    /// is outside `1..=r`, or an entropy is NaN.
    pub fn fit(entropies: &[f64], classes: &[usize], r: usize) -> Self {
        assert!(r >= 2, "Expected r >= 2, got r = {r}");
        assert_eq!(
            entropies.len(),
            classes.len(),
            "Expected as many classes as entropies ({}), got {}",
            entropies.len(),
            classes.len()
        );
        assert!(!entropies.is_empty(), "Expected some entropies, got none");
        assert!(
            classes.iter().all(|c| (1..=r).contains(c)),
            "Expected classes in 1..={r}"
        );
        assert!(entropies.iter().all(|e| !e.is_nan()), "Expected no NaN entropy");
        let mut pairs: Vec<(f64, usize)> = entropies.iter().copied().zip(classes.iter().copied()).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Groups of equal entropy with their class counts.
        let mut values: Vec<f64> = Vec::new();
        let mut counts: Vec<Vec<usize>> = Vec::new();
        for (e, c) in pairs {
            if values.last() != Some(&e) {
                values.push(e);
                counts.push(vec![0; r]);
            }
            counts.last_mut().expect("just pushed")[c - 1] += 1;
        }
        let g = values.len();
        // best[i][k]: most correct among groups 0..=i with group i at level k,
        // levels non-decreasing; from[i][k]: level of group i−1 on that optimum.
        let mut best = vec![vec![0usize; r]; g];
        let mut from = vec![vec![0usize; r]; g];
        best[0][..r].copy_from_slice(&counts[0][..r]);
        for i in 1..g {
            let (mut arg, mut run) = (0usize, best[i - 1][0]);
            for k in 0..r {
                if best[i - 1][k] > run {
                    run = best[i - 1][k];
                    arg = k;
                }
                best[i][k] = run + counts[i][k];
                from[i][k] = arg;
            }
        }
        let mut level = vec![0usize; g];
        let mut k = (0..r).fold(0, |a, k| if best[g - 1][k] > best[g - 1][a] { k } else { a });
        for i in (0..g).rev() {
            level[i] = k;
            if i > 0 {
                k = from[i][k];
            }
        }
        let thresholds = (0..r - 1)
            .map(|k| {
                let below = (0..g).rev().find(|&i| level[i] <= k);
                let above = (0..g).find(|&i| level[i] > k);
                match (below, above) {
                    (Some(a), Some(b)) => 0.5 * (values[a] + values[b]),
                    (None, Some(b)) => values[b],
                    (Some(_), None) => 1.0f64.max(values[g - 1]) + f64::EPSILON,
                    (None, None) => unreachable!("at least one group exists"),
                }
            })
            .collect();
        Self::new(thresholds)
    }
}

/// Confusion matrix `m[predicted − 1][actual − 1]` over levels/classes `1..=r`.
///
/// # Panics
/// Panics if the inputs differ in length or hold a value outside `1..=r`.
pub fn confusion_matrix(predicted: &[usize], actual: &[usize], r: usize) -> Vec<Vec<usize>> {
    assert_eq!(predicted.len(), actual.len(), "Expected equal lengths");
    let mut m = vec![vec![0usize; r]; r];
    for (&p, &a) in predicted.iter().zip(actual) {
        assert!(
            (1..=r).contains(&p) && (1..=r).contains(&a),
            "Expected values in 1..={r}, got {p}, {a}"
        );
        m[p - 1][a - 1] += 1;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_follow_eq28() {
        let l = ComplexityLevels::paper();
        assert_eq!(l.level(0.0), 1);
        assert_eq!(l.level(0.677), 1);
        assert_eq!(l.level(0.678), 2);
        assert_eq!(l.level(0.891), 2);
        assert_eq!(l.level(0.892), 3);
        assert_eq!(l.level(1.0), 3);
    }

    #[test]
    fn fit_separates_separable_classes_at_midpoints() {
        let e = [0.1, 0.2, 0.5, 0.6, 0.9, 0.95];
        let c = [1, 1, 2, 2, 3, 3];
        let l = ComplexityLevels::fit(&e, &c, 3);
        assert_eq!(l.thresholds(), &[0.35, 0.75]);
        let pred: Vec<usize> = e.iter().map(|&x| l.level(x)).collect();
        assert_eq!(pred, c);
    }

    #[test]
    fn fit_maximises_agreement_with_overlap() {
        // One class-2 value sits among class-1 values: the best cut keeps it wrong.
        let e = [0.1, 0.15, 0.2, 0.3, 0.6, 0.7, 0.8, 0.9];
        let c = [1, 2, 1, 1, 2, 2, 3, 3];
        let l = ComplexityLevels::fit(&e, &c, 3);
        let pred: Vec<usize> = e.iter().map(|&x| l.level(x)).collect();
        let correct = pred.iter().zip(&c).filter(|(p, a)| p == a).count();
        assert_eq!(correct, 7);
        let m = confusion_matrix(&pred, &c, 3);
        assert_eq!(m.iter().flatten().sum::<usize>(), 8);
        assert_eq!(m[0][1], 1);
    }
}
