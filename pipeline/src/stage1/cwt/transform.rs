//! The planned CWT of one frame (eqs 6–8), in the frequency domain.
//!
//! Conventions (the same as ssqueezepy's `cwt(..., padtype='symmetric',
//! l1_norm=True)`, against which the tests check it):
//!
//! - **Boundary**: the frame of `M` samples is extended symmetrically (edge
//!   sample repeated, `[4,3,2,1 | 1,2,3,4 | 4,3,2]`) to `N = 2^{1+round(log2 M)}`
//!   samples, `⌈(N−M)/2⌉` on the left; the transform of the extended signal is
//!   cut back to the `M` original positions. At `M = 60`, `N = 128`.
//! - **Normalisation**: L1 ("bandpass"): `W(s,·) = IFFT(X(ω_k) Ψ(s ω_k))` with
//!   no `√s` factor, `Ψ` peaking at 2, so a unit cosine at a scale's peak
//!   frequency gives `|W| = 1` (analytic signal amplitude).
//! - **Frequency grid**: `ω_k = 2πk/N` for `k ≤ N/2`; Ψ vanishes at negative
//!   frequencies; the Nyquist bin is halved (Lilly, jLab issue 13), as ssqueezepy does.
//!
//! Planning (`Cwt::new`) builds the filter bank, the FFT plans and every
//! buffer; `transform` and `scalogram` then allocate nothing.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::morse::MorseWavelet;
use super::scales::ScaleRule;

/// A CWT planned for one frame length, wavelet and scale set.
pub struct Cwt {
    frame_len: usize,
    padded_len: usize,
    left_pad: usize,
    scales: Vec<f64>,
    /// `S × (N/2 + 1)` samples of `Ψ(s ω_k)`, row per scale.
    filters: Vec<f64>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    spectrum: Vec<Complex64>,
    work: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl std::fmt::Debug for Cwt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cwt")
            .field("frame_len", &self.frame_len)
            .field("padded_len", &self.padded_len)
            .field("scales", &self.scales.len())
            .finish()
    }
}

/// Padded length and left padding of ssqueezepy's `p2up`.
pub fn padding(frame_len: usize) -> (usize, usize) {
    let up = 1usize << (1 + (frame_len as f64).log2().round() as u32);
    let right = (up - frame_len) / 2;
    (up, up - frame_len - right)
}

impl Cwt {
    /// Plans the transform of frames of `frame_len` samples.
    ///
    /// # Panics
    /// Panics if `frame_len < 2` or the scale rule panics.
    pub fn new(wavelet: MorseWavelet, frame_len: usize, rule: &ScaleRule) -> Self {
        assert!(frame_len >= 2, "Expected frame_len >= 2, got frame_len = {frame_len}");
        let scales = rule.scales(&wavelet, frame_len);
        let (padded_len, left_pad) = padding(frame_len);
        let half = padded_len / 2;
        let mut filters = Vec::with_capacity(scales.len() * (half + 1));
        for &s in &scales {
            for k in 0..=half {
                let omega = 2.0 * std::f64::consts::PI * k as f64 / padded_len as f64;
                let mut v = wavelet.psi_hat(s * omega);
                if k == half {
                    v *= 0.5;
                }
                filters.push(v);
            }
        }
        let mut planner = FftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(padded_len);
        let inverse = planner.plan_fft_inverse(padded_len);
        let scratch_len = forward.get_inplace_scratch_len().max(inverse.get_inplace_scratch_len());
        Self {
            frame_len,
            padded_len,
            left_pad,
            scales,
            filters,
            forward,
            inverse,
            spectrum: vec![Complex64::default(); padded_len],
            work: vec![Complex64::default(); padded_len],
            scratch: vec![Complex64::default(); scratch_len],
        }
    }

    /// Frame length `M`.
    pub fn frame_len(&self) -> usize {
        self.frame_len
    }

    /// Number of scales `S` (rows of `W`).
    pub fn num_scales(&self) -> usize {
        self.scales.len()
    }

    /// The scales, ascending (row order of `W`).
    pub fn scales(&self) -> &[f64] {
        &self.scales
    }

    /// Length `N` of the symmetrically extended frame.
    pub fn padded_len(&self) -> usize {
        self.padded_len
    }

    /// Samples added before the frame.
    pub fn left_pad(&self) -> usize {
        self.left_pad
    }

    /// `Ψ(s_row ω_k)` for `k = 0..=N/2` as used (Nyquist halved).
    pub fn filter(&self, row: usize) -> &[f64] {
        let w = self.padded_len / 2 + 1;
        &self.filters[row * w..(row + 1) * w]
    }

    /// Symmetric extension of `frame` into `out` (length `N`).
    pub fn extend_symmetric(&self, frame: &[f64], out: &mut [Complex64]) {
        let (m, left) = (self.frame_len, self.left_pad);
        for (i, o) in out.iter_mut().enumerate() {
            let j = i as isize - left as isize;
            // Reflect about the half-sample points -1/2 and M-1/2.
            let idx = if j < 0 {
                (-j - 1) as usize
            } else if j as usize >= m {
                2 * m - 1 - j as usize
            } else {
                j as usize
            };
            *o = Complex64::new(frame[idx], 0.0);
        }
    }

    fn forward_spectrum(&mut self, frame: &[f64]) {
        assert_eq!(
            frame.len(),
            self.frame_len,
            "Expected frame len = {}, got len = {}",
            self.frame_len,
            frame.len()
        );
        let mut spectrum = std::mem::take(&mut self.spectrum);
        self.extend_symmetric(frame, &mut spectrum);
        self.forward.process_with_scratch(&mut spectrum, &mut self.scratch);
        self.spectrum = spectrum;
    }

    /// Inverse transform of the spectrum times row `row`'s filter into `self.work`.
    fn scale_row(&mut self, row: usize) {
        let half = self.padded_len / 2;
        let filt = &self.filters[row * (half + 1)..(row + 1) * (half + 1)];
        let scale = 1.0 / self.padded_len as f64;
        for (k, w) in self.work.iter_mut().enumerate() {
            *w = if k <= half {
                self.spectrum[k] * (filt[k] * scale)
            } else {
                Complex64::default()
            };
        }
        self.inverse.process_with_scratch(&mut self.work, &mut self.scratch);
    }

    /// CWT coefficients `W` (eq 6) of one frame into `out`, row-major `S × M`.
    ///
    /// # Panics
    /// Panics if `frame.len() != M` or `out.len() != S·M`.
    pub fn transform(&mut self, frame: &[f64], out: &mut [Complex64]) {
        let (s, m) = (self.scales.len(), self.frame_len);
        assert_eq!(
            out.len(),
            s * m,
            "Expected out len = {}, got len = {}",
            s * m,
            out.len()
        );
        self.forward_spectrum(frame);
        for row in 0..s {
            self.scale_row(row);
            out[row * m..(row + 1) * m].copy_from_slice(&self.work[self.left_pad..self.left_pad + m]);
        }
    }

    /// Scalogram `|W|²` (eq 9) of one frame into `out`, row-major `S × M`.
    ///
    /// # Panics
    /// Panics if `frame.len() != M` or `out.len() != S·M`.
    pub fn scalogram(&mut self, frame: &[f64], out: &mut [f64]) {
        let (s, m) = (self.scales.len(), self.frame_len);
        assert_eq!(
            out.len(),
            s * m,
            "Expected out len = {}, got len = {}",
            s * m,
            out.len()
        );
        self.forward_spectrum(frame);
        for row in 0..s {
            self.scale_row(row);
            for (o, w) in out[row * m..(row + 1) * m]
                .iter_mut()
                .zip(&self.work[self.left_pad..self.left_pad + m])
            {
                *o = w.norm_sqr();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_matches_ssqueezepy_p2up() {
        assert_eq!(padding(60), (128, 34));
        assert_eq!(padding(100), (256, 78));
        assert_eq!(padding(128), (256, 64));
        assert_eq!(padding(45), (64, 10));
    }

    #[test]
    fn symmetric_extension_repeats_the_edge() {
        let cwt = Cwt::new(MorseWavelet::default(), 4, &ScaleRule::Explicit(vec![1.0]));
        // M = 4 -> N = 8, left pad 2: [2,1 | 1,2,3,4 | 4,3]
        let mut out = vec![Complex64::default(); 8];
        cwt.extend_symmetric(&[1.0, 2.0, 3.0, 4.0], &mut out);
        let re: Vec<f64> = out.iter().map(|c| c.re).collect();
        assert_eq!(re, vec![2.0, 1.0, 1.0, 2.0, 3.0, 4.0, 4.0, 3.0]);
    }
}
