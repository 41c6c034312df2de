//! Every alarm episode of a working day without attack, on one link and seed: when it
//! starts (and where in the patrol's lap), how long it lasts, and the largest correction
//! in it.
//!
//! `cargo run --release -p fdi-campaign --example day_alarms -- [LINK 0-3] [SEED] [HOURS] [NAME=VALUE ...]`
//! (default: link 0, the leader's sensor with odometry; seed 1; 8 h; FdiMitigation
//! parameters after those, RobotFormation's as `plant.NAME=VALUE`, e.g. `plant.noise_std=0.001`).

use fdi_campaign::cosim::{run, Setup, Value, STEP};
use fdi_campaign::day::{day_plant, LAP};
use fdi_campaign::matrix::LINKS;
use fdi_campaign::mitigation_parameters;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let link = LINKS[args.first().map_or(0, |a| a.parse().expect("a link index 0-3"))];
    let seed: i32 = args.get(1).map_or(1, |a| a.parse().expect("a seed"));
    let hours: f64 = args.get(2).map_or(8.0, |a| a.parse().expect("hours"));
    let mut mitigation = mitigation_parameters(&link);
    let mut plant = day_plant(seed, hours, fdi_campaign::matrix::NOISE_STD);
    for kv in args.iter().skip(3) {
        let (name, value) = kv.split_once('=').expect("NAME=VALUE");
        let value = value
            .parse::<i32>()
            .map(Value::Int)
            .unwrap_or_else(|_| Value::Real(value.parse().expect("a number")));
        match name.strip_prefix("plant.") {
            Some(name) => plant.push((Box::leak(name.to_string().into_boxed_str()), value)),
            None => mitigation.push((Box::leak(name.to_string().into_boxed_str()), value)),
        }
    }
    let setup = Setup {
        link: link.link,
        mitigation: Some(mitigation),
        ..Setup::plant_only(plant, hours * 3600.0)
    };
    let t = run(&setup).expect("the day runs");
    println!("{} seed {seed}, {hours} h: alarm episodes without attack", link.name);
    println!("| start [s] | in lap [s] | length [s] | largest correction [m] |\n|---:|---:|---:|---:|");
    let mut k = 0;
    let mut lengths = Vec::new();
    while k < t.alarm.len() {
        if !t.alarm[k] {
            k += 1;
            continue;
        }
        let start = k;
        while k < t.alarm.len() && t.alarm[k] {
            k += 1;
        }
        let worst = (start..k)
            .map(|i| (t.y_corrected[i] - t.y[i]).abs())
            .fold(0.0, f64::max);
        let t0 = start as f64 * STEP;
        println!(
            "| {t0:.2} | {:.2} | {:.2} | {worst:.3} |",
            t0 % LAP,
            (k - start) as f64 * STEP
        );
        lengths.push((k - start) as f64 * STEP);
    }
    lengths.sort_by(f64::total_cmp);
    println!(
        "{} episodes; lengths: median {:.2} s, longest {:.2} s",
        lengths.len(),
        lengths.get(lengths.len() / 2).copied().unwrap_or(0.0),
        lengths.last().copied().unwrap_or(0.0)
    );
}
