//! The leader's routes (parameter `route`): presets 1–4 driven through the safe FMI trait
//! with the links wired directly and no sensor noise.

mod common;

use common::{start, NoLog};
use fmi_export::{Experiment, FmuModel, InstantiateContext, Variable};
use plant::robot_formation::{link_vr, links, output_vr, LeaderReference, N};
use plant::RobotFormation;

const TS: f64 = 0.05;
/// Default `route_accel` (m/s²).
const ACCEL: f64 = 0.5;

fn vr_of(name: &str) -> u32 {
    RobotFormation::variables()
        .iter()
        .find(|v: &&Variable| v.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

fn with_route(route: i32) -> RobotFormation {
    start::<RobotFormation>(|m| m.set_integer(vr_of("route"), route).unwrap())
}

/// What one control sample sees: the leader's reference (for the coming sample) and the
/// leader's true position and speed.
#[derive(Clone, Copy, Debug)]
struct Sample {
    reference: LeaderReference,
    leader: [f64; 2],
    leader_speed: f64,
}

/// The state at sample `m.k`, then one step with every link wired to the sensor outputs.
fn step(m: &mut RobotFormation, k: usize) -> Sample {
    let s = Sample {
        reference: m.leader_reference_now(),
        leader: [m.get_real(output_vr(0, "x")), m.get_real(output_vr(0, "y"))],
        leader_speed: m
            .get_real(output_vr(0, "vx_odom"))
            .hypot(m.get_real(output_vr(0, "vy_odom"))),
    };
    for (j, i) in links() {
        for axis in 0..2 {
            let meas = m.get_real(output_vr(j, if axis == 0 { "x_meas" } else { "y_meas" }));
            m.set_real(link_vr(j, i, axis), meas).unwrap();
        }
    }
    m.do_step(k as f64 * TS, TS, &NoLog).unwrap();
    s
}

fn run(m: &mut RobotFormation, seconds: f64) -> Vec<Sample> {
    (0..=(seconds / TS).round() as usize).map(|k| step(m, k)).collect()
}

fn speed(s: &Sample) -> f64 {
    s.reference.velocity[0].hypot(s.reference.velocity[1])
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Checks the common promises of routes 1–5 and returns the time the reference stops at
/// the last waypoint.
fn check_route(name: &str, m: &RobotFormation, path: &[Sample]) -> f64 {
    let wps = m.route().to_vec();
    let last = wps.last().unwrap().position;
    // Starts from rest, heading along the first leg.
    assert_eq!(speed(&path[0]), 0.0, "{name}: starts from rest");
    for (k, w) in path.windows(2).enumerate() {
        let (a, b) = (speed(&w[0]), speed(&w[1]));
        let leg_speed = wps[w[1].reference.leg + 1].speed;
        assert!(
            b <= leg_speed + 1e-9,
            "{name}: sample {}: speed {b} above the leg's {leg_speed}",
            k + 1
        );
        assert!(
            (b - a).abs() <= ACCEL * TS + 1e-9,
            "{name}: sample {}: speed {a} -> {b} exceeds the acceleration limit",
            k + 1
        );
    }
    // Every dwell: the reference stands still at the waypoint for the dwell time, and the
    // leader has (nearly) stopped by its end. On every lap but the last the last waypoint
    // has its dwell too.
    let laps = m.laps();
    let dwells = (0..laps).flat_map(|lap| {
        let end = if lap + 1 < laps { wps.len() } else { wps.len() - 1 };
        (1..end).map(move |j| (lap, j))
    });
    for (lap, j) in dwells {
        let w = wps[j];
        if w.dwell == 0.0 {
            continue;
        }
        let still: Vec<usize> = (0..path.len())
            .filter(|&k| {
                let r = path[k].reference;
                r.lap == lap && r.leg + 1 == j && dist(r.position, w.position) < 1e-9 && speed(&path[k]) == 0.0
            })
            .collect();
        assert!(!still.is_empty(), "{name}: never rests at waypoint {j}");
        let (first, end) = (still[0], *still.last().unwrap());
        assert_eq!(end - first + 1, still.len(), "{name}: one dwell at waypoint {j}");
        assert!(
            ((still.len() as f64) * TS - w.dwell).abs() <= TS + 1e-9,
            "{name}: dwell at waypoint {j} lasts {} s, not {} s",
            still.len() as f64 * TS,
            w.dwell
        );
        assert!(
            still
                .iter()
                .all(|&k| path[k].reference.position == path[first].reference.position),
            "{name}: the reference moves during the dwell at waypoint {j}"
        );
        // The sample before the dwell was slow enough to land exactly: within one sample.
        assert!(
            speed(&path[first - 1]) <= ACCEL * TS + 1e-9,
            "{name}: lands at waypoint {j} at speed"
        );
        let v_end = path[end].leader_speed;
        assert!(
            v_end < 0.05,
            "{name}: leader still at {v_end} m/s at the end of the dwell at {j}"
        );
    }
    let stop = (0..path.len())
        .find(|&k| {
            let r = path[k].reference;
            r.lap + 1 == laps && r.leg + 2 == wps.len() && dist(r.position, last) < 1e-9 && speed(&path[k]) == 0.0
        })
        .unwrap_or_else(|| panic!("{name}: the reference never stops at the last waypoint"));
    assert!(path[stop..]
        .iter()
        .all(|s| speed(s) == 0.0 && dist(s.reference.position, last) < 1e-9));
    stop as f64 * TS
}

/// The default start (start_x, start_y).
const START: [f64; 2] = [40.0, 45.0];

/// Runs preset `route` for its documented `duration` + 15 s, checks the common promises,
/// that it ends at `last` (relative to the start) after `duration` (± 0.5 s), that the
/// robots start heading along the first leg and that the leader ends within 0.3 m of the
/// last waypoint.
fn check_preset(route: i32, last: [f64; 2], duration: f64) -> (RobotFormation, Vec<Sample>) {
    let name = format!("route {route}");
    let mut m = with_route(route);
    let wps = m.route().to_vec();
    let (a, b) = (wps[0].position, wps[1].position);
    let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
    for i in 0..N {
        assert_eq!(
            m.get_real(output_vr(i, "theta")),
            heading,
            "{name}: robot {i} heads along the first leg"
        );
    }
    let end = wps.last().unwrap().position;
    assert_eq!(end, [START[0] + last[0], START[1] + last[1]], "{name}: last waypoint");
    let path = run(&mut m, duration + 15.0);
    let t_stop = check_route(&name, &m, &path);
    assert!(
        (t_stop - duration).abs() <= 0.5,
        "{name}: stops after {t_stop} s, documented {duration} s"
    );
    let off = dist(path.last().unwrap().leader, end);
    assert!(off < 0.3, "{name}: the leader ends {off} m from the last waypoint");
    (m, path)
}

#[test]
fn stop_and_dwell_rests_at_every_intermediate_waypoint() {
    let (m, _) = check_preset(1, [-26.0, -19.0], 93.8);
    let dwells: Vec<f64> = m.route().iter().map(|w| w.dwell).collect();
    assert_eq!(dwells, [0.0, 8.0, 6.0, 10.0, 0.0]);
}

#[test]
fn turns_are_taken_at_speed() {
    let (m, path) = check_preset(2, [-35.0, -11.0], 73.4);
    assert!(m.route().iter().all(|w| w.dwell == 0.0));
    // Below 0.7 m/s only while speeding up at the start and braking at the end.
    let ramp = (0.7 / (ACCEL * TS)).ceil() as usize + 1;
    let t_stop = check_route("route 2", &m, &path);
    let slow = path[..=(t_stop / TS).round() as usize]
        .iter()
        .filter(|s| speed(s) < 0.7 - 1e-9)
        .count();
    assert!(slow <= 2 * ramp, "{slow} slow samples: the corners are taken at speed");
    // Turns of 90° left, 45° right, 90° right, 45° left.
    let w: Vec<[f64; 2]> = m.route().iter().map(|w| w.position).collect();
    let turns: Vec<f64> = (1..w.len() - 1)
        .map(|j| {
            let h = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
            let d = (h(w[j], w[j + 1]) - h(w[j - 1], w[j])).to_degrees();
            ((d + 540.0) % 360.0 - 180.0).round()
        })
        .collect();
    assert_eq!(turns, [90.0, -45.0, -90.0, 45.0]);
}

#[test]
fn speed_changes_reach_every_leg_speed() {
    let (m, path) = check_preset(3, [-52.0, 0.0], 77.7);
    let wps = m.route();
    for leg in 0..wps.len() - 1 {
        let top = path
            .iter()
            .filter(|s| s.reference.leg == leg)
            .map(speed)
            .fold(0.0, f64::max);
        assert!((top - wps[leg + 1].speed).abs() < 1e-9, "leg {leg} tops at {top}");
    }
    let speeds: Vec<f64> = wps[1..].iter().map(|w| w.speed).collect();
    assert_eq!(speeds, [0.3, 0.7, 1.2, 0.5]);
    // Well below the wheel limit (wheel_radius · wheel_speed_max = 2 m/s).
    assert!(path.iter().all(|s| s.leader_speed < 1.5));
}

#[test]
fn patrol_lasts_more_than_ten_minutes() {
    let (m, path) = check_preset(4, [0.0, 0.0], 635.2);
    assert_eq!(
        m.route().len(),
        1 + 4,
        "one lap of the rectangle, run patrol_laps = 7 times"
    );
    let moving = |from: f64, to: f64| {
        path[(from / TS) as usize..(to / TS) as usize]
            .iter()
            .any(|s| speed(s) > 0.0)
    };
    assert!(moving(590.0, 600.0), "still moving at 590 s");
    assert!(moving(620.0, 630.0));
}

#[test]
fn patrol_laps_sets_the_laps_and_the_reference_stops_after_the_last() {
    let vr = vr_of("patrol_laps");
    let mut m = start::<RobotFormation>(|m| {
        m.set_integer(vr_of("route"), 4).unwrap();
        m.set_integer(vr, 2).unwrap();
    });
    assert_eq!((m.laps(), m.get_integer(vr)), (2, 2));
    let path = run(&mut m, 200.0);
    let stop = check_route("patrol, 2 laps", &m, &path);
    // 7 laps take 635.2 s: 5 s of dwell and 90.7 s of driving each, but the last's dwell.
    assert!(
        (stop - (635.2 + 5.0) * 2.0 / 7.0 + 5.0).abs() < 0.5,
        "stops at {stop} s"
    );
    assert_eq!(path.iter().map(|s| s.reference.lap).max(), Some(1));
    for bad in [0, -1, 100_001] {
        assert!(m.set_integer(vr, bad).is_err(), "patrol_laps = {bad} refused");
    }
}

fn outputs(m: &RobotFormation) -> Vec<u64> {
    let fields = [
        "x", "y", "theta", "x_meas", "y_meas", "vx_odom", "vy_odom", "ref_x", "ref_y",
    ];
    (0..N)
        .flat_map(|r| fields.map(|f| m.get_real(output_vr(r, f)).to_bits()))
        .collect()
}

#[test]
fn default_route_is_bit_identical_to_the_paper_path() {
    // FNV-1a over the bits of all 36 outputs after each of the first 300 and 2000 samples
    // with the default parameters (route 0), links wired to the sensor outputs: the values
    // printed by the same loop run on the code before routes were added (commit 1b8415e).
    let mut m = start::<RobotFormation>(|_| {});
    let mut h: u64 = 0xcbf29ce484222325;
    for k in 0..2000 {
        if k == 300 {
            assert_eq!(h, 0x5978c988a581395d, "t = 15 s");
        }
        let r = m.leader_reference_now();
        // The closed form of route 0: from the start towards (4, 7) at 0.7 m/s.
        let (d, len) = ([-36.0, -38.0], 36f64.hypot(38.0));
        let s = (0.7 * k as f64 * TS).min(len);
        for axis in 0..2 {
            assert!((r.position[axis] - (START[axis] + s * d[axis] / len)).abs() < 1e-9);
        }
        step(&mut m, k);
        for x in outputs(&m) {
            h = (h ^ x).wrapping_mul(0x100000001b3);
        }
    }
    assert_eq!(h, 0xf1d4a5af4b699d75, "t = 100 s");
}

#[test]
fn save_and_load_in_a_dwell_continue_bit_identically() {
    let mut m = with_route(1);
    let mut k = 0;
    while !(k > 0 && m.leader_reference_now().velocity == [0.0; 2]) {
        step(&mut m, k);
        k += 1;
    }
    for _ in 0..80 {
        step(&mut m, k);
        k += 1;
    }
    // 4 s into the 8 s dwell at waypoint 1.
    assert_eq!(m.leader_reference_now().leg, 0);
    // A fresh model with the same parameters takes the dynamic state (the FMU layer restores
    // the parameters, the route among them, through the setters first).
    let mut copy = with_route(1);
    copy.restore(m.dynamic().unwrap()).unwrap();
    assert_eq!(copy.route(), m.route());
    for k in k..k + 600 {
        let (a, b) = (step(&mut m, k), step(&mut copy, k));
        assert_eq!(a.reference, b.reference, "sample {k}");
        assert_eq!(outputs(&m), outputs(&copy), "sample {k}");
    }
    // It left the dwell and moved on.
    assert!(m.leader_reference_now().leg >= 1);
}

#[test]
fn custom_waypoints_reproduce_a_preset() {
    let preset = [
        [-12.0, 0.0, 0.7, 8.0],
        [-12.0, -10.0, 0.7, 6.0],
        [-26.0, -10.0, 0.7, 10.0],
        [-26.0, -19.0, 0.7, 0.0],
    ];
    let mut custom = start::<RobotFormation>(|m| {
        m.set_integer(vr_of("route"), 5).unwrap();
        m.set_integer(vr_of("waypoint_count"), 4).unwrap();
        for (k, w) in preset.iter().enumerate() {
            let v = [START[0] + w[0], START[1] + w[1], w[2], w[3]];
            for (f, field) in ["x", "y", "speed", "dwell"].iter().enumerate() {
                let r = vr_of(&format!("waypoint[{}].{field}", k + 1));
                m.set_real(r, v[f]).unwrap();
                assert_eq!(m.get_real(r), v[f]);
            }
        }
    });
    assert_eq!(custom.get_integer(vr_of("route")), 5);
    assert_eq!(custom.get_integer(vr_of("waypoint_count")), 4);
    let mut dwell = with_route(1);
    assert_eq!(custom.route(), dwell.route());
    for k in 0..2200 {
        step(&mut custom, k);
        step(&mut dwell, k);
        assert_eq!(outputs(&custom), outputs(&dwell), "sample {k}");
    }
}

#[test]
fn route_parameters_are_checked() {
    let mut m = RobotFormation::new(&InstantiateContext::default()).unwrap();
    assert!(m.set_integer(vr_of("route"), 6).is_err());
    assert!(m.set_integer(vr_of("route"), -1).is_err());
    assert!(m.set_integer(vr_of("waypoint_count"), 0).is_err());
    assert!(m.set_integer(vr_of("waypoint_count"), 9).is_err());
    assert!(m.set_real(vr_of("route_accel"), 0.0).is_err());
    m.set_integer(vr_of("route"), 5).unwrap();
    m.set_real(vr_of("waypoint[1].speed"), 0.0).unwrap();
    let exp = Experiment {
        start_time: 0.0,
        stop_time: None,
        tolerance: None,
    };
    assert!(
        m.exit_initialization_mode(&exp).is_err(),
        "a custom leg needs a speed > 0"
    );
    // The default custom route: one waypoint at the default destination.
    let m = with_route(5);
    assert_eq!(m.route().len(), 2);
    assert_eq!(m.route()[1].position, [4.0, 7.0]);
}
