//! Scale rules for the CWT filter bank.
//!
//! Scales are in samples: scale `s` has its peak at `ω_p / s` rad/sample, i.e.
//! at `f_s ω_p / (2π s)` Hz. Both rules share MATLAB `cwtfilterbank`'s bounds:
//!
//! - smallest scale `s_min = ω_c / π`, where `ω_c` is the frequency above the
//!   peak at which the wavelet has fallen to the cut-off fraction of its peak
//!   (MATLAB's default 50 %), so the smallest scale's passband ends at Nyquist;
//! - largest scale `s_max = M / (2 k σ_t)`, with `σ_t` the wavelet's time
//!   standard deviation at unit scale and `k` MATLAB's `StandardDeviations`
//!   (default 2), so that the interval `±k σ_t` of the widest wavelet spans
//!   the frame; if that is below one voice above `s_min`, one voice above is used.
//!
//! MATLAB itself could not be run here; the rule is taken from its
//! documentation, and at `M = 60`, `γ = 3`, `β = 20`, 10 voices it gives 29
//! scales, the "about 30" the task names.
//!
//! Rows are ordered from the smallest scale (highest frequency) up, as MATLAB's `cwt`.

use super::morse::MorseWavelet;

/// How the scales of the filter bank are chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum ScaleRule {
    /// MATLAB's rule: `s_k = s_min 2^{k/v}` for `k = 0..=⌊v log2(s_max/s_min)⌋`.
    /// At `M = 60`, `γ = 3`, `β = 20` and 10 voices this gives 29 scales.
    VoicesPerOctave {
        /// Voices per octave `v` (MATLAB default 10).
        voices: usize,
        /// Cut-off fraction for `s_min` (MATLAB default 0.5).
        cutoff: f64,
        /// Time standard deviations `k` for `s_max` (MATLAB default 2).
        std_devs: f64,
    },
    /// `count` scales spread log-uniformly over the same `[s_min, s_max]`
    /// (the paper's `S = 92`).
    LogUniform {
        /// Number of scales `S`.
        count: usize,
        /// Cut-off fraction for `s_min`.
        cutoff: f64,
        /// Time standard deviations for `s_max`.
        std_devs: f64,
    },
    /// Scales given one by one (tests against external references).
    Explicit(Vec<f64>),
}

impl ScaleRule {
    /// MATLAB's defaults at `voices` per octave.
    pub fn matlab(voices: usize) -> Self {
        ScaleRule::VoicesPerOctave {
            voices,
            cutoff: 0.5,
            std_devs: 2.0,
        }
    }

    /// `count` log-uniform scales between MATLAB's default bounds.
    pub fn log_uniform(count: usize) -> Self {
        ScaleRule::LogUniform {
            count,
            cutoff: 0.5,
            std_devs: 2.0,
        }
    }

    /// The scales for a frame of `frame_len` samples, ascending.
    ///
    /// # Panics
    /// Panics on zero voices or count, on an empty or non-positive explicit
    /// list, and on an explicit list that is not strictly ascending.
    pub fn scales(&self, wavelet: &MorseWavelet, frame_len: usize) -> Vec<f64> {
        match self {
            ScaleRule::VoicesPerOctave {
                voices,
                cutoff,
                std_devs,
            } => {
                assert!(*voices > 0, "Expected voices > 0, got voices = 0");
                let (lo, hi) = bounds(wavelet, frame_len, *cutoff, *std_devs, *voices);
                let octaves = (hi / lo).log2();
                // The small epsilon keeps an exact power of two from losing its last voice.
                let n = (*voices as f64 * octaves + 1e-9).floor() as usize + 1;
                (0..n).map(|k| lo * 2f64.powf(k as f64 / *voices as f64)).collect()
            }
            ScaleRule::LogUniform {
                count,
                cutoff,
                std_devs,
            } => {
                assert!(*count > 0, "Expected count > 0, got count = 0");
                let (lo, hi) = bounds(wavelet, frame_len, *cutoff, *std_devs, 10);
                if *count == 1 {
                    return vec![lo];
                }
                let step = (hi / lo).ln() / (*count - 1) as f64;
                (0..*count).map(|k| lo * (step * k as f64).exp()).collect()
            }
            ScaleRule::Explicit(s) => {
                assert!(!s.is_empty(), "Expected at least one scale, got none");
                assert!(
                    s.iter().all(|&x| x > 0.0) && s.windows(2).all(|w| w[0] < w[1]),
                    "Expected positive, strictly ascending scales, got {s:?}"
                );
                s.clone()
            }
        }
    }
}

/// `(s_min, s_max)` by MATLAB's rule; `s_max` is at least one voice above `s_min`.
pub fn bounds(wavelet: &MorseWavelet, frame_len: usize, cutoff: f64, std_devs: f64, voices: usize) -> (f64, f64) {
    let s_min = wavelet.cutoff_frequency(cutoff) / std::f64::consts::PI;
    let s_max = frame_len as f64 / (2.0 * std_devs * wavelet.time_spread());
    let one_voice = s_min * 2f64.powf(1.0 / voices as f64);
    (s_min, s_max.max(one_voice))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matlab_rule_at_paper_frame_gives_about_thirty_scales() {
        let w = MorseWavelet::default();
        let s = ScaleRule::matlab(10).scales(&w, 60);
        assert!((28..=32).contains(&s.len()), "got {} scales", s.len());
        // Smallest scale puts half the peak at Nyquist.
        assert!((w.psi_hat(s[0] * std::f64::consts::PI) - 1.0).abs() < 1e-9);
        // Ten voices per octave.
        assert!((s[10] / s[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn log_uniform_spans_the_same_bounds() {
        let w = MorseWavelet::default();
        let m = ScaleRule::matlab(10).scales(&w, 60);
        let (lo, hi) = bounds(&w, 60, 0.5, 2.0, 10);
        let s = ScaleRule::log_uniform(92).scales(&w, 60);
        assert_eq!(s.len(), 92);
        assert!((s[0] - m[0]).abs() < 1e-15);
        assert!((s[91] - hi).abs() < 1e-12 * hi && s[0] == lo);
        let r = s[1] / s[0];
        assert!(s.windows(2).all(|p| (p[1] / p[0] - r).abs() < 1e-12));
    }

    #[test]
    #[should_panic(expected = "strictly ascending")]
    fn explicit_scales_must_ascend() {
        ScaleRule::Explicit(vec![2.0, 1.0]).scales(&MorseWavelet::default(), 60);
    }
}
