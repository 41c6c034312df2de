//! `cargo xtask bench-steps`: the cost of one `fmi2DoStep` of each FMU, as a table.
//!
//! Each model runs behind the export layer's `Instance` (everything `fmi2DoStep` does
//! except the pointer checks of the C ABI), one sample per step at T_s = 50 ms, with its
//! inputs set before every step as a master would. The mean is over all steps; the worst
//! single step matters too for a sampled-data block (DESIGN §4.7), so it is printed.
//! The learned stack reads a models folder (default: the set the FMU carries) as the FMU
//! reads its `resources/models/`; its instantiation (reading and verifying the model
//! files) and the first initialisation with the stack (tract's parsing and optimisation)
//! are timed too. `--classifier-steps N` sets its `classifier_steps` (1: each
//! classification within one step, as offline); the breakdown of its steps (Stage I,
//! classifier, base models) comes from `fdi_models::costs`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use fdi_mitigation::FdiMitigation;
use fdi_models::costs::Costs;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use fmi_export::{FmuModel, InstantiateContext};
use plant::robot_formation::{link_vr, links, output_vr};
use plant::{AttackSource, RobotFormation};

const TS: f64 = 0.05;

fn instance<M: FmuModel>() -> Instance<M> {
    let mut inst =
        Instance::<M>::new(Logger::new(None, "bench", false), InstantiateContext::default()).expect("instantiate");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode();
    inst.exit_initialization_mode().expect("initialise");
    inst
}

fn vr<M: FmuModel>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

struct Timing {
    mean_us: f64,
    p99_us: f64,
    max_us: f64,
}

/// The duration of each of `steps` calls of `step(k)`, in ns.
fn durations(steps: usize, mut step: impl FnMut(usize)) -> Vec<u128> {
    (0..steps)
        .map(|k| {
            let t0 = Instant::now();
            step(k);
            t0.elapsed().as_nanos()
        })
        .collect()
}

impl Timing {
    fn of(ns: &[u128]) -> Timing {
        let mut sorted = ns.to_vec();
        sorted.sort_unstable();
        let n = sorted.len();
        Timing {
            mean_us: sorted.iter().sum::<u128>() as f64 / n as f64 / 1e3,
            p99_us: sorted[n * 99 / 100] as f64 / 1e3,
            max_us: sorted[n - 1] as f64 / 1e3,
        }
    }
}

/// Times `steps` calls of `step(k)`.
fn time(steps: usize, step: impl FnMut(usize)) -> Timing {
    Timing::of(&durations(steps, step))
}

/// What a step of the learned stack does besides one forecast: Stage I classifies (on its
/// frame grid), the alarm rises (the leaked samples are re-predicted), or neither.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum StepKind {
    Plain,
    Classifies,
    AlarmRises,
    ClassifiesAndAlarmRises,
}

impl StepKind {
    fn label(self) -> &'static str {
        match self {
            StepKind::Plain => "one forecast (trusted or in alarm)",
            StepKind::Classifies => "Stage I image + classifier, and a forecast",
            StepKind::AlarmRises => "the alarm rises (leaked samples re-predicted)",
            StepKind::ClassifiesAndAlarmRises => "both",
        }
    }
}

fn chirp(t: f64) -> f64 {
    let tau = t % 15.0 - 3.0;
    if (0.0..7.0).contains(&tau) {
        4.0 * (std::f64::consts::TAU * (0.2 * tau + 1.8 / 14.0 * tau * tau)).sin()
    } else {
        0.0
    }
}

/// A `resources/` folder under `target/` holding the set in `models` as the FMU holds it.
fn resources_with(models: &Path) -> Result<PathBuf, String> {
    let resources = crate::root().join("target/bench-steps");
    let _ = std::fs::remove_dir_all(&resources);
    for (path, bytes) in crate::model_resources(models)? {
        let target = resources.join(&path);
        let written = if path.ends_with('/') {
            std::fs::create_dir_all(&target)
        } else {
            std::fs::write(&target, bytes)
        };
        written.map_err(|e| format!("{}: {e}", target.display()))?;
    }
    Ok(resources.join("resources"))
}

pub fn run(models: &Path, classifier_steps: Option<i32>) -> Result<(), String> {
    let steps = 20_000;
    let mut rows = Vec::new();

    let mut robots = instance::<RobotFormation>();
    let all_links = links();
    rows.push((
        "RobotFormation (4 robots, 26 link inputs set per step)",
        time(steps, |k| {
            for &(j, i) in &all_links {
                for axis in 0..2 {
                    let mut m = [0.0];
                    robots
                        .get_real(&[output_vr(j, if axis == 0 { "x_meas" } else { "y_meas" })], &mut m)
                        .unwrap();
                    robots.set_real(&[link_vr(j, i, axis)], &m).unwrap();
                }
            }
            robots.do_step(k as f64 * TS, TS).unwrap();
        }),
    ));

    let mut attack = instance::<AttackSource>();
    let y = vr::<AttackSource>("y");
    rows.push((
        "AttackSource (chirp)",
        time(steps, |k| {
            attack.set_real(&[y], &[0.1 * k as f64]).unwrap();
            attack.do_step(k as f64 * TS, TS).unwrap();
        }),
    ));

    let resources = InstantiateContext {
        resources: Some(resources_with(models)?),
    };
    let loads = 5;
    let load = time(loads, |_| {
        Instance::<FdiMitigation>::new(Logger::new(None, "bench", false), resources.clone()).unwrap();
    });
    // The first fmi2ExitInitializationMode with the stack builds the tract plans.
    let build_ms: Vec<f64> = (0..loads)
        .map(|_| {
            let mut m = Instance::<FdiMitigation>::new(Logger::new(None, "bench", false), resources.clone()).unwrap();
            m.setup_experiment(None, 0.0, None).unwrap();
            m.set_integer(&[vr::<FdiMitigation>("forecaster")], &[1]).unwrap();
            m.enter_initialization_mode();
            let t0 = Instant::now();
            m.exit_initialization_mode().unwrap();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let mut breakdown: Option<(Vec<u128>, Vec<StepKind>, Vec<Costs>)> = None;
    for (label, use_aux, stack) in [
        ("FdiMitigation, signal only (AR)", false, false),
        (
            "FdiMitigation, with aux_rate (ARX, drift and reckoning tests)",
            true,
            false,
        ),
        ("FdiMitigation, learned stack (Stage I + eq 3.13)", false, true),
    ] {
        let mut m = Instance::<FdiMitigation>::new(Logger::new(None, "bench", false), resources.clone()).unwrap();
        m.setup_experiment(None, 0.0, None).unwrap();
        m.set_boolean(&[vr::<FdiMitigation>("use_aux_rate")], &[use_aux])
            .unwrap();
        m.set_integer(&[vr::<FdiMitigation>("forecaster")], &[i32::from(stack)])
            .unwrap();
        if let Some(steps) = classifier_steps {
            m.set_integer(&[vr::<FdiMitigation>("classifier_steps")], &[steps])
                .map_err(|e| format!("classifier_steps = {steps}: {e:?}"))?;
        }
        m.enter_initialization_mode();
        m.exit_initialization_mode().unwrap();
        let (ym, aux) = (vr::<FdiMitigation>("y_measured"), vr::<FdiMitigation>("aux_rate"));
        let alarm = vr::<FdiMitigation>("alarm");
        let mut alarms = Vec::with_capacity(steps);
        let mut parts = Vec::with_capacity(steps);
        let _ = fdi_models::costs::take();
        // A robot at 0.48 m/s with the paper's chirp repeating every 15 s: nominal and alarm steps.
        let ns = durations(steps, |k| {
            let t = k as f64 * TS;
            let noise = 0.02 * ((k as f64 * 12.9898).sin() * 43758.5453).fract();
            m.set_real(&[ym, aux], &[40.0 - 0.48 * t + noise + chirp(t), -0.48])
                .unwrap();
            m.do_step(t, TS).unwrap();
            parts.push(fdi_models::costs::take());
            let mut a = [false];
            m.get_boolean(&[alarm], &mut a).unwrap();
            alarms.push(a[0]);
        });
        rows.push((label, Timing::of(&ns)));
        if stack {
            // Stage I's grid: a frame completes every M − L samples once M exist, an image
            // once c' frames do (the frames of the set's classifier).
            let text = std::fs::read_to_string(models.join("selection.json")).map_err(|e| e.to_string())?;
            let config = fdi_models::SelectionConfig::from_json(&text).map_err(|e| e.to_string())?;
            let spec = config.classifier(&config.classifier).ok_or("no classifier")?;
            let grid = fdi_pipeline::stage1::Stage1Config {
                frame_len: spec.frame_len,
                overlap: spec.overlap,
                channels: spec.channels,
                ..fdi_pipeline::stage1::Stage1Config::paper()
            };
            let (m_len, hop, span) = (grid.frame_len, grid.hop(), grid.image_span());
            let kinds: Vec<StepKind> = (0..steps)
                .map(|k| {
                    let samples = k + 1;
                    let classifies = samples >= span && (samples - m_len) % hop == 0;
                    let rises = alarms[k] && (k == 0 || !alarms[k - 1]);
                    match (classifies, rises) {
                        (false, false) => StepKind::Plain,
                        (true, false) => StepKind::Classifies,
                        (false, true) => StepKind::AlarmRises,
                        (true, true) => StepKind::ClassifiesAndAlarmRises,
                    }
                })
                .collect();
            breakdown = Some((ns, kinds, parts));
        }
    }

    println!(
        "Cost of one fmi2DoStep (one sample, T_s = 50 ms, inputs set before each step), {steps} steps each; learned models: {}, classifier_steps = {}\n",
        models.display(),
        classifier_steps.map_or_else(|| "the FMU's default".to_string(), |s| s.to_string())
    );
    println!("| FMU | mean [µs] | p99 [µs] | max [µs] |");
    println!("|---|---:|---:|---:|");
    for (label, t) in rows {
        println!("| {label} | {:.2} | {:.2} | {:.2} |", t.mean_us, t.p99_us, t.max_us);
    }
    if let Some((ns, kinds, parts)) = breakdown {
        println!("\nThe learned stack's steps by what they do (Stage I's frame grid; the alarm output), with the mean time in Stage I, the classifier and the base models' inferences (their count per step):\n");
        println!("| step | steps | mean [µs] | p99 [µs] | max [µs] | Stage I [µs] | classifier [µs] | forecasts [µs] (inferences) |");
        println!("|---|---:|---:|---:|---:|---:|---:|---:|");
        let mut present: Vec<StepKind> = kinds.clone();
        present.sort_unstable();
        present.dedup();
        for kind in present {
            let of_kind: Vec<u128> = ns
                .iter()
                .zip(&kinds)
                .filter(|(_, k)| **k == kind)
                .map(|(t, _)| *t)
                .collect();
            let t = Timing::of(&of_kind);
            let of_parts: Vec<&Costs> = parts
                .iter()
                .zip(&kinds)
                .filter(|(_, k)| **k == kind)
                .map(|(c, _)| c)
                .collect();
            let mean = |f: fn(&Costs) -> u64| of_parts.iter().map(|c| f(c) as f64).sum::<f64>() / of_parts.len() as f64;
            println!(
                "| {} | {} | {:.2} | {:.2} | {:.2} | {:.0} | {:.0} | {:.0} ({:.1}) |",
                kind.label(),
                of_kind.len(),
                t.mean_us,
                t.p99_us,
                t.max_us,
                mean(|c| c.stage1_ns) / 1e3,
                mean(|c| c.classifier_ns) / 1e3,
                mean(|c| c.forecast_ns) / 1e3,
                mean(|c| c.forecasts),
            );
        }
        let mut order: Vec<usize> = (0..ns.len()).collect();
        order.sort_unstable_by(|&a, &b| ns[b].cmp(&ns[a]));
        let worst: Vec<String> = order
            .iter()
            .take(5)
            .map(|&k| {
                let c = &parts[k];
                format!(
                    "step {k}: {:.0} µs, {} (Stage I {:.0} µs, classifier {:.0} µs, {} inferences {:.0} µs)",
                    ns[k] as f64 / 1e3,
                    kinds[k].label(),
                    c.stage1_ns as f64 / 1e3,
                    c.classifier_ns as f64 / 1e3,
                    c.forecasts,
                    c.forecast_ns as f64 / 1e3
                )
            })
            .collect();
        println!("\nThe five worst steps: {}", worst.join("; "));
    }
    println!(
        "\nfmi2Instantiate of FdiMitigation (model files read, sha256 checked), {loads} times: mean {:.1} ms, max {:.1} ms",
        load.mean_us / 1e3,
        load.max_us / 1e3
    );
    println!(
        "first fmi2ExitInitializationMode with the learned stack (tract parses and optimises), {loads} times: mean {:.1} ms, max {:.1} ms",
        build_ms.iter().sum::<f64>() / loads as f64,
        build_ms.iter().fold(0.0f64, |a, &b| a.max(b))
    );
    Ok(())
}
