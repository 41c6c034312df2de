//! The CWT in three layers: analytic cases, a naive O(N²) time-domain
//! reference against the FFT path on seeded input, and accuracy over sizes.

mod stage1_common;
use stage1_common::*;

use fdi_pipeline::stage1::cwt::{Cwt, MorseWavelet, ScaleRule};
use fdi_rng::Rng;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Naive CWT: the time-domain wavelet by a direct inverse DFT of the planned
/// filter, then a direct circular convolution of the extended frame, O(N²)
/// per scale, no FFT.
fn naive(cwt: &Cwt, x: &[f64]) -> Vec<Complex64> {
    let (n, m, left) = (cwt.padded_len(), cwt.frame_len(), cwt.left_pad());
    let mut ext = vec![Complex64::default(); n];
    cwt.extend_symmetric(x, &mut ext);
    let mut out = Vec::new();
    for row in 0..cwt.num_scales() {
        let filt = cwt.filter(row);
        let psi: Vec<Complex64> = (0..n)
            .map(|t| {
                filt.iter()
                    .enumerate()
                    .map(|(k, &h)| Complex64::from_polar(h, 2.0 * PI * (k * t) as f64 / n as f64))
                    .sum::<Complex64>()
                    / n as f64
            })
            .collect();
        for pos in left..left + m {
            let w: Complex64 = (0..n).map(|j| ext[j] * psi[(pos + n - j) % n]).sum();
            out.push(w);
        }
    }
    out
}

fn transform(cwt: &mut Cwt, x: &[f64]) -> Vec<Complex64> {
    let mut w = vec![Complex64::default(); cwt.num_scales() * x.len()];
    cwt.transform(x, &mut w);
    w
}

fn rel_diff(a: &[Complex64], b: &[Complex64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, c| s.max(c.norm()));
    a.iter().zip(b).fold(0.0f64, |s, (x, y)| s.max((x - y).norm())) / scale
}

#[test]
fn fft_path_equals_naive_reference_on_seeded_input() {
    let mut rng = Rng::new(3);
    for (m, rule) in [
        (60, ScaleRule::log_uniform(92)),
        (60, ScaleRule::matlab(10)),
        (37, ScaleRule::matlab(4)),
    ] {
        let x: Vec<f64> = (0..m).map(|_| rng.normal()).collect();
        let mut cwt = Cwt::new(MorseWavelet::default(), m, &rule);
        let d = rel_diff(&transform(&mut cwt, &x), &naive(&cwt, &x));
        assert!(d < APPROXIMATE, "M = {m}: {d:e}");
    }
}

#[test]
fn accuracy_over_many_sizes_and_wavelets() {
    let mut rng = Rng::new(5);
    for m in [8usize, 16, 23, 45, 64, 90, 100] {
        for &(g, b) in &[(3.0, 20.0), (3.0, 60.0), (2.0, 4.0)] {
            let x: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut cwt = Cwt::new(MorseWavelet::new(g, b), m, &ScaleRule::matlab(6));
            let d = rel_diff(&transform(&mut cwt, &x), &naive(&cwt, &x));
            assert!(d < APPROXIMATE, "M = {m}, γ = {g}, β = {b}: {d:e}");
        }
    }
}

#[test]
fn pure_tone_ridge_lies_at_the_expected_scale() {
    // A unit cosine at ω0 rad/sample peaks at the scale s* = ω_p/ω0, where
    // Ψ(s ω0) is largest; with L1 normalisation the ridge magnitude is 1.
    let w = MorseWavelet::default();
    let m = 256;
    let scales: Vec<f64> = (0..200).map(|k| 1.0 * 1.02f64.powi(k)).collect();
    let mut cwt = Cwt::new(w, m, &ScaleRule::Explicit(scales.clone()));
    for &omega0 in &[0.3f64, 0.6, 1.2] {
        let x: Vec<f64> = (0..m).map(|n| (omega0 * n as f64 + 0.4).cos()).collect();
        let mut sc = vec![0.0; scales.len() * m];
        cwt.scalogram(&x, &mut sc);
        let centre = m / 2;
        let (row, peak) = (0..scales.len())
            .map(|r| (r, sc[r * m + centre]))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let expect = w.peak_frequency() / omega0;
        // Within one step of the 2 % scale grid.
        assert!(
            (scales[row] / expect).ln().abs() <= 1.02f64.ln(),
            "ω0 = {omega0}: ridge at {} vs {expect}",
            scales[row]
        );
        assert!((peak.sqrt() - 1.0).abs() < 0.01, "ω0 = {omega0}: |W| = {}", peak.sqrt());
    }
}

#[test]
fn linearity_and_zero_input() {
    let mut rng = Rng::new(9);
    let mut cwt = Cwt::new(MorseWavelet::default(), 60, &ScaleRule::log_uniform(92));
    let a: Vec<f64> = (0..60).map(|_| rng.normal()).collect();
    let b: Vec<f64> = (0..60).map(|_| rng.normal()).collect();
    let ab: Vec<f64> = a.iter().zip(&b).map(|(x, y)| 2.0 * x - 3.0 * y).collect();
    let (wa, wb, wab) = (
        transform(&mut cwt, &a),
        transform(&mut cwt, &b),
        transform(&mut cwt, &ab),
    );
    let lin: Vec<Complex64> = wa.iter().zip(&wb).map(|(x, y)| x * 2.0 - y * 3.0).collect();
    assert!(rel_diff(&wab, &lin) < CLOSE * 100.0);
    assert!(transform(&mut cwt, &[0.0; 60]).iter().all(|c| c.norm() == 0.0));
}

#[test]
#[should_panic(expected = "Expected frame len = 60, got len = 59")]
fn wrong_frame_length_panics_with_both_lengths() {
    let mut cwt = Cwt::new(MorseWavelet::default(), 60, &ScaleRule::matlab(10));
    let mut out = vec![Complex64::default(); cwt.num_scales() * 60];
    cwt.transform(&[0.0; 59], &mut out);
}
