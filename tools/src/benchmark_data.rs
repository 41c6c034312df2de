//! The paper's synthetic benchmark (§4.A, DESIGN §5), seeded and deterministic.
//!
//! - `N_y = 15000` samples at `T_s = 10 ms` in three partitions of 5000:
//!   class 1 sums of sinusoids, class 2 sums of square waves, class 3 white
//!   noise. Each partition is cut into segments of `segment_len` samples
//!   (default 500 = 5 s); per segment the parameters are redrawn:
//!   `components` (default 3) components with frequency `U[0.5, 2]` Hz,
//!   amplitude `U[0.5, 10]` and phase `U[0, 2π)`; a square component is
//!   `A sign(sin(2πft + φ))` (sign 0 taken as +1); noise is Gaussian with
//!   standard deviation `U[0.5, 10]` (frequency does not apply to it).
//! - 70/30 split *within each partition* in time order (first 3500 samples of
//!   each class train, last 1500 validate): a split of the whole series in time
//!   order would leave no noise in training. The training series is the three
//!   3500-sample pieces concatenated (10500 samples), the validation series
//!   the three 1500-sample pieces (4500).
//! - The 1501-sample switching test series with the paper's ranges (1-based,
//!   inclusive): class 1 on 201–300, 501–700, 1001–1100; class 2 on 401–500,
//!   701–800, 1301–1400; class 3 elsewhere (1–200, 301–400, 801–1000,
//!   1101–1300, 1401–1501; the paper leaves sample 1501 out, we give it class 3).
//!   Each range is generated afresh by its class, parameters redrawn per
//!   range (or every `segment_len` within a longer one).
//!
//! One generator stream per part (partition 1, 2, 3 and the test series),
//! each seeded from the seed by SplitMix64, so changing one part's length
//! never changes another's samples.

use fdi_rng::{stream_seed, Rng};

/// Generating class of a sample (its intended complexity level).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum SignalClass {
    /// Sum of sinusoids (level 1).
    Sinusoids = 1,
    /// Sum of square waves (level 2).
    SquareWaves = 2,
    /// White Gaussian noise (level 3).
    WhiteNoise = 3,
}

impl SignalClass {
    /// All classes in level order.
    pub const ALL: [SignalClass; 3] = [
        SignalClass::Sinusoids,
        SignalClass::SquareWaves,
        SignalClass::WhiteNoise,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            SignalClass::Sinusoids => "sinusoids",
            SignalClass::SquareWaves => "square waves",
            SignalClass::WhiteNoise => "white noise",
        }
    }
}

/// Parameters of the benchmark data.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchmarkConfig {
    /// Seed of every generator stream.
    pub seed: u64,
    /// Sampling period `T_s` in seconds.
    pub sample_period: f64,
    /// Samples per class partition.
    pub partition_len: usize,
    /// Samples between parameter redraws.
    pub segment_len: usize,
    /// Components per sum of sinusoids or squares.
    pub components: usize,
    /// Frequency range in Hz.
    pub freq_range: (f64, f64),
    /// Amplitude (and noise standard deviation) range.
    pub amp_range: (f64, f64),
    /// Fraction of each partition used for training.
    pub train_fraction: f64,
    /// Length of the switching test series.
    pub test_len: usize,
}

impl Default for BenchmarkConfig {
    fn default() -> Self {
        Self {
            seed: 20240531,
            sample_period: 0.01,
            partition_len: 5000,
            segment_len: 500,
            components: 3,
            freq_range: (0.5, 2.0),
            amp_range: (0.5, 10.0),
            train_fraction: 0.7,
            test_len: 1501,
        }
    }
}

/// The paper's test-series class ranges, 1-based inclusive.
pub const TEST_RANGES: [(usize, usize, SignalClass); 11] = [
    (1, 200, SignalClass::WhiteNoise),
    (201, 300, SignalClass::Sinusoids),
    (301, 400, SignalClass::WhiteNoise),
    (401, 500, SignalClass::SquareWaves),
    (501, 700, SignalClass::Sinusoids),
    (701, 800, SignalClass::SquareWaves),
    (801, 1000, SignalClass::WhiteNoise),
    (1001, 1100, SignalClass::Sinusoids),
    (1101, 1300, SignalClass::WhiteNoise),
    (1301, 1400, SignalClass::SquareWaves),
    (1401, 1501, SignalClass::WhiteNoise),
];

/// A series with the generating class of every sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LabelledSeries {
    /// The samples.
    pub samples: Vec<f64>,
    /// Generating class (1..=3) of each sample.
    pub class: Vec<u8>,
}

impl LabelledSeries {
    fn push_segment(&mut self, class: SignalClass, values: &[f64]) {
        self.samples.extend_from_slice(values);
        self.class.extend(std::iter::repeat_n(class as u8, values.len()));
    }

    fn append(&mut self, other: &LabelledSeries, range: std::ops::Range<usize>) {
        self.samples.extend_from_slice(&other.samples[range.clone()]);
        self.class.extend_from_slice(&other.class[range]);
    }

    /// Majority class of samples `start..end`, ties to the newest sample's
    /// class, and whether the range holds one class only.
    pub fn majority_class(&self, start: usize, end: usize) -> (u8, bool) {
        let mut n = [0usize; 4];
        for &c in &self.class[start..end] {
            n[c as usize] += 1;
        }
        let newest = self.class[end - 1];
        let best = (1..=3u8).fold(newest, |b, c| if n[c as usize] > n[b as usize] { c } else { b });
        (best, n[best as usize] == end - start)
    }
}

/// The benchmark: the full series and its train, validation and test parts.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchmarkData {
    /// The 15000 samples, partitions in class order.
    pub full: LabelledSeries,
    /// 70 % of each partition, concatenated.
    pub train: LabelledSeries,
    /// 30 % of each partition, concatenated.
    pub validation: LabelledSeries,
    /// The switching test series.
    pub test: LabelledSeries,
}

/// Fills `out` with one segment of `class` starting at sample `t0`.
fn segment(rng: &mut Rng, class: SignalClass, cfg: &BenchmarkConfig, t0: usize, out: &mut [f64]) {
    let two_pi = 2.0 * std::f64::consts::PI;
    match class {
        SignalClass::WhiteNoise => {
            let sd = rng.uniform(cfg.amp_range.0, cfg.amp_range.1);
            for o in out.iter_mut() {
                *o = sd * rng.normal();
            }
        }
        SignalClass::Sinusoids | SignalClass::SquareWaves => {
            out.fill(0.0);
            for _ in 0..cfg.components {
                let f = rng.uniform(cfg.freq_range.0, cfg.freq_range.1);
                let a = rng.uniform(cfg.amp_range.0, cfg.amp_range.1);
                let phi = rng.uniform(0.0, two_pi);
                for (i, o) in out.iter_mut().enumerate() {
                    let t = (t0 + i) as f64 * cfg.sample_period;
                    let s = (two_pi * f * t + phi).sin();
                    *o += if class == SignalClass::Sinusoids {
                        a * s
                    } else if s >= 0.0 {
                        a
                    } else {
                        -a
                    };
                }
            }
        }
    }
}

/// `n` samples of `class` with parameters redrawn every `segment_len`.
fn class_series(rng: &mut Rng, class: SignalClass, cfg: &BenchmarkConfig, t0: usize, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for (k, chunk) in out.chunks_mut(cfg.segment_len.max(1)).enumerate() {
        segment(rng, class, cfg, t0 + k * cfg.segment_len, chunk);
    }
    out
}

/// Generates the benchmark.
///
/// # Panics
/// Panics if `train_fraction` is outside `(0, 1)`.
pub fn generate(cfg: &BenchmarkConfig) -> BenchmarkData {
    assert!(
        cfg.train_fraction > 0.0 && cfg.train_fraction < 1.0,
        "Expected 0 < train_fraction < 1, got {}",
        cfg.train_fraction
    );
    let n = cfg.partition_len;
    let n_train = (cfg.train_fraction * n as f64).round() as usize;
    let mut full = LabelledSeries::default();
    for (p, class) in SignalClass::ALL.iter().enumerate() {
        let mut rng = Rng::new(stream_seed(cfg.seed, p as u64 + 1));
        let values = class_series(&mut rng, *class, cfg, p * n, n);
        full.push_segment(*class, &values);
    }
    let (mut train, mut validation) = (LabelledSeries::default(), LabelledSeries::default());
    for p in 0..3 {
        train.append(&full, p * n..p * n + n_train);
        validation.append(&full, p * n + n_train..(p + 1) * n);
    }
    let mut test = LabelledSeries::default();
    let mut rng = Rng::new(stream_seed(cfg.seed, 4));
    for &(a, b, class) in TEST_RANGES.iter() {
        if a > cfg.test_len {
            break;
        }
        let b = b.min(cfg.test_len);
        let values = class_series(&mut rng, class, cfg, a - 1, b - a + 1);
        test.push_segment(class, &values);
    }
    BenchmarkData {
        full,
        train,
        validation,
        test,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_classes_and_determinism() {
        let cfg = BenchmarkConfig::default();
        let d = generate(&cfg);
        assert_eq!(d.full.samples.len(), 15000);
        assert_eq!(d.train.samples.len(), 10500);
        assert_eq!(d.validation.samples.len(), 4500);
        assert_eq!(d.test.samples.len(), 1501);
        assert_eq!(d.full.class[4999], 1);
        assert_eq!(d.full.class[5000], 2);
        assert_eq!(d.full.class[14999], 3);
        assert_eq!(d.test.class[199], 3);
        assert_eq!(d.test.class[200], 1);
        assert_eq!(d.test.class[400], 2);
        assert_eq!(d.test.class[1500], 3);
        assert_eq!(generate(&cfg), d);
        let other = generate(&BenchmarkConfig { seed: 1, ..cfg.clone() });
        assert_ne!(other.full.samples, d.full.samples);
        // Square waves take the values ±a1 ± a2 ± a3 only: at most 8 levels per segment.
        let mut lv: Vec<f64> = d.full.samples[5000..5500].to_vec();
        lv.sort_by(f64::total_cmp);
        lv.dedup();
        assert!(lv.len() <= 8, "{} levels", lv.len());
        // Amplitudes stay within components × 10.
        assert!(d.full.samples[..10000].iter().all(|x| x.abs() <= 30.0));
    }

    #[test]
    fn majority_class_prefers_count_then_newest() {
        let s = LabelledSeries {
            samples: vec![0.0; 6],
            class: vec![1, 1, 2, 2, 2, 3],
        };
        assert_eq!(s.majority_class(0, 6), (2, false));
        assert_eq!(s.majority_class(0, 4), (2, false));
        assert_eq!(s.majority_class(2, 5), (2, true));
    }
}
