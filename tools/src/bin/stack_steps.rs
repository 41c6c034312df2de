//! The online learned stack on the switching test series, one sample per step, each step
//! timed: the Rust side of the Python peer's benchmark (`models/peer/bench.py`).
//!
//! A step is what the mitigator's forecaster does per sample: the sample enters the
//! trusted history, `observe` (Stage I streamed one frame every `M − L` samples once the
//! image span exists, the classifier, eq 3.13) and, once `k` samples exist, `predict` of
//! the next sample from the newest `k`. One thread (tract runs single-threaded).
//!
//! Besides the end-to-end runs of [`StackForecaster`], `--split` replays the same steps with
//! the stack's parts called one by one (Stage I, classifier, forecaster), timing each, and
//! checks that they give the same forecasts bit for bit.
//!
//! ```text
//! cargo run --release -p fdi-tools --bin stack-steps -- --models models --reps 5 --out /tmp/steps.json
//! cargo run --release -p fdi-tools --bin stack-steps -- --reference models/peer/rust_forecasts.npy
//! ```

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use fdi_models::classifier::predicted_level;
use fdi_models::online::{model_number, FALLBACK_MEAN};
use fdi_models::{ModelStack, StackForecaster};
use fdi_pipeline::estimator::{History, Sample, WindowForecaster};
use fdi_pipeline::stage1::{Stage1Config, Stage1Stream};
use fdi_tools::benchmark_data::{generate, BenchmarkConfig};
use serde_json::{json, Value};

#[derive(Parser)]
#[command(name = "stack-steps")]
struct Args {
    /// The models folder (selection.json, onnx/).
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// End-to-end repetitions over the whole series (each on a fresh forecaster).
    #[arg(long, default_value_t = 1)]
    reps: usize,
    /// Also time the parts (Stage I, classifier, forecaster) in one more pass.
    #[arg(long)]
    split: bool,
    /// Where to write the JSON (series, forecasts, choices, per-step times).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the reference `(n, 3)` f64 npy: forecast of the next sample (NaN before k
    /// samples), classified level (0 before any), `selected_model` (-1 before a forecast).
    #[arg(long)]
    reference: Option<PathBuf>,
}

/// What one pass over the series gives, per step.
#[derive(Default)]
struct Pass {
    forecast: Vec<f64>,
    level: Vec<i32>,
    confidence: Vec<f64>,
    model: Vec<i32>,
    step_ns: Vec<u64>,
    stage1_ns: Vec<u64>,
    classify_ns: Vec<u64>,
    predict_ns: Vec<u64>,
}

fn sample(z: f64) -> Sample {
    Sample {
        z,
        u: 0.0,
        measured: true,
        raw: z,
    }
}

/// The product path: [`StackForecaster`] as the mitigator drives it.
fn end_to_end(stack: &Arc<ModelStack>, series: &[f64]) -> Result<Pass, Box<dyn std::error::Error>> {
    let mut f = StackForecaster::new(Arc::clone(stack))?;
    let k = f.window();
    let mut h = History::with_capacity(f.history_needed());
    let mut window = vec![0.0; k];
    let mut p = Pass::default();
    for (t, &y) in series.iter().enumerate() {
        let start = Instant::now();
        h.push(sample(y));
        f.observe(&h, t as u64 + 1);
        let forecast = if h.len() >= k {
            for (age, w) in (0..k).rev().zip(window.iter_mut()) {
                *w = h.get(age).z;
            }
            f.predict(&window)
        } else {
            f64::NAN
        };
        let ns = start.elapsed().as_nanos() as u64;
        let c = f.choice();
        p.step_ns.push(ns);
        p.forecast.push(forecast);
        p.level.push(c.level);
        p.confidence.push(c.confidence);
        p.model.push(if forecast.is_nan() { -1 } else { c.model });
    }
    Ok(p)
}

/// The same steps with the parts called one by one and timed apart.
fn split(stack: &Arc<ModelStack>, series: &[f64]) -> Result<Pass, Box<dyn std::error::Error>> {
    let c = &stack.config;
    let spec = c.classifier(&c.classifier).ok_or("no classifier")?;
    let mut stage1 = Stage1Stream::new(Stage1Config {
        image_size: spec.zeta,
        channels: spec.channels,
        frame_len: spec.frame_len,
        overlap: spec.overlap,
        ..Stage1Config::paper()
    });
    let index = |name: &str| stack.forecasters.iter().position(|(n, _)| n == name).unwrap();
    let assigned: Vec<usize> = c.assignment.per_level.iter().map(|a| index(&a.model)).collect();
    let fallback: Vec<usize> = c.selection.fallback.iter().map(|n| index(n)).collect();
    let k = c.window;
    let mut p = Pass::default();
    let mut classified: Option<(usize, f64)> = None;
    for (t, &y) in series.iter().enumerate() {
        let start = Instant::now();
        let image = stage1.push(y).map(|input| input.image.clone());
        let t1 = Instant::now();
        if let Some(image) = image {
            classified = Some(predicted_level(&stack.classifier.confidences(&image)?));
        }
        let t2 = Instant::now();
        let selected =
            classified.and_then(|(level, conf)| (conf >= c.selection.tau_c[level - 1]).then(|| assigned[level - 1]));
        let forecast = if t + 1 >= k {
            let w = &series[t + 1 - k..=t];
            let run = |i: usize| stack.forecasters[i].1.predict(w).unwrap_or(f64::NAN);
            match selected {
                Some(i) => run(i),
                None => fallback.iter().map(|&i| run(i)).sum::<f64>() / fallback.len() as f64,
            }
        } else {
            f64::NAN
        };
        let t3 = Instant::now();
        p.stage1_ns.push((t1 - start).as_nanos() as u64);
        p.classify_ns.push((t2 - t1).as_nanos() as u64);
        p.predict_ns.push((t3 - t2).as_nanos() as u64);
        p.step_ns.push((t3 - start).as_nanos() as u64);
        p.forecast.push(forecast);
        let (level, conf) = classified.map_or((0, 0.0), |(l, c)| (l as i32, c));
        p.level.push(level);
        p.confidence.push(conf);
        let number = selected.map_or(FALLBACK_MEAN, |i| model_number(&stack.forecasters[i].0).unwrap_or(-2));
        p.model.push(if forecast.is_nan() { -1 } else { number });
    }
    Ok(p)
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn main() {
    let args = Args::parse();
    if let Err(e) = run(&args) {
        eprintln!("stack-steps: {e}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let loaded = Instant::now();
    let stack = Arc::new(ModelStack::load(&args.models)?);
    let load_ms = loaded.elapsed().as_secs_f64() * 1e3;
    let series = generate(&BenchmarkConfig::default()).test.samples;
    let mut reps = Vec::new();
    for _ in 0..args.reps.max(1) {
        reps.push(end_to_end(&stack, &series)?);
    }
    let first = &reps[0];
    for (r, p) in reps.iter().enumerate().skip(1) {
        let same = p
            .forecast
            .iter()
            .zip(&first.forecast)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            return Err(format!("repetition {r} gave other forecasts than repetition 0").into());
        }
    }
    let parts = if args.split {
        let s = split(&stack, &series)?;
        let same = s
            .forecast
            .iter()
            .zip(&first.forecast)
            .all(|(a, b)| a.to_bits() == b.to_bits())
            && s.model == first.model;
        if !same {
            return Err("the split pass gave other forecasts than StackForecaster".into());
        }
        Some(s)
    } else {
        None
    };
    let mean_us = |v: &[u64]| v.iter().sum::<u64>() as f64 / v.len() as f64 / 1e3;
    for (r, p) in reps.iter().enumerate() {
        eprintln!("rep {r}: mean step {:.1} µs", mean_us(&p.step_ns));
    }
    if let Some(path) = &args.reference {
        let n = series.len();
        let mut data = Vec::with_capacity(3 * n);
        for t in 0..n {
            data.extend([first.forecast[t], f64::from(first.level[t]), f64::from(first.model[t])]);
        }
        fdi_tools::npy::write_npy(path, &[n, 3], &data)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.out {
        let mut report = json!({
            "command": "cargo run --release -p fdi-tools --bin stack-steps",
            "models": args.models.display().to_string(),
            "series": "fdi_tools::benchmark_data::generate(&BenchmarkConfig::default()).test.samples",
            "load_ms": load_ms,
            "samples": series,
            "forecast": first.forecast.iter().map(|&x| finite_or_null(x)).collect::<Vec<_>>(),
            "level": first.level,
            "confidence": first.confidence,
            "model": first.model,
            "step_ns": reps.iter().map(|p| p.step_ns.clone()).collect::<Vec<_>>(),
        });
        if let Some(s) = parts {
            report["split"] = json!({
                "stage1_ns": s.stage1_ns,
                "classify_ns": s.classify_ns,
                "predict_ns": s.predict_ns,
                "step_ns": s.step_ns,
            });
        }
        std::fs::write(path, serde_json::to_string(&report)? + "\n")?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
