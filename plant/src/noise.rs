//! Deterministic noise: each sample is a pure function of (seed, stream, index), so a run
//! is reproducible, needs no generator state in the FMU state, and is the same whatever
//! the communication step size.

/// SplitMix64's finaliser: a bijective, well-mixing 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1) from 53 hashed bits.
fn uniform(key: u64) -> f64 {
    ((mix(key) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// A uniform number in (0, 1) for `(seed, stream, index)`.
pub fn uniform_at(seed: i64, stream: u64, index: u64) -> f64 {
    uniform(mix(mix(seed as u64) ^ stream.wrapping_mul(0x2545_f491_4f6c_dd1d)) ^ index)
}

/// A standard normal sample for `(seed, stream, index)`, by Box–Muller.
pub fn gaussian_at(seed: i64, stream: u64, index: u64) -> f64 {
    let u1 = uniform_at(seed, stream.wrapping_mul(2), index);
    let u2 = uniform_at(seed, stream.wrapping_mul(2).wrapping_add(1), index);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_moments_and_is_repeatable() {
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|i| gaussian_at(7, 3, i)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
        assert_eq!(gaussian_at(7, 3, 11).to_bits(), gaussian_at(7, 3, 11).to_bits());
        assert_ne!(gaussian_at(7, 3, 11), gaussian_at(8, 3, 11));
        assert_ne!(gaussian_at(7, 3, 11), gaussian_at(7, 4, 11));
    }
}
