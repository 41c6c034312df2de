//! Labelling a data set with OIPE levels: `H*` on the training images
//! (eqs 25–26, dataset form) and `τ_e` on the validation images (eq 28, the
//! procedure of [`fdi_pipeline::stage1::entropy::levels`]), then a level for every image.
//!
//! Only images whose span holds one generating class ("pure") enter the
//! threshold fit; images across a class boundary have no single right level.

use fdi_pipeline::stage1::entropy::improved::ImprovedPermutationEntropy;
use fdi_pipeline::stage1::entropy::levels::ComplexityLevels;
use fdi_pipeline::stage1::entropy::oipe::select_levels_dataset;

/// Result of fitting the labelling.
#[derive(Clone, Debug, PartialEq)]
pub struct LabellingFit {
    /// `H*` of eq 26 over the training fused series.
    pub levels_h: usize,
    /// `Err(H)` for every candidate.
    pub cv_errors: Vec<(usize, f64)>,
    /// Thresholds fitted on the validation set.
    pub levels: ComplexityLevels,
}

/// IPE of every series at `h`.
pub fn entropies(series: &[Vec<f64>], dim: usize, delay: usize, h: usize) -> Vec<f64> {
    let max_len = series.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut ipe = ImprovedPermutationEntropy::new(dim, delay, max_len);
    series.iter().map(|s| ipe.compute(s, h)).collect()
}

/// Fits `H*` on `train` and `r − 1` thresholds on the pure images of `validation`.
///
/// # Panics
/// As [`select_levels_dataset`] and [`ComplexityLevels::fit`].
#[allow(clippy::too_many_arguments)]
pub fn fit_labelling(
    train: &[Vec<f64>],
    validation: &[Vec<f64>],
    validation_class: &[usize],
    validation_pure: &[bool],
    dim: usize,
    delay: usize,
    h_range: (usize, usize),
    folds: usize,
    r: usize,
) -> LabellingFit {
    let refs: Vec<&[f64]> = train.iter().map(|v| v.as_slice()).collect();
    let (levels_h, cv_errors) = select_levels_dataset(&refs, dim, delay, h_range.0, h_range.1, folds);
    let en = entropies(validation, dim, delay, levels_h);
    let (e, c): (Vec<f64>, Vec<usize>) = en
        .iter()
        .zip(validation_class)
        .zip(validation_pure)
        .filter(|(_, &p)| p)
        .map(|((&e, &c), _)| (e, c))
        .unzip();
    LabellingFit {
        levels_h,
        cv_errors,
        levels: ComplexityLevels::fit(&e, &c, r),
    }
}
