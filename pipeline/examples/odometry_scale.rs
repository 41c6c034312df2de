//! With the rate, what an odometry with a scale error does to the mitigation without any
//! attack: a robot on one axis drives 10 minutes of legs of 20 s (0.7, 0, −0.5, 0.3, 0,
//! 0.6 m/s), its position measured with 0.02 m noise, the rate reported as `scale` times
//! the true one. Prints, per scale and noise seed, the alarm samples, the false-alarm
//! episodes and the largest |output − measurement|.
//!
//! `cargo run --release -p fdi-pipeline --example odometry_scale [-- MAX_DEAD_RECKONING_S
//! [RATE_TOLERANCE]]` (the bound on an alarm with the rate, as the FMU's
//! `max_dead_reckoning`, default 0 = unbounded; the rate's check, as the FMU's
//! `rate_tolerance`, default 0.005, 0 = off: both the FMU's defaults).

use fdi_pipeline::estimator::{ArConfig, Mitigator, MitigatorConfig};
use fdi_rng::Rng;

const TS: f64 = 0.05;
const SAMPLES: usize = 12_000;
const LEGS: [f64; 6] = [0.7, 0.0, -0.5, 0.3, 0.0, 0.6];

/// (alarm samples, episodes, largest |output − measurement|).
fn run(scale: f64, seed: u64, max_alarm_aux: usize, rate_tolerance: f64) -> (usize, usize, f64) {
    let defaults = MitigatorConfig::default();
    let ar = ArConfig {
        use_aux: true,
        rate_gain: TS,
        ..defaults.ar
    };
    let cfg = MitigatorConfig {
        ar,
        max_alarm_aux,
        rate_tolerance,
        ..defaults
    };
    let mut m = Mitigator::new(cfg).expect("the defaults are valid");
    let mut noise = Rng::new(seed);
    let (mut x, mut alarms, mut episodes, mut last, mut worst) = (0.0, 0, 0, false, 0.0f64);
    for k in 0..SAMPLES {
        let v = LEGS[(k as f64 * TS / 20.0) as usize % LEGS.len()];
        x += v * TS;
        let y = x + 0.02 * noise.normal();
        let e = m.step(y, scale * v);
        if e.alarm {
            alarms += 1;
            episodes += usize::from(!last);
        }
        last = e.alarm;
        worst = worst.max((e.output - y).abs());
    }
    (alarms, episodes, worst)
}

fn main() {
    let bound: f64 = std::env::args()
        .nth(1)
        .map_or(Ok(0.0), |a| a.parse())
        .expect("MAX_DEAD_RECKONING_S is a number of seconds");
    let max_alarm_aux = (bound / TS).round() as usize;
    let tolerance: f64 = std::env::args()
        .nth(2)
        .map_or(Ok(MitigatorConfig::default().rate_tolerance), |a| a.parse())
        .expect("RATE_TOLERANCE is a number");
    println!("max_dead_reckoning = {bound} s, rate_tolerance = {tolerance}\n");
    println!(
        "| odometry scale | seed | alarm samples (of {SAMPLES}) | episodes | largest |output − measurement| [m] |"
    );
    println!("|---:|---:|---:|---:|---:|");
    for scale in [1.0, 0.99, 0.98, 0.95, 0.9, 1.02, 1.05, 1.1] {
        for seed in 1..=3 {
            let (alarms, episodes, worst) = run(scale, seed, max_alarm_aux, tolerance);
            println!("| {scale:.2} | {seed} | {alarms} | {episodes} | {worst:.3} |");
        }
    }
}
