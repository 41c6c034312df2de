//! The project's one random-number generator, so that every stream is reproducible from
//! its seed alone, on any platform, without a dependency whose stream might change between
//! versions:
//! - [`SplitMix64`] (Steele, Lea and Flood), whose output function [`finalize`] is also the
//!   hash of the counter-based samples;
//! - [`Rng`]: xoshiro256** (Blackman and Vigna, <https://prng.di.unimi.it/>) seeded by
//!   SplitMix64, with Box–Muller normals (Stage I's benchmark data);
//! - [`uniform_at`] / [`gaussian_at`]: samples that are a pure function of (seed, stream,
//!   index), so a simulation's noise needs no generator state in an FMU state and is the
//!   same whatever the communication step (the plant's sensor noise, the attack source).
//!
//! The streams are pinned by tests (here, and through every reference figure that depends
//! on them: the campaign's, Stage I's, the models' training data).

const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's output function: a bijective, well-mixing 64-bit hash.
pub fn finalize(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One SplitMix64 step from state `z`: the finaliser of `z + γ`.
pub fn mix64(z: u64) -> u64 {
    finalize(z.wrapping_add(GAMMA))
}

/// The SplitMix64 generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GAMMA);
        finalize(self.0)
    }
}

/// A seed for part `part` of a stream seeded by `seed`: independent, reproducible streams
/// per part.
pub fn stream_seed(seed: u64, part: u64) -> u64 {
    finalize(seed ^ part.wrapping_mul(GAMMA))
}

/// xoshiro256** with a Box–Muller normal generator.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
    spare_normal: Option<f64>,
}

impl Rng {
    /// Seeds the generator; equal seeds give equal streams.
    pub fn new(seed: u64) -> Self {
        let mut sm = SplitMix64(seed);
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        Self { s, spare_normal: None }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform on `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Uniform integer on `lo..=hi`.
    pub fn integer(&mut self, lo: usize, hi: usize) -> usize {
        assert!(lo <= hi, "Expected lo <= hi, got lo = {lo}, hi = {hi}");
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    /// Standard normal by Box–Muller; the second value of each pair is kept.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // 1 - u keeps the logarithm's argument in (0, 1].
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        let r = (-2.0 * u1.ln()).sqrt();
        let theta = 2.0 * std::f64::consts::PI * u2;
        self.spare_normal = Some(r * theta.sin());
        r * theta.cos()
    }
}

/// A uniform number in (0, 1) from 53 hashed bits.
fn uniform(key: u64) -> f64 {
    ((mix64(key) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// A uniform number in (0, 1) for `(seed, stream, index)`.
pub fn uniform_at(seed: i64, stream: u64, index: u64) -> f64 {
    uniform(mix64(mix64(seed as u64) ^ stream.wrapping_mul(0x2545_f491_4f6c_dd1d)) ^ index)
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
    fn same_seed_same_stream_and_plausible_moments() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let mut r = Rng::new(1);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "var {var}");
        let us: Vec<f64> = (0..n).map(|_| r.next_f64()).collect();
        assert!(us.iter().all(|u| (0.0..1.0).contains(u)));
    }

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

    // Computed from the generators as they were before they moved here (the same formulas
    // written out independently).
    const PINNED_XOSHIRO_42: [u64; 3] = [0x1578_0b2e_0c2e_c716, 0x6104_d986_6d11_3a7e, 0xae17_5332_39e4_99a1];
    const PINNED_GAUSSIAN_7_3_11: u64 = 0xbff3_c6cd_98b8_e55f;
    const PINNED_STREAM_SEED_1_2: u64 = 0xbeeb_8da1_658e_ec67;

    /// The streams every reference figure rests on: a change of any of them shows here
    /// first.
    #[test]
    fn streams_are_pinned() {
        let mut sm = SplitMix64(0);
        assert_eq!(sm.next_u64(), 0xe220_a839_7b1d_cdaf);
        let mut r = Rng::new(42);
        let first: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(first, PINNED_XOSHIRO_42.to_vec());
        assert_eq!(gaussian_at(7, 3, 11).to_bits(), PINNED_GAUSSIAN_7_3_11);
        assert_eq!(stream_seed(1, 2), PINNED_STREAM_SEED_1_2);
    }
}
