//! The streaming form equals the offline path bit for bit, and Stage I's
//! end-to-end outputs have the shapes and ranges the rest of the product expects.

use fdi_pipeline::stage1::{
    BinarizeThreshold, QuantizationChoice, ScaleRule, Stage1, Stage1Config, Stage1Input, Stage1Stream,
};
use fdi_tools::benchmark_data::{generate, BenchmarkConfig};

fn small_config() -> Stage1Config {
    Stage1Config {
        image_size: 32,
        scales: ScaleRule::log_uniform(24),
        ..Stage1Config::paper()
    }
}

fn stream_all(cfg: &Stage1Config, y: &[f64]) -> Vec<Stage1Input> {
    let mut s = Stage1Stream::new(cfg.clone());
    y.iter().filter_map(|&v| s.push(v).cloned()).collect()
}

fn assert_bit_identical(a: &[Stage1Input], b: &[Stage1Input]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.index, y.index);
        assert_eq!(x.end_sample, y.end_sample);
        assert!(x.image.iter().zip(&y.image).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert!(x.fused.iter().zip(&y.fused).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert_eq!(x.complexity.entropy.to_bits(), y.complexity.entropy.to_bits());
        assert_eq!(x.complexity.level, y.complexity.level);
        assert_eq!(x.complexity.levels_h, y.complexity.levels_h);
    }
}

#[test]
fn streaming_equals_batch_bit_for_bit_on_the_test_series() {
    let data = generate(&BenchmarkConfig::default());
    let y = &data.test.samples;
    for cfg in [
        small_config(),
        Stage1Config {
            binarize: BinarizeThreshold::MidRange,
            quantization: QuantizationChoice::PerSeries {
                h_min: 2,
                h_max: 8,
                folds: 10,
            },
            ..small_config()
        },
    ] {
        let batch = Stage1::new(cfg.clone()).process_series(y);
        let stream = stream_all(&cfg, y);
        // 1501 samples: 241 complete frames, 241 − 8 + 1 stacked images.
        assert_eq!(batch.len(), 234);
        assert_bit_identical(&stream, &batch);
        // One input every M − L samples once c' frames exist.
        assert_eq!(stream[0].end_sample, cfg.image_span());
        assert!(stream
            .windows(2)
            .all(|w| w[1].end_sample - w[0].end_sample == cfg.hop()));
    }
}

#[test]
fn streaming_equals_batch_at_the_paper_configuration() {
    let data = generate(&BenchmarkConfig::default());
    let y = &data.train.samples[3400..3700]; // across the sinusoid/square boundary
    let cfg = Stage1Config::paper();
    let batch = Stage1::new(cfg.clone()).process_series(y);
    let stream = stream_all(&cfg, y);
    assert_eq!(batch.len(), (300 - 60) / 6 + 1 - 7);
    assert_bit_identical(&stream, &batch);
    let first = &batch[0];
    assert_eq!(first.image.len(), 8 * 227 * 227);
    assert_eq!(first.fused.len(), 227);
    assert!(first.image.iter().all(|&g| (30.0..=216.0).contains(&g)));
    for x in &batch {
        assert!((0.0..=1.0).contains(&x.complexity.entropy));
        assert!((1..=3).contains(&x.complexity.level));
        assert_eq!(x.complexity.levels_h, 32);
    }
}

#[test]
fn a_stream_after_reset_repeats_itself_and_holds_non_finite_samples() {
    let cfg = small_config();
    let data = generate(&BenchmarkConfig::default());
    let y = &data.test.samples[..400];
    let mut s = Stage1Stream::new(cfg.clone());
    let first: Vec<Stage1Input> = y.iter().filter_map(|&v| s.push(v).cloned()).collect();
    s.reset();
    let again: Vec<Stage1Input> = y.iter().filter_map(|&v| s.push(v).cloned()).collect();
    assert_bit_identical(&first, &again);
    // A NaN is replaced by the previous sample: same as feeding that sample.
    let mut held = y.to_vec();
    held[150] = held[149];
    let mut with_nan = y.to_vec();
    with_nan[150] = f64::NAN;
    let mut s = Stage1Stream::new(cfg.clone());
    let a: Vec<Stage1Input> = with_nan.iter().filter_map(|&v| s.push(v).cloned()).collect();
    assert_eq!(s.held_samples(), 1);
    assert_bit_identical(&a, &stream_all(&cfg, &held));
    assert!(a.iter().all(|x| x.complexity.entropy.is_finite()));
}

#[test]
fn constant_input_gives_zero_entropy_not_nan() {
    let cfg = small_config();
    let out = Stage1::new(cfg).process_series(&[2.5; 200]);
    assert!(!out.is_empty());
    for x in &out {
        assert_eq!(x.complexity.entropy, 0.0);
        assert_eq!(x.complexity.level, 1);
    }
}
