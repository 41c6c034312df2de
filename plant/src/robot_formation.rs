//! The paper's leader–follower formation of four differential-drive robots (§4.B).
//!
//! Kinematics (eq 4.1, heading updated first and the position moved along the new
//! heading): `θ' = θ + ω·Ts`, `x' = x + v·cos θ'·Ts`, `y' = y + v·sin θ'·Ts`. Commands are
//! wheel speeds (eq 4.3), limited to `wheel_speed_max` by scaling both wheels alike (the
//! path curvature is kept), and mapped back to `v = R/2·(ω_R + ω_L)`,
//! `ω = R/O·(ω_R − ω_L)` (eq 4.2; the paper's second line is garbled, this is its
//! inverse of eq 4.3).
//!
//! Each robot tracks a reference point `r` with a local controller: the desired velocity
//! `ṙ + k_p·(r − p̂)` from its own measured position `p̂ = link[i,i]`, driven at the
//! desired heading with gain `k_θ`.
//! - The leader's `r` is a point moving from `start` towards `destination` at
//!   `ref_speed` (paper Fig. 6), stopping there.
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

use std::f64::consts::PI;

use fmi_export::{
    DefaultExperiment, Experiment, FmuModel, InstantiateContext, Log, ModelError, ModelInfo, SnapshotReader,
    SnapshotWriter, Variable,
};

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
    /// `robot[i].<field>` = OUTPUT_BASE + 10(i−1) + field index.
    pub const OUTPUT_BASE: u32 = 100;
    /// `link[j,i].x` = LINK_BASE + 100 j + 10 i, `.y` one more.
    pub const LINK_BASE: u32 = 1000;
}

const OUTPUT_FIELDS: [(&str, &str, &str); 9] = [
    ("x", "m", "true position along X"),
    ("y", "m", "true position along Y"),
    ("theta", "rad", "true heading"),
    ("x_meas", "m", "position sensor, X (true position plus sensor noise)"),
    ("y_meas", "m", "position sensor, Y"),
    (
        "vx_odom",
        "m/s",
        "velocity along X from wheel odometry and heading (independent of the position sensor)",
    ),
    ("vy_odom", "m/s", "velocity along Y from wheel odometry and heading"),
    ("ref_x", "m", "reference point of the local controller, X"),
    ("ref_y", "m", "reference point of the local controller, Y"),
];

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
    seed: i32,
    formation: [[f64; 2]; N],
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Robot {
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

pub struct RobotFormation {
    p: Params,
    robots: [Robot; N],
    /// `links[i][j][axis]`: robot j's position as received by robot i.
    links: [[[f64; 2]; N]; N],
    /// Samples processed so far; the state is at time `t0 + k·Ts`.
    k: u64,
    t0: f64,
}

impl RobotFormation {
    fn initial_robots(p: &Params) -> [Robot; N] {
        let heading = (p.destination[1] - p.start[1]).atan2(p.destination[0] - p.start[0]);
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

    /// The leader's reference point and its rate at time `t` after the start.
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
    fn command(&self, theta: f64, vd: [f64; 2]) -> (f64, f64) {
        let p = &self.p;
        let speed = vd[0].hypot(vd[1]);
        if speed < 1e-12 {
            return (0.0, 0.0);
        }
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
        let (leader_r, leader_rate) = self.leader_reference(t);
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
            robot.vx_odom = v * robot.theta.cos();
            robot.vy_odom = v * robot.theta.sin();
            robot.x += robot.vx_odom * ts;
            robot.y += robot.vy_odom * ts;
            if i > 0 {
                robot.r[0] += rate[i][0] * ts;
                robot.r[1] += rate[i][1] * ts;
            }
        }
        self.k += 1;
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
        seed: 1,
        formation: FORMATION,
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
            Variable::real_parameter("sample_period", vr::SAMPLE_PERIOD, d.sample_period, "s", "Sampling period Ts of the controllers (Table 4.4)"),
            Variable::real_parameter("start_x", vr::START_X, d.start[0], "m", "Initial leader position, X (Table 4.4)"),
            Variable::real_parameter("start_y", vr::START_Y, d.start[1], "m", "Initial leader position, Y (Table 4.4)"),
            Variable::real_parameter("destination_x", vr::DEST_X, d.destination[0], "m", "Destination, X (Table 4.4)"),
            Variable::real_parameter("destination_y", vr::DEST_Y, d.destination[1], "m", "Destination, Y (Table 4.4)"),
            Variable::real_parameter("ref_speed", vr::REF_SPEED, d.ref_speed, "m/s", "Speed of the leader's reference point along the straight path").real_range(Some(0.0), None),
            Variable::real_parameter("wheel_speed_max", vr::WHEEL_SPEED_MAX, d.wheel_speed_max, "rad/s", "Wheel angular speed limit").real_range(Some(1e-6), None),
            Variable::real_parameter("consensus_gain", vr::CONSENSUS_GAIN, d.consensus_gain, "1/s", "Consensus gain k of the offset-form update (eqs 4.12-4.13)").real_range(Some(0.0), None),
            Variable::real_parameter("consensus_integral_gain", vr::CONSENSUS_INTEGRAL_GAIN, d.consensus_integral_gain, "1/s2", "Integral gain k_I of the consensus (removes the lag behind a moving leader; 0 gives the plain offset form)").real_range(Some(0.0), None),
            Variable::real_parameter("position_gain", vr::POSITION_GAIN, d.position_gain, "1/s", "Local controller: gain on the position error").real_range(Some(0.0), None),
            Variable::real_parameter("heading_gain", vr::HEADING_GAIN, d.heading_gain, "1/s", "Local controller: gain on the heading error").real_range(Some(0.0), None),
            Variable::real_parameter("noise_std", vr::NOISE_STD, d.noise_std, "m", "Standard deviation of the Gaussian position-sensor noise").real_range(Some(0.0), None),
            Variable::integer_parameter("seed", vr::SEED, d.seed, "Seed of the sensor noise"),
        ];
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
                v.push(Variable::real_input(
                    format!("link[{},{}].{name}", j + 1, i + 1),
                    link_vr(j, i, axis),
                    start,
                    "m",
                    format!(
                        "Position {name} of robot {} as received by robot {}'s controller ({what})",
                        j + 1,
                        i + 1
                    ),
                ));
            }
        }
        v
    }

    fn new(_ctx: &InstantiateContext) -> Result<Self, ModelError> {
        let p = default_params();
        Ok(RobotFormation {
            robots: Self::initial_robots(&p),
            p,
            links: [[[0.0; 2]; N]; N],
            k: 0,
            t0: 0.0,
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
            r if (vr::FORMATION_BASE..vr::FORMATION_BASE + 2 * N as u32).contains(&r) => {
                let k = (r - vr::FORMATION_BASE) as usize;
                p.formation[k / 2][k % 2]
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
            r => {
                let k = (r - vr::FORMATION_BASE) as usize;
                p.formation[k / 2][k % 2] = x;
            }
        }
        // Parameters move the initial poses; the state is rebuilt until the run starts.
        self.robots = Self::initial_robots(&self.p);
        Ok(())
    }

    fn get_integer(&self, _vr: u32) -> i32 {
        self.p.seed
    }

    fn set_integer(&mut self, _vr: u32, value: i32) -> Result<(), ModelError> {
        self.p.seed = value;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, experiment: &Experiment) -> Result<(), ModelError> {
        self.t0 = experiment.start_time;
        self.robots = Self::initial_robots(&self.p);
        self.k = 0;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &dyn Log) -> Result<(), ModelError> {
        let ts = self.p.sample_period;
        let eps = 1e-9 * ts;
        while self.t0 + self.k as f64 * ts < t + h - eps {
            self.sample();
        }
        Ok(())
    }

    fn save(&self, w: &mut SnapshotWriter) {
        let p = &self.p;
        for x in [
            p.wheel_radius,
            p.wheelbase,
            p.sample_period,
            p.start[0],
            p.start[1],
            p.destination[0],
            p.destination[1],
            p.ref_speed,
            p.wheel_speed_max,
            p.consensus_gain,
            p.consensus_integral_gain,
            p.position_gain,
            p.heading_gain,
            p.noise_std,
        ] {
            w.f64(x);
        }
        w.i32(p.seed);
        for b in p.formation.iter().flatten() {
            w.f64(*b);
        }
        for r in &self.robots {
            for x in [r.x, r.y, r.theta, r.vx_odom, r.vy_odom, r.r[0], r.r[1], r.w[0], r.w[1]] {
                w.f64(x);
            }
        }
        for x in self.links.iter().flatten().flatten() {
            w.f64(*x);
        }
        w.u64(self.k);
        w.f64(self.t0);
    }

    fn load(&mut self, rd: &mut SnapshotReader<'_>) -> Result<(), ModelError> {
        let p = &mut self.p;
        let ([sx, sy], [dx, dy]) = (&mut p.start, &mut p.destination);
        for x in [
            &mut p.wheel_radius,
            &mut p.wheelbase,
            &mut p.sample_period,
            sx,
            sy,
            dx,
            dy,
            &mut p.ref_speed,
            &mut p.wheel_speed_max,
            &mut p.consensus_gain,
            &mut p.consensus_integral_gain,
            &mut p.position_gain,
            &mut p.heading_gain,
            &mut p.noise_std,
        ] {
            *x = rd.f64()?;
        }
        p.seed = rd.i32()?;
        for b in p.formation.iter_mut().flatten() {
            *b = rd.f64()?;
        }
        for r in &mut self.robots {
            let ([r0, r1], [w0, w1]) = (&mut r.r, &mut r.w);
            for x in [
                &mut r.x,
                &mut r.y,
                &mut r.theta,
                &mut r.vx_odom,
                &mut r.vy_odom,
                r0,
                r1,
                w0,
                w1,
            ] {
                *x = rd.f64()?;
            }
        }
        for x in self.links.iter_mut().flatten().flatten() {
            *x = rd.f64()?;
        }
        self.k = rd.u64()?;
        self.t0 = rd.f64()?;
        Ok(())
    }
}
