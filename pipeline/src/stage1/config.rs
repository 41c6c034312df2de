//! Configuration of Stage I: every size and parameter of Algorithms 1 and 2.

use super::cwt::{MorseWavelet, ScaleRule};

/// Threshold `τ_b` of the binarisation (eq 17).
///
/// The paper gives two: `τ_b = (max − min)/2` of the image in Section II and
/// `τ_b = 128` in §4.A. We default to the fixed 128 on the 0–255 gray scale:
/// it is the value the paper's experiment used; a fixed level binarises each
/// channel the same way whatever else is in the stack (so a channel's column
/// sums are a property of its frame alone); and the printed formula is a half
/// *range*, not a level — it equals the mid-level only for images whose
/// minimum is 0 (with viridis the darkest gray is 30.7), so it would cut at
/// about 92 rather than in the middle. Both alternatives remain available.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BinarizeThreshold {
    /// A fixed gray level (paper §4.A: 128).
    Fixed(f32),
    /// `(max − min)/2` over the stacked image, as printed in eq 17's text.
    HalfRange,
    /// `(max + min)/2` over the stacked image, the mid-level.
    MidRange,
}

/// How the number of quantisation levels `H` of the IPE is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QuantizationChoice {
    /// One `H` for every image (e.g. `H*` fitted once on training data, or the paper's 32).
    Fixed(usize),
    /// Algorithm 2 literally: `H*` by K-fold cross-validation within each fused series.
    PerSeries {
        /// Smallest candidate `H_min`.
        h_min: usize,
        /// Largest candidate `H_max`.
        h_max: usize,
        /// Number of folds `K`.
        folds: usize,
    },
}

/// Every parameter of Stage I phases I and II.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage1Config {
    /// Frame length `M` (eq 5).
    pub frame_len: usize,
    /// Overlap `L` between consecutive frames (eq 4).
    pub overlap: usize,
    /// The Morse wavelet (eq 8).
    pub wavelet: MorseWavelet,
    /// Scale rule of the filter bank.
    pub scales: ScaleRule,
    /// Channels `c'`: consecutive frames stacked per image (eq 13).
    pub channels: usize,
    /// Image side `ζ` (eq 14).
    pub image_size: usize,
    /// Binarisation threshold `τ_b` (eq 17).
    pub binarize: BinarizeThreshold,
    /// Embedding dimension `D` (eq 20).
    pub embedding_dim: usize,
    /// Time delay `τ` (eq 20).
    pub delay: usize,
    /// Quantisation levels `H` (eqs 22, 25–26).
    pub quantization: QuantizationChoice,
    /// Thresholds `τ_e` (eq 28), ascending; `r − 1` of them.
    pub thresholds: Vec<f64>,
}

impl Stage1Config {
    /// The paper's configuration (§4.A): `M = 60`, `L = 54`, `γ = 3`, `β = 20`,
    /// `S = 92`, `c' = 8`, `ζ = 227`, `τ_b = 128`, `D = 4`, `τ = 1`, `H = 32`,
    /// `τ_e = (0.678, 0.892)`.
    pub fn paper() -> Self {
        Self {
            frame_len: 60,
            overlap: 54,
            wavelet: MorseWavelet::default(),
            scales: ScaleRule::log_uniform(92),
            channels: 8,
            image_size: 227,
            binarize: BinarizeThreshold::Fixed(128.0),
            embedding_dim: 4,
            delay: 1,
            quantization: QuantizationChoice::Fixed(32),
            thresholds: vec![0.678, 0.892],
        }
    }

    /// Hop between consecutive frames, `M − L`.
    pub fn hop(&self) -> usize {
        self.frame_len - self.overlap
    }

    /// Samples one stacked image spans, `M + (c' − 1)(M − L)`.
    pub fn image_span(&self) -> usize {
        self.frame_len + (self.channels - 1) * self.hop()
    }

    /// Checks the sizes against each other.
    ///
    /// # Panics
    /// Panics with the offending values when a size is inconsistent.
    pub fn validate(&self) {
        assert!(
            self.overlap < self.frame_len,
            "Expected overlap < frame_len, got overlap = {}, frame_len = {}",
            self.overlap,
            self.frame_len
        );
        assert!(self.channels >= 1, "Expected channels >= 1, got 0");
        let span = (self.embedding_dim - 1) * self.delay + 1;
        assert!(
            self.image_size >= span,
            "Expected image_size >= (D-1)τ+1 = {span}, got image_size = {}",
            self.image_size
        );
        if let QuantizationChoice::PerSeries { folds, .. } = self.quantization {
            assert!(
                self.image_size + 1 - span >= folds,
                "Expected at least {folds} embedding vectors, got {}",
                self.image_size + 1 - span
            );
        }
        assert!(
            self.thresholds.windows(2).all(|w| w[0] <= w[1]),
            "Expected ascending thresholds, got {:?}",
            self.thresholds
        );
    }
}
