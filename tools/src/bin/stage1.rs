//! Stage I command line: the paper's Stage I figures on our data, and the
//! benchmark data set for training.
//!
//! Typical usage:
//!
//! ```text
//! cargo run --release -p fdi-tools --bin stage1 -- figures [--seed N]
//! cargo run --release -p fdi-tools --bin stage1 -- generate --out DIR [--zeta 64] [--seed N] [--variant faithful] [--overlap L]
//! cargo run --release -p fdi-tools --bin stage1 -- images --windows W.npy --out I.npy --frame-len M --overlap L --channels C --zeta Z
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use fdi_pipeline::stage1::cwt::scales::bounds;
use fdi_pipeline::stage1::entropy::levels::{confusion_matrix, ComplexityLevels};
use fdi_pipeline::stage1::{
    complete_frames, frame_count, permutation_entropy, Cwt, QuantizationChoice, ScaleRule, Stage1, Stage1Config,
    Stage1Stream,
};
use fdi_tools::benchmark_data::{generate, BenchmarkConfig, BenchmarkVariant, LabelledSeries, SignalClass};
use fdi_tools::labelling::{entropies, fit_labelling, LabellingFit};
use fdi_tools::npy::{parse, write_npy, NpyWriter};

const H_RANGE: (usize, usize) = (2, 32);
const FOLDS: usize = 10;

/// What Stage I gives for one split, one entry per stacked image.
struct SplitImages {
    fused: Vec<Vec<f64>>,
    class: Vec<usize>,
    pure: Vec<bool>,
    end: Vec<usize>,
}

/// Runs Stage I over a split; `visit_image` sees each stacked image.
fn run_split(cfg: &Stage1Config, s: &LabelledSeries, mut visit_image: impl FnMut(&[f32])) -> SplitImages {
    let span = cfg.image_span();
    let mut out = SplitImages {
        fused: Vec::new(),
        class: Vec::new(),
        pure: Vec::new(),
        end: Vec::new(),
    };
    Stage1::new(cfg.clone()).process_series_with(&s.samples, |x| {
        let (c, p) = s.majority_class(x.end_sample - span, x.end_sample);
        out.fused.push(x.fused.clone());
        out.class.push(c as usize);
        out.pure.push(p);
        out.end.push(x.end_sample);
        visit_image(&x.image);
    });
    out
}

fn stats(v: &[f64]) -> (f64, f64, f64, f64) {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, sd, lo, hi)
}

fn print_class_stats(title: &str, en: &[f64], split: &SplitImages) {
    println!("  {title}");
    for c in SignalClass::ALL {
        let v: Vec<f64> = en
            .iter()
            .zip(&split.class)
            .zip(&split.pure)
            .filter(|((_, &k), &p)| p && k == c as usize)
            .map(|((&e, _), _)| e)
            .collect();
        let (m, sd, lo, hi) = stats(&v);
        println!(
            "    class {} {:<13} n = {:4}  mean {:.4}  sd {:.4}  min {:.4}  max {:.4}",
            c as u8,
            c.name(),
            v.len(),
            m,
            sd,
            lo,
            hi
        );
    }
}

/// Prints the confusion matrix (rows predicted, columns actual) and returns the accuracy in %.
fn print_confusion(pred: &[usize], actual: &[usize]) -> f64 {
    let m = confusion_matrix(pred, actual, 3);
    println!("               actual 1  actual 2  actual 3  precision");
    for (i, row) in m.iter().enumerate() {
        let tp = row[i] as f64;
        let p = 100.0 * tp / row.iter().sum::<usize>().max(1) as f64;
        println!("    pred {}   {:9} {:9} {:9}  {:8.1}", i + 1, row[0], row[1], row[2], p);
    }
    let recall: Vec<String> = (0..3)
        .map(|j| {
            let col: usize = m.iter().map(|r| r[j]).sum();
            format!("{:9.1}", 100.0 * m[j][j] as f64 / col.max(1) as f64)
        })
        .collect();
    println!("    recall  {}", recall.join(" "));
    let correct = (0..3).map(|i| m[i][i]).sum::<usize>();
    100.0 * correct as f64 / pred.len().max(1) as f64
}

fn levels_of(l: &ComplexityLevels, en: &[f64]) -> Vec<usize> {
    en.iter().map(|&e| l.level(e)).collect()
}

fn pure_fit(en: &[f64], split: &SplitImages) -> ComplexityLevels {
    let (e, c): (Vec<f64>, Vec<usize>) = en
        .iter()
        .zip(&split.class)
        .zip(&split.pure)
        .filter(|(_, &p)| p)
        .map(|((&e, &c), _)| (e, c))
        .unzip();
    ComplexityLevels::fit(&e, &c, 3)
}

fn accuracy(pred: &[usize], actual: &[usize]) -> f64 {
    100.0 * pred.iter().zip(actual).filter(|(p, a)| p == a).count() as f64 / pred.len().max(1) as f64
}

fn figures(seed: u64) {
    let bench = BenchmarkConfig {
        seed,
        ..BenchmarkConfig::default()
    };
    let data = generate(&bench);
    let cfg = Stage1Config::paper();
    let (m, l, c) = (cfg.frame_len, cfg.overlap, cfg.channels);
    println!(
        "Stage I figures (seed {seed}; paper configuration M = 60, L = 54, S = 92, c' = 8, ζ = 227, D = 4, τ = 1)"
    );
    println!();
    println!("Frames (eq 4)                              ours    paper");
    println!(
        "  N_m by eq 4, N_y = 15000               {:6}   2492",
        frame_count(15000, m, l)
    );
    println!(
        "  complete frames, N_y = 15000           {:6}   -",
        complete_frames(15000, m, l)
    );
    println!(
        "  N_m by eq 4, 10500 training samples    {:6}   -",
        frame_count(10500, m, l)
    );
    println!(
        "  complete frames, 10500 (paper's N_t)   {:6}   1741",
        complete_frames(10500, m, l)
    );
    println!(
        "  stacked images (c' = 8), 10500         {:6}   1741",
        complete_frames(10500, m, l) + 1 - c
    );
    println!(
        "  complete frames, 1501 test (N_I)       {:6}   241",
        complete_frames(1501, m, l)
    );
    println!(
        "  stacked images (c' = 8), 1501          {:6}   241",
        complete_frames(1501, m, l) + 1 - c
    );
    println!("  (eq 4 counts one frame past the end; the paper's N_t and N_I are the complete frames;");
    println!("   an image needs c' = 8 complete frames, so there are c' − 1 = 7 fewer images than frames)");
    println!();
    let w = cfg.wavelet;
    let (lo, hi) = bounds(&w, m, 0.5, 2.0, 10);
    let matlab = Cwt::new(w, m, &ScaleRule::matlab(10));
    let fs = 1.0 / bench.sample_period;
    let hz = |s: f64| w.peak_frequency() / (2.0 * std::f64::consts::PI * s) * fs;
    println!("Scales (Morse γ = 3, β = 20, M = 60)");
    println!(
        "  s_min = {lo:.4} ({:.2} Hz), s_max = {hi:.4} ({:.2} Hz) at f_s = {fs} Hz, σ_t = {:.4}",
        hz(lo),
        hz(hi),
        w.time_spread()
    );
    println!(
        "  MATLAB rule, 10 voices/octave: {} scales (paper: S = 92; we use 92 log-uniform)",
        matlab.num_scales()
    );
    println!();

    let train = run_split(&cfg, &data.train, |_| {});
    let val = run_split(&cfg, &data.validation, |_| {});
    let test = run_split(&cfg, &data.test, |_| {});
    println!(
        "Images: train {} ({} pure), validation {} ({} pure), test {} ({} pure)",
        train.fused.len(),
        train.pure.iter().filter(|&&p| p).count(),
        val.fused.len(),
        val.pure.iter().filter(|&&p| p).count(),
        test.fused.len(),
        test.pure.iter().filter(|&&p| p).count()
    );
    println!("  (an image's class is the majority class of the 102 samples it spans; 'pure' = one class)");
    println!();

    let fit: LabellingFit = fit_labelling(&train.fused, &val.fused, &val.class, &val.pure, 4, 1, H_RANGE, FOLDS, 3);
    println!("OIPE quantisation levels (eqs 25–26, K = 10 folds over training images, H ∈ [2, 32])");
    let errs: Vec<String> = fit
        .cv_errors
        .iter()
        .filter(|(h, _)| [2, 3, 4, 8, 16, 32].contains(h) || *h == fit.levels_h)
        .map(|(h, e)| format!("Err({h}) = {e:.5}"))
        .collect();
    println!("  {}", errs.join(", "));
    println!("  H* = {} (paper: 32)", fit.levels_h);
    println!(
        "  largest IPE a fused series of ζ = 227 can reach at H: ln(224)/ln(H^4) = {:.3} at H = 32, {:.3} at H*",
        (224f64).ln() / (4.0 * 32f64.ln()),
        (224f64).ln() / (4.0 * (fit.levels_h as f64).ln())
    );
    println!();

    let en_tr = entropies(&train.fused, 4, 1, fit.levels_h);
    let en_val = entropies(&val.fused, 4, 1, fit.levels_h);
    let en_test = entropies(&test.fused, 4, 1, fit.levels_h);
    println!(
        "Entropy per generating class (pure images), IPE of the fused series at H* = {}",
        fit.levels_h
    );
    print_class_stats("training", &en_tr, &train);
    print_class_stats("validation", &en_val, &val);
    let en32_val = entropies(&val.fused, 4, 1, 32);
    print_class_stats("validation, H = 32 (paper)", &en32_val, &val);
    println!();
    println!("Fitted thresholds τ_e on validation (max. agreement with the generating class):");
    println!(
        "  τ_e = {:?}   (paper: [0.678, 0.892], for its data)",
        fit.levels.thresholds()
    );
    let val_pred = levels_of(&fit.levels, &en_val);
    println!(
        "  validation agreement: {:.1} % of all images",
        accuracy(&val_pred, &val.class)
    );
    println!();
    println!(
        "Test series (1501 samples), OIPE levels vs generating class, all {} images:",
        test.fused.len()
    );
    let pred = levels_of(&fit.levels, &en_test);
    let acc = print_confusion(&pred, &test.class);
    println!("  accuracy {acc:.1} %   (paper, CNN classifier: 96.68 %)");
    let paper_pred = levels_of(&ComplexityLevels::paper(), &en_test);
    println!(
        "  with the paper's τ_e = [0.678, 0.892] on our entropies: accuracy {:.1} %",
        accuracy(&paper_pred, &test.class)
    );
    println!();

    // What would separate the classes: the same fitting procedure on other measures.
    println!("Alternatives, same τ_e fitting on validation, accuracy on the test images:");
    let raw = |split: &SplitImages, s: &LabelledSeries, span: usize| -> Vec<Vec<f64>> {
        split.end.iter().map(|&e| s.samples[e - span..e].to_vec()).collect()
    };
    type Measure = Box<dyn Fn(&[f64]) -> f64>;
    let alternatives: Vec<(&str, Measure, usize)> = vec![
        (
            "IPE of fused series, H = 32 (paper's H)",
            Box::new(|x: &[f64]| fdi_pipeline::stage1::improved_permutation_entropy(x, 4, 1, 32)),
            0,
        ),
        (
            "PE (D = 4) of the fused series",
            Box::new(|x: &[f64]| permutation_entropy(x, 4, 1)),
            0,
        ),
        (
            "PE (D = 4) of the newest raw frame (60 samples)",
            Box::new(|x: &[f64]| permutation_entropy(x, 4, 1)),
            m,
        ),
        (
            "PE (D = 4) of the raw image span (102 samples)",
            Box::new(|x: &[f64]| permutation_entropy(x, 4, 1)),
            cfg.image_span(),
        ),
        (
            "IPE (D = 4, H = 4) of the raw image span",
            Box::new(|x: &[f64]| fdi_pipeline::stage1::improved_permutation_entropy(x, 4, 1, 4)),
            cfg.image_span(),
        ),
    ];
    for (name, f, span) in alternatives {
        let inputs = |split: &SplitImages, s: &LabelledSeries| {
            if span == 0 {
                split.fused.clone()
            } else {
                raw(split, s, span)
            }
        };
        let ev: Vec<f64> = inputs(&val, &data.validation).iter().map(|x| f(x)).collect();
        let et: Vec<f64> = inputs(&test, &data.test).iter().map(|x| f(x)).collect();
        let lv = pure_fit(&ev, &val);
        let acc_v = accuracy(&levels_of(&lv, &ev), &val.class);
        let acc_t = accuracy(&levels_of(&lv, &et), &test.class);
        let t: Vec<String> = lv.thresholds().iter().map(|t| format!("{t:.4}")).collect();
        println!(
            "  {name:<50} τ_e = [{}]  validation {acc_v:5.1} %  test {acc_t:5.1} %",
            t.join(", ")
        );
    }
}

fn write_json(path: &Path, v: &serde_json::Value) -> std::io::Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(v).expect("serialisable") + "\n")
}

fn code_version() -> String {
    let git = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    format!(
        "fdi-pipeline {} (git {})",
        env!("CARGO_PKG_VERSION"),
        git.unwrap_or_else(|| "unknown".into())
    )
}

fn generate_cmd(out: &Path, zeta: usize, seed: u64, variant: BenchmarkVariant, overlap: usize) -> std::io::Result<()> {
    std::fs::create_dir_all(out)?;
    let bench = BenchmarkConfig {
        seed,
        variant,
        ..BenchmarkConfig::default()
    };
    let data = generate(&bench);
    let cfg = Stage1Config {
        image_size: zeta,
        overlap,
        ..Stage1Config::paper()
    };
    let (m, c) = (cfg.frame_len, cfg.channels);
    let mut files = serde_json::Map::new();
    let mut note = |name: &str, shape: &[usize], dtype: &str| {
        files.insert(name.to_string(), serde_json::json!({"shape": shape, "dtype": dtype}));
    };
    let mut splits = Vec::new();
    for (name, s) in [
        ("train", &data.train),
        ("validation", &data.validation),
        ("test", &data.test),
    ] {
        let n = s.samples.len();
        write_npy(&out.join(format!("{name}_series.npy")), &[n], &s.samples)?;
        note(&format!("{name}_series.npy"), &[n], "float64");
        write_npy(&out.join(format!("{name}_sample_class.npy")), &[n], &s.class)?;
        note(&format!("{name}_sample_class.npy"), &[n], "uint8");
        let nf = complete_frames(n, m, cfg.overlap);
        let frames: Vec<f64> = (0..nf)
            .flat_map(|f| s.samples[f * cfg.hop()..f * cfg.hop() + m].iter().copied())
            .collect();
        write_npy(&out.join(format!("{name}_frames.npy")), &[nf, m], &frames)?;
        note(&format!("{name}_frames.npy"), &[nf, m], "float64");
        let ni = nf + 1 - c;
        let shape = [ni, c, zeta, zeta];
        let mut w = NpyWriter::<f32>::create(&out.join(format!("{name}_images.npy")), &shape)?;
        let mut err = None;
        let imgs = run_split(&cfg, s, |img| {
            if err.is_none() {
                err = w.write(img).err();
            }
        });
        if let Some(e) = err {
            return Err(e);
        }
        w.finish()?;
        note(&format!("{name}_images.npy"), &shape, "float32");
        splits.push((name, imgs));
    }
    let val = &splits[1].1;
    let fit = fit_labelling(
        &splits[0].1.fused,
        &val.fused,
        &val.class,
        &val.pure,
        4,
        1,
        H_RANGE,
        FOLDS,
        3,
    );
    for (name, imgs) in &splits {
        let ni = imgs.fused.len();
        let fused: Vec<f64> = imgs.fused.iter().flatten().copied().collect();
        write_npy(&out.join(format!("{name}_fused.npy")), &[ni, zeta], &fused)?;
        note(&format!("{name}_fused.npy"), &[ni, zeta], "float64");
        let en = entropies(&imgs.fused, 4, 1, fit.levels_h);
        write_npy(&out.join(format!("{name}_entropy.npy")), &[ni], &en)?;
        note(&format!("{name}_entropy.npy"), &[ni], "float64");
        let lv: Vec<u8> = en.iter().map(|&e| fit.levels.level(e) as u8).collect();
        write_npy(&out.join(format!("{name}_level.npy")), &[ni], &lv)?;
        note(&format!("{name}_level.npy"), &[ni], "uint8");
        let cl: Vec<u8> = imgs.class.iter().map(|&k| k as u8).collect();
        write_npy(&out.join(format!("{name}_image_class.npy")), &[ni], &cl)?;
        note(&format!("{name}_image_class.npy"), &[ni], "uint8");
        let pure: Vec<u8> = imgs.pure.iter().map(|&p| p as u8).collect();
        write_npy(&out.join(format!("{name}_image_pure.npy")), &[ni], &pure)?;
        note(&format!("{name}_image_pure.npy"), &[ni], "uint8");
        let end: Vec<i64> = imgs.end.iter().map(|&e| e as i64).collect();
        write_npy(&out.join(format!("{name}_image_end.npy")), &[ni], &end)?;
        note(&format!("{name}_image_end.npy"), &[ni], "int64");
    }
    let manifest = serde_json::json!({
        "code_version": code_version(),
        "seed": seed,
        "variant": variant.name(),
        "benchmark": {
            "variant": variant.name(), "noise_components": bench.noise_components, "crossfade": bench.crossfade,
            "sample_period_s": bench.sample_period, "partition_len": bench.partition_len,
            "segment_len": bench.segment_len, "components": bench.components,
            "freq_range_hz": [bench.freq_range.0, bench.freq_range.1],
            "amp_range": [bench.amp_range.0, bench.amp_range.1],
            "train_fraction": bench.train_fraction, "test_len": bench.test_len,
            "classes": {"1": "sums of sinusoids", "2": "sums of square waves",
                        "3": if variant == BenchmarkVariant::Faithful { "band-limited noise (0.5-2 Hz)" } else { "white noise" }},
            "split": "first 70 % of each class partition train, last 30 % validation, concatenated",
        },
        "stage1": {
            "frame_len": cfg.frame_len, "overlap": cfg.overlap, "gamma": cfg.wavelet.gamma,
            "beta": cfg.wavelet.beta, "scales": format!("{:?}", cfg.scales), "channels": c,
            "image_size": zeta, "image_layout": "N x c' x zeta x zeta, channel 0 oldest, rows = scales (smallest first), columns = time",
            "colormap": "viridis (matplotlib, CC0), per-frame min-max, 256 levels, gray = 0.299R+0.587G+0.114B on 0-255",
            "binarize": format!("{:?}", cfg.binarize), "embedding_dim": cfg.embedding_dim, "delay": cfg.delay,
            "levels_h": fit.levels_h, "h_selection": format!("dataset K-fold, K = {FOLDS}, H in {H_RANGE:?}, on training images"),
            "cv_errors": fit.cv_errors, "thresholds": fit.levels.thresholds(),
            "threshold_fit": "maximum agreement with the generating class on pure validation images",
            "image_class": "majority generating class of the samples an image spans; image_pure = 1 if only one",
        },
        "files": files,
    });
    let _ = QuantizationChoice::Fixed(fit.levels_h);
    write_json(&out.join("manifest.json"), &manifest)?;
    println!(
        "wrote {} (H* = {}, τ_e = {:?})",
        out.display(),
        fit.levels_h,
        fit.levels.thresholds()
    );
    Ok(())
}

/// Stage I: the paper's figures on our data, and the benchmark data set for training.
#[derive(Parser)]
#[command(name = "stage1")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Prints the Stage I figures (entropies, levels, confusion matrices).
    Figures {
        /// Seed of the benchmark data.
        #[arg(long, default_value_t = BenchmarkConfig::default().seed)]
        seed: u64,
    },
    /// Writes the benchmark data set (images, series, labels) for training.
    Generate {
        /// The folder to write.
        #[arg(long)]
        out: PathBuf,
        /// Images per stack ζ (at least 4).
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u64).range(4..))]
        zeta: u64,
        /// Seed of the benchmark data.
        #[arg(long, default_value_t = BenchmarkConfig::default().seed)]
        seed: u64,
        /// Benchmark variant: segments (the committed set's) or faithful (the paper's text).
        #[arg(long, default_value = "segments", value_parser = parse_variant)]
        variant: BenchmarkVariant,
        /// Overlap L between frames (M = 60; the paper's default 54).
        #[arg(long, default_value_t = Stage1Config::paper().overlap as u64, value_parser = clap::value_parser!(u64).range(0..60))]
        overlap: u64,
    },
    /// The images of given windows: each row of `--windows` (an (n, span) array of `<f8`
    /// or `<f4`, span = M + (c' − 1)(M − L)) is streamed through Stage I as the online
    /// stack streams its trusted history, and its one image is written, in order, to
    /// `--out` as an (n, c', ζ, ζ) `<f4` array.
    Images {
        #[arg(long)]
        windows: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Frame length M.
        #[arg(long, value_parser = clap::value_parser!(u64).range(4..))]
        frame_len: u64,
        /// Overlap L between frames (less than M).
        #[arg(long)]
        overlap: u64,
        /// Frames per image c'.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        channels: u64,
        /// Image side ζ (at least 4).
        #[arg(long, value_parser = clap::value_parser!(u64).range(4..))]
        zeta: u64,
    },
}

/// Stage I's image of every row of `windows`, into `out`.
fn images_cmd(windows: &Path, out: &Path, cfg: Stage1Config) -> Result<(), Box<dyn std::error::Error>> {
    if cfg.overlap >= cfg.frame_len {
        return Err(format!("overlap {} must be less than frame_len {}", cfg.overlap, cfg.frame_len).into());
    }
    let rows = parse(&std::fs::read(windows)?)?;
    let span = cfg.image_span();
    let [n, width] = rows.shape[..] else {
        return Err(format!("expected a 2-D array of windows, got shape {:?}", rows.shape).into());
    };
    if width != span {
        return Err(format!("expected windows of {span} samples (M + (c' - 1)(M - L)), got {width}").into());
    }
    let (c, z) = (cfg.channels, cfg.image_size);
    let mut stream = Stage1Stream::new(cfg);
    let mut writer = NpyWriter::<f32>::create(out, &[n, c, z, z])?;
    for row in rows.data.chunks_exact(span) {
        stream.reset();
        let mut image = None;
        for &y in row {
            image = stream.push(y).map(|input| input.image.clone());
        }
        writer.write(&image.ok_or("a whole span completed no image")?)?;
    }
    writer.finish()?;
    Ok(())
}

fn parse_variant(name: &str) -> Result<BenchmarkVariant, String> {
    BenchmarkVariant::from_name(name).ok_or_else(|| format!("unknown variant {name:?} (segments, faithful)"))
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Figures { seed } => {
            figures(seed);
            ExitCode::SUCCESS
        }
        Command::Generate {
            out,
            zeta,
            seed,
            variant,
            overlap,
        } => match generate_cmd(&out, zeta as usize, seed, variant, overlap as usize) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("generate failed writing {}: {e}", out.display());
                ExitCode::FAILURE
            }
        },
        Command::Images {
            windows,
            out,
            frame_len,
            overlap,
            channels,
            zeta,
        } => {
            let cfg = Stage1Config {
                frame_len: frame_len as usize,
                overlap: overlap as usize,
                channels: channels as usize,
                image_size: zeta as usize,
                ..Stage1Config::paper()
            };
            match images_cmd(&windows, &out, cfg) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("images failed ({} -> {}): {e}", windows.display(), out.display());
                    ExitCode::FAILURE
                }
            }
        }
    }
}
