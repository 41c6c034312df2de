//! The paper's leader–follower formation of four differential-drive robots (§4.B).
//!
//! Kinematics (eq 4.1, heading updated first and the position moved along the new
//! heading): `θ' = θ + ω·Ts`, `x' = x + v·cos θ'·Ts`, `y' = y + v·sin θ'·Ts`. Commands are
//! wheel speeds (eq 4.3), limited to `wheel_speed_max` by scaling both wheels alike (the
//! path curvature is kept), and mapped back to `v = R/2·(ω_R + ω_L)`,
//! `ω = R/O·(ω_R − ω_L)` (eq 4.2; the paper's second line is garbled, this is its
//! inverse of eq 4.3). With `limit_desired_speed` (default true) the desired speed is
//! first limited to the top speed, so that a reference point far off does not take the
//! turn away (see `RobotFormation::command`); false scales the wheels alone.
//!
//! Each robot tracks a reference point `r` with a local controller: the desired velocity
//! `ṙ + k_p·(r − p̂)` from its own measured position `p̂ = link[i,i]`, driven at the
//! desired heading with gain `k_θ`.
//! - The leader's `r` follows the route chosen by `route` (below); the default, route 0,
//!   is the paper's: a point moving from `start` towards `destination` at `ref_speed`
//!   (paper Fig. 6), stopping there.
//! - Followers run the distributed consensus of eqs 4.12–4.13 in offset form with a gain
//!   and an integral term, `d_i = Σ_j α_ij[(y^{[j,i]} − b_j) − (y^{[i,i]} − b_i)]`,
//!   `w_i += k_I·Ts·d_i`, `ψ_i = Ts·(k·d_i + w_i)`, `r_i += ψ_i`. The literal update
//!   `r += Σ α(y_j − y_i) + b` adds `b` every step and diverges; the offset form with
//!   `k_I = 0` converges to the square but trails a moving leader by `V/k` (1.4 m at the
//!   paper's speed with k = 0.5); the integral term removes that lag. Defaults k = 1,
//!   k_I = 0.25 (critically damped common mode, `s² + k·s + k_I`).
//!
//! Sampled data: one control sample every `sample_period` from the start time; inputs are
//! held between samples. Outputs depend only on the state (no direct feedthrough). The
//! heading used by the controllers is the true one (a compass or IMU is assumed
//! trustworthy; only position links are attacked).
//!
//! # Routes of the leader's reference
//!
//! `route` picks the path of the leader's reference point. Route 0 is a pure function of
//! time; routes 1–5 are polylines of waypoints (waypoint 0 is the start) run by a small
//! state machine advanced once per control sample (leg, distance along the leg, speed,
//! dwell time left), which is part of the FMU state. On routes 1–5 the reference speed is
//! limited by `route_accel` (a, default 0.5 m/s²): it starts from rest, changes by at most
//! `a·Ts` per sample, never exceeds the speed of the leg it is on, and brakes so that it
//! comes to rest exactly (within one sample) at every waypoint with a dwell and at the
//! last one (`v ≤ √(2·a·d)`, d the path distance to the next stop, in its exact
//! discrete-time form). At a waypoint without dwell the direction turns instantly and the
//! speed carries over: it slows down before the waypoint when the next leg is slower and
//! speeds up after it when the next leg is faster. During a dwell the reference stands
//! still and its rate is 0. The controller's feedforward `ṙ` (rate of the leader's
//! reference) is the reference velocity, speed × leg direction. The robots start heading
//! along the first leg.
//!
//! Presets 1–4, waypoints relative to `(start_x, start_y)` in m, each with the speed of the
//! leg arriving at it and the dwell there (durations with the default `route_accel` and
//! `sample_period`, until the reference stops at the last waypoint):
//! - 0 `straight`: `start` → `destination` at `ref_speed`, full speed from t = 0 (the
//!   paper; ignores `route_accel`). 75 s with the defaults.
//! - 1 `stop_and_dwell`: (−12, 0) dwell 8 s, (−12, −10) dwell 6 s, (−26, −10) dwell
//!   10 s, (−26, −19); 0.7 m/s on every leg. About 94 s.
//! - 2 `turns`: (−12, 0), (−12, −10), (−19, −17), (−25, −11), (−35, −11) at 0.7 m/s, no
//!   dwell: turns of 90° left, 45° right, 90° right, 45° left, taken at speed. About 73 s.
//! - 3 `speed_changes`: straight along −X through (−6, 0), (−20, 0), (−44, 0), (−52, 0),
//!   legs at 0.3, 0.7, 1.2, 0.5 m/s, no dwell. About 78 s.
//! - 4 `patrol`: `patrol_laps` (default 7) laps of the 20 m × 12 m rectangle (−20, 0),
//!   (−20, −12) at 1 m/s, (0, −12) at 0.5 m/s, (0, 0) at 1 m/s with a 5 s dwell at the end
//!   of each lap but the last, where it stops. About 635 s with 7 laps (90.7 s a lap);
//!   318 laps are a working day of 8 h. [`RobotFormation::route`] holds one lap.
//! - 5 `custom`: `waypoint[1..=waypoint_count]` (`waypoint[k].x`, `.y` absolute in m,
//!   `.speed` of the leg arriving at k in m/s, `.dwell` at k in s; the dwell of the last
//!   one is ignored). The defaults, one waypoint at the default destination at 0.7 m/s,
//!   give the paper's straight path with a ramped start and stop.
//!
//! # Physical limits (what an estimator may rely on)
//!
//! The robots' linear speed is at most `wheel_radius·wheel_speed_max` (2 m/s with the
//! defaults): the wheel commands are limited to `wheel_speed_max`. The robots themselves
//! have no acceleration limit: the local controller may change the velocity completely
//! within one sample. Only the leader's reference is acceleration-limited, and only on
//! routes 1–5. The formation keeps its orientation (the offsets `b` are in world axes).

use std::f64::consts::PI;

use fmi_export::{
    DefaultExperiment, Experiment, FmuModel, InstantiateContext, Log, ModelError, ModelInfo, Variable,
    MIN_SAMPLE_PERIOD,
};
use serde::{Deserialize, Serialize};

use crate::noise::gaussian_at;

pub const N: usize = 4;
/// Adjacency matrix `A` of the paper (row i: whom robot i listens to).
pub const ADJACENCY: [[u8; N]; N] = [[0, 0, 0, 0], [1, 0, 1, 1], [1, 1, 0, 1], [1, 1, 1, 0]];
/// Formation offsets `B_t` of the paper (a 3 m square).
pub const FORMATION: [[f64; 2]; N] = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0]];

mod vr {
    pub const WHEEL_RADIUS: u32 = 1;
    pub const WHEELBASE: u32 = 2;
    pub const SAMPLE_PERIOD: u32 = 3;
    pub const START_X: u32 = 4;
    pub const START_Y: u32 = 5;
    pub const DEST_X: u32 = 6;
    pub const DEST_Y: u32 = 7;
    pub const REF_SPEED: u32 = 8;
    pub const WHEEL_SPEED_MAX: u32 = 9;
    pub const CONSENSUS_GAIN: u32 = 10;
    pub const CONSENSUS_INTEGRAL_GAIN: u32 = 11;
    pub const POSITION_GAIN: u32 = 12;
    pub const HEADING_GAIN: u32 = 13;
    pub const NOISE_STD: u32 = 14;
    pub const SEED: u32 = 15;
    /// `formation[i].bx` = FORMATION_BASE + 2(i−1), `.by` one more.
    pub const FORMATION_BASE: u32 = 16;
    pub const ROUTE: u32 = 30;
    pub const ROUTE_ACCEL: u32 = 31;
    pub const WAYPOINT_COUNT: u32 = 32;
    pub const ODOMETRY_SCALE: u32 = 33;
    pub const PATROL_LAPS: u32 = 34;
    pub const LIMIT_DESIRED_SPEED: u32 = 35;
    /// `waypoint[k].<field>` = WAYPOINT_BASE + 4(k−1) + field (x, y, speed, dwell).
    pub const WAYPOINT_BASE: u32 = 40;
    /// `robot[i].<field>` = OUTPUT_BASE + 10(i−1) + field index.
    pub const OUTPUT_BASE: u32 = 100;
    /// `link[j,i].x` = LINK_BASE + 100 j + 10 i, `.y` one more.
    pub const LINK_BASE: u32 = 1000;
}

/// Description of the `route` parameter (the presets in short; the module doc has them all).
const ROUTE_DESCRIPTION: &str = "Route of the leader's reference; waypoints (dx, dy) in m relative to start_x/start_y, routes 1-5 ramp the speed with route_accel and stop at the end. 0 straight: start to destination at ref_speed from t = 0 (the paper). 1 stop_and_dwell: (-12,0) dwell 8 s, (-12,-10) dwell 6 s, (-26,-10) dwell 10 s, (-26,-19), 0.7 m/s, about 94 s. 2 turns: (-12,0), (-12,-10), (-19,-17), (-25,-11), (-35,-11) at 0.7 m/s, no dwell (90 deg left, 45 right, 90 right, 45 left), about 73 s. 3 speed_changes: straight to (-6,0), (-20,0), (-44,0), (-52,0) at 0.3, 0.7, 1.2, 0.5 m/s, about 78 s. 4 patrol: patrol_laps (7) laps of the 20 m x 12 m rectangle (-20,0), (-20,-12) at 1 m/s, (0,-12) at 0.5 m/s, (0,0) at 1 m/s, 5 s dwell per lap, about 635 s with 7 laps. 5 custom: waypoint[1..waypoint_count] (absolute).";

const OUTPUT_FIELDS: [(&str, &str, &str); 9] = [
    ("x", "m", "true position along X"),
    ("y", "m", "true position along Y"),
    ("theta", "rad", "true heading"),
    ("x_meas", "m", "position sensor, X (true position plus sensor noise)"),
    ("y_meas", "m", "position sensor, Y"),
    (
        "vx_odom",
        "m/s",
        "velocity along X from wheel odometry and heading (independent of the position sensor; odometry_scale times the true one)",
    ),
    ("vy_odom", "m/s", "velocity along Y from wheel odometry and heading"),
    ("ref_x", "m", "reference point of the local controller, X"),
    ("ref_y", "m", "reference point of the local controller, Y"),
];

/// Names of the `route` presets, indexed by its value.
pub const ROUTE_NAMES: [&str; 6] = [
    "straight",
    "stop_and_dwell",
    "turns",
    "speed_changes",
    "patrol",
    "custom",
];
/// The custom route (5) has up to this many waypoints after the start.
pub const CUSTOM_WAYPOINTS: usize = 8;

const WAYPOINT_FIELDS: [(&str, &str, &str); 4] = [
    ("x", "m", "position along X (absolute)"),
    ("y", "m", "position along Y (absolute)"),
    ("speed", "m/s", "speed of the leg arriving at it"),
    (
        "dwell",
        "s",
        "time the reference stands still at it (ignored at the last waypoint)",
    ),
];

/// Preset waypoints `[dx, dy, speed, dwell]` relative to the start (see the module doc).
const STOP_AND_DWELL: [[f64; 4]; 4] = [
    [-12.0, 0.0, 0.7, 8.0],
    [-12.0, -10.0, 0.7, 6.0],
    [-26.0, -10.0, 0.7, 10.0],
    [-26.0, -19.0, 0.7, 0.0],
];
const TURNS: [[f64; 4]; 5] = [
    [-12.0, 0.0, 0.7, 0.0],
    [-12.0, -10.0, 0.7, 0.0],
    [-19.0, -17.0, 0.7, 0.0],
    [-25.0, -11.0, 0.7, 0.0],
    [-35.0, -11.0, 0.7, 0.0],
];
const SPEED_CHANGES: [[f64; 4]; 4] = [
    [-6.0, 0.0, 0.3, 0.0],
    [-20.0, 0.0, 0.7, 0.0],
    [-44.0, 0.0, 1.2, 0.0],
    [-52.0, 0.0, 0.5, 0.0],
];
const PATROL_LAP: [[f64; 4]; 4] = [
    [-20.0, 0.0, 1.0, 0.0],
    [-20.0, -12.0, 1.0, 0.0],
    [0.0, -12.0, 0.5, 0.0],
    [0.0, 0.0, 1.0, 5.0],
];
/// Default `patrol_laps`, and the largest value it takes.
const PATROL_LAPS: i32 = 7;
const MAX_PATROL_LAPS: i32 = 100_000;
const MAX_WAYPOINTS: usize = 1 + CUSTOM_WAYPOINTS;
const _: () = assert!(MAX_WAYPOINTS > PATROL_LAP.len());

/// One waypoint of the leader's route (absolute position).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Waypoint {
    pub position: [f64; 2],
    /// Speed of the leg arriving here (m/s; unused for waypoint 0).
    pub speed: f64,
    /// Time the reference stands still here (s; ignored at the last waypoint).
    pub dwell: f64,
}

/// The leader's reference at the current time, as the next control sample uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeaderReference {
    pub position: [f64; 2],
    /// Its rate, the controller's feedforward: speed × leg direction, 0 while dwelling.
    pub velocity: [f64; 2],
    /// The leg it is on: from waypoint `leg` to `leg + 1` of [`RobotFormation::route`].
    pub leg: usize,
    /// Laps of the route completed (the patrol; 0 on the other routes).
    pub lap: usize,
}

/// The polyline of a route, with its leg lengths and directions (fixed size: no allocation).
#[derive(Clone, Debug, PartialEq)]
struct Route {
    wp: [Waypoint; MAX_WAYPOINTS],
    /// Waypoints including the start (≥ 2); legs = n − 1.
    n: usize,
    /// Times the waypoints are run (the patrol's laps; 1 on the other routes): at the end
    /// of each lap but the last, the reference dwells at the last waypoint, which is the
    /// start, and goes on from leg 0.
    laps: usize,
    len: [f64; MAX_WAYPOINTS],
    dir: [[f64; 2]; MAX_WAYPOINTS],
}

/// Where the reference is on a route (routes 1–5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RouteState {
    /// Current leg, from waypoint `leg` to `leg + 1`.
    leg: usize,
    /// Distance along it.
    s: f64,
    /// Speed for the coming sample.
    v: f64,
    /// Dwell time left at waypoint `leg + 1` (then `s` is the leg length and `v` = 0).
    dwell: f64,
    /// Laps completed (the patrol).
    #[serde(default)]
    lap: usize,
}

/// Distance (m) under which the reference counts as at a waypoint.
const AT_WAYPOINT: f64 = 1e-9;

impl Route {
    fn of(p: &Params) -> Route {
        let mut wp = [Waypoint::default(); MAX_WAYPOINTS];
        wp[0].position = p.start;
        let mut n = 1;
        let mut push = |x: f64, y: f64, speed: f64, dwell: f64| {
            wp[n] = Waypoint {
                position: [x, y],
                speed,
                dwell,
            };
            n += 1;
        };
        let relative = |table: &[[f64; 4]], push: &mut dyn FnMut(f64, f64, f64, f64)| {
            for w in table {
                push(p.start[0] + w[0], p.start[1] + w[1], w[2], w[3]);
            }
        };
        match p.route {
            1 => relative(&STOP_AND_DWELL, &mut push),
            2 => relative(&TURNS, &mut push),
            3 => relative(&SPEED_CHANGES, &mut push),
            4 => relative(&PATROL_LAP, &mut push),
            5 => {
                for w in &p.waypoints[..p.waypoint_count.clamp(1, CUSTOM_WAYPOINTS as i32) as usize] {
                    push(w[0], w[1], w[2], w[3]);
                }
            }
            _ => push(p.destination[0], p.destination[1], p.ref_speed, 0.0),
        }
        let mut route = Route {
            wp,
            n,
            laps: if p.route == 4 { p.patrol_laps as usize } else { 1 },
            len: [0.0; MAX_WAYPOINTS],
            dir: [[0.0; 2]; MAX_WAYPOINTS],
        };
        for i in 0..n - 1 {
            let d = [
                wp[i + 1].position[0] - wp[i].position[0],
                wp[i + 1].position[1] - wp[i].position[1],
            ];
            let len = d[0].hypot(d[1]);
            route.len[i] = len;
            if len > 0.0 {
                route.dir[i] = [d[0] / len, d[1] / len];
            }
        }
        route
    }

    fn waypoints(&self) -> &[Waypoint] {
        &self.wp[..self.n]
    }

    /// Heading of the first leg that has a length.
    fn initial_heading(&self) -> f64 {
        (0..self.n - 1).find(|&i| self.len[i] > 0.0).map_or(0.0, |i| {
            let (a, b) = (self.wp[i].position, self.wp[i + 1].position);
            (b[1] - a[1]).atan2(b[0] - a[0])
        })
    }

    /// Whether the reference comes to rest at waypoint `j`.
    fn stops_at(&self, j: usize) -> bool {
        j == self.n - 1 || self.wp[j].dwell > 0.0
    }

    /// Whether waypoint `j` on lap `lap` is where the route ends.
    fn ends_at(&self, j: usize, lap: usize) -> bool {
        j == self.n - 1 && lap + 1 >= self.laps
    }

    fn position(&self, st: &RouteState) -> [f64; 2] {
        let (a, u) = (self.wp[st.leg].position, self.dir[st.leg]);
        [a[0] + st.s * u[0], a[1] + st.s * u[1]]
    }

    fn velocity(&self, st: &RouteState) -> [f64; 2] {
        let u = self.dir[st.leg];
        [st.v * u[0], st.v * u[1]]
    }

    /// The highest speed for the coming sample: the leg's speed, and for every waypoint up
    /// to the next stop, the speed from which braking at `delta` per sample gets down to the
    /// next leg's speed (0 at a stop) by the time the reference gets there.
    fn speed_limit(&self, st: &RouteState, delta: f64, ts: f64) -> f64 {
        let mut limit = self.wp[st.leg + 1].speed;
        let mut d = self.len[st.leg] - st.s;
        for j in st.leg + 1..self.n {
            if self.stops_at(j) {
                return limit.min(braking_speed(d, 0.0, delta, ts));
            }
            limit = limit.min(braking_speed(d, self.wp[j + 1].speed, delta, ts));
            d += self.len[j];
        }
        limit
    }

    /// One control sample: count a dwell down, or move by `v·Ts` along the path (through
    /// waypoints without dwell, and past legs of zero length) and stop at a stop; then pick
    /// the next speed.
    fn advance(&self, st: &mut RouteState, accel: f64, ts: f64) {
        let mut rest = st.v * ts;
        if st.dwell > 0.0 {
            st.dwell -= ts;
            if st.dwell > 1e-9 * ts {
                return;
            }
            st.dwell = 0.0;
            st.leg += 1;
            if st.leg == self.n - 1 {
                st.leg = 0;
                st.lap += 1;
            }
            st.s = 0.0;
            rest = 0.0;
        }
        loop {
            let len = self.len[st.leg];
            if st.s + rest < len - AT_WAYPOINT {
                st.s += rest;
                break;
            }
            rest = (rest - (len - st.s)).max(0.0);
            let j = st.leg + 1;
            if self.stops_at(j) {
                st.s = len;
                st.v = 0.0;
                if !self.ends_at(j, st.lap) {
                    st.dwell = self.wp[j].dwell;
                }
                return;
            }
            st.leg = j;
            st.s = 0.0;
        }
        let delta = accel * ts;
        st.v = self.speed_limit(st, delta, ts).min(st.v + delta);
    }
}

/// The highest speed `v` such that moving `v·ts` now and slowing down by `delta` per sample
/// afterwards has the speed at `c` or below before the distance `d` is covered: with `m`
/// samples above `c` (speeds v, v − δ, …, v − (m−1)δ) the distance is
/// `ts·(m·v − δ·m(m−1)/2) ≤ d`. With `c` = 0 the reference lands exactly on the stop, and
/// following the bound from one sample to the next never asks for more than `delta`.
fn braking_speed(d: f64, c: f64, delta: f64, ts: f64) -> f64 {
    let q = d.max(0.0) / ts;
    // Piece m (v in (c + (m−1)δ, c + mδ]) is reachable when m·c + δ·m(m−1)/2 ≤ q.
    let reachable = |m: f64| m * c + delta * m * (m - 1.0) / 2.0 <= q;
    let b = c - delta / 2.0;
    let mut m = ((-b + (b * b + 2.0 * delta * q).sqrt()) / delta).floor().max(0.0);
    while m > 0.0 && !reachable(m) {
        m -= 1.0;
    }
    while reachable(m + 1.0) {
        m += 1.0;
    }
    if m == 0.0 {
        return c;
    }
    (c + m * delta).min((q + delta * m * (m - 1.0) / 2.0) / m)
}

/// The links that exist: every edge of `A` (j → i) and each robot's own sensor link (i → i).
pub fn links() -> Vec<(usize, usize)> {
    let mut l = Vec::new();
    for i in 0..N {
        for j in 0..N {
            if i == j || ADJACENCY[i][j] == 1 {
                l.push((j, i));
            }
        }
    }
    l
}

pub fn link_vr(from: usize, to: usize, axis: usize) -> u32 {
    vr::LINK_BASE + 100 * (from as u32 + 1) + 10 * (to as u32 + 1) + axis as u32
}

pub fn output_vr(robot: usize, field: &str) -> u32 {
    let f = OUTPUT_FIELDS
        .iter()
        .position(|(n, ..)| *n == field)
        .expect("known output field");
    vr::OUTPUT_BASE + 10 * robot as u32 + f as u32
}

#[derive(Clone, Debug, PartialEq)]
struct Params {
    wheel_radius: f64,
    wheelbase: f64,
    sample_period: f64,
    start: [f64; 2],
    destination: [f64; 2],
    ref_speed: f64,
    wheel_speed_max: f64,
    consensus_gain: f64,
    consensus_integral_gain: f64,
    position_gain: f64,
    heading_gain: f64,
    noise_std: f64,
    /// The wheel odometry reports this times the robots' true velocity.
    odometry_scale: f64,
    /// The local controller limits the desired speed to the top speed before the heading
    /// law (false: the wheel limit alone, both wheels scaled alike).
    limit_desired_speed: bool,
    seed: i32,
    formation: [[f64; 2]; N],
    route: i32,
    route_accel: f64,
    /// Laps of the patrol (route 4).
    patrol_laps: i32,
    waypoint_count: i32,
    /// Custom waypoints `[x, y, speed, dwell]`.
    waypoints: [[f64; 4]; CUSTOM_WAYPOINTS],
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    x: f64,
    y: f64,
    theta: f64,
    vx_odom: f64,
    vy_odom: f64,
    /// Reference point of the local controller.
    r: [f64; 2],
    /// Integral state of the consensus (followers only).
    w: [f64; 2],
}

/// The largest position a link may carry [m]: a received value beyond it is refused (no
/// robot of this plant is 1000 km away), so the controllers' integral states stay finite.
pub const MAX_LINK: f64 = 1e6;

/// What an FMU state carries beyond the parameters and the inputs (the links).
#[derive(Serialize, Deserialize)]
pub struct Dynamic {
    robots: [Robot; N],
    k: u64,
    t0: f64,
    route_state: RouteState,
}

pub struct RobotFormation {
    p: Params,
    robots: [Robot; N],
    /// `links[i][j][axis]`: robot j's position as received by robot i.
    links: [[[f64; 2]; N]; N],
    /// Samples processed so far; the state is at time `t0 + k·Ts`.
    k: u64,
    t0: f64,
    /// The leader's route, built from the parameters (routes 1–5 run it).
    route: Route,
    route_state: RouteState,
}

impl RobotFormation {
    fn initial_robots(p: &Params, route: &Route) -> [Robot; N] {
        let heading = if p.route == 0 {
            (p.destination[1] - p.start[1]).atan2(p.destination[0] - p.start[0])
        } else {
            route.initial_heading()
        };
        std::array::from_fn(|i| {
            let x = p.start[0] + p.formation[i][0];
            let y = p.start[1] + p.formation[i][1];
            Robot {
                x,
                y,
                theta: heading,
                r: [x, y],
                ..Robot::default()
            }
        })
    }

    /// Parameters changed: the route and the initial poses follow until the run starts.
    fn rebuild(&mut self) {
        self.route = Route::of(&self.p);
        self.robots = Self::initial_robots(&self.p, &self.route);
    }

    /// The route of the leader's reference (for route 0: start and destination; for the
    /// patrol one lap, run [`RobotFormation::laps`] times).
    pub fn route(&self) -> &[Waypoint] {
        self.route.waypoints()
    }

    /// Times the reference runs [`RobotFormation::route`] (`patrol_laps` on the patrol, else 1).
    pub fn laps(&self) -> usize {
        self.route.laps
    }

    /// The leader's reference point, its rate and its leg at the current time `t0 + k·Ts`,
    /// as the next control sample uses them.
    pub fn leader_reference_now(&self) -> LeaderReference {
        if self.p.route == 0 {
            let (position, velocity) = self.leader_reference(self.k as f64 * self.p.sample_period);
            LeaderReference {
                position,
                velocity,
                leg: 0,
                lap: 0,
            }
        } else {
            LeaderReference {
                position: self.route.position(&self.route_state),
                velocity: self.route.velocity(&self.route_state),
                leg: self.route_state.leg,
                lap: self.route_state.lap,
            }
        }
    }

    /// Route 0: the leader's reference point and its rate at time `t` after the start.
    fn leader_reference(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        let p = &self.p;
        let d = [p.destination[0] - p.start[0], p.destination[1] - p.start[1]];
        let len = d[0].hypot(d[1]);
        if len == 0.0 {
            return (p.start, [0.0; 2]);
        }
        let u = [d[0] / len, d[1] / len];
        let s = (p.ref_speed * t).min(len);
        let rate = if p.ref_speed * t < len { p.ref_speed } else { 0.0 };
        (
            [p.start[0] + s * u[0], p.start[1] + s * u[1]],
            [rate * u[0], rate * u[1]],
        )
    }

    fn measurement(&self, robot: usize, axis: usize) -> f64 {
        let r = &self.robots[robot];
        let truth = if axis == 0 { r.x } else { r.y };
        if self.p.noise_std == 0.0 {
            truth
        } else {
            truth + self.p.noise_std * gaussian_at(self.p.seed as i64, (2 * robot + axis) as u64, self.k)
        }
    }

    /// Wheel-speed commands (eq 4.3) for a desired velocity, limited, mapped back (eq 4.2).
    /// The heading law's turn rate does not grow with the desired speed, its forward speed
    /// does: scaled back to `wheel_speed_max` alike, a desired speed far above the top
    /// speed leaves almost no turn, and a robot whose reference point ran far off drives
    /// nearly straight, ever farther from it. `limit_desired_speed` takes the top speed
    /// off the desired speed first, which keeps the turn.
    fn command(&self, theta: f64, vd: [f64; 2]) -> (f64, f64) {
        let p = &self.p;
        let speed = vd[0].hypot(vd[1]);
        if speed < 1e-12 {
            return (0.0, 0.0);
        }
        let speed = if p.limit_desired_speed {
            speed.min(p.wheel_radius * p.wheel_speed_max)
        } else {
            speed
        };
        let err = wrap(vd[1].atan2(vd[0]) - theta);
        let v = speed * err.cos();
        let omega = p.heading_gain * err;
        let mut wl = (v - omega * p.wheelbase / 2.0) / p.wheel_radius;
        let mut wr = (v + omega * p.wheelbase / 2.0) / p.wheel_radius;
        let scale = wl.abs().max(wr.abs()) / p.wheel_speed_max;
        if scale > 1.0 {
            wl /= scale;
            wr /= scale;
        }
        (
            p.wheel_radius / 2.0 * (wr + wl),
            p.wheel_radius / p.wheelbase * (wr - wl),
        )
    }

    /// One control sample: controllers read the links, robots move one period.
    fn sample(&mut self) {
        let ts = self.p.sample_period;
        let t = self.k as f64 * ts;
        let b = self.p.formation;
        let mut rate = [[0.0; 2]; N];
        let (leader_r, leader_rate) = if self.p.route == 0 {
            self.leader_reference(t)
        } else {
            (
                self.route.position(&self.route_state),
                self.route.velocity(&self.route_state),
            )
        };
        self.robots[0].r = leader_r;
        rate[0] = leader_rate;
        for i in 1..N {
            for axis in 0..2 {
                let own = self.links[i][i][axis] - b[i][axis];
                let d: f64 = (0..N)
                    .filter(|&j| ADJACENCY[i][j] == 1)
                    .map(|j| (self.links[i][j][axis] - b[j][axis]) - own)
                    .sum();
                let robot = &mut self.robots[i];
                robot.w[axis] += self.p.consensus_integral_gain * ts * d;
                let psi = ts * (self.p.consensus_gain * d + robot.w[axis]);
                rate[i][axis] = psi / ts;
            }
        }
        for i in 0..N {
            let robot = self.robots[i];
            let own = self.links[i][i];
            let kp = self.p.position_gain;
            let vd = [
                rate[i][0] + kp * (robot.r[0] - own[0]),
                rate[i][1] + kp * (robot.r[1] - own[1]),
            ];
            let (v, omega) = self.command(robot.theta, vd);
            let robot = &mut self.robots[i];
            robot.theta = wrap(robot.theta + omega * ts);
            let (vx, vy) = (v * robot.theta.cos(), v * robot.theta.sin());
            robot.x += vx * ts;
            robot.y += vy * ts;
            robot.vx_odom = self.p.odometry_scale * vx;
            robot.vy_odom = self.p.odometry_scale * vy;
            if i > 0 {
                robot.r[0] += rate[i][0] * ts;
                robot.r[1] += rate[i][1] * ts;
            }
        }
        if self.p.route != 0 {
            self.route.advance(&mut self.route_state, self.p.route_accel, ts);
        }
        self.k += 1;
    }

    fn check_route(&self) -> Result<(), ModelError> {
        let p = &self.p;
        if p.route_accel.is_nan() || p.route_accel <= 0.0 {
            return Err(ModelError::invalid("route_accel", p.route_accel, "must be > 0"));
        }
        if p.route == 5 {
            for (k, w) in p.waypoints[..p.waypoint_count as usize].iter().enumerate() {
                if !w.iter().all(|x| x.is_finite()) || w[2] <= 0.0 || w[3] < 0.0 {
                    return Err(ModelError::invalid(
                        format!("waypoint[{}]", k + 1),
                        format!("{w:?}"),
                        "needs a finite position, speed > 0 and dwell >= 0",
                    ));
                }
            }
        }
        Ok(())
    }
}

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

fn default_params() -> Params {
    Params {
        wheel_radius: 0.1,
        wheelbase: 0.5,
        sample_period: 0.05,
        start: [40.0, 45.0],
        destination: [4.0, 7.0],
        ref_speed: 0.7,
        wheel_speed_max: 20.0,
        consensus_gain: 1.0,
        consensus_integral_gain: 0.25,
        position_gain: 1.0,
        heading_gain: 4.0,
        noise_std: 0.0,
        odometry_scale: 1.0,
        limit_desired_speed: true,
        seed: 1,
        formation: FORMATION,
        route: 0,
        route_accel: 0.5,
        patrol_laps: PATROL_LAPS,
        waypoint_count: 1,
        waypoints: [[4.0, 7.0, 0.7, 0.0]; CUSTOM_WAYPOINTS],
    }
}

impl FmuModel for RobotFormation {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "RobotFormation",
            model_identifier: "RobotFormation",
            description: "Four differential-drive robots in leader-follower formation (distributed consensus), with position sensors, wheel odometry and every sensor and neighbour link as an input",
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 15.0, step_size: 0.05 },
            needs_resources: false,
            enumerations: Vec::new(),
        }
    }

    fn variables() -> Vec<Variable> {
        let d = default_params();
        let mut v = vec![
            Variable::real_parameter("wheel_radius", vr::WHEEL_RADIUS, d.wheel_radius, "m", "Wheel radius R (Table 4.4)").real_range(Some(1e-6), None),
            Variable::real_parameter("wheelbase", vr::WHEELBASE, d.wheelbase, "m", "Wheelbase O (Table 4.4)").real_range(Some(1e-6), None),
            Variable::real_parameter("sample_period", vr::SAMPLE_PERIOD, d.sample_period, "s", "Sampling period Ts of the controllers (Table 4.4)").real_range(Some(MIN_SAMPLE_PERIOD), None),
            Variable::real_parameter("start_x", vr::START_X, d.start[0], "m", "Initial leader position, X (Table 4.4)"),
            Variable::real_parameter("start_y", vr::START_Y, d.start[1], "m", "Initial leader position, Y (Table 4.4)"),
            Variable::real_parameter("destination_x", vr::DEST_X, d.destination[0], "m", "Destination, X (Table 4.4; route 0)"),
            Variable::real_parameter("destination_y", vr::DEST_Y, d.destination[1], "m", "Destination, Y (Table 4.4; route 0)"),
            Variable::real_parameter("ref_speed", vr::REF_SPEED, d.ref_speed, "m/s", "Speed of the leader's reference point along the straight path (route 0)").real_range(Some(0.0), None),
            Variable::real_parameter("wheel_speed_max", vr::WHEEL_SPEED_MAX, d.wheel_speed_max, "rad/s", "Wheel angular speed limit").real_range(Some(1e-6), None),
            Variable::real_parameter("consensus_gain", vr::CONSENSUS_GAIN, d.consensus_gain, "1/s", "Consensus gain k of the offset-form update (eqs 4.12-4.13)").real_range(Some(0.0), None),
            Variable::real_parameter("consensus_integral_gain", vr::CONSENSUS_INTEGRAL_GAIN, d.consensus_integral_gain, "1/s2", "Integral gain k_I of the consensus (removes the lag behind a moving leader; 0 gives the plain offset form)").real_range(Some(0.0), None),
            Variable::real_parameter("position_gain", vr::POSITION_GAIN, d.position_gain, "1/s", "Local controller: gain on the position error").real_range(Some(0.0), None),
            Variable::real_parameter("heading_gain", vr::HEADING_GAIN, d.heading_gain, "1/s", "Local controller: gain on the heading error").real_range(Some(0.0), None),
            Variable::real_parameter("noise_std", vr::NOISE_STD, d.noise_std, "m", "Standard deviation of the Gaussian position-sensor noise").real_range(Some(0.0), None),
            Variable::integer_parameter("seed", vr::SEED, d.seed, "Seed of the sensor noise"),
            Variable::real_parameter("odometry_scale", vr::ODOMETRY_SCALE, d.odometry_scale, "1", "Scale error of the wheel odometry: vx_odom and vy_odom are this times the true velocity (1 = exact; 0.98 = a wheel radius taken 2 % too small)").real_range(Some(1e-6), None),
            Variable::boolean_parameter("limit_desired_speed", vr::LIMIT_DESIRED_SPEED, d.limit_desired_speed, "Local controller: limit the desired speed to the top speed (wheel_radius times wheel_speed_max) before the heading law, so that a reference point far off keeps the turn towards it (default). false = the wheel limit alone: both wheels scaled alike, the path's curvature kept, which under a desired speed far above the top speed leaves almost no turn, and a follower driven far off can drive away for good (README, \"Further draws\")"),
            Variable::integer_parameter("route", vr::ROUTE, d.route, ROUTE_DESCRIPTION).integer_range(Some(0), Some(5)),
            Variable::real_parameter("route_accel", vr::ROUTE_ACCEL, d.route_accel, "m/s2", "Acceleration limit of the leader's reference speed on routes 1-5 (start from rest, speed changes, braking to rest at every dwell and at the end)").real_range(Some(1e-6), None),
            Variable::integer_parameter("patrol_laps", vr::PATROL_LAPS, d.patrol_laps, "Route 4 (patrol): laps of the rectangle, each about 90.7 s with a 5 s dwell at its end (7: about 635 s; 318: a working day of 8 h)").integer_range(Some(1), Some(MAX_PATROL_LAPS)),
            Variable::integer_parameter("waypoint_count", vr::WAYPOINT_COUNT, d.waypoint_count, "Route 5 (custom): number of waypoints after the start").integer_range(Some(1), Some(CUSTOM_WAYPOINTS as i32)),
        ];
        for k in 0..CUSTOM_WAYPOINTS {
            for (f, (field, unit, text)) in WAYPOINT_FIELDS.iter().enumerate() {
                let var = Variable::real_parameter(
                    format!("waypoint[{}].{field}", k + 1),
                    vr::WAYPOINT_BASE + 4 * k as u32 + f as u32,
                    d.waypoints[k][f],
                    unit,
                    format!("Route 5 (custom), waypoint {}: {text}", k + 1),
                );
                v.push(match *field {
                    "speed" => var.real_range(Some(1e-6), None),
                    "dwell" => var.real_range(Some(0.0), None),
                    _ => var,
                });
            }
        }
        for i in 0..N {
            for (axis, name) in ["bx", "by"].iter().enumerate() {
                v.push(Variable::real_parameter(
                    format!("formation[{}].{name}", i + 1),
                    vr::FORMATION_BASE + 2 * i as u32 + axis as u32,
                    d.formation[i][axis],
                    "m",
                    format!("Formation offset b of robot {} (B_t of eq 4.13)", i + 1),
                ));
            }
        }
        for i in 0..N {
            for (f, (field, unit, text)) in OUTPUT_FIELDS.iter().enumerate() {
                v.push(Variable::real_output(
                    format!("robot[{}].{field}", i + 1),
                    vr::OUTPUT_BASE + 10 * i as u32 + f as u32,
                    unit,
                    format!("Robot {}: {text}", i + 1),
                ));
            }
        }
        for (j, i) in links() {
            for (axis, name) in ["x", "y"].iter().enumerate() {
                let start = d.start[axis] + d.formation[j][axis];
                let what = if i == j {
                    "its own position sensor".to_string()
                } else {
                    format!("robot {}", j + 1)
                };
                v.push(
                    Variable::real_input(
                        format!("link[{},{}].{name}", j + 1, i + 1),
                        link_vr(j, i, axis),
                        start,
                        "m",
                        format!(
                            "Position {name} of robot {} as received by robot {}'s controller ({what})",
                            j + 1,
                            i + 1
                        ),
                    )
                    .real_range(Some(-MAX_LINK), Some(MAX_LINK)),
                );
            }
        }
        v
    }

    fn new(_ctx: &InstantiateContext) -> Result<Self, ModelError> {
        let p = default_params();
        let route = Route::of(&p);
        Ok(RobotFormation {
            robots: Self::initial_robots(&p, &route),
            p,
            links: [[[0.0; 2]; N]; N],
            k: 0,
            t0: 0.0,
            route,
            route_state: RouteState::default(),
        })
    }

    fn get_real(&self, r: u32) -> f64 {
        let p = &self.p;
        match r {
            vr::WHEEL_RADIUS => p.wheel_radius,
            vr::WHEELBASE => p.wheelbase,
            vr::SAMPLE_PERIOD => p.sample_period,
            vr::START_X => p.start[0],
            vr::START_Y => p.start[1],
            vr::DEST_X => p.destination[0],
            vr::DEST_Y => p.destination[1],
            vr::REF_SPEED => p.ref_speed,
            vr::WHEEL_SPEED_MAX => p.wheel_speed_max,
            vr::CONSENSUS_GAIN => p.consensus_gain,
            vr::CONSENSUS_INTEGRAL_GAIN => p.consensus_integral_gain,
            vr::POSITION_GAIN => p.position_gain,
            vr::HEADING_GAIN => p.heading_gain,
            vr::NOISE_STD => p.noise_std,
            vr::ODOMETRY_SCALE => p.odometry_scale,
            vr::ROUTE_ACCEL => p.route_accel,
            r if (vr::FORMATION_BASE..vr::FORMATION_BASE + 2 * N as u32).contains(&r) => {
                let k = (r - vr::FORMATION_BASE) as usize;
                p.formation[k / 2][k % 2]
            }
            r if (vr::WAYPOINT_BASE..vr::WAYPOINT_BASE + 4 * CUSTOM_WAYPOINTS as u32).contains(&r) => {
                let k = (r - vr::WAYPOINT_BASE) as usize;
                p.waypoints[k / 4][k % 4]
            }
            r if (vr::OUTPUT_BASE..vr::OUTPUT_BASE + 10 * N as u32).contains(&r) => {
                let i = ((r - vr::OUTPUT_BASE) / 10) as usize;
                let robot = &self.robots[i];
                match (r - vr::OUTPUT_BASE) % 10 {
                    0 => robot.x,
                    1 => robot.y,
                    2 => robot.theta,
                    3 => self.measurement(i, 0),
                    4 => self.measurement(i, 1),
                    5 => robot.vx_odom,
                    6 => robot.vy_odom,
                    7 => robot.r[0],
                    _ => robot.r[1],
                }
            }
            r => {
                let k = r - vr::LINK_BASE;
                let (j, i, axis) = ((k / 100) as usize - 1, ((k / 10) % 10) as usize - 1, (k % 10) as usize);
                self.links[i][j][axis]
            }
        }
    }

    fn set_real(&mut self, r: u32, x: f64) -> Result<(), ModelError> {
        if r >= vr::LINK_BASE {
            if !x.is_finite() {
                return Err(ModelError::invalid(format!("link vr {r}"), x, "a measurement fed to the controllers must be finite (route it through FdiMitigation, which tolerates NaN)"));
            }
            let k = r - vr::LINK_BASE;
            let (j, i, axis) = ((k / 100) as usize - 1, ((k / 10) % 10) as usize - 1, (k % 10) as usize);
            self.links[i][j][axis] = x;
            return Ok(());
        }
        let p = &mut self.p;
        match r {
            vr::WHEEL_RADIUS => p.wheel_radius = x,
            vr::WHEELBASE => p.wheelbase = x,
            vr::SAMPLE_PERIOD => {
                if x <= 0.0 {
                    return Err(ModelError::invalid("sample_period", x, "must be > 0"));
                }
                p.sample_period = x
            }
            vr::START_X => p.start[0] = x,
            vr::START_Y => p.start[1] = x,
            vr::DEST_X => p.destination[0] = x,
            vr::DEST_Y => p.destination[1] = x,
            vr::REF_SPEED => p.ref_speed = x,
            vr::WHEEL_SPEED_MAX => p.wheel_speed_max = x,
            vr::CONSENSUS_GAIN => p.consensus_gain = x,
            vr::CONSENSUS_INTEGRAL_GAIN => p.consensus_integral_gain = x,
            vr::POSITION_GAIN => p.position_gain = x,
            vr::HEADING_GAIN => p.heading_gain = x,
            vr::NOISE_STD => p.noise_std = x,
            vr::ODOMETRY_SCALE => {
                if !(x.is_finite() && x > 0.0) {
                    return Err(ModelError::invalid("odometry_scale", x, "must be finite and > 0"));
                }
                p.odometry_scale = x
            }
            vr::ROUTE_ACCEL => {
                if x.is_nan() || x <= 0.0 {
                    return Err(ModelError::invalid("route_accel", x, "must be > 0"));
                }
                p.route_accel = x
            }
            r if (vr::WAYPOINT_BASE..vr::WAYPOINT_BASE + 4 * CUSTOM_WAYPOINTS as u32).contains(&r) => {
                let k = (r - vr::WAYPOINT_BASE) as usize;
                p.waypoints[k / 4][k % 4] = x;
            }
            r => {
                let k = (r - vr::FORMATION_BASE) as usize;
                p.formation[k / 2][k % 2] = x;
            }
        }
        // Parameters move the route and the initial poses; the state is rebuilt until the
        // run starts.
        self.rebuild();
        Ok(())
    }

    fn get_boolean(&self, _r: u32) -> bool {
        self.p.limit_desired_speed
    }

    fn set_boolean(&mut self, _r: u32, value: bool) -> Result<(), ModelError> {
        self.p.limit_desired_speed = value;
        Ok(())
    }

    fn get_integer(&self, r: u32) -> i32 {
        match r {
            vr::ROUTE => self.p.route,
            vr::WAYPOINT_COUNT => self.p.waypoint_count,
            vr::PATROL_LAPS => self.p.patrol_laps,
            _ => self.p.seed,
        }
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), ModelError> {
        match r {
            vr::ROUTE => {
                if !(0..=5).contains(&value) {
                    return Err(ModelError::invalid("route", value, "must be 0 to 5"));
                }
                self.p.route = value;
            }
            vr::WAYPOINT_COUNT => {
                if !(1..=CUSTOM_WAYPOINTS as i32).contains(&value) {
                    return Err(ModelError::invalid("waypoint_count", value, "must be 1 to 8"));
                }
                self.p.waypoint_count = value;
            }
            vr::PATROL_LAPS => {
                if !(1..=MAX_PATROL_LAPS).contains(&value) {
                    return Err(ModelError::invalid("patrol_laps", value, "must be 1 to 100000"));
                }
                self.p.patrol_laps = value;
            }
            _ => self.p.seed = value,
        }
        self.rebuild();
        Ok(())
    }

    fn exit_initialization_mode(&mut self, experiment: &Experiment) -> Result<(), ModelError> {
        self.check_route()?;
        self.t0 = experiment.start_time;
        self.rebuild();
        self.route_state = RouteState::default();
        self.k = 0;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &dyn Log) -> Result<(), ModelError> {
        let n = fmi_export::samples_until(self.t0, self.k, self.p.sample_period, t + h)?;
        for _ in 0..n {
            self.sample();
        }
        Ok(())
    }

    const STATE_VERSION: u32 = 1;
    type Dynamic = Dynamic;

    fn dynamic(&self) -> Option<Dynamic> {
        Some(Dynamic {
            robots: self.robots,
            k: self.k,
            t0: self.t0,
            route_state: self.route_state,
        })
    }

    fn restore(&mut self, d: Dynamic) -> Result<(), ModelError> {
        let st = &d.route_state;
        let robots_finite = d.robots.iter().all(|r| {
            [r.x, r.y, r.theta, r.vx_odom, r.vy_odom, r.r[0], r.r[1], r.w[0], r.w[1]]
                .iter()
                .all(|x| x.is_finite())
        });
        let route_finite = [st.s, st.v, st.dwell, d.t0].iter().all(|x| x.is_finite());
        if !(robots_finite && route_finite) {
            return Err(ModelError::BadState(
                "a robot or the route holds a non-finite value".into(),
            ));
        }
        if st.leg + 1 >= self.route.n || st.lap >= self.route.laps {
            return Err(ModelError::BadState(format!(
                "leg {} of lap {} on a route with {} waypoints and {} laps",
                st.leg, st.lap, self.route.n, self.route.laps
            )));
        }
        self.robots = d.robots;
        self.k = d.k;
        self.t0 = d.t0;
        self.route_state = d.route_state;
        Ok(())
    }
}
