//! Where one attacked run's harm comes from: the attacked robot's path mitigated and
//! unmitigated against its no-attack twin, and how much the unmitigated run's largest
//! deviation moves when its measurement is nudged for one sample.
//!
//! `cargo run --release -p fdi-campaign --example harm_anatomy -- N [--held-out | --drawn-routes] [--rule-before] [--wheel-limit-alone] [NUDGE_M] [EVERY_S]`
//! runs case N of the full (or held-out, or drawn routes') matrix (the rows of `out/campaign/attacked.csv`)
//! at the defaults, or with `--rule-before` as the campaign's `--set follow_at_plant_pace=false
//! --set max_mitigation=2` (the envelope judging the measurement itself, for 2 s), and with
//! `--wheel-limit-alone` as its `--plant-set limit_desired_speed=false` (the plant's default
//! before the desired speed was limited; the twin keeps the default),
//! and prints, every second from the attack's start, the deviation from the twin (x, y)
//! of both runs and the status of the mitigation; then the unmitigated run again with a
//! one-sample bias of ±NUDGE_M (default 0.001 m) added after the attack at every EVERY_S
//! seconds (default 0.5 s) of the attack's first 60 s, and the spread of its largest
//! deviation over those runs.

use fdi_campaign::cosim::{deviation, run, Setup, Trace, Value, STEP};
use fdi_campaign::matrix::{cases, Scope};
use fdi_campaign::{attacked_setups, twin_setup, Options};

fn largest(t: &Trace, twin: &Trace, robot: usize) -> (f64, usize) {
    deviation(t, twin, robot)
        .into_iter()
        .enumerate()
        .fold((0.0, 0), |(m, at), (k, d)| if d > m { (d, k) } else { (m, at) })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let held_out = args.iter().any(|a| a == "--held-out");
    let drawn = args.iter().any(|a| a == "--drawn-routes");
    let rule_before = args.iter().any(|a| a == "--rule-before");
    let wheel_limit_alone = args.iter().any(|a| a == "--wheel-limit-alone");
    let rest: Vec<&String> = args
        .iter()
        .filter(|a| !["--held-out", "--drawn-routes", "--rule-before", "--wheel-limit-alone"].contains(&a.as_str()))
        .collect();
    let n: usize = rest.first().expect("a case number").parse().expect("a case number");
    let nudge: f64 = rest.get(1).map_or(0.001, |a| a.parse().expect("a nudge in m"));
    let every: f64 = rest.get(2).map_or(0.5, |a| a.parse().expect("seconds between nudges"));
    let scope = match (held_out, drawn) {
        (true, true) => Scope::DrawnHeldOut,
        (true, false) => Scope::HeldOut,
        (false, true) => Scope::DrawnRoutes,
        (false, false) => Scope::Full,
    };
    let case = cases(scope).into_iter().nth(n).expect("a case of the matrix");
    let robot = case.link.link.attacked_robot();
    let twin = run(&twin_setup(&case.route, case.seed, fdi_campaign::matrix::NOISE_STD)).expect("the twin");
    let mitigation = if rule_before {
        vec![
            ("follow_at_plant_pace", Value::Bool(false)),
            ("max_mitigation", Value::Real(2.0)),
        ]
    } else {
        Vec::new()
    };
    let plant = if wheel_limit_alone {
        vec![("limit_desired_speed", Value::Bool(false))]
    } else {
        Vec::new()
    };
    let options = Options {
        mitigation,
        plant,
        ..Options::default()
    };
    let (mitigated, unmitigated) = attacked_setups(&case, &options);
    let (m, u) = (
        run(&mitigated).expect("mitigated"),
        run(&unmitigated).expect("unmitigated"),
    );
    println!(
        "{} / {} / {} / {} / seed {}",
        case.route.name,
        case.link.name,
        case.attack.name,
        case.timing.name(),
        case.seed
    );
    let ((dm, km), (du, ku)) = (largest(&m, &twin, robot), largest(&u, &twin, robot));
    println!(
        "largest deviation: mitigated {dm:.4} m at {:.2} s, unmitigated {du:.4} m at {:.2} s, harm {:.4} m",
        km as f64 * STEP,
        ku as f64 * STEP,
        dm - du
    );
    println!("| t [s] | status | mitigated − twin (x, y) [m] | unmitigated − twin (x, y) [m] |\n|---:|---:|---:|---:|");
    let off = |t: &Trace, k: usize| {
        let (p, q) = (t.pose[k][robot], twin.pose[k][robot]);
        format!("{:+.3}, {:+.3}", p[0] - q[0], p[1] - q[1])
    };
    let first = (case.t_start() / STEP).round() as usize;
    let last = ((case.t_stop().min(case.route.duration) + 5.0) / STEP).round() as usize;
    for k in (first..last.min(m.pose.len())).step_by((1.0 / STEP).round() as usize) {
        println!(
            "| {:.0} | {} | {} | {} |",
            k as f64 * STEP,
            m.status[k],
            off(&m, k),
            off(&u, k)
        );
    }
    let t_end = case.t_stop().min(case.t_start() + 60.0).min(case.route.duration - STEP);
    let mut nudged = Vec::new();
    let mut t = case.t_start();
    while t < t_end {
        for sign in [1.0, -1.0] {
            let mut setup: Setup = unmitigated.clone();
            setup.attack.push(vec![
                ("kind", Value::Int(1)),
                ("amplitude", Value::Real(sign * nudge)),
                ("sample_period", Value::Real(STEP)),
                ("t_start", Value::Real(t - STEP / 2.0)),
                ("t_stop", Value::Real(t + STEP / 2.0)),
            ]);
            nudged.push(largest(&run(&setup).expect("nudged"), &twin, robot).0);
        }
        t += every;
    }
    let lo = nudged.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = nudged.iter().copied().fold(0.0, f64::max);
    println!(
        "unmitigated, nudged by ±{:.1} mm for one sample ({} runs): largest deviation {lo:.4} to {hi:.4} m",
        nudge * 1e3,
        nudged.len()
    );
}
