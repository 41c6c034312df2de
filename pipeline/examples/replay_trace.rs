//! Replays a campaign trace's attacked measurement (and rate) through the mitigator with
//! its defaults and prints, sample by sample, what it makes of it: the attack, the output
//! and the forecast against the genuine measurement, the status and the score, and, signal
//! only in alarm, the plausibility envelope's edges against it (where the genuine
//! measurement lies beyond an edge, the plant moved outside the envelope's hypotheses). The
//! closed loop is not re-run: the measurements are the trace's, so the evaluations are
//! the FMU's own in that run.
//!
//! `cargo xtask campaign --trace N FILE --full` writes the trace; then
//! `cargo run --release -p fdi-pipeline --example replay_trace -- FILE [FROM [TO]]`
//! (sample indices, default the whole run). Only traces of runs on the default
//! parameters (`sample_period` 0.05 s, `use_aux_rate` either way; the rate limits and the
//! wideband rules as set) are replayed; a relative link's trace (`--relative-links`) is
//! replayed, and printed, relative to the receiving robot's own reading, on the settings
//! FdiMitigation takes for a connected reference (`relative_rate_limit`, by default
//! [`RELATIVE_RATE_LIMIT`], and `relative_pass_wideband`, by default true).

use std::process::ExitCode;

use fdi_pipeline::estimator::{ArConfig, Mitigator, MitigatorConfig, RELATIVE_RATE_LIMIT};

fn series(doc: &serde_json::Value, key: &str) -> Result<Vec<f64>, String> {
    let values = doc[key].as_array().ok_or_else(|| format!("the trace has no `{key}`"))?;
    // NaN is written as null.
    Ok(values.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
}

fn replay(args: &[String]) -> Result<(), String> {
    let path = args.first().ok_or("usage: replay_trace FILE [FROM [TO]]")?;
    let index = |i: usize, default: usize| -> Result<usize, String> {
        args.get(i)
            .map_or(Ok(default), |a| a.parse().map_err(|e| format!("{a}: {e}")))
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let doc: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let mitigation = doc["mitigation"].as_object().ok_or("the trace has no mitigated run")?;
    for (name, value) in mitigation {
        let default = match name.as_str() {
            "sample_period" => value.as_f64() == Some(0.05),
            "use_aux_rate" => value.is_boolean(),
            "rate_limit" | "relative_rate_limit" => value.as_f64().is_some_and(|r| r.is_finite() && r >= 0.0),
            "pass_wideband" | "relative_pass_wideband" => value.is_boolean(),
            _ => false,
        };
        if !default {
            return Err(format!("the run set {name} = {value}; only the defaults are replayed"));
        }
    }
    let use_aux = mitigation
        .get("use_aux_rate")
        .and_then(|v| v.as_bool())
        .unwrap_or(false);
    let (mut y, mut attacked, rate) = (
        series(&doc, "y")?,
        series(&doc, "y_attacked")?,
        series(&doc, "aux_rate")?,
    );
    // A relative link: the mitigator saw the measurements less the receiver's own reading
    // (`aux_rate` is recorded as it was given); every column below is relative to it.
    let relative = doc.get("y_reference").is_some();
    if relative {
        let reference = series(&doc, "y_reference")?;
        for ((y, a), r) in y.iter_mut().zip(&mut attacked).zip(&reference) {
            *y -= r;
            *a -= r;
        }
    }
    let (from, to) = (index(1, 0)?, index(2, attacked.len())?.min(attacked.len()));
    let defaults = MitigatorConfig::default();
    let (rate_limit, pass_wideband) = if relative {
        ("relative_rate_limit", "relative_pass_wideband")
    } else {
        ("rate_limit", "pass_wideband")
    };
    let cfg = MitigatorConfig {
        ar: ArConfig { use_aux, ..defaults.ar },
        rate_limit: mitigation
            .get(rate_limit)
            .and_then(|v| v.as_f64())
            .unwrap_or(if relative {
                RELATIVE_RATE_LIMIT
            } else {
                defaults.rate_limit
            }),
        pass_wideband: mitigation
            .get(pass_wideband)
            .and_then(|v| v.as_bool())
            .unwrap_or(relative || defaults.pass_wideband),
        ..defaults
    };
    let ts = cfg.ar.rate_gain;
    let mut m = Mitigator::new(cfg).map_err(|e| e.to_string())?;
    println!("{}", doc["case"].as_str().unwrap_or(""));
    println!("t [s], genuine y, attack, output − y, forecast − y, rate, status, score, envelope lo − y, hi − y");
    for k in 0..to {
        let u = if use_aux { rate[k] } else { 0.0 };
        let e = m.step(attacked[k], u);
        // The envelope from the gate the sample was judged with, as committed.
        let (lo, hi) = m.envelope(&m.export_state().gate).unwrap_or((f64::NAN, f64::NAN));
        if k >= from {
            println!(
                "{:.2}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}, {:?}, {:.1}, {:.3}, {:.3}",
                k as f64 * ts,
                y[k],
                attacked[k] - y[k],
                e.output - y[k],
                e.prediction - y[k],
                u,
                e.status,
                e.score,
                lo - y[k],
                hi - y[k]
            );
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match replay(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("replay_trace: {e}");
            ExitCode::FAILURE
        }
    }
}
