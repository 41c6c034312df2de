//! Measures the single-call inference time of every base model and classifier where
//! they run: in this crate, one call at a time, one thread, a fresh state per call.
//!
//! Typical usage (from the repository root; writes models/times.json, which
//! `python -m models.train select` reads for the assignment of eq 3.12):
//!
//! ```text
//! cargo run --release -p fdi-tools --bin measure-times
//! cargo run --release -p fdi-tools --bin measure-times -- --models models --seconds 2
//! ```
//!
//! Built with `--features ort` (off by default), `--backend ort` times the same ONNX files
//! in onnxruntime instead (the library from `ORT_DYLIB_PATH`), same input and budget, and
//! reports max |ort − tract| on that input (issue 12, item 5):
//!
//! ```text
//! ORT_DYLIB_PATH=.venv-train/lib/python3.11/site-packages/onnxruntime/capi/libonnxruntime.so.1.32.0 \
//!   cargo run --release -p fdi-tools --features ort --bin measure-times -- \
//!   --models models --backend ort --out /tmp/ort.json --seconds 2
//! ```

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::Parser;
use fdi_models::forecaster::{least_squares_ar, Forecaster};
use fdi_models::OnnxModel;
use serde_json::{json, Map, Value};

const WINDOW: usize = 60;
const MAX_AR_ORDER: usize = 8;

/// Measures the single-call inference time of every base model and classifier (tract,
/// one thread, a fresh state per call) and writes them as JSON.
#[derive(Parser)]
#[command(name = "measure-times")]
struct Args {
    /// The models folder (with onnx/ and selection.json).
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// Where to write the times (default: times.json in the models folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Measuring budget per model, in seconds.
    #[arg(long, default_value_t = 1.0)]
    seconds: f64,
    /// Build the plans with tract's own ops only, without the runtime's kernels (to
    /// measure what the kernels gain).
    #[arg(long)]
    tract_only: bool,
    /// Which engine runs the ONNX models: `tract` (the embedded one) or `ort` (onnxruntime,
    /// loaded from `ORT_DYLIB_PATH`; only the ONNX models are timed then).
    #[cfg(feature = "ort")]
    #[arg(long, default_value = "tract", value_parser = ["tract", "ort"])]
    backend: String,
}

/// Runs `f` for about `budget` after a warm-up; returns per-call statistics in µs.
fn time_calls(budget: Duration, mut f: impl FnMut()) -> Value {
    let warmup = Instant::now();
    let mut warm = 0;
    while warm < 10 || (warmup.elapsed() < budget / 10 && warm < 1000) {
        f();
        warm += 1;
    }
    let mut samples = Vec::new();
    let start = Instant::now();
    while samples.len() < 20 || (start.elapsed() < budget && samples.len() < 100_000) {
        let t = Instant::now();
        f();
        samples.push(t.elapsed().as_secs_f64() * 1e6);
    }
    samples.sort_by(|a, b| a.total_cmp(b));
    let n = samples.len();
    let mean = samples.iter().sum::<f64>() / n as f64;
    json!({
        "mean_us": mean,
        "median_us": samples[n / 2],
        "p99_us": samples[(n * 99) / 100],
        "max_us": samples[n - 1],
        "calls": n,
    })
}

/// A deterministic test signal: a sum of two tones plus a small ramp.
fn signal(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.01;
            3.0 * (2.0 * std::f64::consts::PI * 1.1 * t).sin()
                + 1.5 * (2.0 * std::f64::consts::PI * 0.6 * t).cos()
                + 0.01 * t
        })
        .collect()
}

/// The model's name (the file stem) and bytes.
fn read_model(path: &std::path::Path) -> Result<(String, Vec<u8>), Box<dyn std::error::Error>> {
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or("bad file name")?
        .to_string();
    let bytes = std::fs::read(path)?;
    Ok((name, bytes))
}

fn tract_model(args: &Args, name: &str, bytes: &[u8]) -> Result<OnnxModel, Box<dyn std::error::Error>> {
    Ok(if args.tract_only {
        OnnxModel::from_bytes_tract_only(name, bytes)?
    } else {
        OnnxModel::from_bytes(name, bytes)?
    })
}

/// The one input every backend is timed on: the test signal, scaled to about unit spread.
fn model_input(len: usize) -> Vec<f32> {
    signal(len).iter().map(|&x| x as f32 / 3.0).collect()
}

fn main() {
    let args = Args::parse();
    if let Err(e) = run(&args) {
        eprintln!("measure-times: {e}");
        std::process::exit(1);
    }
}

/// The ONNX files of `models/onnx/`, sorted by name.
fn onnx_files(models: &std::path::Path) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let onnx_dir = models.join("onnx");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&onnx_dir)
        .map_err(|e| format!("Cannot list {}: {e}", onnx_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "onnx"))
        .collect();
    files.sort();
    Ok(files)
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    #[cfg(feature = "ort")]
    if args.backend == "ort" {
        return run_ort(args);
    }
    let budget = Duration::from_secs_f64(args.seconds);
    let mut times = Map::new();
    for path in onnx_files(&args.models)? {
        let (name, bytes) = read_model(&path)?;
        let loaded = Instant::now();
        let model = tract_model(args, &name, &bytes)?;
        let load_ms = loaded.elapsed().as_secs_f64() * 1e3;
        let input = model_input(model.input_len());
        let mut stats = time_calls(budget, || {
            std::hint::black_box(model.run(std::hint::black_box(&input)).expect("inference"));
        });
        stats["load_ms"] = json!(load_ms);
        stats["input_shape"] = json!(model.input_shape());
        println!(
            "{name:24} {:10.1} µs (median {:.1})",
            stats["mean_us"].as_f64().unwrap_or(0.0),
            stats["median_us"].as_f64().unwrap_or(0.0)
        );
        times.insert(name, stats);
    }
    let window = signal(WINDOW);
    let stats = time_calls(budget, || {
        std::hint::black_box(
            Forecaster::Persistence
                .predict(std::hint::black_box(&window))
                .expect("persistence"),
        );
    });
    println!(
        "{:24} {:10.3} µs",
        "persistence",
        stats["mean_us"].as_f64().unwrap_or(0.0)
    );
    times.insert("persistence".to_string(), stats);
    // The straight line of the plant set: the least-squares slope of the newest 20.
    let line = Forecaster::Line { window: 20 };
    let stats = time_calls(budget, || {
        std::hint::black_box(line.predict(std::hint::black_box(&window)).expect("line"));
    });
    println!("{:24} {:10.3} µs", "line", stats["mean_us"].as_f64().unwrap_or(0.0));
    times.insert("line".to_string(), stats);
    for order in 1..=MAX_AR_ORDER {
        // One refit on the window's rows and one prediction: the estimator's per-sample work.
        let stats = time_calls(budget, || {
            std::hint::black_box(least_squares_ar(std::hint::black_box(&window), order));
        });
        let name = format!("ar{order}");
        println!("{name:24} {:10.3} µs", stats["mean_us"].as_f64().unwrap_or(0.0));
        times.insert(name, stats);
    }
    let report = json!({
        "command": "cargo run --release -p fdi-tools --bin measure-times",
        "unit": "µs per single call, one thread, fresh state per call",
        "threads": 1,
        "available_parallelism": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "budget_s_per_model": args.seconds,
        "kernels": if args.tract_only { "tract's own ops only" } else { "fdi_models::kernels swapped in" },
        "models": Value::Object(times),
    });
    let out = args.out.clone().unwrap_or_else(|| args.models.join("times.json"));
    std::fs::write(&out, serde_json::to_string_pretty(&report)? + "\n")?;
    println!("wrote {}", out.display());
    Ok(())
}

/// `--backend ort`: every ONNX model in onnxruntime (one intra-op thread), timed as for
/// tract, with the session creation time and max |ort − tract| on the same input.
#[cfg(feature = "ort")]
fn run_ort(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    use fdi_models::ort_backend::{load_library, OrtModel};

    let budget = Duration::from_secs_f64(args.seconds);
    let loaded = Instant::now();
    let (lib, version) = load_library(None)?;
    let lib_load_ms = loaded.elapsed().as_secs_f64() * 1e3;
    let lib_bytes = std::fs::metadata(&lib).map(|m| m.len()).unwrap_or(0);
    println!(
        "onnxruntime {version} from {} ({lib_bytes} bytes, {lib_load_ms:.1} ms to load)",
        lib.display()
    );
    let mut times = Map::new();
    for path in onnx_files(&args.models)? {
        let (name, bytes) = read_model(&path)?;
        let built = Instant::now();
        let tract = tract_model(args, &name, &bytes)?;
        let tract_load_ms = built.elapsed().as_secs_f64() * 1e3;
        let created = Instant::now();
        let model = OrtModel::from_bytes(&name, &bytes)?;
        let load_ms = created.elapsed().as_secs_f64() * 1e3;
        if model.input_shape() != tract.input_shape() {
            return Err(format!(
                "{name}: onnxruntime input shape {:?}, tract {:?}",
                model.input_shape(),
                tract.input_shape()
            )
            .into());
        }
        let input = model_input(model.input_len());
        let ours = model.run(&input)?;
        let theirs = tract.run(&input)?;
        if ours.len() != theirs.len() {
            return Err(format!(
                "{name}: {} outputs from onnxruntime, {} from tract",
                ours.len(),
                theirs.len()
            )
            .into());
        }
        let max_abs_diff = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| f64::from((a - b).abs()))
            .fold(0.0, f64::max);
        drop(tract);
        let mut stats = time_calls(budget, || {
            std::hint::black_box(model.run(std::hint::black_box(&input)).expect("inference"));
        });
        stats["load_ms"] = json!(load_ms);
        stats["tract_load_ms"] = json!(tract_load_ms);
        stats["max_abs_diff_vs_tract"] = json!(max_abs_diff);
        stats["input_shape"] = json!(model.input_shape());
        println!(
            "{name:24} {:10.1} µs (median {:.1}), session {load_ms:.1} ms (tract plan {tract_load_ms:.1} ms), max |ort − tract| {max_abs_diff:.2e}",
            stats["mean_us"].as_f64().unwrap_or(0.0),
            stats["median_us"].as_f64().unwrap_or(0.0)
        );
        times.insert(name, stats);
    }
    let report = json!({
        "command": "cargo run --release -p fdi-tools --features ort --bin measure-times -- --backend ort",
        "backend": "onnxruntime",
        "library": lib.display().to_string(),
        "library_version": version,
        "library_build_info": fdi_models::ort_backend::build_info(),
        "library_bytes": lib_bytes,
        "library_load_ms": lib_load_ms,
        "unit": "µs per single call, one intra-op and one inter-op thread, sequential, all graph optimisations",
        "threads": 1,
        "available_parallelism": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "budget_s_per_model": args.seconds,
        "diff_reference": if args.tract_only { "tract's own ops only" } else { "tract with fdi_models::kernels swapped in" },
        "models": Value::Object(times),
    });
    let out = args
        .out
        .clone()
        .ok_or("--backend ort needs --out (models/times.json is tract's)")?;
    std::fs::write(&out, serde_json::to_string_pretty(&report)? + "\n")?;
    println!("wrote {}", out.display());
    Ok(())
}
