//! Binarisation, column sums and the fused series (eqs 17–19).
//!
//! Each `ζ × ζ` channel `j` of the stacked image is binarised at `τ_b` (eq 17:
//! 1 where the gray level is strictly above it), each time column `p_x` is
//! summed over the scale rows (eq 18), giving `T_b^{(j)}(p_x)`, the number of
//! scale pixels above the threshold at that time; the fused series is the
//! element-wise product over the channels (eq 19), taken oldest to newest.
//! Counts are at most ζ, so the product of `c'` of them is exact in f64 while
//! `ζ^{c'} < 2^53`; beyond that (227⁸ ≈ 7·10¹⁸) it rounds, always the same way.

/// Threshold `τ_b` of eq 17 for a stacked image whose gray levels span `[lo, hi]`.
pub fn threshold(rule: crate::stage1::BinarizeThreshold, lo: f32, hi: f32) -> f32 {
    use crate::stage1::BinarizeThreshold as B;
    match rule {
        B::Fixed(t) => t,
        B::HalfRange => 0.5 * (hi - lo),
        B::MidRange => 0.5 * (hi + lo),
    }
}

/// Column sums `T_b(p_x)` (eq 18) of one binarised row-major `ζ × ζ` channel.
///
/// # Panics
/// Panics if `channel.len() != ζ²` where `ζ = counts.len()`.
pub fn column_sums(channel: &[f32], tau_b: f32, counts: &mut [f64]) {
    let size = counts.len();
    assert_eq!(
        channel.len(),
        size * size,
        "Expected channel len = {}, got len = {}",
        size * size,
        channel.len()
    );
    counts.fill(0.0);
    for row in channel.chunks_exact(size) {
        for (c, &v) in counts.iter_mut().zip(row) {
            if v > tau_b {
                *c += 1.0;
            }
        }
    }
}

/// Fused series (eq 19) of channels given oldest first, into `fused` (length ζ);
/// `counts` is scratch of the same length.
///
/// # Panics
/// Panics on an empty channel list or wrong lengths.
pub fn fused_series<'a, I>(channels: I, tau_b: f32, counts: &mut [f64], fused: &mut [f64])
where
    I: IntoIterator<Item = &'a [f32]>,
{
    assert_eq!(
        counts.len(),
        fused.len(),
        "Expected counts len = {}, got len = {}",
        fused.len(),
        counts.len()
    );
    let mut any = false;
    fused.fill(1.0);
    for ch in channels {
        any = true;
        column_sums(ch, tau_b, counts);
        for (f, c) in fused.iter_mut().zip(counts.iter()) {
            *f *= *c;
        }
    }
    assert!(any, "Expected at least one channel, got none");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stage1::BinarizeThreshold;

    #[test]
    fn hand_computed_case() {
        // Two 3 × 3 channels, rows top to bottom.
        let a = [200.0, 10.0, 129.0, 200.0, 200.0, 10.0, 10.0, 200.0, 128.0];
        let b = [200.0, 200.0, 200.0, 10.0, 200.0, 200.0, 10.0, 10.0, 10.0];
        let mut counts = [0.0; 3];
        column_sums(&a, 128.0, &mut counts);
        // 128 is not above 128 (eq 17 uses ≤ for 0).
        assert_eq!(counts, [2.0, 2.0, 1.0]);
        let mut fused = [0.0; 3];
        fused_series([&a[..], &b[..]], 128.0, &mut counts, &mut fused);
        assert_eq!(fused, [2.0 * 1.0, 2.0 * 2.0, 1.0 * 2.0]);
        assert_eq!(threshold(BinarizeThreshold::HalfRange, 10.0, 200.0), 95.0);
        assert_eq!(threshold(BinarizeThreshold::MidRange, 10.0, 200.0), 105.0);
    }
}
