//! Cost per frame of Stage I (criterion): the CWT, the image pipeline and
//! OIPE, at the paper's configuration and at ζ ∈ {32, 64, 128, 227}.
//!
//! `cargo bench -p fdi-pipeline --bench stage1`

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use fdi_pipeline::stage1::pipeline::{ComplexityAnalyzer, FrameImager};
use fdi_pipeline::stage1::{Cwt, QuantizationChoice, Stage1Config, Stage1Stream};
use fdi_tools::benchmark_data::{generate, BenchmarkConfig};
use rustfft::num_complex::Complex64;

fn series() -> Vec<f64> {
    generate(&BenchmarkConfig::default()).test.samples
}

fn bench_cwt(c: &mut Criterion) {
    let cfg = Stage1Config::paper();
    let y = series();
    let mut cwt = Cwt::new(cfg.wavelet, cfg.frame_len, &cfg.scales);
    let mut w = vec![Complex64::default(); cwt.num_scales() * cfg.frame_len];
    let mut sc = vec![0.0; cwt.num_scales() * cfg.frame_len];
    c.bench_function("cwt/transform S=92 M=60", |b| {
        b.iter(|| cwt.transform(black_box(&y[600..660]), &mut w))
    });
    c.bench_function("cwt/scalogram S=92 M=60", |b| {
        b.iter(|| cwt.scalogram(black_box(&y[600..660]), &mut sc))
    });
}

fn bench_image_and_oipe(c: &mut Criterion) {
    let y = series();
    let mut g = c.benchmark_group("per-frame");
    for zeta in [32usize, 64, 128, 227] {
        let cfg = Stage1Config {
            image_size: zeta,
            ..Stage1Config::paper()
        };
        let mut imager = FrameImager::new(&cfg);
        let z2 = zeta * zeta;
        let mut channels = vec![0.0f32; cfg.channels * z2];
        for (k, ch) in channels.chunks_exact_mut(z2).enumerate() {
            imager.channel(&y[600 + 6 * k..660 + 6 * k], ch);
        }
        g.bench_with_input(BenchmarkId::new("image (CWT+gray+resize)", zeta), &zeta, |b, _| {
            b.iter(|| imager.channel(black_box(&y[600..660]), &mut channels[..z2]))
        });
        let mut analyzer = ComplexityAnalyzer::new(&cfg);
        g.bench_with_input(BenchmarkId::new("oipe H=32", zeta), &zeta, |b, _| {
            b.iter(|| analyzer.analyze(channels.chunks_exact(z2)))
        });
        let per_series = Stage1Config {
            quantization: QuantizationChoice::PerSeries {
                h_min: 2,
                h_max: 32,
                folds: 10,
            },
            ..cfg.clone()
        };
        let mut analyzer = ComplexityAnalyzer::new(&per_series);
        g.bench_with_input(
            BenchmarkId::new("oipe per-series K-fold H 2..=32", zeta),
            &zeta,
            |b, _| b.iter(|| analyzer.analyze(channels.chunks_exact(z2))),
        );
        // A whole hop of the stream: M − L pushes, one of which yields an input.
        let mut stream = Stage1Stream::new(cfg.clone());
        for &v in &y[..cfg.image_span()] {
            stream.push(v);
        }
        let mut t = cfg.image_span();
        g.bench_with_input(
            BenchmarkId::new("stream hop (6 pushes, 1 input)", zeta),
            &zeta,
            |b, _| {
                b.iter(|| {
                    for _ in 0..cfg.hop() {
                        black_box(stream.push(y[t % y.len()]));
                        t += 1;
                    }
                })
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = bench_cwt, bench_image_and_oipe
}
criterion_main!(benches);
