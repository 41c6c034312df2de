//! Routes drawn at random, the same ones in every run: the campaign on geometry that no
//! default was chosen on ([`Scope::DrawnRoutes`](crate::matrix::Scope::DrawnRoutes)).
//! Each is RobotFormation's custom route (`route` = 5): 4–8 legs of 3–15 m at 0.3–1.5 m/s,
//! turns of up to 150° either way at every waypoint, and a dwell of 2–10 s at 40 % of them.
//! Its length and its maneuver instant come from the leader's reference on the plant
//! itself, not from a formula of the route's own.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::sync::{Mutex, OnceLock};

use fdi_rng::{stream_seed, Rng};
use plant::robot_formation::CUSTOM_WAYPOINTS;

use crate::cosim::{leader_references, Value, STEP};
use crate::matrix::{Route, NOISE_STD};

/// How many routes are drawn.
pub const COUNT: usize = 8;
/// The draw's seed: route k comes from stream k of it.
const SEED: u64 = 20_261_224;
/// The held-out draw's seed ([`Scope::DrawnHeldOut`](crate::matrix::Scope::DrawnHeldOut)):
/// routes no setting was chosen on, drawn as the others are.
const HELD_OUT_SEED: u64 = 777;
/// Further draws ([`Scope::FurtherDraw`](crate::matrix::Scope::FurtherDraw)): draw K ≥ 3
/// comes from stream K of this seed, its routes drawn as the others are. No setting was
/// chosen on any of them.
const FURTHER_SEED: u64 = 4_224;
/// The first further draw's number (1 and 2 are the drawn routes and the held-out draw).
pub const FIRST_FURTHER: u32 = 3;
/// Where every drawn route starts (`start_x`, `start_y`, set explicitly; RobotFormation's
/// defaults, where the followers' formation starts around).
pub const START: [f64; 2] = [40.0, 45.0];
/// The drawn routes of the test suite's subset ([`Scope::DrawnSmoke`](crate::matrix::Scope::DrawnSmoke)):
/// drawn 5 and drawn 8, whose first legs (1.16 and 1.44 m/s) the robots still speed up on at 3 s.
pub const SMOKE: [usize; 2] = [4, 7];
const NAMES: [&str; COUNT] = [
    "drawn 1", "drawn 2", "drawn 3", "drawn 4", "drawn 5", "drawn 6", "drawn 7", "drawn 8",
];
const HELD_OUT_NAMES: [&str; COUNT] = [
    "redrawn 1",
    "redrawn 2",
    "redrawn 3",
    "redrawn 4",
    "redrawn 5",
    "redrawn 6",
    "redrawn 7",
    "redrawn 8",
];

/// Legs per route (at most the custom route's waypoints), a leg's length [m] and speed
/// [m/s], the largest turn at a waypoint [rad], the share of waypoints with a dwell (the
/// last one's is ignored) and its length [s].
const LEGS: (usize, usize) = (4, 8);
const LENGTH: (f64, f64) = (3.0, 15.0);
const SPEED: (f64, f64) = (0.3, 1.5);
const TURN: f64 = 150.0 * PI / 180.0;
const DWELL_SHARE: f64 = 0.4;
const DWELL: (f64, f64) = (2.0, 10.0);
/// The run goes on this long after the reference's final stop (rounded up to 5 s), as
/// the presets' runs do by 12–17 s.
const AFTER_STOP: f64 = 15.0;
/// The maneuver instant: one second before the reference's velocity first changes after
/// this time [s] (a turn, a speed change, braking, or a start after a dwell).
const MANEUVER_AFTER: f64 = 10.0;

const _: () = assert!(LEGS.1 <= CUSTOM_WAYPOINTS);

macro_rules! waypoint_names {
    ($($k:literal),*) => {
        [$([
            concat!("waypoint[", $k, "].x"),
            concat!("waypoint[", $k, "].y"),
            concat!("waypoint[", $k, "].speed"),
            concat!("waypoint[", $k, "].dwell"),
        ]),*]
    };
}

/// RobotFormation's parameter names of the custom route's waypoints 1–8 (x, y, speed, dwell).
const WAYPOINT_PARAMETERS: [[&str; 4]; 8] = waypoint_names!(1, 2, 3, 4, 5, 6, 7, 8);
const _: () = assert!(WAYPOINT_PARAMETERS.len() == CUSTOM_WAYPOINTS);

/// The plant parameters that select `route` (none for the paper's straight line).
pub fn route_parameters(route: &Route) -> Vec<(&'static str, Value)> {
    let mut p = Vec::new();
    if route.preset != 0 {
        p.push(("route", Value::Int(route.preset)));
    }
    if !route.waypoints.is_empty() {
        p.push(("start_x", Value::Real(START[0])));
        p.push(("start_y", Value::Real(START[1])));
        p.push(("waypoint_count", Value::Int(route.waypoints.len() as i32)));
        for (names, w) in WAYPOINT_PARAMETERS.iter().zip(route.waypoints) {
            p.extend(names.iter().zip(w).map(|(&n, &v)| (n, Value::Real(v))));
        }
    }
    p
}

/// Route `k`'s waypoints `[x, y, speed, dwell]`, absolute.
pub fn draw(k: usize) -> Vec<[f64; 4]> {
    draw_from(SEED, k)
}

/// Route `k` of the draw with `seed`.
fn draw_from(seed: u64, k: usize) -> Vec<[f64; 4]> {
    let mut rng = Rng::new(stream_seed(seed, k as u64));
    let legs = rng.integer(LEGS.0, LEGS.1);
    let mut heading = rng.uniform(-PI, PI);
    let mut at = START;
    (0..legs)
        .map(|leg| {
            if leg > 0 {
                heading += rng.uniform(-TURN, TURN);
            }
            let length = rng.uniform(LENGTH.0, LENGTH.1);
            at = [at[0] + length * heading.cos(), at[1] + length * heading.sin()];
            let speed = rng.uniform(SPEED.0, SPEED.1);
            let dwell = if rng.next_f64() < DWELL_SHARE {
                rng.uniform(DWELL.0, DWELL.1)
            } else {
                0.0
            };
            [at[0], at[1], speed, dwell]
        })
        .collect()
}

/// A route through `waypoints`, timed on the plant's own reference: the run ends
/// [`AFTER_STOP`] after the final stop, the maneuver instant is a second before the
/// first change of the reference's velocity after [`MANEUVER_AFTER`].
pub fn timed(name: &'static str, waypoints: &'static [[f64; 4]]) -> Result<Route, String> {
    let untimed = Route {
        name,
        preset: 5,
        duration: 0.0,
        maneuver: 0.0,
        waypoints,
    };
    // Long enough for the slowest legs, the dwells and the ramps at every waypoint.
    let bound: f64 = waypoints
        .iter()
        .scan(START, |from, w| {
            let d = ((w[0] - from[0]).powi(2) + (w[1] - from[1]).powi(2)).sqrt();
            *from = [w[0], w[1]];
            Some(d / w[2] + w[3] + 2.0 * w[2] / 0.5 + 1.0)
        })
        .sum::<f64>()
        + 60.0;
    let refs = leader_references(crate::plant_parameters(&untimed, 1, NOISE_STD), bound)?;
    let speed = |k: usize| refs[k].velocity[0].hypot(refs[k].velocity[1]);
    let last_moving = (0..refs.len())
        .rev()
        .find(|&k| speed(k) > 0.0)
        .ok_or_else(|| format!("{name}: the reference never moves"))?;
    if last_moving + 1 == refs.len() {
        return Err(format!("{name}: the reference is still moving after {bound:.0} s"));
    }
    let stop = (last_moving + 1) as f64 * STEP;
    let first = (MANEUVER_AFTER / STEP).round() as usize;
    let change = (first..=last_moving)
        .find(|&k| {
            let (a, b) = (refs[k].velocity, refs[k - 1].velocity);
            (a[0] - b[0]).hypot(a[1] - b[1]) > 1e-9
        })
        .ok_or_else(|| format!("{name}: no maneuver after {MANEUVER_AFTER} s"))?;
    Ok(Route {
        duration: ((stop + AFTER_STOP) / 5.0).ceil() * 5.0,
        maneuver: ((change as f64 * STEP - 1.0) * 10.0).round() / 10.0,
        ..untimed
    })
}

/// The [`COUNT`] drawn routes, timed (drawn and timed once per process; their waypoints
/// live as long as it does).
pub fn routes() -> &'static [Route] {
    static ROUTES: OnceLock<Vec<Route>> = OnceLock::new();
    ROUTES.get_or_init(|| timed_draw(SEED, &NAMES))
}

/// The [`COUNT`] routes of the held-out draw, timed as [`routes`] are.
pub fn held_out_routes() -> &'static [Route] {
    static ROUTES: OnceLock<Vec<Route>> = OnceLock::new();
    ROUTES.get_or_init(|| timed_draw(HELD_OUT_SEED, &HELD_OUT_NAMES))
}

/// The [`COUNT`] routes of further draw `draw` (≥ [`FIRST_FURTHER`]), named "draw K.k",
/// timed as [`routes`] are (drawn and timed once per process and draw).
pub fn further_routes(draw: u32) -> Vec<Route> {
    assert!(
        draw >= FIRST_FURTHER,
        "further draws start at {FIRST_FURTHER}, got {draw}"
    );
    static DRAWS: Mutex<BTreeMap<u32, &'static [Route]>> = Mutex::new(BTreeMap::new());
    let mut draws = DRAWS.lock().unwrap_or_else(|e| e.into_inner());
    let routes = draws.entry(draw).or_insert_with(|| {
        let names: Vec<&'static str> = (1..=COUNT)
            .map(|k| &*Box::leak(format!("draw {draw}.{k}").into_boxed_str()))
            .collect();
        let names: [&'static str; COUNT] = names.try_into().expect("COUNT names");
        Box::leak(timed_draw(stream_seed(FURTHER_SEED, u64::from(draw)), &names).into_boxed_slice())
    });
    routes.to_vec()
}

fn timed_draw(seed: u64, names: &[&'static str; COUNT]) -> Vec<Route> {
    names
        .iter()
        .enumerate()
        .map(|(k, &name)| {
            let waypoints: &'static [[f64; 4]] = Box::leak(draw_from(seed, k).into_boxed_slice());
            timed(name, waypoints).unwrap_or_else(|e| panic!("a drawn route is timed: {e}"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cosim::run;

    #[test]
    fn the_draw_is_the_same_every_time_and_within_its_bounds() {
        for k in 0..COUNT {
            let w = draw(k);
            assert_eq!(w, draw(k));
            assert!((LEGS.0..=LEGS.1).contains(&w.len()));
            let mut from = START;
            for p in &w {
                let length = (p[0] - from[0]).hypot(p[1] - from[1]);
                assert!((LENGTH.0..LENGTH.1).contains(&(length + 1e-9)), "{length}");
                assert!((SPEED.0..SPEED.1).contains(&p[2]));
                assert!(p[3] == 0.0 || (DWELL.0..DWELL.1).contains(&p[3]));
                from = [p[0], p[1]];
            }
        }
        assert_ne!(draw(0), draw(1));
        assert_ne!(draw(0), draw_from(HELD_OUT_SEED, 0));
        let further = draw_from(stream_seed(FURTHER_SEED, u64::from(FIRST_FURTHER)), 0);
        assert_ne!(draw(0), further);
        assert_ne!(draw_from(HELD_OUT_SEED, 0), further);
    }

    #[test]
    fn a_drawn_route_runs_to_its_last_waypoint_and_stops_there_before_the_run_ends() {
        for route in routes().iter().chain(held_out_routes()) {
            assert!(route.maneuver >= MANEUVER_AFTER - 1.0 && route.maneuver < route.duration - AFTER_STOP);
            let twin = run(&crate::twin_setup(route, 1, NOISE_STD)).expect("runs");
            let last = route.waypoints.last().expect("a waypoint");
            let leader = twin.pose.last().expect("samples")[0];
            let off = (leader[0] - last[0]).hypot(leader[1] - last[1]);
            assert!(
                off < 0.05,
                "{}: the leader ends {off:.3} m off its last waypoint",
                route.name
            );
            // Come to rest in the last seconds of the run (moving, it would cover 1.5 m or more).
            let before = twin.pose[twin.pose.len() - (5.0 / STEP) as usize][0];
            let moved = (leader[0] - before[0]).hypot(leader[1] - before[1]);
            assert!(
                moved < 0.05,
                "{}: the leader moved {moved:.4} m in the last 5 s",
                route.name
            );
        }
    }
}
