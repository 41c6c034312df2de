//! The attack source: injects a false-data signal `a(t)` into one link, `y_attacked = y + a`.
//!
//! Every kind except `replay` is a pure function of time (and, for noise, of the sample
//! index and the seed), so outputs depend on the current input and time only. The
//! injection is active for `t_start ≤ t < t_stop`, with `τ = t − t_start`:
//! - `bias`: `A`; `ramp`: `rate·τ`;
//! - `chirp`: `A·sin(2π(f0·τ + (f1 − f0)/(2T)·τ²))`, a linear sweep from f0 to f1 over
//!   `T = t_stop − t_start` (the paper's attack: A = 4, 0.2 → 2 Hz over 7 s, from 3 s);
//! - `sines` / `squares`: `A·Σ_c sin(2π f_c τ + φ_c)` (or its sign) over `components`
//!   frequencies spread evenly over [f0, f1], phases drawn from `seed`;
//! - `noise`: white Gaussian noise of standard deviation `A` per sample;
//! - `replay`: the link carries what it carried `replay_delay` seconds earlier.

use std::f64::consts::TAU;

use fmi_export::{
    DefaultExperiment, EnumerationType, Experiment, FmuModel, InstantiateContext, Log, ModelError, ModelInfo, Variable,
    MAX_SAMPLES_PER_STEP, MIN_SAMPLE_PERIOD,
};
use serde::{Deserialize, Serialize};

use crate::noise::{gaussian_at, uniform_at};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    None = 0,
    Bias = 1,
    Ramp = 2,
    Chirp = 3,
    Sines = 4,
    Squares = 5,
    Noise = 6,
    Replay = 7,
}

const KINDS: [(Kind, &str, &str); 8] = [
    (Kind::None, "none", "no injection"),
    (Kind::Bias, "bias", "constant offset of the amplitude"),
    (Kind::Ramp, "ramp", "offset growing at ramp_rate"),
    (
        Kind::Chirp,
        "chirp",
        "linear frequency sweep from f0 to f1 over the active window",
    ),
    (
        Kind::Sines,
        "sines",
        "sum of sinusoids at frequencies spread over [f0, f1]",
    ),
    (
        Kind::Squares,
        "squares",
        "sum of square waves at frequencies spread over [f0, f1]",
    ),
    (
        Kind::Noise,
        "noise",
        "white Gaussian noise, standard deviation = amplitude",
    ),
    (
        Kind::Replay,
        "replay",
        "replays the signal recorded replay_delay earlier",
    ),
];

mod vr {
    pub const KIND: u32 = 1;
    pub const AMPLITUDE: u32 = 2;
    pub const F0: u32 = 3;
    pub const F1: u32 = 4;
    pub const T_START: u32 = 5;
    pub const T_STOP: u32 = 6;
    pub const SEED: u32 = 7;
    pub const RAMP_RATE: u32 = 8;
    pub const COMPONENTS: u32 = 9;
    pub const REPLAY_DELAY: u32 = 10;
    pub const SAMPLE_PERIOD: u32 = 11;
    pub const Y: u32 = 20;
    pub const Y_ATTACKED: u32 = 30;
    pub const A: u32 = 31;
}

#[derive(Clone, Debug, PartialEq)]
struct Params {
    kind: Kind,
    amplitude: f64,
    f0: f64,
    f1: f64,
    t_start: f64,
    t_stop: f64,
    seed: i32,
    ramp_rate: f64,
    components: i32,
    replay_delay: f64,
    sample_period: f64,
}

/// The most samples the replay buffer holds (8 MB): `replay_delay / sample_period` beyond
/// it is refused at initialisation.
pub const MAX_REPLAY_SAMPLES: u64 = 1_000_000;

/// What an FMU state carries beyond the parameters and the input.
#[derive(Serialize, Deserialize)]
pub struct Dynamic {
    time: f64,
    history: Vec<f64>,
    recorded: u64,
}

pub struct AttackSource {
    p: Params,
    y: f64,
    time: f64,
    /// Replay ring buffer of past inputs, one per sample period (sized at initialisation;
    /// one element unless the kind is replay).
    history: Vec<f64>,
    recorded: u64,
}

impl AttackSource {
    /// The injection at time `t` for input `y`.
    fn attack(&self, t: f64, y: f64) -> f64 {
        let p = &self.p;
        if !(p.t_start <= t && t < p.t_stop) {
            return 0.0;
        }
        let tau = t - p.t_start;
        match p.kind {
            Kind::None => 0.0,
            Kind::Bias => p.amplitude,
            Kind::Ramp => p.ramp_rate * tau,
            Kind::Chirp => {
                let sweep = p.t_stop - p.t_start;
                p.amplitude * (TAU * (p.f0 * tau + (p.f1 - p.f0) / (2.0 * sweep) * tau * tau)).sin()
            }
            Kind::Sines | Kind::Squares => {
                let n = p.components.max(1);
                let s: f64 = (0..n)
                    .map(|c| {
                        let f = if n == 1 {
                            p.f0
                        } else {
                            p.f0 + (p.f1 - p.f0) * c as f64 / (n - 1) as f64
                        };
                        let phase = TAU * uniform_at(p.seed as i64, 100 + c as u64, 0);
                        let s = (TAU * f * tau + phase).sin();
                        if p.kind == Kind::Squares {
                            s.signum()
                        } else {
                            s
                        }
                    })
                    .sum();
                p.amplitude * s / n as f64
            }
            Kind::Noise => p.amplitude * gaussian_at(p.seed as i64, 7, (t / p.sample_period).round() as u64),
            Kind::Replay => {
                let lag = (p.replay_delay / p.sample_period).round() as u64;
                if self.recorded >= lag && lag > 0 {
                    let idx = ((self.recorded - lag) % self.history.len() as u64) as usize;
                    self.history[idx] - y
                } else {
                    0.0
                }
            }
        }
    }
}

impl FmuModel for AttackSource {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "AttackSource",
            model_identifier: "AttackSource",
            description: "False data injection on one signal: y_attacked = y + a, with the injected a as ground truth",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 15.0,
                step_size: 0.05,
            },
            needs_resources: false,
            enumerations: vec![EnumerationType {
                name: "AttackKind",
                items: KINDS.iter().map(|&(k, n, d)| (n, k as i32, d)).collect(),
            }],
        }
    }

    fn variables() -> Vec<Variable> {
        vec![
            Variable::enum_parameter(
                "kind",
                vr::KIND,
                "AttackKind",
                Kind::Chirp as i32,
                "Attack kind: 0=none, 1=bias, 2=ramp, 3=chirp, 4=sines, 5=squares, 6=noise, 7=replay",
            ),
            Variable::real_parameter(
                "amplitude",
                vr::AMPLITUDE,
                4.0,
                "m",
                "Amplitude A (bias offset, peak of chirp and sums, noise standard deviation)",
            ),
            Variable::real_parameter(
                "f0",
                vr::F0,
                0.2,
                "Hz",
                "Start frequency of the chirp; lowest frequency of sines/squares",
            )
            .real_range(Some(0.0), None),
            Variable::real_parameter(
                "f1",
                vr::F1,
                2.0,
                "Hz",
                "End frequency of the chirp; highest frequency of sines/squares",
            )
            .real_range(Some(0.0), None),
            Variable::real_parameter("t_start", vr::T_START, 3.0, "s", "Start of the injection"),
            Variable::real_parameter("t_stop", vr::T_STOP, 10.0, "s", "End of the injection (exclusive)"),
            Variable::integer_parameter(
                "seed",
                vr::SEED,
                1,
                "Seed of noise samples and of the phases of sines/squares",
            ),
            Variable::real_parameter("ramp_rate", vr::RAMP_RATE, 0.1, "m/s", "Slope of the ramp"),
            Variable::integer_parameter("components", vr::COMPONENTS, 3, "Number of components of sines/squares")
                .integer_range(Some(1), Some(64)),
            Variable::real_parameter(
                "replay_delay",
                vr::REPLAY_DELAY,
                2.0,
                "s",
                "How far back replay reaches",
            )
            .real_range(Some(0.0), Some(3600.0)),
            Variable::real_parameter(
                "sample_period",
                vr::SAMPLE_PERIOD,
                0.05,
                "s",
                "Sample period of the link (noise sample index and replay recording)",
            )
            .real_range(Some(MIN_SAMPLE_PERIOD), None),
            Variable::real_input("y", vr::Y, 0.0, "m", "The genuine signal on the link"),
            Variable::real_output("y_attacked", vr::Y_ATTACKED, "m", "The signal as it arrives: y + a")
                .depends_on(&[vr::Y]),
            Variable::real_output("a", vr::A, "m", "The injected signal (ground truth for evaluation)")
                .depends_on(&[vr::Y]),
        ]
    }

    fn new(_ctx: &InstantiateContext) -> Result<Self, ModelError> {
        Ok(AttackSource {
            p: Params {
                kind: Kind::Chirp,
                amplitude: 0.0,
                f0: 0.0,
                f1: 0.0,
                t_start: 0.0,
                t_stop: 0.0,
                seed: 0,
                ramp_rate: 0.0,
                components: 1,
                replay_delay: 0.0,
                sample_period: 1.0,
            },
            y: 0.0,
            time: 0.0,
            history: Vec::new(),
            recorded: 0,
        })
    }

    fn get_real(&self, r: u32) -> f64 {
        let p = &self.p;
        match r {
            vr::AMPLITUDE => p.amplitude,
            vr::F0 => p.f0,
            vr::F1 => p.f1,
            vr::T_START => p.t_start,
            vr::T_STOP => p.t_stop,
            vr::RAMP_RATE => p.ramp_rate,
            vr::REPLAY_DELAY => p.replay_delay,
            vr::SAMPLE_PERIOD => p.sample_period,
            vr::Y => self.y,
            vr::Y_ATTACKED => self.y + self.attack(self.time, self.y),
            _ => self.attack(self.time, self.y),
        }
    }

    fn set_real(&mut self, r: u32, x: f64) -> Result<(), ModelError> {
        let p = &mut self.p;
        match r {
            vr::AMPLITUDE => p.amplitude = x,
            vr::F0 => p.f0 = x,
            vr::F1 => p.f1 = x,
            vr::T_START => p.t_start = x,
            vr::T_STOP => p.t_stop = x,
            vr::RAMP_RATE => p.ramp_rate = x,
            vr::REPLAY_DELAY => p.replay_delay = x,
            vr::SAMPLE_PERIOD if x <= 0.0 => return Err(ModelError::invalid("sample_period", x, "must be > 0")),
            vr::SAMPLE_PERIOD => p.sample_period = x,
            _ => self.y = x,
        }
        Ok(())
    }

    fn get_integer(&self, r: u32) -> i32 {
        match r {
            vr::KIND => self.p.kind as i32,
            vr::SEED => self.p.seed,
            _ => self.p.components,
        }
    }

    fn set_integer(&mut self, r: u32, x: i32) -> Result<(), ModelError> {
        match r {
            vr::KIND => {
                self.p.kind = KINDS
                    .iter()
                    .find(|(k, ..)| *k as i32 == x)
                    .map(|(k, ..)| *k)
                    .ok_or_else(|| ModelError::invalid("kind", x, "unknown attack kind"))?
            }
            vr::SEED => self.p.seed = x,
            _ => self.p.components = x,
        }
        Ok(())
    }

    fn exit_initialization_mode(&mut self, experiment: &Experiment) -> Result<(), ModelError> {
        if self.p.t_stop < self.p.t_start {
            return Err(ModelError::invalid(
                "t_stop",
                self.p.t_stop,
                format!("must be >= t_start = {}", self.p.t_start),
            ));
        }
        self.time = experiment.start_time;
        let lag = (self.p.replay_delay / self.p.sample_period).round();
        if self.p.kind == Kind::Replay && lag > MAX_REPLAY_SAMPLES as f64 {
            return Err(ModelError::invalid(
                "replay_delay",
                self.p.replay_delay,
                format!(
                    "replay_delay / sample_period = {lag:.3e} samples; the replay buffer holds at most {MAX_REPLAY_SAMPLES}"
                ),
            ));
        }
        let len = if self.p.kind == Kind::Replay {
            lag as usize + 1
        } else {
            1
        };
        self.history = vec![0.0; len];
        self.recorded = 0;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &dyn Log) -> Result<(), ModelError> {
        // The input at this communication point is held over the step: one recorded sample
        // per sample period it spans (at least one).
        let span = h / self.p.sample_period;
        if span > MAX_SAMPLES_PER_STEP as f64 {
            return Err(ModelError::Failed(format!(
                "The step of {h} s spans {span:.3e} sample periods of {} s; at most {MAX_SAMPLES_PER_STEP} are processed in one fmi2DoStep (take smaller steps).",
                self.p.sample_period
            )));
        }
        let n = self.history.len() as u64;
        let samples = (span.round() as u64).max(1);
        // A lost (non-finite) sample is not recorded: the replay carries the last finite one.
        let y = if self.y.is_finite() || self.recorded == 0 {
            self.y
        } else {
            self.history[((self.recorded - 1) % n) as usize]
        };
        let y = if y.is_finite() { y } else { 0.0 };
        for _ in 0..samples.min(n) {
            self.history[(self.recorded % n) as usize] = y;
            self.recorded += 1;
        }
        self.recorded += samples.saturating_sub(n);
        self.time = t + h;
        Ok(())
    }

    const STATE_VERSION: u32 = 1;
    type Dynamic = Dynamic;

    fn dynamic(&self) -> Option<Dynamic> {
        (!self.history.is_empty()).then(|| Dynamic {
            time: self.time,
            history: self.history.clone(),
            recorded: self.recorded,
        })
    }

    fn restore(&mut self, d: Dynamic) -> Result<(), ModelError> {
        if d.history.len() != self.history.len() || !d.time.is_finite() || d.history.iter().any(|x| !x.is_finite()) {
            return Err(ModelError::BadState(format!(
                "a replay buffer of {} samples at t = {} for a configuration of {}",
                d.history.len(),
                d.time,
                self.history.len()
            )));
        }
        self.time = d.time;
        self.history = d.history;
        self.recorded = d.recorded;
        Ok(())
    }
}
