//! `cargo xtask plant-data [--out DIR]`: operational training data from the project's own
//! FMUs (issue 11), for `python -m models.train … --data plant`.
//!
//! Trusted series: every robot's position sensor, x and y, recorded from the
//! RobotFormation model without attack, on
//! - random custom routes (`route` = 5: 3–7 legs of 4–15 m turning by up to 135°, leg
//!   speeds 0.3–1.2 m/s, dwells of 0–8 s, `route_accel` 0.3–1.0 m/s²), and
//! - the five presets of the campaign, at three speeds (route 0: `ref_speed` 0.4 / 0.7 /
//!   1.0 m/s; routes 1–4: `route_accel` 0.3 / 0.5 / 1.0 m/s²),
//!
//! each at sensor noise 0, 0.01, 0.02 and 0.05 m (random routes: one of them, drawn).
//! Parts: `train` (random routes 1–60, presets with noise seeds 101–102), `validation`
//! (routes 61–75, seed 103), `test` (routes 76–90, seed 104). The noise seeds differ from
//! the campaign's (1–3), the presets are the same routes.
//!
//! Attacked series with their ground truth (`attacked_*`): the campaign's 22 attacks at its
//! two timings on its three signal-only links, on presets 0–3 (the patrol left out for
//! size), noise 0.02 m, seed 104, unmitigated in closed loop: `y` (genuine), `y_attacked`,
//! `a` (injected).
//!
//! Files: `{part}_series.npy` (float64, all series of the part end to end),
//! `{part}_offsets.npy` (int64, start of each series and the total length), the same for
//! `attacked_{y,y_attacked,a}.npy` with `attacked_offsets.npy`, and `manifest.json` (one
//! entry per series: where it came from). Deterministic: the same files every run.

use std::path::Path;
use std::sync::OnceLock;

use fdi_campaign::cosim::{run, Setup, Trace, Value, STEP};
use fdi_campaign::matrix::{attacks, Case, Scope, ROUTES, TIMINGS};
use fdi_campaign::{attack_parameters, matrix};
use fdi_rng::Rng;
use fdi_tools::npy::write_npy;
use plant::robot_formation::{CUSTOM_WAYPOINTS, N};
use serde_json::{json, Value as Json};

const NOISE_LEVELS: [f64; 4] = [0.0, 0.01, 0.02, 0.05];
const START: [f64; 2] = [40.0, 45.0];

/// One plant run to record: its parameters, how long, and what to call it.
struct Run {
    part: &'static str,
    plant: Vec<(&'static str, Value)>,
    stop_time: f64,
    meta: Json,
}

/// `waypoint[k].{x,y,speed,dwell}` as 'static names (parameters live for the whole run).
fn waypoint_names() -> &'static [[&'static str; 4]] {
    static NAMES: OnceLock<Vec<[&'static str; 4]>> = OnceLock::new();
    NAMES.get_or_init(|| {
        (1..=CUSTOM_WAYPOINTS)
            .map(|k| ["x", "y", "speed", "dwell"].map(|f| &*Box::leak(format!("waypoint[{k}].{f}").into_boxed_str())))
            .collect()
    })
}

/// A random custom route (route 5) and a stop time that covers it with 10 s to spare.
fn random_route(id: u64, rng: &mut Rng) -> (Vec<(&'static str, Value)>, f64, Json) {
    let legs = rng.integer(3, 7).min(CUSTOM_WAYPOINTS);
    let accel = rng.uniform(0.3, 1.0);
    let mut p = vec![
        ("route", Value::Int(5)),
        ("waypoint_count", Value::Int(legs as i32)),
        ("route_accel", Value::Real(accel)),
    ];
    let (mut at, mut heading) = (START, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI));
    let mut time = 0.0;
    let mut points = Vec::new();
    for names in &waypoint_names()[..legs] {
        heading += rng.uniform(-0.75, 0.75) * std::f64::consts::PI;
        let length = rng.uniform(4.0, 15.0);
        let speed = rng.uniform(0.3, 1.2);
        let dwell = if rng.next_f64() < 0.5 {
            0.0
        } else {
            rng.uniform(2.0, 8.0)
        };
        at = [at[0] + length * heading.cos(), at[1] + length * heading.sin()];
        // The leg, braking and starting at the acceleration limit, and the dwell.
        time += length / speed + speed / accel + dwell;
        for (name, v) in names.iter().zip([at[0], at[1], speed, dwell]) {
            p.push((name, Value::Real(v)));
        }
        points.push(json!({"x": at[0], "y": at[1], "speed": speed, "dwell": dwell}));
    }
    let stop = ((time + 10.0) / STEP).ceil() * STEP;
    (
        p,
        stop,
        json!({"route": "random", "route_id": id, "route_accel": accel, "waypoints": points}),
    )
}

fn runs() -> Vec<Run> {
    let mut out = Vec::new();
    let parts: [(&str, std::ops::RangeInclusive<u64>, &[i32]); 3] = [
        ("train", 1..=60, &[101, 102]),
        ("validation", 61..=75, &[103]),
        ("test", 76..=90, &[104]),
    ];
    for (part, ids, seeds) in parts {
        for id in ids {
            let mut rng = Rng::new(fdi_rng::stream_seed(0x706c_616e_74, id));
            let (mut plant, stop_time, mut meta) = random_route(id, &mut rng);
            let noise = NOISE_LEVELS[rng.integer(0, NOISE_LEVELS.len() - 1)];
            let seed = 1000 + id as i32;
            plant.extend([("noise_std", Value::Real(noise)), ("seed", Value::Int(seed))]);
            meta["noise_std"] = json!(noise);
            meta["seed"] = json!(seed);
            out.push(Run {
                part,
                plant,
                stop_time,
                meta,
            });
        }
        for route in ROUTES {
            let variants: [(&'static str, f64); 3] = if route.preset == 0 {
                [("ref_speed", 0.4), ("ref_speed", 0.7), ("ref_speed", 1.0)]
            } else {
                [("route_accel", 0.3), ("route_accel", 0.5), ("route_accel", 1.0)]
            };
            for (name, value) in variants {
                for noise in NOISE_LEVELS {
                    for &seed in seeds {
                        let mut plant = vec![
                            ("route", Value::Int(route.preset)),
                            (name, Value::Real(value)),
                            ("noise_std", Value::Real(noise)),
                            ("seed", Value::Int(seed)),
                        ];
                        // Slower on the straight line: it needs longer to arrive.
                        let stop_time = if route.preset == 0 {
                            (route.duration * 0.7 / value).ceil()
                        } else {
                            route.duration
                        };
                        plant.push(("sample_period", Value::Real(STEP)));
                        let meta = json!({"route": route.name, "preset": route.preset, name: value,
                                          "noise_std": noise, "seed": seed});
                        out.push(Run {
                            part,
                            plant,
                            stop_time,
                            meta,
                        });
                    }
                }
            }
        }
    }
    for r in &mut out {
        if !r.plant.iter().any(|(n, _)| *n == "sample_period") {
            r.plant.push(("sample_period", Value::Real(STEP)));
        }
    }
    out
}

fn write(dir: &Path, name: &str, data: &[f64]) -> Result<(), String> {
    let path = dir.join(name);
    write_npy(&path, &[data.len()], data).map_err(|e| format!("{}: {e}", path.display()))
}

fn write_offsets(dir: &Path, name: &str, offsets: &[i64]) -> Result<(), String> {
    let path = dir.join(name);
    write_npy(&path, &[offsets.len()], offsets).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn main(out: &Path, threads: usize) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let start = std::time::Instant::now();
    let all = runs();
    let traces: Vec<Result<Trace, String>> =
        fdi_campaign::parallel(&all, threads, |r| run(&Setup::plant_only(r.plant.clone(), r.stop_time)));
    let mut entries = Vec::new();
    let mut counts = serde_json::Map::new();
    for part in ["train", "validation", "test"] {
        let (mut series, mut offsets) = (Vec::new(), Vec::new());
        for (r, t) in all.iter().zip(&traces).filter(|(r, _)| r.part == part) {
            let t = t.as_ref().map_err(|e| e.clone())?;
            for robot in 0..N {
                for axis in 0..2 {
                    offsets.push(series.len() as i64);
                    series.extend(t.meas.iter().map(|m| m[robot][axis]));
                    let mut meta = r.meta.clone();
                    meta["part"] = json!(part);
                    meta["robot"] = json!(robot + 1);
                    meta["axis"] = json!(["x", "y"][axis]);
                    meta["start"] = json!(*offsets.last().expect("pushed"));
                    meta["length"] = json!(t.meas.len());
                    entries.push(meta);
                }
            }
        }
        offsets.push(series.len() as i64);
        counts.insert(
            part.into(),
            json!({"series": offsets.len() - 1, "samples": series.len()}),
        );
        write(out, &format!("{part}_series.npy"), &series)?;
        write_offsets(out, &format!("{part}_offsets.npy"), &offsets)?;
    }
    // Attacked series with ground truth: closed loop, unmitigated.
    let cases: Vec<Case> = matrix::cases(Scope::Full)
        .into_iter()
        .filter(|c| c.route.preset <= 3 && c.seed == matrix::SEEDS[0] && !c.link.use_aux)
        .map(|c| Case { seed: 104, ..c })
        .collect();
    debug_assert_eq!(cases.len(), 4 * 3 * attacks().len() * TIMINGS.len());
    let attacked: Vec<Result<Trace, String>> = fdi_campaign::parallel(&cases, threads, |c| {
        run(&Setup {
            plant: fdi_campaign::plant_parameters(&c.route, c.seed, matrix::NOISE_STD),
            link: c.link.link,
            attack: vec![attack_parameters(c)],
            mitigation: None,
            models: None,
            stop_time: c.route.duration,
            noise_free: false,
            relative: false,
        })
    });
    let (mut y, mut ya, mut a, mut offsets, mut att_entries) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (c, t) in cases.iter().zip(&attacked) {
        let t = t.as_ref().map_err(|e| e.clone())?;
        offsets.push(y.len() as i64);
        att_entries.push(
            json!({"route": c.route.name, "preset": c.route.preset, "link": c.link.name,
            "attack": c.attack.name, "class": format!("{:?}", c.attack.class), "timing": c.timing.name(),
            "t_start": c.t_start(), "t_stop": c.t_stop().min(c.route.duration), "noise_std": matrix::NOISE_STD,
            "seed": c.seed, "start": y.len(), "length": t.y.len()}),
        );
        y.extend(&t.y);
        ya.extend(&t.y_attacked);
        a.extend(&t.a);
    }
    offsets.push(y.len() as i64);
    write(out, "attacked_y.npy", &y)?;
    write(out, "attacked_y_attacked.npy", &ya)?;
    write(out, "attacked_a.npy", &a)?;
    write_offsets(out, "attacked_offsets.npy", &offsets)?;
    counts.insert("attacked".into(), json!({"series": cases.len(), "samples": y.len()}));
    let manifest = json!({
        "generator": "cargo xtask plant-data",
        "sample_period": STEP,
        "noise_levels": NOISE_LEVELS,
        "counts": counts,
        "series": entries,
        "attacked": att_entries,
    });
    let path = out.join("manifest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&manifest).expect("json"))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    println!(
        "plant data: {} in {:.1} s on {threads} threads; wrote {}",
        serde_json::to_string(&manifest["counts"]).expect("json"),
        start.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_are_disjoint_and_the_runs_deterministic() {
        let (a, b) = (runs(), runs());
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!((x.part, &x.plant, x.stop_time), (y.part, &y.plant, y.stop_time));
        }
        // 60 + 15 + 15 random routes; 5 presets x 3 speeds x 4 noise levels x (2 + 1 + 1) seeds.
        let count = |p: &str| a.iter().filter(|r| r.part == p).count();
        assert_eq!(
            (count("train"), count("validation"), count("test")),
            (60 + 120, 15 + 60, 15 + 60)
        );
        // No random route and no noise seed of one part appears in another.
        let ids = |p: &str, field: &str| -> std::collections::BTreeSet<i64> {
            a.iter()
                .filter(|r| r.part == p)
                .filter_map(|r| r.meta[field].as_i64())
                .collect()
        };
        for field in ["route_id", "seed"] {
            let (tr, va, te) = (ids("train", field), ids("validation", field), ids("test", field));
            assert!(
                tr.is_disjoint(&va) && tr.is_disjoint(&te) && va.is_disjoint(&te),
                "{field} shared"
            );
        }
    }

    #[test]
    fn a_random_route_is_driven_to_its_end_within_its_stop_time() {
        for id in [1, 7, 61, 90] {
            let mut rng = Rng::new(fdi_rng::stream_seed(0x706c_616e_74, id));
            let (mut plant, stop, meta) = random_route(id, &mut rng);
            plant.push(("sample_period", Value::Real(STEP)));
            let t = run(&Setup::plant_only(plant, stop)).unwrap();
            let last = meta["waypoints"].as_array().unwrap().last().unwrap().clone();
            let end = t.pose.last().unwrap()[0];
            let miss = (end[0] - last["x"].as_f64().unwrap()).hypot(end[1] - last["y"].as_f64().unwrap());
            assert!(
                miss < 0.5,
                "route {id}: the leader ends {miss} m from its last waypoint"
            );
            assert!(t.meas.iter().flatten().flatten().all(|v| v.is_finite()));
        }
    }
}
