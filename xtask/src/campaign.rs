//! `cargo xtask campaign [--smoke] [--out DIR] [--threads N] [--set NAME=VALUE]...`: runs
//! the no-harm campaign
//! (`fdi-campaign`; `--set` gives FdiMitigation a parameter value), writes `DIR/attacked.csv`, `DIR/clean.csv` and `DIR/summary.md`
//! (default `DIR` = `out/campaign`, or `out/campaign-smoke`) and prints the summary.
//! `cargo xtask campaign --trace N FILE [--full] [--set NAME=VALUE]...` writes smoke (or full-campaign) case N's
//! setup and its mitigated run, sample by sample, with the attacked robot's deviation from
//! its no-attack twin mitigated and unmitigated, as JSON (the fmpy cross-check reads it).

use std::path::{Path, PathBuf};
use std::time::Instant;

use fdi_campaign::cosim::{deviation, run, Value};
use fdi_campaign::matrix::{cases, Scope};
use fdi_campaign::{attacked_setups, campaign, report, twin_setup, Options};

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn params_json(p: &[(&str, Value)]) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for &(name, v) in p {
        let v = match v {
            Value::Real(x) => serde_json::json!(x),
            Value::Int(x) => serde_json::json!(x),
            Value::Bool(x) => serde_json::json!(x),
        };
        m.insert(name.to_string(), v);
    }
    serde_json::Value::Object(m)
}

fn trace(index: usize, path: &Path, scope: Scope, options: &Options) -> Result<(), String> {
    let all = cases(scope);
    let case = all
        .get(index)
        .ok_or_else(|| format!("Expected a case index < {}, got {index}", all.len()))?;
    let (setup, unmitigated) = attacked_setups(case, options);
    let t = run(&setup)?;
    let robot = setup.link.attacked_robot();
    let twin = run(&twin_setup(&case.route, case.seed))?;
    let plain = run(&unmitigated)?;
    let doc = serde_json::json!({
        "case": format!("{} / {} / {} / {} / seed {}", case.route.name, case.link.name, case.attack.name, case.timing.name(), case.seed),
        "link": [setup.link.from, setup.link.to, setup.link.axis],
        "stop_time": setup.stop_time,
        "plant": params_json(&setup.plant),
        "attack": params_json(setup.attack.as_deref().unwrap_or(&[])),
        "mitigation": params_json(setup.mitigation.as_deref().unwrap_or(&[])),
        "y": t.y,
        "y_attacked": t.y_attacked,
        "y_corrected": t.y_corrected,
        "alarm": t.alarm,
        "status": t.status,
        "robot_x": t.pose.iter().map(|p| p[robot][0]).collect::<Vec<_>>(),
        "robot_y": t.pose.iter().map(|p| p[robot][1]).collect::<Vec<_>>(),
        "deviation_mitigated": deviation(&t, &twin, robot),
        "deviation_unmitigated": deviation(&plain, &twin, robot),
    });
    write(path, &doc.to_string())
}

pub fn main(args: &[String], root: &Path) -> Result<(), String> {
    let mut trace_case: Option<(usize, PathBuf)> = None;
    let mut full = false;
    let smoke = args.iter().any(|a| a == "--smoke");
    let scope = if smoke { Scope::Smoke } else { Scope::Full };
    let mut out = root.join(if smoke { "out/campaign-smoke" } else { "out/campaign" });
    let mut threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let mut options = Options::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--trace" => {
                let n = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--trace needs a case number")?;
                let file = it.next().ok_or("--trace needs an output file")?;
                trace_case = Some((n, PathBuf::from(file)));
            }
            "--full" => full = true,
            "--out" => out = PathBuf::from(it.next().ok_or("--out needs a folder")?),
            "--threads" => {
                threads = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--threads needs a number")?
            }
            "--smoke" => {}
            "--set" => {
                let kv = it.next().ok_or("--set needs NAME=VALUE")?;
                let (name, value) = kv.split_once('=').ok_or("--set needs NAME=VALUE")?;
                let value = if let Ok(i) = value.parse::<i32>() {
                    Value::Int(i)
                } else if let Ok(b) = value.parse::<bool>() {
                    Value::Bool(b)
                } else {
                    Value::Real(value.parse().map_err(|e| format!("--set {kv}: {e}"))?)
                };
                // Parameters live for the whole run; leaking the name keeps `Options` simple.
                options
                    .mitigation
                    .push((Box::leak(name.to_string().into_boxed_str()), value));
            }
            other => return Err(format!("unknown campaign argument {other}")),
        }
    }
    if let Some((n, file)) = trace_case {
        let scope = if full { Scope::Full } else { Scope::Smoke };
        return trace(n, &file, scope, &options);
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let start = Instant::now();
    let results = campaign(scope, threads, &options)?;
    let elapsed = start.elapsed().as_secs_f64();
    write(&out.join("attacked.csv"), &report::attacked_csv(&results))?;
    write(&out.join("clean.csv"), &report::clean_csv(&results))?;
    let summary = report::summary(&results);
    write(&out.join("summary.md"), &summary)?;
    println!("{summary}");
    println!(
        "campaign ({}): {} attacked and {} clean cases in {elapsed:.1} s on {threads} threads; wrote {}",
        if smoke { "smoke" } else { "full" },
        results.attacked.len(),
        results.clean.len(),
        out.display()
    );
    Ok(())
}
