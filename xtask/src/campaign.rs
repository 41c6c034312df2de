//! `cargo xtask campaign [--smoke] [--held-out | --drawn-routes | --draw K] [--out DIR] [--threads N] [--set NAME=VALUE]...
//! [--plant-set NAME=VALUE]... [--noise-std M] [--oracle N,N,... [--oracle-hop H] [--oracle-lookahead L]
//! [--oracle-judge output|deviation]]`: runs the no-harm campaign
//! (`fdi-campaign`; `--set` gives FdiMitigation a parameter value; `--noise-std` sets every
//! run's position-sensor noise, the twins' included; `--oracle` runs every
//! mitigated run as the per-hop oracle over those `forecaster` values), writes `DIR/attacked.csv`, `DIR/clean.csv` and `DIR/summary.md`
//! (default `DIR` = `out/campaign`, `out/campaign-smoke`, `out/campaign-held-out`,
//! `out/campaign-drawn-routes`, `out/campaign-drawn-smoke` or `out/campaign-draw-K`; on drawn routes `DIR/routes.csv`
//! too) and prints the summary.
//! `cargo xtask campaign --trace N FILE [--full] [--set NAME=VALUE]... [--oracle ...]` writes smoke (or full-campaign) case N's
//! setup and its mitigated run (the oracle's, with `--oracle`), sample by sample, with the attacked robot's deviation from
//! its no-attack twin mitigated and unmitigated, as JSON (the fmpy cross-check reads it).
//! `cargo xtask working-day [--hours H | --smoke] [--held-out] [--out DIR] [--threads N] [--set NAME=VALUE]...
//! [--plant-set NAME=VALUE]... [--noise-std M]`: the patrol for H hours (default 8) on every link, without attack and with an
//! attack every 20 minutes (`fdi_campaign::day`); writes `DIR/episodes.csv`, `DIR/clean.csv` and `DIR/summary.md`
//! (default `DIR` = `out/working-day`, `out/working-day-smoke` or `out/working-day-held-out`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use fdi_campaign::cosim::{deviation, run, Judge, Oracle, Value};
use fdi_campaign::day::{schedule, working_day};
use fdi_campaign::matrix::{self, cases, Scope, HELD_OUT_SEEDS, SEEDS};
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
    let robot = setup.link.attacked_robot();
    let twin = run(&twin_setup(&case.route, case.seed, options.noise_std()))?;
    let t = options.simulate(&setup, &twin)?.0;
    let plain = run(&unmitigated)?;
    let mut doc = serde_json::json!({
        "case": format!("{} / {} / {} / {} / seed {}", case.route.name, case.link.name, case.attack.name, case.timing.name(), case.seed),
        "link": [setup.link.from, setup.link.to, setup.link.axis],
        "stop_time": setup.stop_time,
        "plant": params_json(&setup.plant),
        "attack": params_json(setup.attack.first().map_or(&[][..], |a| a.as_slice())),
        "mitigation": params_json(setup.mitigation.as_deref().unwrap_or(&[])),
        "y": t.y,
        "y_attacked": t.y_attacked,
        "y_corrected": t.y_corrected,
        "alarm": t.alarm,
        "status": t.status,
        "aux_rate": t.aux,
        "robot_x": t.pose.iter().map(|p| p[robot][0]).collect::<Vec<_>>(),
        "robot_y": t.pose.iter().map(|p| p[robot][1]).collect::<Vec<_>>(),
        "deviation_mitigated": deviation(&t, &twin, robot),
        "deviation_unmitigated": deviation(&plain, &twin, robot),
    });
    if setup.relative {
        doc["y_reference"] = t.reference.clone().into();
    }
    write(path, &doc.to_string())
}

/// `cargo xtask campaign`: the no-harm campaign, or one case of it traced.
#[derive(clap::Args)]
pub struct CampaignArgs {
    /// The smoke subset (two routes, one seed) instead of the full matrix (with
    /// --drawn-routes: two of the drawn routes, default out/campaign-drawn-smoke).
    #[arg(long, conflicts_with = "held_out")]
    smoke: bool,
    /// The full matrix on the held-out noise seeds 4, 5, 6 instead of 1, 2, 3 (the
    /// defaults were chosen on the latter; default out/campaign-held-out); with
    /// --drawn-routes, on 8 routes of a second draw, on seeds 1, 2, 3 (default
    /// out/campaign-drawn-held-out).
    #[arg(long)]
    held_out: bool,
    /// The full matrix on 8 routes drawn at random (the same every time: 4-8 legs of
    /// 3-15 m at 0.3-1.5 m/s, turns up to 150°, dwells) instead of the five presets, on
    /// which the defaults were chosen (default out/campaign-drawn-routes).
    #[arg(long)]
    drawn_routes: bool,
    /// The full matrix on 8 routes of further draw K (K >= 3; draw 1 is --drawn-routes,
    /// draw 2 --drawn-routes --held-out), drawn as those are, on seeds 1, 2, 3 (default
    /// out/campaign-draw-K): as many more routes as one cares to run.
    #[arg(long, value_name = "K", conflicts_with_all = ["smoke", "held_out", "drawn_routes"],
          value_parser = clap::value_parser!(u32).range(i64::from(fdi_campaign::drawn::FIRST_FURTHER)..))]
    draw: Option<u32>,
    /// Output folder (default out/campaign, or out/campaign-smoke).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    settings: Settings,
    /// Writes case N's setup and its run, sample by sample, as JSON to FILE.
    #[arg(long, num_args = 2, value_names = ["N", "FILE"])]
    trace: Option<Vec<String>>,
    /// With --trace: N indexes the full matrix (out/campaign/attacked.csv rows), not the smoke subset
    /// (with --held-out or --drawn-routes as well: that matrix, its attacked.csv rows; --drawn-routes
    /// without --full: the drawn routes' smoke subset).
    #[arg(long)]
    full: bool,
    /// The learned models' folder (selection.json and its ONNX files), as the FMU's
    /// resources/models/ (default: the set the FMU carries, models/plant/). A learned
    /// `forecaster` leaves the links with odometry out (those models read the signal only).
    #[arg(long, value_name = "DIR")]
    models: Option<PathBuf>,
    /// Every mitigated run as the greedy per-hop oracle over these `forecaster` values
    /// (comma-separated, e.g. 2,3,4,5,6,7,8,9): each hop keeps the candidate whose output
    /// lies nearest the genuine measurement, in hindsight.
    #[arg(long, value_delimiter = ',', value_name = "N,N,...")]
    oracle: Option<Vec<i32>>,
    /// Samples between two choices of the oracle (default 6: the plant set's Stage I hop,
    /// M - L, where the stack can switch).
    #[arg(long, default_value_t = 6, value_name = "H")]
    oracle_hop: usize,
    /// Samples past each hop over which the oracle also judges a candidate going on alone
    /// (default 40: 2 s, the default max_mitigation when the oracle was measured; 0 = the hop
    /// alone).
    #[arg(long, default_value_t = 40, value_name = "L")]
    oracle_lookahead: usize,
    /// What the oracle keeps a hop for: the output nearest the genuine measurement
    /// (output), or the attacked robot nearest its no-attack twin (deviation).
    #[arg(long, default_value = "output", value_parser = ["output", "deviation"])]
    oracle_judge: String,
}

/// What the campaign and the working day share: threads and parameter settings.
#[derive(clap::Args)]
pub struct Settings {
    /// Worker threads (default: the machine's parallelism).
    #[arg(long)]
    threads: Option<usize>,
    /// Gives FdiMitigation a parameter value, NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    set: Vec<(String, Value)>,
    /// Gives RobotFormation a parameter value in every run with something in the link,
    /// NAME=VALUE (repeatable; e.g. odometry_scale=0.98).
    #[arg(long = "plant-set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    plant_set: Vec<(String, Value)>,
    /// The position sensors' noise [m] in every run, the no-attack twins' included
    /// (default 0.02, the campaign's): how the defaults fare on a quieter or a noisier
    /// sensor.
    #[arg(long = "noise-std", value_name = "M")]
    noise_std: Option<f64>,
    /// Wires the links between two robots relative to the receiving robot: its own position
    /// sensor is FdiMitigation's y_reference (its odometry is taken off aux_rate), which
    /// then mitigates the difference on relative_rate_limit (4 m/s by default: two robots at
    /// 2 m/s each) and relative_pass_wideband (true). The leader's own sensor links stay on
    /// the measurement itself.
    #[arg(long = "relative-links")]
    relative_links: bool,
}

impl Settings {
    /// Puts the settings into `options`; returns the number of threads.
    fn apply(self, options: &mut Options) -> usize {
        for (name, value) in self.set {
            // Parameters live for the whole run; leaking the name keeps `Options` simple.
            options.mitigation.push((Box::leak(name.into_boxed_str()), value));
        }
        for (name, value) in self.plant_set {
            options.plant.push((Box::leak(name.into_boxed_str()), value));
        }
        options.sensor_noise = self.noise_std;
        options.relative_links = self.relative_links;
        self.threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()))
    }
}

/// The summary's first lines where `--noise-std` set the sensors' noise or
/// `--relative-links` the wiring (none otherwise, so that the default summary reads as
/// before).
fn noise_line(options: &Options) -> String {
    let mut s = options.sensor_noise.map_or_else(String::new, |m| {
        format!("Position sensors' noise: {m} m (`--noise-std`), the twins' included.\n\n")
    });
    if options.relative_links {
        // The last `--set` of a name is the one in force; FdiMitigation's defaults otherwise.
        let set = |wanted: &str| {
            options
                .mitigation
                .iter()
                .rev()
                .find(|&&(name, _)| name == wanted)
                .map(|&(_, v)| v)
        };
        let d = fdi_models::filter::FilterConfig::default();
        let rate_limit = match set("relative_rate_limit") {
            Some(Value::Real(r)) => r,
            Some(Value::Int(r)) => f64::from(r),
            _ => d.relative_rate_limit,
        };
        let pass_wideband = match set("relative_pass_wideband") {
            Some(Value::Bool(b)) => b,
            _ => d.relative_pass_wideband,
        };
        s += &format!(
            "Links between two robots relative to the receiving robot (`--relative-links`): its own position sensor is `y_reference`, `relative_rate_limit` {rate_limit} and `relative_pass_wideband` {pass_wideband} there.\n\n"
        );
    }
    s
}

/// `NAME=VALUE`: an integer, a boolean or a real, by how VALUE reads.
fn parse_setting(kv: &str) -> Result<(String, Value), String> {
    let (name, value) = kv.split_once('=').ok_or("expected NAME=VALUE")?;
    let value = if let Ok(i) = value.parse::<i32>() {
        Value::Int(i)
    } else if let Ok(b) = value.parse::<bool>() {
        Value::Bool(b)
    } else {
        Value::Real(value.parse().map_err(|e| format!("{kv}: {e}"))?)
    };
    Ok((name.to_string(), value))
}

pub fn main(args: CampaignArgs, root: &Path) -> Result<(), String> {
    let mut options = Options {
        models: Some(args.models.unwrap_or_else(|| root.join(crate::FMU_MODELS))),
        oracle: args.oracle.map(|candidates| Oracle {
            candidates,
            hop: args.oracle_hop,
            lookahead: args.oracle_lookahead,
            judge: if args.oracle_judge == "deviation" {
                Judge::Deviation
            } else {
                Judge::Output
            },
        }),
        ..Options::default()
    };
    let threads = args.settings.apply(&mut options);
    if let Some(trace_args) = args.trace {
        let n = trace_args[0]
            .parse()
            .map_err(|e| format!("--trace needs a case number, got {:?}: {e}", trace_args[0]))?;
        let scope = match (args.draw, args.full, args.held_out, args.drawn_routes) {
            (Some(k), ..) => Scope::FurtherDraw(k),
            (None, _, true, true) => Scope::DrawnHeldOut,
            (None, _, true, false) => Scope::HeldOut,
            (None, true, _, true) => Scope::DrawnRoutes,
            (None, false, _, true) => Scope::DrawnSmoke,
            (None, true, false, false) => Scope::Full,
            (None, false, false, false) => Scope::Smoke,
        };
        return trace(n, Path::new(&trace_args[1]), scope, &options);
    }
    let (scope, name) = match (args.draw, args.smoke, args.held_out, args.drawn_routes) {
        (Some(k), ..) => (Scope::FurtherDraw(k), format!("draw {k}")),
        (None, true, _, true) => (Scope::DrawnSmoke, "drawn routes, smoke".into()),
        (None, true, _, false) => (Scope::Smoke, "smoke".into()),
        (None, false, true, true) => (Scope::DrawnHeldOut, "drawn routes, held out".into()),
        (None, false, true, false) => (Scope::HeldOut, "held-out".into()),
        (None, false, false, true) => (Scope::DrawnRoutes, "drawn routes".into()),
        (None, false, false, false) => (Scope::Full, "full".into()),
    };
    let out = args.out.unwrap_or_else(|| {
        root.join(match scope {
            Scope::Smoke => "out/campaign-smoke".to_string(),
            Scope::HeldOut => "out/campaign-held-out".to_string(),
            Scope::Full => "out/campaign".to_string(),
            Scope::DrawnRoutes => "out/campaign-drawn-routes".to_string(),
            Scope::DrawnSmoke => "out/campaign-drawn-smoke".to_string(),
            Scope::DrawnHeldOut => "out/campaign-drawn-held-out".to_string(),
            Scope::FurtherDraw(k) => format!("out/campaign-draw-{k}"),
        })
    });
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let start = Instant::now();
    let results = campaign(scope, threads, &options)?;
    let elapsed = start.elapsed().as_secs_f64();
    write(&out.join("attacked.csv"), &report::attacked_csv(&results))?;
    write(&out.join("clean.csv"), &report::clean_csv(&results))?;
    let routes_line = if matches!(
        scope,
        Scope::DrawnRoutes | Scope::DrawnSmoke | Scope::DrawnHeldOut | Scope::FurtherDraw(_)
    ) {
        write(&out.join("routes.csv"), &report::routes_csv(&matrix::routes(scope)))?;
        let draw = match scope {
            Scope::DrawnHeldOut => {
                "`--drawn-routes --held-out`: the held-out draw, which no setting was chosen on".to_string()
            }
            Scope::FurtherDraw(k) => format!("`--draw {k}`: a further draw, which no setting was chosen on"),
            _ => "`--drawn-routes`".to_string(),
        };
        format!(
            "Routes: {} drawn at random ({draw}; the same in every run; `routes.csv` lists their waypoints), not the five presets.\n\n",
            matrix::routes(scope).len()
        )
    } else {
        String::new()
    };
    let summary = routes_line + &noise_line(&options) + &report::summary(&results);
    write(&out.join("summary.md"), &summary)?;
    println!("{summary}");
    if !results.oracle_choices.is_empty() {
        let hops: usize = results.oracle_choices.iter().map(|c| c.1).sum();
        let decisive: usize = results.oracle_choices.iter().map(|c| c.2).sum();
        let each: Vec<String> = results
            .oracle_choices
            .iter()
            .map(|(f, n, d)| format!("{f}: {n} ({d})"))
            .collect();
        println!(
            "oracle: {hops} hops, {decisive} decisive (the candidates' hops differed); hops taken per forecaster \
             (decisive): {}",
            each.join(", ")
        );
    }
    println!(
        "campaign ({name}): {} attacked and {} clean cases in {elapsed:.1} s on {threads} threads; wrote {}",
        results.attacked.len(),
        results.clean.len(),
        out.display()
    );
    Ok(())
}

/// `cargo xtask working-day`: the component in the loop for a working day.
#[derive(clap::Args)]
pub struct DayArgs {
    /// Hours of patrol (default 8).
    #[arg(long, default_value_t = 8.0)]
    hours: f64,
    /// The test suite's subset: 0.75 h (two episodes) on seed 1 (default out/working-day-smoke).
    #[arg(long, conflicts_with_all = ["held_out", "hours"])]
    smoke: bool,
    /// The noise seeds 4, 5, 6 instead of 1, 2, 3 (default out/working-day-held-out).
    #[arg(long)]
    held_out: bool,
    /// Output folder (default out/working-day).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    settings: Settings,
}

pub fn day_main(args: DayArgs, root: &Path) -> Result<(), String> {
    let mut options = Options {
        models: Some(root.join(crate::FMU_MODELS)),
        ..Options::default()
    };
    let threads = args.settings.apply(&mut options);
    let (hours, seeds, dir) = match (args.smoke, args.held_out) {
        (true, _) => (fdi_campaign::day::SMOKE_HOURS, vec![SEEDS[0]], "out/working-day-smoke"),
        (false, true) => (args.hours, HELD_OUT_SEEDS.to_vec(), "out/working-day-held-out"),
        (false, false) => (args.hours, SEEDS.to_vec(), "out/working-day"),
    };
    if !(hours.is_finite() && hours > 0.0 && hours <= 24.0) {
        return Err(format!("Expected 0 < --hours <= 24, got {hours}"));
    }
    let out = args.out.unwrap_or_else(|| root.join(dir));
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let start = Instant::now();
    let plan = schedule(hours);
    let results = working_day(hours, &seeds, threads, &options)?;
    let elapsed = start.elapsed().as_secs_f64();
    write(&out.join("episodes.csv"), &report::day_episodes_csv(&plan, &results))?;
    write(&out.join("clean.csv"), &report::day_clean_csv(hours, &results))?;
    let summary = noise_line(&options) + &report::day_summary(hours, &plan, &results);
    write(&out.join("summary.md"), &summary)?;
    println!("{summary}");
    println!(
        "working day: {hours} h, {} days (links × seeds), each without and with attacks, in {elapsed:.1} s on {threads} threads; wrote {}",
        results.len(),
        out.display()
    );
    Ok(())
}
