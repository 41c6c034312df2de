//! The `FdiMitigation` model: one measured signal in, the corrected signal out.
//!
//! Sampled-data semantics: one sample every `sample_period` from the start time.
//! - Setting an input at a communication point that is a sample instant re-evaluates that
//!   sample against the committed state, and the outputs show the result at once (direct
//!   feedthrough, no `fmi2DoStep` needed).
//! - `fmi2DoStep` commits that sample into the state and processes every further sample
//!   instant inside the step with the inputs held. After it, the outputs show the last
//!   processed sample until an input is set again (so a master that reads outputs right
//!   after the step, like fmpy's SSP runner, records the committed samples).
//! - Setting an input between sample instants changes what the next sample will read,
//!   not the outputs.
//!
//! `y_reference` (0 unless connected): the pipeline runs on `y_measured − y_reference` and
//! `y_corrected` adds it back (exactly `y_measured` where the sample passes); a non-finite
//! reference stands for the last finite one, which the FMU state carries.
//!
//! Forecaster behind the residual gate of `fdi_pipeline::estimator`, chosen by the
//! `forecaster` parameter:
//! - `least_squares` (default): the least-squares AR(p) forecaster, ARX with `aux_rate`
//!   when `use_aux_rate`; `complexity_level` and `confidence` report 0, `selected_model` 1.
//! - `learned_stack`: Stage I classifies the trusted window every `M − L` samples, eq 3.13
//!   picks the base model, and it forecasts (`fdi_models::StackForecaster`); the three
//!   outputs report the classification and the model in use.
//! - a base model's `selected_model` number (2..=9): that model of the stack alone, for
//!   comparing the base models in closed loop; Stage I still classifies and reports.
//!
//! The models (`resources/models/selection.json` and the ONNX files it names) are read and
//! verified against their sha256 once, in `fmi2Instantiate`; tract parses and optimises
//! them once, at the first `fmi2ExitInitializationMode` that asks for a learned forecaster
//! (so `least_squares` never pays for it). Both are shared by every later reset,
//! (re)initialisation and state restore of the instance; no file is read after
//! instantiation. An FMU given no resources runs `least_squares` only.

use std::sync::Arc;

use fdi_models::filter::{Filter, FilterConfig, ForecasterKind, Models, Output, Reference};
use fdi_pipeline::estimator::{DegradedPolicy, LevelShift, MitigatorState, Mode};
use fmi_export::{
    DefaultExperiment, EnumerationType, Experiment, FmuModel, InstantiateContext, Log, ModelError, ModelInfo, Variable,
    MIN_SAMPLE_PERIOD,
};
use serde::{Deserialize, Serialize};

pub use fdi_models::filter::{DEFAULT_MAX_MITIGATION, DEFAULT_RECKON_HORIZON, DEFAULT_RECKON_TEST_HORIZON};

pub mod vr {
    pub const SAMPLE_PERIOD: u32 = 1;
    pub const AR_ORDER: u32 = 2;
    pub const WINDOW: u32 = 3;
    pub const USE_AUX_RATE: u32 = 4;
    pub const MODE: u32 = 5;
    pub const CUSUM_DRIFT: u32 = 6;
    pub const CUSUM_THRESHOLD: u32 = 7;
    pub const JUMP_THRESHOLD: u32 = 8;
    pub const CLEAR_THRESHOLD: u32 = 9;
    pub const CLEAR_SAMPLES: u32 = 10;
    pub const RESIDUAL_FLOOR: u32 = 11;
    pub const WARMUP: u32 = 12;
    pub const DRIFT_HORIZON: u32 = 13;
    pub const DRIFT_WINDOW: u32 = 14;
    pub const FORECASTER: u32 = 15;
    pub const MAX_MITIGATION: u32 = 16;
    pub const DEGRADED_POLICY: u32 = 17;
    pub const RATE_LIMIT: u32 = 18;
    pub const TREND_WINDOW: u32 = 19;
    pub const LEVEL_SHIFT: u32 = 22;
    pub const MAX_DEAD_RECKONING: u32 = 23;
    pub const ACCEL_LIMIT: u32 = 24;
    pub const RECKON_HORIZON: u32 = 25;
    pub const CLASSIFIER_STEPS: u32 = 26;
    pub const RATE_TOLERANCE: u32 = 27;
    pub const RECKON_TEST_HORIZON: u32 = 28;
    pub const GAIN_BAND: u32 = 29;
    pub const FOLLOW_AT_PLANT_PACE: u32 = 38;
    pub const PACE_FLOOR: u32 = 39;
    pub const PASS_WIDEBAND: u32 = 41;
    pub const RELATIVE_RATE_LIMIT: u32 = 42;
    pub const RELATIVE_PASS_WIDEBAND: u32 = 43;
    pub const Y_MEASURED: u32 = 20;
    pub const AUX_RATE: u32 = 21;
    pub const Y_REFERENCE: u32 = 40;
    pub const Y_CORRECTED: u32 = 30;
    pub const ATTACK_ESTIMATE: u32 = 31;
    pub const ALARM: u32 = 32;
    pub const COMPLEXITY_LEVEL: u32 = 33;
    pub const CONFIDENCE: u32 = 34;
    pub const SELECTED_MODEL: u32 = 35;
    pub const RESIDUAL_SCORE: u32 = 36;
    pub const STATUS: u32 = 37;
}

/// The folder of the learned models inside the FMU's `resources/`.
pub const MODELS_DIR: &str = "models";

/// The FMU: the variable table and the FMI glue around one [`Filter`] (the composition of
/// the online pipeline lives in `fdi_models::filter`, shared with the zenoh bridge).
pub struct FdiMitigation {
    cfg: FilterConfig,
    /// Read at instantiation; Err says why there are none.
    models: Result<Arc<Models>, String>,
    /// Built at `fmi2ExitInitializationMode`, from the parameters.
    filter: Option<Filter>,
    y: f64,
    aux: f64,
    /// `y_reference` as set.
    reference: f64,
    /// The last finite `y_reference` committed: what a non-finite one stands for (0 before
    /// any).
    held_reference: Reference,
    t0: f64,
    time: f64,
    /// Samples committed; the next sample instant is `t0 + k·Ts`.
    k: u64,
    /// What the outputs show now.
    current: Output,
    /// Alarm state of the last committed sample, for event messages.
    last_alarm: bool,
    /// The event that the relative settings are in force was logged (once per
    /// initialisation).
    said_relative: bool,
}

/// What an FMU state carries beyond the parameters and the inputs.
#[derive(Serialize, Deserialize)]
pub struct Dynamic {
    t0: f64,
    time: f64,
    k: u64,
    current: Output,
    last_alarm: bool,
    held_reference: f64,
    /// The filter takes the stream relative to the reference ([`Filter::take_relative`]).
    relative: bool,
    mitigator: MitigatorState,
}

impl FdiMitigation {
    /// An instance on models read elsewhere (a master that runs many instances reads them
    /// once and shares them); Err: the learned forecasters fail their initialisation
    /// with this message.
    pub fn with_models(models: Result<Arc<Models>, String>) -> Self {
        FdiMitigation {
            cfg: FilterConfig::default(),
            models,
            filter: None,
            y: 0.0,
            aux: 0.0,
            reference: 0.0,
            held_reference: Reference::default(),
            t0: 0.0,
            time: 0.0,
            k: 0,
            current: Output::default(),
            last_alarm: false,
            said_relative: false,
        }
    }

    fn at_sample_instant(&self) -> bool {
        let ts = self.cfg.sample_period;
        (self.t0 + self.k as f64 * ts - self.time).abs() <= 1e-9 * ts.max(self.time.abs())
    }

    /// The reference the sample is taken relative to: `y_reference`, or the last finite one
    /// where it is not finite.
    fn reference(&self) -> f64 {
        self.held_reference.resolve(self.reference).unwrap_or(0.0)
    }

    /// Once `y_reference` is connected (non-zero), the filter takes the stream relative to it:
    /// the relative settings from then on ([`Filter::take_relative`]).
    fn take_relative_if_connected(&mut self, r: f64) {
        if r != 0.0 {
            if let Some(f) = self.filter.as_mut() {
                f.take_relative();
            }
        }
    }

    /// Re-evaluates the outputs after an input changed or time moved.
    fn refresh(&mut self) {
        if self.at_sample_instant() {
            let r = self.reference();
            self.take_relative_if_connected(r);
            if let Some(f) = self.filter.as_mut() {
                self.current = Output::relative(&f.evaluate(self.y - r, self.aux), self.y, r);
            }
        }
    }

    fn level_shift_code(&self) -> i32 {
        match self.cfg.level_shift {
            LevelShift::Accept => 0,
            LevelShift::Remove => 1,
        }
    }

    fn policy_code(&self) -> i32 {
        match self.cfg.degraded_policy {
            DegradedPolicy::PassThrough => 0,
            DegradedPolicy::Hold => 1,
        }
    }

    fn mode_code(&self) -> i32 {
        match self.cfg.mode {
            Mode::Gated => 0,
            Mode::Paper => 1,
        }
    }
}

/// The items of the `forecaster` enumeration: the two pipelines, then each base model alone.
fn forecaster_kinds() -> Vec<(&'static str, i32, &'static str)> {
    let mut items = vec![
        (
            "least_squares",
            ForecasterKind::LeastSquares.code(),
            "least-squares AR(p), ARX with aux_rate",
        ),
        (
            "learned_stack",
            ForecasterKind::LearnedStack.code(),
            "Stage I classifier and eq 3.13 selection among the base models of resources/models (signal only)",
        ),
    ];
    items.extend(fdi_models::online::MODEL_NUMBERS.iter().map(|&(name, n)| {
        (
            name,
            n,
            "this base model of resources/models alone; Stage I still reports",
        )
    }));
    items
}

/// Reads the learned models from `resources/models/`; Err when the FMU has none. Present
/// but unusable (a changed or missing file, a bad config, a path outside the folder): only
/// the learned forecasters need them, so `least_squares` still runs and a learned
/// forecaster fails its initialisation with this message.
fn read_models(resources: Option<&std::path::Path>) -> Result<Arc<Models>, String> {
    let Some(dir) = resources.map(|r| r.join(MODELS_DIR)) else {
        return Err("the importer gave no resource location".into());
    };
    Models::read(&dir)
}

impl FmuModel for FdiMitigation {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "FdiMitigation",
            model_identifier: "FdiMitigation",
            description: "Online mitigation of false data injection on a measured signal: forecasts the signal from trusted history, detects the injection from the residual, outputs the corrected signal",
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 15.0, step_size: 0.05 },
            needs_resources: false,
            enumerations: vec![
                EnumerationType {
                    name: "MitigationMode",
                    items: vec![("gated", 0, "trusted history and residual gate (recommended)"), ("paper", 1, "the paper's literal eqs 3.15-3.16: output is always the prediction from the compromised series")],
                },
                EnumerationType {
                    name: "ForecasterKind",
                    items: forecaster_kinds(),
                },
            ],
        }
    }

    fn variables() -> Vec<Variable> {
        let d = FilterConfig::default();
        let signal = &[vr::Y_MEASURED, vr::AUX_RATE, vr::Y_REFERENCE];
        vec![
            Variable::real_parameter("sample_period", vr::SAMPLE_PERIOD, 0.05, "s", "Sampling period Ts of the measured signal: one sample per period").real_range(Some(MIN_SAMPLE_PERIOD), None),
            Variable::integer_parameter("ar_order", vr::AR_ORDER, d.ar_order as i32, "Order p of the least-squares AR forecaster (on increments)").integer_range(Some(0), Some(fdi_pipeline::estimator::MAX_ORDER as i32)),
            Variable::integer_parameter("window", vr::WINDOW, d.window as i32, "Rows of trusted history the forecaster is fitted on (the paper's window k)").integer_range(Some(1), Some(100_000)),
            Variable::boolean_parameter("use_aux_rate", vr::USE_AUX_RATE, d.use_aux_rate, "Dead-reckon with aux_rate (the rate of the measured quantity from an independent source, e.g. wheel odometry) and enable the drift test. The rate must be the measured quantity's derivative: a gain error beyond rate_tolerance hands the run over to signal only (README, \"With odometry, a rate with a scale error\")"),
            Variable::enum_parameter("mode", vr::MODE, "MitigationMode", 0, "0=gated (trusted history, residual gate), 1=paper (literal eqs 3.15-3.16)"),
            Variable::enum_parameter("forecaster", vr::FORECASTER, "ForecasterKind", ForecasterKind::LeastSquares.code(), "0=least_squares (AR(p)/ARX), 1=learned_stack (Stage I + eq 3.13 selection among the base models in resources/models), 2..9=one base model alone (numbers of selected_model); the learned ones read the signal only, sigma = running RMS of their residuals"),
            Variable::real_parameter("cusum_drift", vr::CUSUM_DRIFT, d.cusum_drift, "", "CUSUM drift kappa, in residual standard deviations"),
            Variable::real_parameter("cusum_threshold", vr::CUSUM_THRESHOLD, d.cusum_threshold, "", "CUSUM decision threshold h, in residual standard deviations"),
            Variable::real_parameter("jump_threshold", vr::JUMP_THRESHOLD, d.jump_threshold, "", "A single residual beyond this many standard deviations raises the alarm at once"),
            Variable::real_parameter("clear_threshold", vr::CLEAR_THRESHOLD, d.clear_threshold, "", "Consistency band for clearing the alarm, in residual standard deviations"),
            Variable::integer_parameter("clear_samples", vr::CLEAR_SAMPLES, d.clear_samples as i32, "Consecutive consistent samples that clear the alarm").integer_range(Some(1), Some(100_000)),
            Variable::real_parameter("residual_floor", vr::RESIDUAL_FLOOR, d.residual_floor, "", "Lower bound of the residual standard deviation, in signal units"),
            Variable::real_parameter("drift_horizon", vr::DRIFT_HORIZON, d.drift_horizon, "", "Samples in alarm after which the clearing band has widened by sqrt(2) (allows for the drift of a free-running forecast)"),
            Variable::integer_parameter("drift_window", vr::DRIFT_WINDOW, d.drift_window as i32, "Horizon in samples of the drift test (measurement against the forecast chained over this many samples); used only with use_aux_rate, 0 = off").integer_range(Some(0), Some(10_000)),
            Variable::real_parameter("max_mitigation", vr::MAX_MITIGATION, DEFAULT_MAX_MITIGATION, "s", "Longest an alarm may last; after it the output follows degraded_policy and status reports 2 (degraded) until the measurement is consistent with itself again. 0 = unbounded (a free run may then extrapolate for ever)").real_range(Some(0.0), None),
            Variable::real_parameter("max_dead_reckoning", vr::MAX_DEAD_RECKONING, 0.0, "s", "With use_aux_rate: longest an alarm may last (the forecast is dead reckoning from aux_rate, whose error grows only with the rate's own error); 0 = unbounded (default)").real_range(Some(0.0), None),
            Variable::real_parameter("reckon_horizon", vr::RECKON_HORIZON, DEFAULT_RECKON_HORIZON, "s", "With use_aux_rate: time constant of the long-horizon dead reckoning (aux_rate integrated, pulled towards trusted measurements with this time constant); a measurement back in agreement with it ends an alarm, e.g. one raised by the end of a drift that came in too slowly to be seen. 0 = off").real_range(Some(0.0), None),
            Variable::real_parameter("rate_tolerance", vr::RATE_TOLERANCE, d.rate_tolerance, "1", "With use_aux_rate: the relative gain error of aux_rate (its motion against y_measured's, fitted on trusted samples) above which the rate is taken as miscalibrated: a warning is logged and the rest of the run is mitigated signal only. 0 = never").real_range(Some(0.0), None),
            Variable::real_parameter("gain_band", vr::GAIN_BAND, d.gain_band, "1", "With use_aux_rate: the largest relative gain error of aux_rate the alarm's dead reckoning allows for (0 = off; at most 0.5; the default 0.005 is rate_tolerance's default, the errors the rate's check lets pass). In alarm the output is kept within a band about the dead reckoning, that error (or what the rate's check has not excluded, if less) times the motion integrated since the alarm began, plus as much again up to clear_threshold times the noise's spread: while the true value lies in the band, the output is no farther from it than y_measured is, so a miscalibrated rate cannot carry the output away. On an exact rate it lets long attacks through, as the band grows with the motion (README, With odometry, a rate with a scale error)").real_range(Some(0.0), Some(fdi_pipeline::estimator::MAX_GAIN_BAND)),
            Variable::real_parameter("reckon_test_horizon", vr::RECKON_TEST_HORIZON, DEFAULT_RECKON_TEST_HORIZON, "s", "With use_aux_rate: time constant of the reckoning test's dead reckoning (aux_rate integrated, pulled towards trusted measurements with this time constant); the measurement against it, less what a gain error of aux_rate not yet excluded by the rate's check could explain over the motion it integrated, feeds a CUSUM that raises the alarm on a drift too slow for the drift test (above all on a robot at rest) and holds it while the drift lasts. 0 = off").real_range(Some(0.0), None),
            Variable::integer_parameter("degraded_policy", vr::DEGRADED_POLICY, 0, "What the output does once an alarm outlasted max_mitigation: 0 = pass the measurement through (as without mitigation), 1 = hold the last output").integer_range(Some(0), Some(1)),
            Variable::real_parameter("rate_limit", vr::RATE_LIMIT, d.rate_limit, "", "Signal only: the largest rate (per second) the plant can give the measured quantity; an increment beyond it cannot end an alarm. Default: the robots' speed bound wheel_radius*wheel_speed_max = 2 m/s. 0 = no bound").real_range(Some(0.0), None),
            Variable::real_parameter("accel_limit", vr::ACCEL_LIMIT, d.accel_limit, "", "Signal only: the acceleration (per second squared) the plausibility envelope allows the measured quantity beyond its motion before an alarm; in alarm the output is kept no farther from any value in the envelope than the measurement is (a measurement inside it passes, an attack larger than it is removed). 0 = no envelope (the output is the free run)").real_range(Some(0.0), None),
            Variable::boolean_parameter("follow_at_plant_pace", vr::FOLLOW_AT_PLANT_PACE, d.follow_at_plant_pace, "Signal only, with the envelope: in alarm the envelope judges the measurement as followed no faster than the plant can move (between standing and the free run's speed, widened by accel_limit times the time since the alarm and by the noise of one increment or, where larger, pace_floor), so that the output moves no faster than the plant could and an attack's fast swings reach it only at that pace; a measurement beyond the envelope by more than its width is judged as measured, and the pace starts again from the output; false = the measurement itself, the rule before this release, with max_mitigation 2 s (README, \"Followed at the plant's pace\")"),
            Variable::real_parameter("pace_floor", vr::PACE_FLOOR, d.pace_floor, "", "Signal only, followed at the plant's pace: the least rate (per second) at which the output may move towards the measurement in alarm, whatever the envelope's speeds and the noise of one increment allow. Default 3, 1.5 times rate_limit's 2 m/s: a measurement sweeping at the plant's top speed with noise on top is followed without a lag that builds up; rate_limit's 2 is the floor before this release (README, \"The pace's floor\"). 0 = no floor").real_range(Some(0.0), None),
            Variable::boolean_parameter("pass_wideband", vr::PASS_WIDEBAND, d.pass_wideband, "Signal only, followed at the plant's pace: an alarm found wideband (noise-like: the measurement changes side of the free run at 40 % or more of its samples, or half or more of its increments are beyond the plant's step and turn sign) passes the measurement instead of clamping it symmetrically about the free run; the plant low-passes zero-mean noise. An alarm raised within 10 samples (0.5 s at 20 Hz) of an accepted level shift is taken as wideband from its first sample. False (default) = the clamp; with y_reference connected, relative_pass_wideband applies instead"),
            Variable::real_parameter("relative_rate_limit", vr::RELATIVE_RATE_LIMIT, d.relative_rate_limit, "", "Signal only, once y_reference is connected (non-zero): rate_limit for the difference y_measured - y_reference. Default 4: two robots of 2 m/s each change their difference at up to 4 m/s (README, \"Relative links\"). 0 = no bound").real_range(Some(0.0), None),
            Variable::boolean_parameter("relative_pass_wideband", vr::RELATIVE_PASS_WIDEBAND, d.relative_pass_wideband, "Signal only, once y_reference is connected (non-zero): pass_wideband for the difference y_measured - y_reference. Default true: on the campaign's links between robots the clamp did harm in noise attacks that passing does not (README, \"Relative links\")"),
            Variable::integer_parameter("trend_window", vr::TREND_WINDOW, d.trend_window as i32, "Signal only: trusted samples whose straight-line slope a free run extrapolates").integer_range(Some(2), Some(100_000)),
            Variable::integer_parameter("level_shift", vr::LEVEL_SHIFT, 0, "Signal only, a jump after which the measurement moves as before: 0 = accept it once the two samples after the jump move as the plant can (the jump's sample and the next pass meanwhile: the end of an undetected ramp is taken at once, so nothing is made worse than without mitigation; a bias passes), 1 = remove it until the measurement returns (biases removed; the end of an undetected ramp is held off too, which makes that run worse)").integer_range(Some(0), Some(1)),
            Variable::integer_parameter("warmup", vr::WARMUP, d.warmup as i32, "Samples before the detector may act").integer_range(Some(0), Some(100_000)),
            Variable::integer_parameter("classifier_steps", vr::CLASSIFIER_STEPS, d.classifier_steps as i32, "Learned forecasters: samples each Stage I classification is spread over (its classifier run in as many parts of about equal arithmetic, one per sample from the one that completes the image); the level found applies from the sample after the last part. 1 = at once, as offline").integer_range(Some(1), Some(6)),
            Variable::real_input("y_measured", vr::Y_MEASURED, 0.0, "", "The measurement as received, possibly compromised; NaN or Inf is treated as an untrusted sample"),
            Variable::real_input("aux_rate", vr::AUX_RATE, 0.0, "", "Rate of the measured quantity from an independent source (per second), used when use_aux_rate"),
            Variable::real_input("y_reference", vr::Y_REFERENCE, 0.0, "", "A trusted reading that moves with y_measured, e.g. the receiving robot's own position sensor (same axis) where y_measured is a neighbour's position: the mitigation works on y_measured - y_reference, and y_corrected adds it back. 0 (unconnected) = on y_measured itself. From its first non-zero value on, the difference is mitigated on relative_rate_limit and relative_pass_wideband instead of rate_limit and pass_wideband, and aux_rate is the difference's rate. A non-finite value stands for the last finite one (README, \"Relative links\")"),
            Variable::real_output("y_corrected", vr::Y_CORRECTED, "", "The corrected measurement: y_measured when trusted, the forecast when not; never NaN").depends_on(signal),
            Variable::real_output("attack_estimate", vr::ATTACK_ESTIMATE, "", "The injected signal removed, y_measured - y_corrected (0 when trusted or for a non-finite input)").depends_on(signal),
            Variable::boolean_output("alarm", vr::ALARM, "True while the measurement is not trusted").depends_on(signal),
            Variable::integer_output("complexity_level", vr::COMPLEXITY_LEVEL, "Stage I complexity level 1..3 (learned_stack); 0 = not classified yet or least_squares"),
            Variable::real_output("confidence", vr::CONFIDENCE, "", "Top normalised confidence score of the Stage I classifier; 0 when not classified"),
            Variable::integer_output("selected_model", vr::SELECTED_MODEL, "Forecaster in use: 1 = least-squares AR(p)/ARX; learned_stack: 0 = mean of the fallback models (eq 3.13), 2 = GRU, 3 = LSTM, 4 = CNN-LSTM, 5 = ResNet-50-LSTM, 6 = Xception-LSTM, 7 = AR(p) fitted on the window, 8 = persistence, 9 = the straight line of the newest samples (in the sets that carry it)"),
            Variable::real_output("residual_score", vr::RESIDUAL_SCORE, "", "Normalised residual (y_measured - forecast) / sigma of the current sample").depends_on(signal),
            Variable::integer_output("status", vr::STATUS, "0 = trusted (the measurement passes), 1 = mitigating (alarm: the output is the correction), 2 = degraded (the alarm outlasted max_mitigation: the output follows degraded_policy), 3 = warming up").depends_on(signal),
        ]
    }

    fn new(ctx: &InstantiateContext) -> Result<Self, ModelError> {
        Ok(Self::with_models(read_models(ctx.resources.as_deref())))
    }

    /// `fmi2Reset` keeps the models loaded at instantiation.
    fn renew(&self, _ctx: &InstantiateContext) -> Result<Self, ModelError> {
        Ok(Self::with_models(self.models.clone()))
    }

    fn get_real(&self, r: u32) -> f64 {
        let c = &self.cfg;
        match r {
            vr::SAMPLE_PERIOD => c.sample_period,
            vr::MAX_MITIGATION => c.max_mitigation,
            vr::MAX_DEAD_RECKONING => c.max_dead_reckoning,
            vr::RECKON_HORIZON => c.reckon_horizon,
            vr::RECKON_TEST_HORIZON => c.reckon_test_horizon,
            vr::RATE_TOLERANCE => c.rate_tolerance,
            vr::GAIN_BAND => c.gain_band,
            vr::RATE_LIMIT => c.rate_limit,
            vr::RELATIVE_RATE_LIMIT => c.relative_rate_limit,
            vr::ACCEL_LIMIT => c.accel_limit,
            vr::PACE_FLOOR => c.pace_floor,
            vr::CUSUM_DRIFT => c.cusum_drift,
            vr::CUSUM_THRESHOLD => c.cusum_threshold,
            vr::JUMP_THRESHOLD => c.jump_threshold,
            vr::CLEAR_THRESHOLD => c.clear_threshold,
            vr::RESIDUAL_FLOOR => c.residual_floor,
            vr::DRIFT_HORIZON => c.drift_horizon,
            vr::Y_MEASURED => self.y,
            vr::AUX_RATE => self.aux,
            vr::Y_REFERENCE => self.reference,
            vr::Y_CORRECTED => self.current.y_corrected,
            vr::ATTACK_ESTIMATE => self.current.attack_estimate,
            vr::RESIDUAL_SCORE => self.current.score,
            _ => self.filter.as_ref().map_or(0.0, Filter::confidence),
        }
    }

    fn set_real(&mut self, r: u32, x: f64) -> Result<(), ModelError> {
        let positive = |name: &str| {
            if x > 0.0 {
                Ok(x)
            } else {
                Err(ModelError::invalid(name, x, "must be > 0"))
            }
        };
        let non_negative = |name: &str| {
            if x.is_finite() && x >= 0.0 {
                Ok(x)
            } else {
                Err(ModelError::invalid(name, x, "must be finite and >= 0"))
            }
        };
        let c = &mut self.cfg;
        match r {
            vr::SAMPLE_PERIOD => c.sample_period = positive("sample_period")?,
            vr::RATE_LIMIT => c.rate_limit = non_negative("rate_limit")?,
            vr::RELATIVE_RATE_LIMIT => c.relative_rate_limit = non_negative("relative_rate_limit")?,
            vr::RATE_TOLERANCE => c.rate_tolerance = non_negative("rate_tolerance")?,
            vr::GAIN_BAND => {
                let max = fdi_pipeline::estimator::MAX_GAIN_BAND;
                if !(x.is_finite() && (0.0..=max).contains(&x)) {
                    return Err(ModelError::invalid("gain_band", x, format!("must be in [0, {max}]")));
                }
                c.gain_band = x
            }
            vr::RECKON_HORIZON => c.reckon_horizon = non_negative("reckon_horizon")?,
            vr::RECKON_TEST_HORIZON => c.reckon_test_horizon = non_negative("reckon_test_horizon")?,
            vr::PACE_FLOOR => c.pace_floor = non_negative("pace_floor")?,
            vr::ACCEL_LIMIT => c.accel_limit = non_negative("accel_limit")?,
            vr::MAX_MITIGATION => c.max_mitigation = non_negative("max_mitigation")?,
            vr::MAX_DEAD_RECKONING => c.max_dead_reckoning = non_negative("max_dead_reckoning")?,
            vr::CUSUM_DRIFT => c.cusum_drift = positive("cusum_drift")?,
            vr::CUSUM_THRESHOLD => c.cusum_threshold = positive("cusum_threshold")?,
            vr::JUMP_THRESHOLD => c.jump_threshold = positive("jump_threshold")?,
            vr::CLEAR_THRESHOLD => c.clear_threshold = positive("clear_threshold")?,
            vr::RESIDUAL_FLOOR => c.residual_floor = positive("residual_floor")?,
            vr::DRIFT_HORIZON => c.drift_horizon = positive("drift_horizon")?,
            vr::Y_MEASURED => {
                self.y = x;
                self.refresh();
            }
            vr::Y_REFERENCE => {
                self.reference = x;
                self.refresh();
            }
            _ => {
                self.aux = x;
                self.refresh();
            }
        }
        Ok(())
    }

    fn get_integer(&self, r: u32) -> i32 {
        let c = &self.cfg;
        match r {
            vr::AR_ORDER => c.ar_order as i32,
            vr::WINDOW => c.window as i32,
            vr::MODE => self.mode_code(),
            vr::CLEAR_SAMPLES => c.clear_samples as i32,
            vr::WARMUP => c.warmup as i32,
            vr::DRIFT_WINDOW => c.drift_window as i32,
            vr::FORECASTER => c.forecaster.code(),
            vr::DEGRADED_POLICY => self.policy_code(),
            vr::TREND_WINDOW => c.trend_window as i32,
            vr::CLASSIFIER_STEPS => c.classifier_steps as i32,
            vr::LEVEL_SHIFT => self.level_shift_code(),
            vr::STATUS => self.current.status,
            vr::COMPLEXITY_LEVEL => self.filter.as_ref().map_or(0, Filter::complexity_level),
            _ => self.filter.as_ref().map_or(
                fdi_pipeline::estimator::model_index::LEAST_SQUARES_AR,
                Filter::selected_model,
            ),
        }
    }

    fn set_integer(&mut self, r: u32, x: i32) -> Result<(), ModelError> {
        let c = &mut self.cfg;
        let n = usize::try_from(x).map_err(|_| ModelError::invalid(format!("vr {r}"), x, "must be >= 0"))?;
        match r {
            vr::AR_ORDER => c.ar_order = n,
            vr::WINDOW => c.window = n,
            vr::MODE => c.mode = if x == 1 { Mode::Paper } else { Mode::Gated },
            vr::CLEAR_SAMPLES => c.clear_samples = n,
            vr::DRIFT_WINDOW => c.drift_window = n,
            vr::FORECASTER => {
                c.forecaster = ForecasterKind::from_code(x)
                    .ok_or_else(|| ModelError::invalid("forecaster", x, "must be an item of ForecasterKind (0..=9)"))?
            }
            vr::TREND_WINDOW => c.trend_window = n,
            vr::CLASSIFIER_STEPS => c.classifier_steps = n,
            vr::LEVEL_SHIFT => {
                c.level_shift = match x {
                    0 => LevelShift::Accept,
                    1 => LevelShift::Remove,
                    _ => {
                        return Err(ModelError::invalid(
                            "level_shift",
                            x,
                            "must be 0 (accept) or 1 (remove)",
                        ))
                    }
                }
            }
            vr::DEGRADED_POLICY => {
                c.degraded_policy = match x {
                    0 => DegradedPolicy::PassThrough,
                    1 => DegradedPolicy::Hold,
                    _ => {
                        return Err(ModelError::invalid(
                            "degraded_policy",
                            x,
                            "must be 0 (pass through) or 1 (hold)",
                        ))
                    }
                }
            }
            _ => c.warmup = n,
        }
        Ok(())
    }

    fn get_boolean(&self, r: u32) -> bool {
        match r {
            vr::USE_AUX_RATE => self.cfg.use_aux_rate,
            vr::FOLLOW_AT_PLANT_PACE => self.cfg.follow_at_plant_pace,
            vr::PASS_WIDEBAND => self.cfg.pass_wideband,
            vr::RELATIVE_PASS_WIDEBAND => self.cfg.relative_pass_wideband,
            _ => self.current.alarm,
        }
    }

    fn set_boolean(&mut self, r: u32, x: bool) -> Result<(), ModelError> {
        match r {
            vr::FOLLOW_AT_PLANT_PACE => self.cfg.follow_at_plant_pace = x,
            vr::PASS_WIDEBAND => self.cfg.pass_wideband = x,
            vr::RELATIVE_PASS_WIDEBAND => self.cfg.relative_pass_wideband = x,
            _ => self.cfg.use_aux_rate = x,
        }
        Ok(())
    }

    fn exit_initialization_mode(&mut self, experiment: &Experiment) -> Result<(), ModelError> {
        let f = Filter::new(&self.cfg, self.models.as_ref().map_err(String::as_str))
            .map_err(|e| ModelError::Failed(format!("Invalid pipeline settings: {e}.")))?;
        self.filter = Some(f);
        self.t0 = experiment.start_time;
        self.time = experiment.start_time;
        self.k = 0;
        self.said_relative = false;
        self.refresh();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &dyn Log) -> Result<(), ModelError> {
        let ts = self.cfg.sample_period;
        let n = fmi_export::samples_until(self.t0, self.k, ts, t + h)?;
        // The inputs are held over the step, and so is the reference they are taken against.
        let r = self.reference();
        self.take_relative_if_connected(r);
        let f = self
            .filter
            .as_mut()
            .ok_or_else(|| ModelError::Failed("not initialised".into()))?;
        if f.is_relative() && !self.said_relative {
            self.said_relative = true;
            log.event(format_args!(
                "y_reference is connected (t = {}): the difference y_measured - y_reference is mitigated, on relative_rate_limit {} and relative_pass_wideband {}",
                self.t0 + self.k as f64 * ts,
                self.cfg.relative_rate_limit,
                self.cfg.relative_pass_wideband
            ));
        }
        for _ in 0..n {
            let e = f.evaluate(self.y - r, self.aux);
            let miscalibrated = f.rate_miscalibrated();
            f.commit(&e, self.y - r, self.aux);
            self.held_reference.hold(r);
            if f.rate_miscalibrated() && !miscalibrated {
                let at = self.t0 + self.k as f64 * ts;
                log.warning(format_args!(
                    "aux_rate disagrees with y_measured (t = {at}): a gain of {:.3} fits their motion, not 1. The rest of the run is mitigated signal only; calibrate the rate, or switch use_aux_rate off",
                    f.rate_gain()
                ));
            }
            self.current = Output::relative(&e, self.y, r);
            if e.alarm != self.last_alarm {
                let at = self.t0 + self.k as f64 * ts;
                if e.alarm {
                    log.event(format_args!(
                        "Alarm raised at t = {at}: residual {:.1} sigma, y_measured = {}",
                        e.score, self.y
                    ));
                } else {
                    log.event(format_args!("Alarm cleared at t = {at}: measurement trusted again"));
                }
                self.last_alarm = e.alarm;
            }
            self.k += 1;
        }
        self.time = t + h;
        Ok(())
    }

    /// 5: whether the stream is taken relative to the reference; 4: the held `y_reference`;
    /// 3: the gate's state carries the motion since the alarm's anchor (the gain band); 2:
    /// the mitigator's state carries the reckoning test's.
    const STATE_VERSION: u32 = 5;
    type Dynamic = Dynamic;

    fn dynamic(&self) -> Option<Dynamic> {
        self.filter.as_ref().map(|f| Dynamic {
            t0: self.t0,
            time: self.time,
            k: self.k,
            current: self.current,
            last_alarm: self.last_alarm,
            held_reference: self.held_reference.held().unwrap_or(0.0),
            relative: f.is_relative(),
            mitigator: f.export_state(),
        })
    }

    fn restore(&mut self, d: Dynamic) -> Result<(), ModelError> {
        let o = &d.current;
        let finite = [
            d.t0,
            d.time,
            o.y_corrected,
            o.attack_estimate,
            o.score,
            d.held_reference,
        ]
        .iter()
        .all(|x| x.is_finite());
        if !finite || !o.status_is_known() {
            return Err(ModelError::BadState(
                "the clock or the outputs hold a non-finite value or an unknown status".into(),
            ));
        }
        let f = self
            .filter
            .as_mut()
            .ok_or_else(|| ModelError::BadState("not initialised".into()))?;
        f.import_state(&d.mitigator).map_err(ModelError::BadState)?;
        f.set_relative(d.relative);
        self.t0 = d.t0;
        self.time = d.time;
        self.k = d.k;
        self.current = d.current;
        self.last_alarm = d.last_alarm;
        self.held_reference = Reference::holding(d.held_reference);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Quiet;
    impl Log for Quiet {
        fn event(&self, _: std::fmt::Arguments<'_>) {}
        fn warning(&self, _: std::fmt::Arguments<'_>) {}
    }

    fn initialised() -> FdiMitigation {
        initialised_on(|_| {})
    }

    /// Initialised on the defaults as `set` changes them.
    fn initialised_on(set: impl Fn(&mut FdiMitigation)) -> FdiMitigation {
        let mut m = FdiMitigation::with_models(Err("no models in this test".into()));
        set(&mut m);
        m.exit_initialization_mode(&Experiment {
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
        })
        .expect("the settings initialise");
        m
    }

    /// One sample per step: sets the inputs (the reference first when given), reads the
    /// outputs, steps.
    fn run(samples: &[(f64, Option<f64>)]) -> Vec<(f64, f64, bool, i32)> {
        run_on(samples, |_| {})
    }

    /// [`run`] on the defaults as `set` changes them.
    fn run_on(samples: &[(f64, Option<f64>)], set: impl Fn(&mut FdiMitigation)) -> Vec<(f64, f64, bool, i32)> {
        let mut m = initialised_on(set);
        let ts = m.cfg.sample_period;
        samples
            .iter()
            .enumerate()
            .map(|(k, &(y, r))| {
                if let Some(r) = r {
                    m.set_real(vr::Y_REFERENCE, r).expect("a reference");
                }
                m.set_real(vr::Y_MEASURED, y).expect("a measurement");
                let out = (
                    m.get_real(vr::Y_CORRECTED),
                    m.get_real(vr::ATTACK_ESTIMATE),
                    m.get_boolean(vr::ALARM),
                    m.get_integer(vr::STATUS),
                );
                m.do_step(k as f64 * ts, ts, &Quiet).expect("a step");
                out
            })
            .collect()
    }

    /// A neighbour's position: the receiver's own track plus a slowly varying offset, with a
    /// 2 m bias injected in the middle.
    fn neighbour(k: usize) -> (f64, f64) {
        let t = k as f64 * 0.05;
        let own = 0.7 * t + 0.3 * (0.4 * t).sin();
        let offset = 1.5 + 0.1 * (0.2 * t).cos() + 0.01 * (1.3 * t).sin();
        let bias = if (100..140).contains(&k) { 2.0 } else { 0.0 };
        (own + offset + bias, own)
    }

    #[test]
    fn with_a_reference_the_mitigation_works_on_the_difference_and_adds_the_reference_back() {
        let n = 300;
        let relative = run(&(0..n)
            .map(|k| (neighbour(k).0, Some(neighbour(k).1)))
            .collect::<Vec<_>>());
        // Unconnected, the difference itself on the settings a connected reference takes.
        let difference = run_on(
            &(0..n)
                .map(|k| (neighbour(k).0 - neighbour(k).1, None))
                .collect::<Vec<_>>(),
            |m| {
                m.set_real(vr::RATE_LIMIT, 4.0).expect("a rate limit");
                m.set_boolean(vr::PASS_WIDEBAND, true).expect("pass_wideband");
            },
        );
        assert!(relative.iter().any(|o| o.2), "the bias raises the alarm");
        for (k, (a, b)) in relative.iter().zip(&difference).enumerate() {
            let (y, own) = neighbour(k);
            // A sample passed is the measurement itself; a correction is on the difference.
            let expected = if b.0 == y - own { y } else { b.0 + own };
            assert_eq!(a.0, expected, "y_corrected at sample {k}");
            assert_eq!(
                (a.1, a.2, a.3),
                (b.1, b.2, b.3),
                "estimate, alarm, status at sample {k}"
            );
        }
    }

    #[test]
    fn an_unconnected_reference_is_zero_and_the_measurement_is_mitigated_as_it_is() {
        let samples: Vec<(f64, Option<f64>)> = (0..200).map(|k| (neighbour(k).0, None)).collect();
        let zero: Vec<(f64, Option<f64>)> = samples.iter().map(|&(y, _)| (y, Some(0.0))).collect();
        assert_eq!(initialised().get_real(vr::Y_REFERENCE), 0.0);
        assert_eq!(run(&samples), run(&zero));
    }

    #[test]
    fn a_non_finite_reference_stands_for_the_last_finite_one_and_no_nan_comes_out() {
        let mut lost: Vec<(f64, Option<f64>)> = (0..200).map(|k| (neighbour(k).0, Some(neighbour(k).1))).collect();
        let mut held = lost.clone();
        for k in [60, 61, 62, 150] {
            lost[k].1 = Some(if k == 150 { f64::INFINITY } else { f64::NAN });
            held[k].1 = held[k - 1].1;
        }
        let (a, b) = (run(&lost), run(&held));
        assert!(a.iter().all(|o| o.0.is_finite() && o.1.is_finite()));
        assert_eq!(a, b);
    }

    /// Collects the events and warnings logged.
    #[derive(Default)]
    struct Messages(std::cell::RefCell<Vec<String>>);
    impl Log for Messages {
        fn event(&self, message: std::fmt::Arguments<'_>) {
            self.0.borrow_mut().push(message.to_string());
        }
        fn warning(&self, message: std::fmt::Arguments<'_>) {
            self.0.borrow_mut().push(format!("warning: {message}"));
        }
    }

    /// 100 samples of a neighbour's position (no attack), with the reference connected or
    /// not, on settings `set`: the instance and what it logged about the reference.
    fn hundred_samples(connected: bool, set: impl Fn(&mut FdiMitigation)) -> (FdiMitigation, Vec<String>) {
        let mut m = initialised_on(set);
        let log = Messages::default();
        let ts = m.cfg.sample_period;
        for k in 0..100 {
            let (y, own) = neighbour(k);
            if connected {
                m.set_real(vr::Y_REFERENCE, own).expect("a reference");
            }
            m.set_real(vr::Y_MEASURED, y).expect("a measurement");
            m.do_step(k as f64 * ts, ts, &log).expect("a step");
        }
        let said = log
            .0
            .into_inner()
            .into_iter()
            .filter(|s| s.contains("y_reference"))
            .collect();
        (m, said)
    }

    #[test]
    fn a_connected_reference_takes_the_relative_settings_and_says_so_once() {
        let (m, said) = hundred_samples(true, |_| {});
        assert!(m.filter.as_ref().expect("initialised").is_relative());
        assert_eq!(said.len(), 1, "{said:?}");
        assert!(
            said[0].contains("relative_rate_limit 4 and relative_pass_wideband true")
                && !said[0].starts_with("warning"),
            "{}",
            said[0]
        );
        let (m, said) = hundred_samples(true, |m| {
            m.set_real(vr::RELATIVE_RATE_LIMIT, 3.0).expect("a relative rate limit");
            m.set_boolean(vr::RELATIVE_PASS_WIDEBAND, false)
                .expect("relative_pass_wideband");
        });
        assert!(said[0].contains("relative_rate_limit 3 and relative_pass_wideband false"));
        assert_eq!(m.get_real(vr::RELATIVE_RATE_LIMIT), 3.0);
        assert!(!m.get_boolean(vr::RELATIVE_PASS_WIDEBAND));
        let (m, said) = hundred_samples(false, |_| {});
        assert!(!m.filter.as_ref().expect("initialised").is_relative(), "unconnected");
        assert!(said.is_empty(), "{said:?}");
        assert!(initialised().set_real(vr::RELATIVE_RATE_LIMIT, -1.0).is_err());
        assert!(initialised().set_real(vr::RELATIVE_RATE_LIMIT, f64::NAN).is_err());
    }

    #[test]
    fn the_relative_settings_travel_with_the_fmu_state() {
        let (relative, _) = hundred_samples(true, |_| {});
        let (plain, _) = hundred_samples(false, |_| {});
        let mut other = initialised();
        other
            .restore(relative.dynamic().expect("initialised"))
            .expect("the state fits");
        assert!(other.filter.as_ref().expect("initialised").is_relative());
        other
            .restore(plain.dynamic().expect("initialised"))
            .expect("the state fits");
        assert!(!other.filter.as_ref().expect("initialised").is_relative());
    }

    #[test]
    fn the_held_reference_travels_with_the_fmu_state() {
        let mut m = initialised();
        let ts = m.cfg.sample_period;
        for k in 0..50 {
            let (y, own) = neighbour(k);
            m.set_real(vr::Y_REFERENCE, own).expect("a reference");
            m.set_real(vr::Y_MEASURED, y).expect("a measurement");
            m.do_step(k as f64 * ts, ts, &Quiet).expect("a step");
        }
        let state = m.dynamic().expect("initialised");
        let mut other = initialised();
        other.restore(state).expect("the state fits");
        for x in [&mut m, &mut other] {
            x.set_real(vr::Y_REFERENCE, f64::NAN).expect("a lost reference");
            x.set_real(vr::Y_MEASURED, neighbour(50).0).expect("a measurement");
        }
        assert_eq!(other.get_real(vr::Y_CORRECTED), m.get_real(vr::Y_CORRECTED));
        assert_eq!(other.get_real(vr::RESIDUAL_SCORE), m.get_real(vr::RESIDUAL_SCORE));
        // Held at 0 instead, the difference jumps by the receiver's whole position.
        let mut zero = initialised();
        zero.restore(m.dynamic().expect("initialised")).expect("the state fits");
        zero.held_reference = Reference::holding(0.0);
        zero.set_real(vr::Y_REFERENCE, f64::NAN).expect("a lost reference");
        zero.set_real(vr::Y_MEASURED, neighbour(50).0).expect("a measurement");
        assert!(zero.get_real(vr::RESIDUAL_SCORE).abs() > 10.0 * m.get_real(vr::RESIDUAL_SCORE).abs());
    }
}
