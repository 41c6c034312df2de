//! The online mitigator: forecaster, gate and trusted history together, one sample at a
//! time. Everything is allocated in [`Mitigator::new`]; a sample allocates nothing (a
//! plugged-in [`WindowForecaster`] may allocate inside its own calls).
//!
//! The forecaster is the least-squares AR(p)/ARX of [`super::ar`], or a
//! [`WindowForecaster`] (the learned stack) given to [`Mitigator::with_forecaster`]. With
//! the latter, `ŷ` comes from it, σ̂ is the running RMS of its own one-step residuals on
//! trusted samples, and the AR fit stays for the measurement's self-consistency check
//! that clears an alarm and as the fallback when the forecaster returns NaN.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::ar::{ArConfig, ArForecaster, MAX_ORDER};
use super::gate::{GateConfig, GateState};
use super::history::{History, Sample};
use super::rate_check::RateCheck;
use super::window::{fill_window, ForecastChoice, WindowForecaster};

/// The largest `gain_band`: a gain error of 1/2 already lets the band's upper side run at
/// twice the dead-reckoned motion.
pub const MAX_GAIN_BAND: f64 = 0.5;

/// After a degraded alarm ends, new alarms are degraded at once for this many times
/// `max_alarm` samples.
const PROBATION_ALARMS: usize = 5;

/// Samples just before an alarm that the free run's slope leaves out.
const TREND_GUARD: usize = 3;

/// The drift residual's long-run variance over its variance. Consecutive drift residuals
/// share the samples their chains start from, so they are correlated: on white sensor
/// noise, with the default `drift_window` and AR order, about 0.16 at lag 1 and 0.06 at
/// lag 2 (the test `drift_residuals_are_correlated_as_the_long_run_factor_says` measures
/// them). A CUSUM of such residuals divided by their plain spread sums more than its
/// threshold assumes, and false-alarmed about 20 times as often as on independent ones
/// (README, "A working day"); the drift test divides by the long-run spread instead.
pub const DRIFT_LONG_RUN: f64 = 1.44;

/// The reckoning test's CUSUM threshold over the gate's: by Siegmund's approximation of a
/// CUSUM's run length on white residuals, h = 8 instead of 6 at κ = 1 makes false alarms
/// about e⁴ ≈ 55 times rarer, while a growing residual (a slow ramp's) crosses it a few
/// samples later. With h = 6 the test false-alarmed over the working day with odometry
/// (README, "With the rate").
pub const RECKON_TEST_THRESHOLD: f64 = 4.0 / 3.0;

/// Signal only, the samples of an alarm that pass before a level shift is accepted with
/// the next: the jump and one sample that moved as the plant can.
const SHIFT_SAMPLES: usize = 2;
/// With `pass_wideband`: an alarm raised within this many samples (0.5 s at 20 Hz) of an
/// accepted level shift is taken as wideband from its first sample.
const RESHIFT_SAMPLES: usize = 10;

/// Signal only, a stream that is the difference of two positions (README, "Relative
/// links"): the `rate_limit` it takes by default, for two robots of the default plant's
/// 2 m/s top speed, which change their difference at up to 4 m/s.
pub const RELATIVE_RATE_LIMIT: f64 = 4.0;

/// Committed samples whose mean is the "standing" motion hypothesis of the gate.
const STANDING_SAMPLES: usize = 3;

/// Signal only, how far (in σ̂) the samples since an accepted level shift may lie off
/// their line for it to be a motion hypothesis of the gate ([`Mitigator::since_shift_line`]).
/// On a plant, the largest residual of three samples about their line has a spread of
/// 0.82 σ̂. Noise taken for a shift gave 2.2 σ̂ in a held-out campaign run (the test
/// `a_level_shift_taken_from_noise_does_not_widen_the_gate`); with 3 σ̂ its line let more
/// of the noise in as trusted and the run did 0.068 m of harm.
const LINE_FIT: f64 = 2.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Trusted history and a residual gate (DESIGN §4.5).
    Gated,
    /// The paper's literal eqs 3.15–3.16: the forecaster reads the compromised series and
    /// the output is always its prediction.
    Paper,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MitigatorConfig {
    pub ar: ArConfig,
    pub gate: GateConfig,
    pub mode: Mode,
    /// Samples before the gate may act (the forecaster needs a fit first).
    pub warmup: usize,
    /// Horizon n of the drift test: the measurement against the forecast chained over the
    /// last n samples from trusted history, normalised by its own running spread and fed
    /// to a second CUSUM. Used only with the auxiliary rate: a signal-only forecaster
    /// cannot tell a slow drift from the plant's own motion, so the test would flag every
    /// acceleration. 0 switches it off.
    pub drift_window: usize,
    /// Samples an alarm may last before the output gives up mitigating and follows
    /// `degraded_policy` (0 = unbounded): a free run is never trusted for ever.
    pub max_alarm: usize,
    /// The same bound with the auxiliary rate, whose forecast is dead reckoning: its error
    /// grows with the rate's own error only, so 0 (unbounded) is the default.
    pub max_alarm_aux: usize,
    pub degraded_policy: DegradedPolicy,
    /// Signal only: the trusted samples whose straight-line slope the free run extrapolates.
    pub trend_window: usize,
    /// Signal only: the largest rate of the measured quantity the plant can produce, in
    /// signal units per unit of the rate (per second with `rate_gain` = T_s); an increment
    /// beyond it cannot re-synchronise an alarm. 0 = no bound.
    pub rate_limit: f64,
    /// Signal only: what a level shift (a jump after which the measurement moves as the
    /// plant did) is taken for.
    pub level_shift: LevelShift,
    /// Signal only: the acceleration (signal units per unit of the rate squared, m/s² with
    /// `rate_gain` = T_s) the plausibility envelope allows the plant beyond the motion
    /// before the alarm. In alarm the output is kept where it can be no farther from the
    /// true value than the measurement is, as long as the true value lies in the envelope
    /// ([`Mitigator::envelope`]). 0 = no envelope: the output is the free run.
    pub accel_limit: f64,
    /// Signal only, with the envelope: in alarm the envelope judges the measurement as
    /// followed no faster than the plant can move ([`Mitigator::follow_at_plant_pace`]), not
    /// the measurement itself. The output then moves no faster than the plant could, and an
    /// attack's fast swings (a chirp's) reach it only at that pace; judged as measured,
    /// swings inside the envelope pass whole. A measurement beyond the envelope by more than
    /// the envelope's width is judged as measured, and the pace starts again from the
    /// output. On by default, with `max_alarm` at 5 s: over the campaign's four sets of
    /// routes and seeds it does harm in 26 runs instead of 90, and its worst harm is
    /// 0.207 m instead of 1.115 m (README, "Followed at the plant's pace"). False is the
    /// rule before (with `max_alarm` at 2 s).
    pub follow_at_plant_pace: bool,
    /// Signal only, followed at the plant's pace: the least rate (signal units per unit of
    /// the rate, per second with `rate_gain` = T_s) at which the paced value may move
    /// towards the measurement, whatever the envelope's hypotheses and the noise allow
    /// ([`Mitigator::follow_at_plant_pace`]). 3 by default, 1.5 times `rate_limit`'s 2:
    /// over the campaign's four sets it does harm in 18 runs where the top speed itself
    /// (2, the floor before) does in 28 (README, "The pace's floor"). 0 = no floor.
    pub pace_floor: f64,
    /// Signal only, with the envelope: an alarm found wideband (noise-like: the tests of
    /// [`GateState::note_side`] and [`GateState::note_increment`]) passes the measurement,
    /// instead of clamping it symmetrically about the free run. The plant low-passes
    /// zero-mean noise, and the clamp takes samples off unevenly where the free run is off
    /// the truth. An alarm raised within 10 samples of an accepted level shift is
    /// taken as wideband from its first sample: a level of the plant's, or a bias's, holds,
    /// and a new jump so soon says the shift was the flank of noise, which the free run
    /// would start from. Off by default; on for a link relative to the receiver
    /// (`y_reference`), where a level shift taken from the noise's first swings (the
    /// difference's wider `rate_limit` lets them pass as plant-like) can set the free run
    /// off: there the campaign's four sets have no run with harm, where the clamp does harm
    /// in 6 (README, "Relative links").
    pub pass_wideband: bool,
    /// With the rate: the time constant, in samples, of the long-horizon dead reckoning,
    /// the rate integrated and pulled towards trusted measurements by 1/horizon of the
    /// residual per sample (by 1/n for the n-th sample of the warm-up: a plain mean).
    /// A measurement back in agreement with it ends an alarm even where the short forecast
    /// disagrees: the forecast may start from a drift that came in too slowly to be seen,
    /// whose end raised the alarm. 0 = off.
    pub reckon_horizon: usize,
    /// With the rate: the gain error of the rate, relative, above which the rate is taken
    /// as miscalibrated and the run goes on signal only ([`RateCheck`]); 0 = never (the
    /// signal-only twin is then not kept).
    pub rate_tolerance: f64,
    /// With the rate: the time constant, in samples, of the reckoning test's dead
    /// reckoning, pulled towards trusted measurements as the long one is. The measurement
    /// against it, less what a gain error of the rate not yet excluded could explain over
    /// the motion it integrated ([`RateCheck::gain_bound`], or the long fit's
    /// [`RateCheck::long_bound`] where tighter), feeds a third CUSUM
    /// ([`RECKON_TEST_THRESHOLD`]): it sees a drift too slow for the drift test where the
    /// rate is known well enough, above all on a robot at rest. 0 = off.
    pub reckon_test_horizon: usize,
    /// With the rate: the largest relative gain error of the rate the alarm's dead
    /// reckoning allows for (0 = off; at most [`MAX_GAIN_BAND`]; default the rate's check's
    /// own tolerance, `rate_tolerance`'s default of 0.005: the errors the check lets pass). In
    /// alarm the output is bounded by the gain band ([`Mitigator::gain_band`]) as the
    /// signal-only free run is by its envelope: while the truth lies in it, no output is
    /// farther from it than the measurement, so a rate with a scale error up to this (or up
    /// to what the rate's check has not excluded, if less) cannot carry the output away. It
    /// costs long attacks on an exact rate: the band grows with the motion and lets them
    /// through.
    pub gain_band: f64,
}

/// Signal only, a jump followed by a measurement that moves as the plant did is either the
/// start of a shift (a bias, a replay) or the end of one that came in too slowly to be seen
/// (a ramp that drops back). The two cannot be told apart from the signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelShift {
    /// Trusted again after two such samples ([`SHIFT_SAMPLES`] pass meanwhile, the jump's
    /// and the next): an undetected drift's end is taken at once, so no run is made worse
    /// than without mitigation, and a bias passes. One plant-like sample is not enough: the
    /// flank of a chirp or of noise can give one.
    Accept,
    /// Removed: the output is carried along the measurement's increments with the jump
    /// taken off until the measurement returns or the alarm reaches `max_alarm`. Biases are
    /// removed; the end of an undetected ramp is held off too, which makes it worse.
    Remove,
}

/// What the output does once an alarm has outlasted `max_alarm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DegradedPolicy {
    /// The measurement passes through (as without mitigation); a non-finite one holds the
    /// last output.
    PassThrough,
    /// The last output is held.
    Hold,
}

/// What the mitigator is doing with the current sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// The measurement passes through.
    Trusted = 0,
    /// The alarm is up and the output is the correction.
    Mitigating = 1,
    /// The alarm outlasted its bound; the output follows the degraded policy.
    Degraded = 2,
    /// Too little history to test against yet.
    WarmingUp = 3,
}

impl Default for MitigatorConfig {
    fn default() -> Self {
        MitigatorConfig {
            ar: ArConfig {
                order: 2,
                window: 60,
                use_aux: false,
                rate_gain: 0.05,
            },
            gate: GateConfig::default(),
            mode: Mode::Gated,
            warmup: 20,
            drift_window: 20,
            max_alarm: 100,
            max_alarm_aux: 0,
            degraded_policy: DegradedPolicy::PassThrough,
            trend_window: 20,
            rate_limit: 2.0,
            level_shift: LevelShift::Accept,
            accel_limit: 0.5,
            follow_at_plant_pace: true,
            pace_floor: 3.0,
            pass_wideband: false,
            reckon_horizon: 400,
            rate_tolerance: super::rate_check::TOLERANCE,
            reckon_test_horizon: 60,
            gain_band: super::rate_check::TOLERANCE,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError(pub String);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl MitigatorConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.gate;
        let err = |m: String| Err(ConfigError(m));
        if self.ar.order > MAX_ORDER {
            return err(format!("Expected ar_order <= {MAX_ORDER}, got {}", self.ar.order));
        }
        if self.ar.window < self.ar.min_rows() {
            return err(format!(
                "Expected window >= {} for ar_order = {}, got {}",
                self.ar.min_rows(),
                self.ar.order,
                self.ar.window
            ));
        }
        for (name, v) in [
            ("cusum_drift", g.drift),
            ("cusum_threshold", g.threshold),
            ("jump_threshold", g.jump),
            ("clear_threshold", g.clear),
            ("drift_horizon", g.drift_horizon),
            ("residual_floor", g.sigma_floor),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return err(format!("Expected {name} > 0, got {v}"));
            }
        }
        if g.clear_samples == 0 {
            return err("Expected clear_samples >= 1, got 0".into());
        }
        if !(self.rate_limit.is_finite() && self.rate_limit >= 0.0) {
            return err(format!("Expected rate_limit >= 0, got {}", self.rate_limit));
        }
        if !(self.accel_limit.is_finite() && self.accel_limit >= 0.0) {
            return err(format!("Expected accel_limit >= 0, got {}", self.accel_limit));
        }
        if !(self.pace_floor.is_finite() && self.pace_floor >= 0.0) {
            return err(format!("Expected pace_floor >= 0, got {}", self.pace_floor));
        }
        if !(self.rate_tolerance.is_finite() && self.rate_tolerance >= 0.0) {
            return err(format!("Expected rate_tolerance >= 0, got {}", self.rate_tolerance));
        }
        if self.trend_window < 2 {
            return err(format!("Expected trend_window >= 2, got {}", self.trend_window));
        }
        if !(self.gain_band.is_finite() && (0.0..=MAX_GAIN_BAND).contains(&self.gain_band)) {
            return err(format!(
                "Expected 0 <= gain_band <= {MAX_GAIN_BAND}, got {}",
                self.gain_band
            ));
        }
        Ok(())
    }
}

/// What one sample gives, before it is committed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// `y̆_t`, never NaN.
    pub output: f64,
    /// The injected part removed, `ỹ_t − y̆_t` (0 when trusted or when `ỹ_t` is not finite).
    pub attack_estimate: f64,
    /// `ŷ_t` (equal to the measurement before the forecaster is ready).
    pub prediction: f64,
    pub alarm: bool,
    /// `(ỹ_t − ŷ_t)/σ̂`, 0 before the forecaster is ready or for a non-finite input.
    pub score: f64,
    /// The drift test's residual (NaN when the test is off or not possible yet).
    pub drift: f64,
    pub status: Status,
    trusted: bool,
    /// Samples before this one that are replaced by predictions (the alarm's leak).
    replace: usize,
    /// An accepted level shift: the committed history moves by this much, so that the
    /// forecaster sees one continuous signal at the new level (0 otherwise).
    rebase: f64,
    /// The value committed as history `z` when not trusted, if it is not `output`.
    committed: f64,
    /// Re-synchronised: the newest committed samples that were consistent measurements
    /// become trusted history again, so the forecaster continues from the measurement.
    accept_back: usize,
    /// Cleared by the long-horizon reckoning: the history is rewritten from it (samples
    /// that agree with it are taken as measured, the others replaced by it).
    reckon_rewrite: bool,
    gate: GateState,
    /// The plugged-in forecaster's residual `ỹ_t − ŷ_t` on a trusted sample, for its σ̂
    /// (NaN otherwise).
    residual: f64,
}

/// The largest magnitude of a measurement or a rate the mitigator takes (beyond any
/// physical reading in SI units, and where an `f64` still resolves 1): a larger one is a
/// glitch or an attack, taken as a lost sample, so no arithmetic overflows.
pub const MAX_ABS_INPUT: f64 = 1e15;

/// The largest magnitude `residual_score` reports.
pub const MAX_ABS_SCORE: f64 = 1e12;

/// `x`, or NaN (a lost sample) when it is not finite or beyond ±[`MAX_ABS_INPUT`].
fn admitted(x: f64) -> f64 {
    if x.abs() <= MAX_ABS_INPUT {
        x
    } else {
        f64::NAN
    }
}

impl Evaluation {
    /// The last line of defence of "every output finite": an output that overflowed holds
    /// `fallback` (the last committed output), the estimate follows it, the score is
    /// clamped. Normal inputs never reach any of these branches.
    fn make_finite(&mut self, fallback: f64, y: f64) {
        let fallback = if fallback.is_finite() { fallback } else { 0.0 };
        if !self.output.is_finite() {
            self.output = fallback;
        }
        if !self.prediction.is_finite() {
            self.prediction = self.output;
        }
        if !self.attack_estimate.is_finite() {
            let d = y - self.output;
            self.attack_estimate = if d.is_finite() { d } else { 0.0 };
        }
        self.score = if self.score.is_nan() {
            0.0
        } else {
            self.score.clamp(-MAX_ABS_SCORE, MAX_ABS_SCORE)
        };
    }

    /// The measurement is trusted and passes through.
    fn trusted(y: f64, prediction: f64, score: f64, gate: GateState, drift: f64) -> Self {
        Evaluation {
            output: y,
            attack_estimate: 0.0,
            prediction,
            alarm: false,
            score,
            drift,
            status: Status::Trusted,
            trusted: true,
            replace: 0,
            rebase: 0.0,
            accept_back: 0,
            reckon_rewrite: false,
            committed: f64::NAN,
            gate,
            residual: f64::NAN,
        }
    }

    /// The measurement `y` is replaced by `prediction`; a non-finite `y` estimates no attack.
    fn untrusted(prediction: f64, y: f64, score: f64, gate: GateState) -> Self {
        let attack_estimate = if y.is_finite() { y - prediction } else { 0.0 };
        Evaluation {
            output: prediction,
            attack_estimate,
            prediction,
            alarm: true,
            score,
            drift: f64::NAN,
            status: Status::Mitigating,
            trusted: false,
            replace: 0,
            rebase: 0.0,
            accept_back: 0,
            reckon_rewrite: false,
            committed: f64::NAN,
            gate,
            residual: f64::NAN,
        }
    }
}

pub struct Mitigator {
    cfg: MitigatorConfig,
    history: History,
    ar: ArForecaster,
    gate: GateState,
    samples: u64,
    /// Predictions that replace leaked samples, newest first (allocated once).
    scratch: Vec<f64>,
    /// Running mean square of the drift residual on trusted samples, and its count.
    drift_var: f64,
    drift_count: u64,
    /// The plugged-in forecaster, its window buffer, the running mean square of its
    /// trusted residuals with their count, and its plain prediction for the sample after
    /// `samples` committed ones (evaluating twice runs it once).
    learned: Option<Box<dyn WindowForecaster>>,
    /// The rate per sample of the latest free run (signal only), for an alarm that comes
    /// before a full trend window of measurements exists again.
    slope_memory: f64,
    /// Samples left during which a new alarm is degraded at once (signal only): set when a
    /// degraded alarm ends.
    probation: usize,
    /// Signal only: samples since the latest accepted level shift, from 1 on the sample
    /// that accepted it; 0 when there was none within the AR's window.
    shift_age: usize,
    window_buf: Vec<f64>,
    resid_var: f64,
    resid_count: u64,
    cached: Option<(u64, f64)>,
    /// The long-horizon dead reckoning (NaN before the first sample), and the trusted
    /// samples that placed it.
    reckoned: f64,
    reckon_count: u64,
    /// With the rate, the dead reckoning of the reckoning test (`reckon_test_horizon`;
    /// NaN before the first sample), the motion it has integrated (weighted as its error from a
    /// gain error of the rate would be), and the running mean square of its trusted
    /// residuals with their count.
    near: f64,
    near_motion: f64,
    near_var: f64,
    near_count: u64,
    /// With the rate: the signal-only mitigator that runs beside this one on the same
    /// samples, the check of the rate against the measurement, and the evaluations of the
    /// latest sample by this one and by the twin (for `commit`).
    twin: Option<Box<Mitigator>>,
    rate_check: RateCheck,
    pending: Option<(u64, Evaluation, Evaluation)>,
}

impl Mitigator {
    pub fn new(cfg: MitigatorConfig) -> Result<Self, ConfigError> {
        Self::build(cfg, None)
    }

    /// A mitigator whose prediction `ŷ` comes from `forecaster`, which reads the signal only.
    pub fn with_forecaster(cfg: MitigatorConfig, forecaster: Box<dyn WindowForecaster>) -> Result<Self, ConfigError> {
        if cfg.ar.use_aux {
            return Err(ConfigError(
                "The learned forecaster reads the measured signal only: switch use_aux_rate off".into(),
            ));
        }
        if forecaster.window() == 0 {
            return Err(ConfigError("Expected a forecaster window >= 1, got 0".into()));
        }
        Self::build(cfg, Some(forecaster))
    }

    fn build(cfg: MitigatorConfig, learned: Option<Box<dyn WindowForecaster>>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let needed = learned.as_ref().map_or(0, |f| f.history_needed().max(f.window()));
        let capacity = cfg
            .ar
            .window
            .max(cfg.drift_window)
            .max(cfg.trend_window + TREND_GUARD)
            .max(needed)
            .max(if cfg.ar.use_aux {
                2 * super::rate_check::LONG_PAIR + 1
            } else {
                0
            })
            + cfg.ar.context()
            + 2;
        Ok(Mitigator {
            history: History::with_capacity(capacity),
            ar: ArForecaster::new(cfg.ar),
            gate: GateState::default(),
            samples: 0,
            scratch: vec![0.0; capacity],
            drift_var: 0.0,
            drift_count: 0,
            window_buf: vec![0.0; learned.as_ref().map_or(0, |f| f.window())],
            slope_memory: 0.0,
            probation: 0,
            shift_age: 0,
            learned,
            resid_var: 0.0,
            resid_count: 0,
            cached: None,
            reckoned: f64::NAN,
            reckon_count: 0,
            near: f64::NAN,
            near_motion: 0.0,
            near_var: 0.0,
            near_count: 0,
            twin: if cfg.ar.use_aux && cfg.rate_tolerance > 0.0 {
                Some(Box::new(Mitigator::new(Self::signal_only_config(cfg))?))
            } else {
                None
            },
            rate_check: RateCheck::default(),
            pending: None,
            cfg,
        })
    }

    /// The configuration of the signal-only twin: this one without the rate, and the
    /// envelope judging the measurement itself, the rule the odometry link's figures were
    /// reached with. (In a throwaway build whose twin followed at the plant's pace too,
    /// 60 s ramps at a maneuver on the odometry link, where the rate's check hands over to
    /// the twin, went well over 0.05 m.)
    fn signal_only_config(cfg: MitigatorConfig) -> MitigatorConfig {
        MitigatorConfig {
            ar: ArConfig {
                use_aux: false,
                ..cfg.ar
            },
            follow_at_plant_pace: false,
            ..cfg
        }
    }

    /// With the rate: whether the rate was found miscalibrated ([`RateCheck`]), so that the
    /// outputs are the signal-only twin's for the rest of the run.
    pub fn rate_miscalibrated(&self) -> bool {
        self.rate_check.miscalibrated
    }

    /// With the rate: the rate's gain as [`RateCheck`] fits it (1 before any motion or
    /// without the rate).
    pub fn rate_gain(&self) -> f64 {
        self.rate_check.gain()
    }

    /// The plugged-in forecaster's current choice (None with the AR forecaster).
    pub fn choice(&self) -> Option<ForecastChoice> {
        self.learned.as_ref().map(|f| f.choice())
    }

    pub fn config(&self) -> &MitigatorConfig {
        &self.cfg
    }

    /// Signal only: `rate_limit` and `pass_wideband` from the next sample on, the signal-only
    /// twin's too (a stream found to be a difference of two positions: README, "Relative
    /// links"). The state is kept as it is.
    ///
    /// # Errors
    /// A `rate_limit` that is not finite and ≥ 0; the settings are then left as they were.
    pub fn set_signal_limits(&mut self, rate_limit: f64, pass_wideband: bool) -> Result<(), ConfigError> {
        let cfg = MitigatorConfig {
            rate_limit,
            pass_wideband,
            ..self.cfg
        };
        cfg.validate()?;
        if let Some(twin) = self.twin.as_mut() {
            twin.set_signal_limits(rate_limit, pass_wideband)?;
        }
        self.cfg = cfg;
        Ok(())
    }

    pub fn samples(&self) -> u64 {
        self.samples
    }

    fn sigma(&self) -> f64 {
        let sigma = if self.learned.is_some() {
            self.resid_var.sqrt()
        } else {
            self.ar.sigma()
        };
        sigma.max(self.cfg.gate.sigma_floor)
    }

    fn ready(&self) -> bool {
        let base = self.ar.is_fitted()
            && self.samples >= self.cfg.warmup as u64
            && self.history.len() >= self.cfg.ar.context();
        // The plugged-in forecaster's σ̂ needs residuals first.
        base && (self.learned.is_none() || self.resid_count >= (self.cfg.warmup as u64).max(1))
    }

    /// The prediction of the sample at age `offset − 1` (0 = the next sample) from the
    /// samples older than it, where the newest `n` samples read `scratch[..n]`; `u` is the
    /// rate at the predicted sample. NaN when not even the AR fallback has its context.
    fn predict_at(&mut self, offset: usize, n: usize, u: f64) -> f64 {
        let (h, s) = (&self.history, &self.scratch);
        let value = |j: usize| if j < n { s[j] } else { h.get(j).z };
        if let Some(f) = self.learned.as_mut().filter(|_| h.len() > offset) {
            fill_window(&mut self.window_buf, h.len().saturating_sub(offset), |i| {
                value(offset + i)
            });
            let p = f.predict(&self.window_buf);
            if p.is_finite() {
                return p;
            }
        }
        if h.len() < offset + self.cfg.ar.context() {
            return f64::NAN;
        }
        self.ar.predict(|i| (value(offset + i), h.get(offset + i).u), u)
    }

    /// `ŷ_t` of the next sample from the trusted history.
    fn prediction(&mut self, u: f64) -> f64 {
        if self.learned.is_none() {
            return self.predict_at(0, 0, u);
        }
        match self.cached {
            Some((k, p)) if k == self.samples => p,
            _ => {
                let p = self.predict_at(0, 0, u);
                self.cached = Some((self.samples, p));
                p
            }
        }
    }

    /// Fills `scratch[..n]` with chained predictions that replace the newest `n` samples,
    /// and returns the prediction of the next sample on top of them.
    fn predict_replacing(&mut self, n: usize, u_next: f64) -> f64 {
        // The rate of a replaced sample is the one recorded with it.
        for b in (0..n).rev() {
            let u = self.history.get(b).u;
            let value = self.predict_at(b + 1, n, u);
            self.scratch[b] = value;
        }
        self.predict_at(0, n, u_next)
    }

    /// Whether the drift test may raise and hold the alarm (with the rate only).
    fn drift_active(&self) -> bool {
        self.cfg.ar.use_aux && self.cfg.drift_window > 0
    }

    /// Whether the drift residual is computed: for the test, and signal only for the
    /// spread of free runs (not with a plugged-in forecaster, whose chained predictions
    /// would cost `drift_window` inferences per sample).
    fn drift_measured(&self) -> bool {
        self.cfg.drift_window > 0 && (self.cfg.ar.use_aux || self.learned.is_none())
    }

    /// The drift residual `ỹ_t − ŷ_{t|t−n}` (forecast chained over the newest n samples).
    fn drift_residual(&mut self, y: f64, u: f64) -> f64 {
        let n = self.cfg.drift_window;
        if !self.drift_measured() || self.history.len() < n + self.cfg.ar.context() {
            return f64::NAN;
        }
        y - self.predict_replacing(n, u)
    }

    /// The drift test acts once its spread is estimated from a window's worth of samples.
    fn drift_ready(&self) -> bool {
        self.drift_active() && self.drift_count >= self.cfg.drift_window as u64
    }

    /// The drift test's normaliser: the long-run spread of the drift residual
    /// ([`DRIFT_LONG_RUN`]).
    fn drift_sigma(&self) -> f64 {
        (DRIFT_LONG_RUN * self.drift_var).sqrt().max(self.cfg.gate.sigma_floor)
    }

    /// The reckoning test's CUSUM settings: the gate's, its threshold raised by
    /// [`RECKON_TEST_THRESHOLD`].
    fn near_gate(&self) -> GateConfig {
        GateConfig {
            threshold: RECKON_TEST_THRESHOLD * self.cfg.gate.threshold,
            ..self.cfg.gate
        }
    }

    /// Whether the reckoning test is on (with the rate only).
    fn near_active(&self) -> bool {
        self.cfg.ar.use_aux && self.cfg.reckon_test_horizon > 0
    }

    /// The reckoning test acts once its spread is estimated over a warm-up's worth of
    /// trusted samples after its own warm-up.
    fn near_ready(&self) -> bool {
        self.near_active() && self.near_count >= 2 * self.cfg.warmup.max(1) as u64
    }

    /// The reckoning test's residual in units of its spread, less what a gain error of the
    /// rate could explain: the measurement against the short dead reckoning, shrunk towards
    /// 0 by the largest gain error not excluded ([`RateCheck::gain_bound`], or the long
    /// fit's [`RateCheck::long_bound`] where tighter) times the motion the reckoning
    /// integrated.
    fn near_excess(&self, y: f64, u: f64) -> f64 {
        let d = self.cfg.ar.rate_gain * u;
        let r = y - (self.near + d);
        let keep = 1.0 - 1.0 / self.cfg.reckon_test_horizon as f64;
        let motion = keep * (self.near_motion + d.abs());
        let sigma = self.sigma();
        let bound = self
            .rate_check
            .gain_bound(sigma, self.cfg.rate_tolerance)
            .min(self.rate_check.long_bound(sigma));
        let allowance = (bound * motion).min(f64::MAX);
        let sigma = self.near_var.sqrt().max(self.cfg.gate.sigma_floor);
        r.signum() * (r.abs() - allowance).max(0.0) / sigma
    }

    /// With the rate: the long-horizon dead reckoning of the next sample (NaN when off or
    /// before the first sample).
    fn reckoned_next(&self, u: f64) -> f64 {
        if !self.cfg.ar.use_aux || self.cfg.reckon_horizon == 0 {
            return f64::NAN;
        }
        self.reckoned + self.cfg.ar.rate_gain * u
    }

    /// Whether `y` agrees with the long-horizon dead reckoning, within `clear` times σ̂ (the
    /// spread of trusted residuals about the reckoning would take in any drift it absorbed),
    /// once a warm-up's worth of trusted samples has placed it.
    fn agrees_with_reckoning(&self, y: f64, u: f64) -> bool {
        let r = self.reckoned_next(u);
        r.is_finite() && self.reckon_count >= self.cfg.warmup.max(1) as u64 && (y - r).abs() <= self.reckon_band()
    }

    fn reckon_band(&self) -> f64 {
        self.cfg.gate.clear * self.sigma()
    }

    /// Rewrites the history from the long-horizon reckoning, run backwards from the newest
    /// committed sample: a sample whose measurement agrees with it is measured again, any
    /// other (the drift the alarm's forecast started from) takes the reckoned value.
    fn rewrite_from_reckoning(&mut self) {
        let band = self.reckon_band();
        let mut r = self.reckoned;
        for b in 0..self.history.len() {
            let s = self.history.get_mut(b);
            if s.raw.is_finite() && (s.raw - r).abs() <= band {
                s.z = s.raw;
                s.measured = true;
            } else {
                s.z = r;
                s.measured = false;
            }
            r -= self.cfg.ar.rate_gain * s.u;
        }
    }

    /// The measurement's own one-step prediction from the raw history (NaN if unavailable).
    fn raw_prediction(&self, u: f64) -> f64 {
        let h = &self.history;
        self.ar.predict(|i| (h.get(i).raw, h.get(i).u), u)
    }

    /// Evaluates sample `y` (rate `u`) without committing it. `&mut` only for scratch space:
    /// evaluating twice gives the same result.
    ///
    /// Every number it returns is finite: a measurement beyond ±[`MAX_ABS_INPUT`] counts as
    /// lost, an untrusted rate is replaced by the last committed one ([`Mitigator::rate`]),
    /// and an output that still overflowed is held at the last committed one.
    ///
    /// With the rate, the signal-only twin evaluates the sample too; once the rate has been
    /// found miscalibrated ([`Mitigator::rate_miscalibrated`]) its evaluation is the one
    /// returned.
    pub fn evaluate(&mut self, y: f64, u: f64) -> Evaluation {
        let own = self.evaluate_own(y, u);
        let Some(twin) = self.twin.as_mut() else {
            return own;
        };
        let alone = twin.evaluate(y, u);
        self.pending = Some((self.samples, own, alone));
        if self.rate_check.miscalibrated {
            alone
        } else {
            own
        }
    }

    fn evaluate_own(&mut self, y: f64, u: f64) -> Evaluation {
        let (y, u) = (admitted(y), self.rate(u));
        let mut e = self.evaluate_admitted(y, u);
        self.bound_by_envelope(&mut e, y);
        e.make_finite(self.last_output(), y);
        e
    }

    /// Signal only, the range `[lo, hi]` the true value can be in at this sample of an
    /// alarm, if the plant's motion changed at most by `accel_limit` since the anchor:
    /// between "standing at the anchor" and "moving on at the free run's slope" (a stop, a
    /// turn away from this axis), widened by the free run's spread and by `a·t²/2` (a
    /// start, a speed-up). None when the envelope is off or not in alarm.
    pub fn envelope(&self, gate: &GateState) -> Option<(f64, f64)> {
        let a = self.cfg.accel_limit;
        if a <= 0.0 || !gate.alarm || !self.signal_only() || !gate.anchor.is_finite() {
            return None;
        }
        let n = gate.anchor_lead + gate.alarm_len;
        let t = n as f64 * self.cfg.ar.rate_gain;
        let moved = gate.anchor + n as f64 * gate.slope;
        let margin = self.cfg.gate.clear * self.free_run_sigma(n) + 0.5 * a * t * t;
        Some((gate.anchor.min(moved) - margin, gate.anchor.max(moved) + margin))
    }

    /// With the rate and `gain_band` > 0, the range `[lo, hi]` the true value can be in at
    /// this sample of an alarm if the rate's gain is off 1 by no more than b, the largest
    /// error the rate's check has not excluded ([`RateCheck::gain_bound`]) but at most
    /// `gain_band`: the dead reckoning `free` ± b/(1 − b) of the motion integrated since
    /// the anchor (a rate s times the true one dead-reckons the motion M where the plant
    /// moved M/s), widened by as much again, up to `clear_threshold`·σ̂ (what the
    /// long-horizon reckoning's agreement test allows the reckoning): the anchor's own
    /// noise, which a band in a long alarm must allow for, but not where the robot has not
    /// moved since the anchor, so that a slow drift on a standing robot stays held off as
    /// the reckoning test holds it. The margin does not grow with the alarm as the gate's
    /// clearing band does: an exact rate dead-reckons without drift, and a margin that grew
    /// by √(1 + n/`drift_horizon`) let long attacks through (README, "The gain band"). A
    /// rate with noise of its own, whose dead reckoning walks at random, is not modelled.
    /// None signal only, when off, or not in alarm.
    pub fn gain_band(&self, gate: &GateState, free: f64) -> Option<(f64, f64)> {
        if self.signal_only()
            || self.cfg.gain_band <= 0.0
            || !gate.alarm
            || !gate.anchor.is_finite()
            || !free.is_finite()
        {
            return None;
        }
        // Not the long fit's tighter bound (`RateCheck::long_bound`): an anchor an unseen
        // drift moved, with the rate off by more than the check has yet seen, is then held
        // on the dead reckoning for good (README, "The gain band").
        let b = self
            .rate_check
            .gain_bound(self.sigma(), self.cfg.rate_tolerance)
            .min(self.cfg.gain_band);
        let gain = b / (1.0 - b) * gate.motion.abs();
        let half = gain + self.reckon_band().min(gain);
        Some((free - half, free + half))
    }

    /// In alarm with an envelope, the output moves from the free run towards the
    /// measurement just as far as needed for it to be no farther from any value in the
    /// envelope than the measurement is: a measurement inside the envelope passes; one
    /// beyond `hi` allows outputs in `[max(lo, 2·hi − y), hi]` (symmetrically below `lo`),
    /// and the free run is clamped into that range. An attack larger than the envelope is
    /// removed as by the free run; a smaller one, or a plant that maneuvered, passes.
    /// A wideband attack (the measurement changes side of the free run at 40 % or more of
    /// its samples, as noise does: [`GateState::note_side`]; or, followed at the plant's
    /// pace, half or more of its increments are beyond the plant's step and turn sign:
    /// [`GateState::note_increment`]) is projected onto the envelope instead: the plant
    /// low-passes zero-mean noise well, and the free run's side of the envelope would take
    /// off the large samples of one sign only, a bias the plant does not filter out.
    /// The history keeps the free run.
    fn bound_by_envelope(&self, e: &mut Evaluation, y: f64) {
        // A sample the alarm lets pass on purpose (the jump that raised it, with
        // `LevelShift::Accept`) has its committed value set already.
        if e.status != Status::Mitigating || !y.is_finite() || !e.committed.is_nan() {
            return;
        }
        let envelope = self.envelope(&e.gate);
        let Some((lo, hi)) = envelope.or_else(|| self.gain_band(&e.gate, e.output)) else {
            return;
        };
        let free = e.output;
        let paced = envelope.is_some() && self.cfg.follow_at_plant_pace;
        // The measurement the envelope judges.
        let mut m = if paced {
            self.follow_at_plant_pace(&mut e.gate, y, lo, hi)
        } else {
            y
        };
        let mut wideband = e.gate.note_side(y > free);
        // Paced, a measurement beyond the envelope by more than the envelope's own width is
        // judged as measured, and the pace starts again from the output: no motion the plant
        // can have made comes near it, so the free run (clamped) is output, as without the
        // pace. Followed at the pace, it pulled the output to the envelope's edge instead,
        // and after a short chirp the output came back from there only at the pace (README,
        // "Followed at the plant's pace").
        let mut restart = false;
        if paced {
            // Followed at the plant's pace, a noise attack becomes a slow error the plant
            // does not filter out, and noise about a free run that drifts off the truth
            // changes side less often than at 40 % of the samples: once wideband, the
            // alarm stays so. Its increments say so too, whatever the free run does.
            let before = self.history.get(0).raw;
            if before.is_finite() {
                let plant_step = self.cfg.rate_limit * self.cfg.ar.rate_gain + self.increment_noise();
                wideband |= e.gate.note_increment(y - before, plant_step);
            }
            wideband |= e.gate.wideband_held;
            e.gate.wideband_held = wideband;
            let width = hi - lo;
            restart = !wideband && (y > hi + width || y < lo - width);
            if restart {
                m = y;
            }
        }
        let output = if wideband && paced && self.cfg.pass_wideband {
            y
        } else if wideband {
            // Symmetric about the free run, so that the noise's large samples are taken off
            // on both sides alike: the envelope itself reaches farther back (to "standing")
            // than ahead, and clamping into it left the noise a bias towards the anchor.
            // (The gain band is symmetric about the dead reckoning already.) About the free
            // run clamped into the envelope: a plugged-in forecaster's free run may leave it,
            // and the range must still hold the envelope for no output to be farther from a
            // truth inside it than the measurement.
            let centre = free.clamp(lo, hi);
            let w = (hi - centre).max(centre - lo);
            y.clamp(centre - w, centre + w)
        } else if m > hi {
            free.clamp(lo.max(2.0 * hi - m), hi)
        } else if m < lo {
            free.clamp(lo, hi.min(2.0 * lo - m))
        } else {
            m
        };
        if restart {
            e.gate.paced = Some(output);
        }
        e.committed = free;
        e.output = output;
        e.attack_estimate = y - output;
    }

    /// Signal only, in alarm: the measurement followed no faster than the plant can move.
    /// From the value before (the free run's at the alarm's first judged sample) it moves
    /// towards the measurement clamped into the envelope `[lo, hi]`, by at most what the
    /// envelope's hypotheses allow per sample (between standing and the free run's slope,
    /// widened by `accel_limit`·t·T_s, the change of speed since the anchor) and by
    /// `clear_threshold`·√2·σ̂, the noise of one increment, or by `pace_floor`·T_s where
    /// that is larger. A measurement that sweeps faster than that (a chirp, whose swings
    /// reach meters within a second) is followed only at that pace; one that moves as the
    /// plant can is followed exactly, once reached. Stored in the gate for the next sample.
    ///
    /// The floor: on the campaign's 2 cm sensor the noise term is about the plant's top
    /// speed's step (`rate_limit`·T_s), and on a quieter sensor the pace without a floor
    /// held the output to the envelope's hypotheses so closely that, on the robot's own
    /// sensor link, the robot's controller ran ahead of an output that lagged it (1 mm of
    /// noise: 16 runs with harm, worst 0.834 m; with the top speed as the floor 6, worst
    /// 0.169 m; README, "Sensor noise"). The default floor is 1.5 times the top speed: a
    /// measurement that sweeps at the top speed, noise on top, is then followed without
    /// a lag that builds up, and a chirp's slow swings on the robot's own sensor at a
    /// speed change no longer leave the output behind the robot (README, "The pace's
    /// floor").
    pub fn follow_at_plant_pace(&self, gate: &mut GateState, y: f64, lo: f64, hi: f64) -> f64 {
        let before = gate.paced.unwrap_or_else(|| self.last_output());
        let n = gate.anchor_lead + gate.alarm_len;
        let t_s = self.cfg.ar.rate_gain;
        let speed_up = self.cfg.accel_limit * n as f64 * t_s * t_s;
        let noise = self.increment_noise().max(self.cfg.pace_floor * t_s);
        let step = (y.clamp(lo, hi) - before).clamp(
            gate.slope.min(0.0) - speed_up - noise,
            gate.slope.max(0.0) + speed_up + noise,
        );
        let paced = before + step;
        gate.paced = Some(paced);
        paced
    }

    /// `clear_threshold`·√2·σ̂: the noise of one increment between two measurements.
    fn increment_noise(&self) -> f64 {
        self.cfg.gate.clear * std::f64::consts::SQRT_2 * self.sigma()
    }

    /// The rate a sample uses: `u` when the rate is used and `u` is finite and within
    /// ±[`MAX_ABS_INPUT`]; else (a glitch or an attack on the rate source) the last committed
    /// rate, so a dead reckoning goes on as it was; 0 when the rate is not used.
    pub fn rate(&self, u: f64) -> f64 {
        if !self.cfg.ar.use_aux {
            return 0.0;
        }
        match admitted(u) {
            u if u.is_finite() => u,
            _ if self.history.is_empty() => 0.0,
            _ => self.history.get(0).u,
        }
    }

    fn evaluate_admitted(&mut self, y: f64, u: f64) -> Evaluation {
        let cfg = self.cfg;
        let gate = self.gate;
        if !self.ready() {
            // Warm-up: nothing to test against yet; a non-finite sample holds the last value.
            // A plugged-in forecaster collects the residuals of its σ̂ meanwhile.
            let last = self.last_output();
            let mut e = if y.is_finite() {
                let residual = if self.learned.is_some() && !self.history.is_empty() {
                    y - self.prediction(u)
                } else {
                    f64::NAN
                };
                Evaluation {
                    residual,
                    ..Evaluation::trusted(y, y, 0.0, gate, f64::NAN)
                }
            } else {
                Evaluation::untrusted(last, f64::NAN, 0.0, gate)
            };
            e.status = Status::WarmingUp;
            return e;
        }
        let mut prediction = self.prediction(u);
        if gate.alarm && self.line_free_run() {
            prediction = self.last_output() + gate.slope;
        }
        let sigma = self.sigma();
        if cfg.mode == Mode::Paper {
            return self.evaluate_paper(y, prediction, sigma);
        }
        if gate.degraded {
            return self.evaluate_degraded(y, u, prediction, sigma);
        }
        if !y.is_finite() {
            let mut gate = gate;
            if !gate.alarm {
                gate.raise();
                gate.anchor = self.last_output();
                if self.signal_only() {
                    gate.slope = self.trend_slope(0);
                    let free = if self.line_free_run() {
                        self.last_output() + gate.slope
                    } else {
                        prediction
                    };
                    return Evaluation::untrusted(
                        free,
                        f64::NAN,
                        0.0,
                        GateState {
                            alarm_len: 1,
                            free_len: 1,
                            ..gate
                        },
                    );
                }
            }
            gate.alarm_len += 1;
            gate.free_len += 1;
            gate.clear_count = 0;
            gate.motion += cfg.ar.rate_gain * u;
            if self.bound_reached(&gate) {
                return self.degrade(y, gate);
            }
            return Evaluation::untrusted(prediction, f64::NAN, 0.0, gate);
        }
        if !gate.alarm || !gate.evidence {
            return self.evaluate_trusted(y, u, prediction, sigma);
        }
        self.evaluate_alarm(y, u, prediction, sigma)
    }

    fn evaluate_paper(&mut self, y: f64, prediction: f64, sigma: f64) -> Evaluation {
        let cfg = self.cfg;
        let mut gate = self.gate;
        let residual = self.learned_residual(y, prediction);
        if !y.is_finite() {
            return Evaluation::untrusted(prediction, f64::NAN, 0.0, gate);
        }
        // Eqs 3.15–3.16 literally; the CUSUM only reports.
        let score = (y - prediction) / sigma;
        gate.accumulate(&cfg.gate, score);
        let alarm = gate.step.largest() > cfg.gate.threshold;
        Evaluation {
            alarm,
            attack_estimate: y - prediction,
            residual,
            ..Evaluation::trusted(prediction, prediction, score, gate, f64::NAN)
        }
    }

    /// The plugged-in forecaster's residual for its σ̂ (NaN with the AR forecaster).
    fn learned_residual(&self, y: f64, prediction: f64) -> f64 {
        if self.learned.is_some() {
            y - prediction
        } else {
            f64::NAN
        }
    }

    /// The gate's residual: against the prediction, or, signal only, against the interval
    /// between the two motion hypotheses "moving on as forecast" and "standing where the
    /// signal was" (0 inside it), so that a stop is no surprise. "Where it was" is the mean
    /// of the newest [`STANDING_SAMPLES`] committed values: a shift of the signal then
    /// stays outside the interval for a few samples, long enough for the CUSUM. Soon after
    /// an accepted level shift, a third hypothesis widens it: moving on as since the shift
    /// ([`Mitigator::since_shift_line`]).
    fn gate_residual(&self, y: f64, prediction: f64) -> f64 {
        let n = STANDING_SAMPLES.min(self.history.len());
        if self.cfg.ar.use_aux || n == 0 {
            return y - prediction;
        }
        let standing = (0..n).map(|i| self.history.get(i).z).sum::<f64>() / n as f64;
        let (mut lo, mut hi) = (prediction.min(standing), prediction.max(standing));
        if let Some(line) = self.since_shift_line() {
            (lo, hi) = (lo.min(line), hi.max(line));
        }
        y - y.clamp(lo, hi)
    }

    /// Signal only, soon after an accepted level shift: the next sample on the line
    /// through the measurements since the shift (the jump's among them; at most
    /// `trend_window` of them). A plant whose velocity changed with the shift (a controller
    /// reading this signal reacts to a jump at once; a robot turns a corner) moves on along
    /// it, while the forecaster, fitted mostly on the samples before, still carries the old
    /// velocity: without this hypothesis every few samples raised an alarm again, each
    /// taken for a new shift, on a sensor quiet enough that σ̂ is below the maneuver's
    /// one-step change (README, "Sensor noise"). None unless every one of those samples
    /// lies within [`LINE_FIT`]·σ̂ of the line.
    fn since_shift_line(&self) -> Option<f64> {
        if self.shift_age == 0 {
            return None;
        }
        let n = (self.shift_age + SHIFT_SAMPLES).min(self.cfg.trend_window);
        if self.history.len() < n || !(0..n).all(|b| self.history.get(b).measured) {
            return None;
        }
        let (mean_z, slope) = self.fitted_line(0, n);
        // The samples must lie on it as a plant's would: noise or a chirp's flank taken for
        // a shift leaves them farther off.
        let mid = (n - 1) as f64 / 2.0;
        let tolerance = LINE_FIT * self.sigma();
        let on_line = (0..n).all(|b| (self.history.get(b).z - (mean_z + slope * (mid - b as f64))).abs() <= tolerance);
        // The window's mean lies (n − 1)/2 samples before its newest sample.
        on_line.then(|| mean_z + slope * (mid + 1.0))
    }

    /// The spread of a forecast extrapolated over `n` samples: σ̂ widened by the drift
    /// horizon, plus the measured spread of `drift_window`-step extrapolations on trusted
    /// history, its variance growing in proportion to `n`.
    fn free_run_sigma(&self, n: usize) -> f64 {
        let g = &self.cfg.gate;
        let s = self.sigma();
        let mut var = s * s * (1.0 + n as f64 / g.drift_horizon);
        if self.drift_count > 0 && self.cfg.drift_window > 0 {
            var += self.drift_var * n as f64 / self.cfg.drift_window as f64;
        }
        var.sqrt()
    }

    /// A sample tested as a trusted one: raises the alarm on the CUSUM, the jump threshold
    /// or (with the rate) the drift test. Also judges the first finite sample after lost
    /// ones (an alarm without evidence), against the spread of the extrapolation over them.
    fn evaluate_trusted(&mut self, y: f64, u: f64, prediction: f64, sigma: f64) -> Evaluation {
        let cfg = self.cfg;
        let mut gate = self.gate;
        let residual = self.learned_residual(y, prediction);
        let dropout = gate.alarm;
        let spread = if dropout {
            self.free_run_sigma(gate.free_len)
        } else {
            sigma
        };
        let test = self.gate_residual(y, prediction) / spread;
        let score = (y - prediction) / sigma;
        let drift = self.drift_residual(y, u);
        let drift_fires = !dropout && self.drift_ready() && gate.drift.update(&cfg.gate, drift / self.drift_sigma());
        let near_fires = !dropout && self.near_ready() && {
            let excess = self.near_excess(y, u);
            gate.near.update(&self.near_gate(), excess)
        };
        let drift_fires = drift_fires || near_fires;
        // Signal only, the CUSUM is left out: persistent small residuals are what the
        // plant's own maneuvers (a start from rest, a stop, a turn) produce against any
        // forecast, so only a jump raises the alarm.
        let jump_only = dropout || !cfg.ar.use_aux;
        let fires = if jump_only {
            test.abs() > cfg.gate.jump
        } else {
            gate.accumulate(&cfg.gate, test)
        };
        if !(fires | drift_fires) {
            if dropout {
                gate.clear();
            }
            return Evaluation {
                residual,
                ..Evaluation::trusted(y, prediction, score, gate, drift)
            };
        }
        if dropout {
            // The samples after the lost ones are implausible: a real alarm from here on.
            gate.evidence = true;
            gate.alarm_len += 1;
            gate.free_len += 1;
            gate.motion += cfg.ar.rate_gain * u;
            let score = (y - prediction) / sigma;
            return Evaluation::untrusted(prediction, y, score, gate);
        }
        // Raised: the samples the firing CUSUM had been accumulating were attacked too.
        let run = if drift_fires {
            gate.step
                .run
                .max(gate.drift.run)
                .max(if near_fires { gate.near.run } else { 0 })
        } else {
            gate.step.run
        };
        let leaked = run.saturating_sub(1).min(self.history.len() - cfg.ar.context());
        gate.raise();
        gate.evidence = true;
        gate.alarm_len = 1;
        gate.free_len = 1;
        gate.anchor = self.last_output_before(leaked);
        gate.anchor_lead = leaked;
        if !self.signal_only() {
            let h = &self.history;
            gate.motion = cfg.ar.rate_gain * ((0..leaked).map(|b| h.get(b).u).sum::<f64>() + u);
        }
        if self.signal_only() && self.probation > 0 {
            // Soon after a degraded alarm the trusted history may hold the attack: a free
            // run would start from it, so this alarm is degraded from its first sample.
            gate.slope = self.slope_memory;
            return self.degrade(y, gate);
        }
        if self.signal_only() && cfg.pass_wideband && self.shift_age > 0 && self.shift_age <= RESHIFT_SAMPLES {
            // A jump so soon after an accepted level shift: the shift was the flank of
            // noise (a plant's new level, or a bias's, holds), and the free run would start
            // from it.
            gate.wideband_held = true;
        }
        if self.signal_only() {
            // The envelope's "moving on" hypothesis, whatever forecaster runs free.
            gate.slope = self.trend_slope(leaked);
            if let Some(line) = self.trend_line_at(leaked) {
                gate.anchor = line;
            }
        }
        // Nothing leaked: the chain is the prediction already made (with a plugged-in
        // forecaster, one inference less at the alarm's first sample).
        let chained = if leaked == 0 {
            prediction
        } else {
            self.predict_replacing(leaked, u)
        };
        let prediction = if self.line_free_run() {
            gate.anchor + (leaked + 1) as f64 * gate.slope
        } else {
            chained
        };
        let score = (y - prediction) / sigma;
        let raised = Evaluation {
            replace: leaked,
            drift,
            ..Evaluation::untrusted(prediction, y, score, gate)
        };
        if self.signal_only() && cfg.level_shift == LevelShift::Accept {
            // Whether the jump starts an attack or ends an undetected drift is known one
            // sample later; until then the measurement passes (the free run continues from
            // the value before the jump), so the end of a drift is never held back.
            return Evaluation {
                output: y,
                attack_estimate: 0.0,
                committed: prediction,
                ..raised
            };
        }
        raised
    }

    /// A finite sample while the alarm is up; the output is the free-running forecast.
    ///
    /// Signal only, the measurement is trusted again when it moves as a plant signal does:
    /// - a level shift: right after the jump that raised the alarm, its increment matches
    ///   the slope the free run extrapolates (taken per [`LevelShift`]);
    /// - re-synchronisation: for `clear_samples` samples in a row it agrees with its own
    ///   one-step prediction and its increment is within `rate_limit` (any velocity: the
    ///   plant may have stopped or turned meanwhile). With [`LevelShift::Remove`] it must
    ///   also be near the forecast, and while it moves as the plant did the output is
    ///   carried along its increments with the jump taken off.
    ///
    /// With the rate: near the dead-reckoned forecast and consistent with itself for
    /// `clear_samples` samples, and the drift test quiet; or back at the long-horizon
    /// reckoning for as many, during which the measurement is the output.
    fn evaluate_alarm(&mut self, y: f64, u: f64, prediction: f64, sigma: f64) -> Evaluation {
        let cfg = self.cfg;
        let mut gate = self.gate;
        gate.alarm_len += 1;
        gate.motion += cfg.ar.rate_gain * u;
        let score = (y - prediction) / sigma;
        let last = *self.history.get(0);
        let own = (y - self.raw_prediction(u)).abs();
        let self_consistent = own <= cfg.gate.clear * sigma;
        let increment = y - last.raw;
        let as_before = (increment - (prediction - last.z)).abs() <= cfg.gate.clear * sigma;
        if cfg.ar.use_aux {
            let band = cfg.gate.clear * sigma * (1.0 + gate.alarm_len as f64 / cfg.gate.drift_horizon).sqrt();
            let mut consistent = (y - prediction).abs() <= band && self_consistent;
            if self.drift_ready() {
                // With a trustworthy rate the free-run forecast does not drift: a residual
                // that keeps one sign (a slow ramp still running) blocks clearing. The sums
                // are capped at 2h so they drain within a few dozen samples once the
                // residual is small.
                gate.drift.update(&cfg.gate, (y - prediction) / self.drift_sigma());
                gate.drift.pos = gate.drift.pos.min(2.0 * cfg.gate.threshold);
                gate.drift.neg = gate.drift.neg.min(2.0 * cfg.gate.threshold);
                consistent &= gate.drift.largest() < cfg.gate.threshold;
            }
            if self.near_ready() {
                // The reckoning test goes on in alarm (its reckoning runs on the rate alone
                // meanwhile): a drift it sees blocks clearing. Its sums are capped two
                // drifts above the threshold, so that they are below it again within three
                // samples once the measurement is back.
                let near = self.near_gate();
                gate.near.update(&near, self.near_excess(y, u));
                let cap = near.threshold + 2.0 * near.drift;
                gate.near.pos = gate.near.pos.min(cap);
                gate.near.neg = gate.near.neg.min(cap);
                consistent &= gate.near.largest() < near.threshold;
            }
            // Back where the long-horizon reckoning has it: the alarm may have been raised
            // by the end of a drift that came in unseen, which the forecast carries on.
            // Only where the measurement is nearer to the reckoning than half the forecast
            // is: a drift still running (the forecast nearer) keeps the alarm.
            let r = self.reckoned_next(u);
            let reckoned =
                self_consistent && self.agrees_with_reckoning(y, u) && (y - r).abs() < 0.5 * (prediction - r).abs();
            // Meanwhile the measurement passes (and is committed): the forecast carries the
            // drift's offset on, and holding it for the clearing samples held the robot off
            // by as much.
            let output = if reckoned { y } else { prediction };
            let e = self.count_towards_clearing(gate, consistent || reckoned, y, prediction, score, output);
            return Evaluation {
                reckon_rewrite: e.trusted && reckoned,
                ..e
            };
        }
        let plausible =
            cfg.rate_limit <= 0.0 || increment.abs() <= cfg.rate_limit * cfg.ar.rate_gain + cfg.gate.clear * sigma;
        let moves_like_a_plant = self_consistent && plausible;
        match cfg.level_shift {
            LevelShift::Accept => {
                // The loop may have reacted to the jump (a controller reading this signal
                // turns at once): any change of rate the plant can make is allowed.
                let shift_like = (increment - (prediction - last.z)).abs()
                    <= cfg.rate_limit * cfg.ar.rate_gain + cfg.gate.clear * sigma;
                let shift = shift_like && plausible && last.raw.is_finite();
                if gate.alarm_len == 2 && shift {
                    // One plant-like increment may be the flank of a chirp or of noise
                    // taken for a level: the next sample decides, and this one passes
                    // as the jump did.
                    gate.free_len += 1;
                    gate.shift_pending = true;
                    return Evaluation {
                        output: y,
                        attack_estimate: 0.0,
                        committed: prediction,
                        ..Evaluation::untrusted(prediction, y, score, gate)
                    };
                }
                if gate.shift_pending && shift && self.history.len() >= SHIFT_SAMPLES {
                    // The history moves by the jump, as the jump's sample measured it.
                    let jump = self.history.get(SHIFT_SAMPLES - 1);
                    gate.clear();
                    return Evaluation {
                        rebase: jump.raw - jump.z,
                        ..Evaluation::trusted(y, prediction, score, gate, f64::NAN)
                    };
                }
                gate.shift_pending = false;
                gate.free_len += 1;
                let band = cfg.gate.clear * self.free_run_sigma(gate.free_len);
                let near = (y - prediction).abs() <= band;
                self.count_towards_clearing(gate, near && moves_like_a_plant, y, prediction, score, prediction)
            }
            LevelShift::Remove => {
                let carried = as_before && moves_like_a_plant && last.raw.is_finite();
                let output = if carried {
                    last.z + increment
                } else {
                    gate.free_len += 1;
                    prediction
                };
                let band = cfg.gate.clear * self.free_run_sigma(gate.free_len);
                let near = (y - prediction).abs() <= band;
                let mut e = self.count_towards_clearing(gate, near && moves_like_a_plant, y, prediction, score, output);
                if carried && e.status == Status::Mitigating {
                    // Committed as it is output: the envelope bounds free runs only, and
                    // holding a bias off is what `Remove` asks for.
                    e.committed = e.output;
                }
                e
            }
        }
    }

    /// Counts a consistent sample towards clearing; clears after `clear_samples` of them,
    /// degrades once the alarm outlasts its bound, else outputs `output`.
    fn count_towards_clearing(
        &self,
        mut gate: GateState,
        consistent: bool,
        y: f64,
        prediction: f64,
        score: f64,
        output: f64,
    ) -> Evaluation {
        gate.clear_count = if consistent { gate.clear_count + 1 } else { 0 };
        if gate.clear_count >= self.cfg.gate.clear_samples {
            let accept_back = if self.signal_only() { gate.clear_count - 1 } else { 0 };
            gate.clear();
            return Evaluation {
                accept_back,
                ..Evaluation::trusted(y, prediction, score, gate, f64::NAN)
            };
        }
        if self.bound_reached(&gate) {
            return self.degrade(y, gate);
        }
        Evaluation {
            prediction,
            ..Evaluation::untrusted(output, y, score, gate)
        }
    }

    /// Signal only: only a jump raises the alarm, the plausibility envelope bounds the
    /// output, a level shift is judged, and a cleared alarm accepts its consistent samples
    /// back. The same whatever forecaster runs free, so a plugged-in forecaster can do no
    /// more harm than the straight line within the envelope.
    fn signal_only(&self) -> bool {
        !self.cfg.ar.use_aux
    }

    /// Signal only, without a plugged-in forecaster, a free run extrapolates a straight line
    /// (with one, the forecaster's own chained predictions).
    fn line_free_run(&self) -> bool {
        self.signal_only() && self.learned.is_none()
    }

    /// The rate per sample a free run extrapolates: the least-squares slope of the newest
    /// `trend_window` committed values older than the newest `skip`, when they are all
    /// accepted measurements; else the slope of the last free run (right after an alarm,
    /// the history is too short or holds the previous free run). Bounded by `rate_limit`.
    fn trend_slope(&self, skip: usize) -> f64 {
        // The newest samples before a jump may hold the attack's first, smaller values.
        let skip = skip + TREND_GUARD;
        let n = self.cfg.trend_window;
        let fresh = self.history.len() >= skip + n && (skip..skip + n).all(|b| self.history.get(b).measured);
        let slope = if fresh {
            self.fitted_line(skip, n).1
        } else {
            self.slope_memory
        };
        let bound = self.cfg.rate_limit * self.cfg.ar.rate_gain;
        if bound > 0.0 {
            slope.clamp(-bound, bound)
        } else {
            slope
        }
    }

    /// Signal only, the trend line's value at the newest committed sample older than the
    /// newest `skip`: the line fitted as [`Mitigator::trend_slope`] fits it, extrapolated
    /// over the [`TREND_GUARD`] samples it leaves out. A measurement there may already hold
    /// the attack's first, smaller values, and a single one holds the sensor's noise. None
    /// when the window is not all accepted measurements.
    fn trend_line_at(&self, skip: usize) -> Option<f64> {
        let n = self.cfg.trend_window;
        let from = skip + TREND_GUARD;
        if n < 2 || self.history.len() < from + n || !(from..from + n).all(|b| self.history.get(b).measured) {
            return None;
        }
        let (mean_z, slope) = self.fitted_line(from, n);
        // The window's mean lies (n − 1)/2 samples before its newest sample.
        Some(mean_z + slope * ((n - 1) as f64 / 2.0 + TREND_GUARD as f64))
    }

    /// The least-squares line through the `n` committed values older than the newest
    /// `skip`: their mean and the slope per sample.
    fn fitted_line(&self, skip: usize, n: usize) -> (f64, f64) {
        let mean_i = (n - 1) as f64 / 2.0;
        let mean_z = (0..n).map(|b| self.history.get(skip + b).z).sum::<f64>() / n as f64;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for b in 0..n {
            // Time runs opposite to the back-index.
            let i = (n - 1 - b) as f64 - mean_i;
            sxy += i * (self.history.get(skip + b).z - mean_z);
            sxx += i * i;
        }
        (mean_z, sxy / sxx)
    }

    fn bound_reached(&self, gate: &GateState) -> bool {
        let bound = if self.cfg.ar.use_aux {
            self.cfg.max_alarm_aux
        } else {
            self.cfg.max_alarm
        };
        bound > 0 && gate.alarm_len > bound
    }

    /// The newest committed value older than the newest `skip`.
    fn last_output_before(&self, skip: usize) -> f64 {
        if self.history.len() > skip {
            self.history.get(skip).z
        } else {
            self.last_output()
        }
    }

    /// The value the output holds when there is nothing better: the last committed one.
    fn last_output(&self) -> f64 {
        if self.history.is_empty() {
            0.0
        } else {
            self.history.get(0).z
        }
    }

    /// The output under the degraded policy.
    fn degraded_output(&self, y: f64) -> f64 {
        match self.cfg.degraded_policy {
            DegradedPolicy::PassThrough if y.is_finite() => y,
            _ => self.last_output(),
        }
    }

    /// The alarm outlasted `max_alarm` (or came during probation): the output follows the
    /// degraded policy from here on.
    fn degrade(&self, y: f64, mut gate: GateState) -> Evaluation {
        gate.degraded = true;
        gate.clear_count = 0;
        let output = self.degraded_output(y);
        Evaluation {
            status: Status::Degraded,
            ..Evaluation::untrusted(output, y, 0.0, gate)
        }
    }

    /// Degraded: the output follows the policy until the measurement has been consistent
    /// with itself for `clear_samples` samples; then it is trusted again.
    fn evaluate_degraded(&mut self, y: f64, u: f64, prediction: f64, sigma: f64) -> Evaluation {
        let cfg = self.cfg;
        let mut gate = self.gate;
        gate.alarm_len += 1;
        // Signal only, the change of the measurement's increment, which needs no fit (the
        // AR's intercept still carries the motion before the alarm); with the rate, its
        // dead-reckoned one-step prediction.
        let own = if self.signal_only() && self.history.len() >= 2 {
            let (a, b) = (self.history.get(0).raw, self.history.get(1).raw);
            ((y - a) - (a - b)).abs() / std::f64::consts::SQRT_2
        } else {
            (y - self.raw_prediction(u)).abs()
        };
        let consistent = y.is_finite() && own <= cfg.gate.clear * sigma;
        gate.clear_count = if consistent { gate.clear_count + 1 } else { 0 };
        let score = if y.is_finite() { (y - prediction) / sigma } else { 0.0 };
        if gate.clear_count >= cfg.gate.clear_samples {
            let accept_back = gate.clear_count - 1;
            gate.clear();
            return Evaluation {
                accept_back,
                ..Evaluation::trusted(y, prediction, score, gate, f64::NAN)
            };
        }
        let output = self.degraded_output(y);
        Evaluation {
            status: Status::Degraded,
            prediction,
            ..Evaluation::untrusted(output, if y.is_finite() { y } else { f64::NAN }, score, gate)
        }
    }

    /// Commits an evaluation of `(y, u)` made by [`Mitigator::evaluate`] on this state.
    pub fn commit(&mut self, e: &Evaluation, y: f64, u: f64) {
        if self.twin.is_none() {
            return self.commit_own(e, y, u);
        }
        let (own, alone) = match self.pending.take() {
            Some((k, own, alone)) if k == self.samples => (own, alone),
            _ => {
                let own = self.evaluate_own(y, u);
                let alone = self.twin.as_mut().map_or(own, |t| t.evaluate(y, u));
                (own, alone)
            }
        };
        self.commit_own(&own, y, u);
        if let Some(t) = self.twin.as_mut() {
            t.commit(&alone, y, u);
        }
        let sigma = self.sigma();
        self.rate_check.update(
            &self.history,
            self.cfg.drift_window,
            self.cfg.ar.rate_gain,
            sigma,
            self.cfg.rate_tolerance,
        );
    }

    fn commit_own(&mut self, e: &Evaluation, y: f64, u: f64) {
        let (y, u) = (admitted(y), self.rate(u));
        if e.replace > 0 {
            for b in 0..e.replace {
                let s = self.history.get_mut(b);
                s.z = self.scratch[b];
                s.measured = false;
            }
        }
        for b in 0..e.accept_back.min(self.history.len()) {
            let s = self.history.get_mut(b);
            if s.raw.is_finite() {
                s.z = s.raw;
                s.measured = true;
            }
        }
        if e.reckon_rewrite {
            self.rewrite_from_reckoning();
        }
        if e.rebase != 0.0 && !self.history.is_empty() {
            // The newest samples (the jump and the one that confirmed it) are taken as
            // measured, the older ones move to them.
            let level = SHIFT_SAMPLES.min(self.history.len());
            for b in 0..level {
                let s = self.history.get_mut(b);
                if s.raw.is_finite() {
                    s.z = s.raw;
                    s.measured = true;
                }
            }
            for b in level..self.history.len() {
                let s = self.history.get_mut(b);
                s.z += e.rebase;
                s.raw += e.rebase;
            }
        }
        let paper = self.cfg.mode == Mode::Paper && y.is_finite();
        let (z, measured) = if paper || e.trusted {
            (y, true)
        } else if e.committed.is_nan() {
            (e.output, false)
        } else {
            (e.committed, false)
        };
        self.history.push(Sample { z, u, measured, raw: y });
        if e.trusted && e.drift.is_finite() {
            // Running mean square: plain mean for the first 200 samples, then exponential.
            self.drift_count += 1;
            let alpha = (1.0 / self.drift_count as f64).max(1.0 / 200.0);
            self.drift_var += alpha * (e.drift * e.drift - self.drift_var);
        }
        if e.trusted && e.residual.is_finite() {
            self.resid_count += 1;
            let alpha = (1.0 / self.resid_count as f64).max(1.0 / 200.0);
            self.resid_var += alpha * (e.residual * e.residual - self.resid_var);
        }
        if e.gate.alarm {
            self.slope_memory = e.gate.slope;
        }
        self.shift_age = if e.rebase != 0.0 {
            1
        } else if self.shift_age > 0 && self.shift_age < self.cfg.ar.window {
            self.shift_age + 1
        } else {
            0
        };
        self.advance_reckoning(e, y, u);
        if self.gate.degraded && !e.gate.alarm {
            self.probation = PROBATION_ALARMS * self.cfg.max_alarm.max(1);
        } else {
            self.probation = self.probation.saturating_sub(1);
        }
        self.gate = e.gate;
        self.samples += 1;
        self.cached = None;
        if measured || e.replace > 0 || e.rebase != 0.0 || e.accept_back > 0 || e.reckon_rewrite {
            self.ar.fit(&self.history);
        }
        if let Some(f) = self.learned.as_mut() {
            f.observe(&self.history, self.samples);
        }
    }

    /// The long-horizon dead reckoning moves by the rate and, on a trusted measurement, by
    /// 1/horizon of its residual.
    fn advance_reckoning(&mut self, e: &Evaluation, y: f64, u: f64) {
        self.advance_near(e, y, u);
        let next = self.reckoned_next(u);
        if !self.cfg.ar.use_aux || self.cfg.reckon_horizon == 0 {
            return;
        }
        if !next.is_finite() {
            // The first sample, or one after a state without it.
            if y.is_finite() {
                self.reckoned = y;
            }
            return;
        }
        self.reckoned = next;
        if e.trusted && y.is_finite() {
            let r = y - next;
            self.reckon_count += 1;
            // A drift too slow to be seen moves it only by 1/horizon of its offset per sample.
            self.reckoned += self.pull(self.reckon_count, self.cfg.reckon_horizon) * r;
        }
    }

    /// How far a dead reckoning moves towards its `count`-th trusted measurement: a plain
    /// mean over the warm-up, then 1/`horizon` of the residual.
    fn pull(&self, count: u64, horizon: usize) -> f64 {
        if count <= self.cfg.warmup as u64 {
            1.0 / count as f64
        } else {
            1.0 / horizon as f64
        }
    }

    /// The reckoning test's dead reckoning moves by the rate and, on a trusted measurement,
    /// by 1/`reckon_test_horizon` of its residual (a plain mean over the warm-up); the
    /// motion it integrated decays by as much. The spread of its residuals is their running
    /// RMS after the warm-up.
    fn advance_near(&mut self, e: &Evaluation, y: f64, u: f64) {
        if !self.near_active() {
            return;
        }
        if !self.near.is_finite() {
            if y.is_finite() {
                self.near = y;
            }
            return;
        }
        let d = self.cfg.ar.rate_gain * u;
        self.near += d;
        self.near_motion += d.abs();
        if e.trusted && y.is_finite() && !e.gate.alarm {
            let r = y - self.near;
            self.near_count += 1;
            let pull = self.pull(self.near_count, self.cfg.reckon_test_horizon);
            self.near += pull * r;
            self.near_motion *= 1.0 - pull;
            if self.near_count > self.cfg.warmup as u64 {
                let alpha = (1.0 / (self.near_count - self.cfg.warmup as u64) as f64).max(1.0 / 200.0);
                self.near_var += alpha * (r * r - self.near_var);
            }
        }
    }

    /// Evaluates and commits one sample.
    pub fn step(&mut self, y: f64, u: f64) -> Evaluation {
        let e = self.evaluate(y, u);
        self.commit(&e, y, u);
        e
    }

    /// The state for serialisation: (history oldest first, coefficients, σ, fitted, gate, samples).
    pub fn export_state(&self) -> MitigatorState {
        MitigatorState {
            history: self.history.iter_oldest_first().copied().collect(),
            coef: self.ar.coefficients().to_vec(),
            sigma: self.ar.sigma(),
            fitted: self.ar.is_fitted(),
            gate: self.gate,
            samples: self.samples,
            drift_var: self.drift_var,
            drift_count: self.drift_count,
            resid_var: self.resid_var,
            resid_count: self.resid_count,
            slope_memory: self.slope_memory,
            probation: self.probation,
            shift_age: self.shift_age,
            reckoned: self.reckoned,
            reckon_count: self.reckon_count,
            near: NearState {
                reckoned: self.near,
                motion: self.near_motion,
                var: self.near_var,
                count: self.near_count,
            },
            forecaster: self.learned.as_ref().map(|f| f.export_state()),
            twin: self.twin.as_ref().map(|t| Box::new(t.export_state())),
            rate_check: self.rate_check,
        }
    }

    /// Takes a state from [`Mitigator::export_state`] of a mitigator with this configuration;
    /// a state that could not have come from one (wrong sizes, non-finite values, counters
    /// beyond any run) is refused and nothing changes.
    pub fn import_state(&mut self, s: &MitigatorState) -> Result<(), ConfigError> {
        let g = &s.gate;
        let finite = s
            .history
            .iter()
            .all(|x| x.z.is_finite() && x.u.is_finite() && !x.raw.is_infinite())
            && s.coef.iter().all(|c| c.is_finite())
            && [
                s.sigma,
                g.slope,
                g.step.pos,
                g.step.neg,
                g.drift.pos,
                g.drift.neg,
                g.near.pos,
                g.near.neg,
                g.anchor,
                g.motion,
                g.paced.unwrap_or(0.0),
                s.near.motion,
                s.near.var,
            ]
            .iter()
            .all(|x| x.is_finite())
            && [s.drift_var, s.resid_var, s.slope_memory].iter().all(|x| x.is_finite())
            && !s.reckoned.is_infinite()
            && !s.near.reckoned.is_infinite()
            && s.near.motion >= 0.0
            && s.near.var >= 0.0
            && s.rate_check.is_finite();
        let counters = [
            g.free_len,
            g.alarm_len,
            g.clear_count,
            g.step.run,
            g.drift.run,
            g.near.run,
            g.anchor_lead,
            s.probation,
            s.shift_age,
        ];
        if !finite || counters.iter().any(|&n| n > MAX_COUNTER) || s.sigma < 0.0 {
            return Err(ConfigError(
                "state holds a non-finite value or a counter beyond any run".into(),
            ));
        }
        if s.history.len() > self.history.capacity() || s.coef.len() != self.ar.coefficients().len() {
            return Err(ConfigError(format!(
                "state does not match the configuration ({} samples for capacity {}, {} coefficients for {})",
                s.history.len(),
                self.history.capacity(),
                s.coef.len(),
                self.ar.coefficients().len()
            )));
        }
        // The twin's state goes into a fresh twin, swapped in once everything is accepted. A
        // state saved before the twin existed starts it afresh (its warm-up, and a rate
        // judged again).
        let twin = match (&self.twin, &s.twin) {
            (Some(_), Some(state)) => {
                let mut t = Mitigator::new(Self::signal_only_config(self.cfg))?;
                t.import_state(state)?;
                Some(Box::new(t))
            }
            (Some(_), None) => Some(Box::new(Mitigator::new(Self::signal_only_config(self.cfg))?)),
            (None, None) => None,
            (None, Some(_)) => {
                return Err(ConfigError(
                    "state holds a signal-only twin, the configuration uses no rate".into(),
                ))
            }
        };
        match (self.learned.as_mut(), &s.forecaster) {
            (Some(f), Some(state)) => f.import_state(state)?,
            (None, None) => {}
            _ => {
                return Err(ConfigError(
                    "state and configuration disagree on the learned forecaster".into(),
                ))
            }
        }
        self.history.clear();
        for &x in &s.history {
            self.history.push(x);
        }
        self.ar.restore(&s.coef, s.sigma, s.fitted);
        self.gate = s.gate;
        self.samples = s.samples;
        self.drift_var = s.drift_var;
        self.drift_count = s.drift_count;
        self.resid_var = s.resid_var;
        self.resid_count = s.resid_count;
        self.slope_memory = s.slope_memory;
        self.probation = s.probation;
        self.shift_age = s.shift_age;
        self.reckoned = s.reckoned;
        self.reckon_count = s.reckon_count;
        self.near = s.near.reckoned;
        self.near_motion = s.near.motion;
        self.near_var = s.near.var;
        self.near_count = s.near.count;
        self.rate_check = if s.twin.is_some() {
            s.rate_check
        } else {
            RateCheck::default()
        };
        self.twin = twin;
        self.pending = None;
        self.cached = None;
        Ok(())
    }
}

/// The largest sample counter a state may hold: 2^40 samples are 1744 years at 50 ms.
const MAX_COUNTER: usize = 1 << 40;

/// A plain copy of the mitigator's state, for FMU state snapshots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MitigatorState {
    pub history: Vec<Sample>,
    pub coef: Vec<f64>,
    pub sigma: f64,
    pub fitted: bool,
    pub gate: GateState,
    pub samples: u64,
    pub drift_var: f64,
    pub drift_count: u64,
    /// The plugged-in forecaster's σ̂ statistics and its own state.
    pub resid_var: f64,
    pub resid_count: u64,
    /// The rate per sample of the latest free run (signal only).
    pub slope_memory: f64,
    /// Samples left during which a new alarm is degraded at once.
    pub probation: usize,
    /// Samples since the latest accepted level shift (0: none recent; absent in a state
    /// saved before it was kept).
    #[serde(default)]
    pub shift_age: usize,
    /// The long-horizon dead reckoning (NaN before the first sample) and the trusted samples
    /// that placed it.
    pub reckoned: f64,
    pub reckon_count: u64,
    /// With the rate: the reckoning test's state (a state saved before it was kept starts
    /// the test afresh).
    #[serde(default)]
    pub near: NearState,
    pub forecaster: Option<Vec<f64>>,
    /// With the rate: the signal-only twin's state and the rate's check (absent in a state
    /// saved before they were kept).
    #[serde(default)]
    pub twin: Option<Box<MitigatorState>>,
    #[serde(default)]
    pub rate_check: RateCheck,
}

/// The reckoning test's dead reckoning (NaN before the first sample), the motion it
/// integrated, the mean square of its trusted residuals and their count.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NearState {
    pub reckoned: f64,
    pub motion: f64,
    pub var: f64,
    pub count: u64,
}

impl Default for NearState {
    fn default() -> Self {
        NearState {
            reckoned: f64::NAN,
            motion: 0.0,
            var: 0.0,
            count: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::gate::{WIDEBAND_CROSSINGS, WIDEBAND_MIN_INCREMENTS, WIDEBAND_MIN_SAMPLES};

    /// A noise-free line, `attack(k)` added from sample 100 on, the alarm unbounded: for
    /// each sample the envelope bounds, the measurement, the free run (what the history
    /// keeps), the output, the envelope and the gate's side counters.
    fn in_alarm(attack: impl Fn(usize) -> f64) -> Vec<(f64, f64, f64, (f64, f64), GateState)> {
        in_alarm_with(false, attack)
    }

    /// [`in_alarm`], the envelope judging the measurement followed at the plant's pace or
    /// the measurement itself.
    fn in_alarm_with(
        follow_at_plant_pace: bool,
        attack: impl Fn(usize) -> f64,
    ) -> Vec<(f64, f64, f64, (f64, f64), GateState)> {
        in_alarm_on(
            MitigatorConfig {
                max_alarm: 0,
                follow_at_plant_pace,
                ..MitigatorConfig::default()
            },
            attack,
        )
    }

    /// [`in_alarm`] on the settings `cfg`.
    fn in_alarm_on(cfg: MitigatorConfig, attack: impl Fn(usize) -> f64) -> Vec<(f64, f64, f64, (f64, f64), GateState)> {
        let mut m = Mitigator::new(cfg).unwrap();
        let mut seen = Vec::new();
        for k in 0..200 {
            let y = 40.0 - 0.024 * k as f64 + if k >= 100 { attack(k) } else { 0.0 };
            let e = m.evaluate(y, 0.0);
            // The envelope's samples (the jump that raised the alarm passes on purpose).
            if e.status == Status::Mitigating && e.gate.sided > 0 {
                let env = m.envelope(&e.gate).expect("an envelope in alarm");
                seen.push((y, e.committed, e.output, env, e.gate));
            }
            m.commit(&e, y, 0.0);
        }
        seen
    }

    #[test]
    fn drift_residuals_are_correlated_as_the_long_run_factor_says() {
        // With the rate: a robot at rest measured with white noise (0.02 m), its rate exact.
        // The drift residuals' variance and lag-1 and lag-2 autocovariances over 100 000
        // trusted samples give the long-run factor 1 + 2ρ₁ + 2ρ₂ that `DRIFT_LONG_RUN` states.
        let cfg = MitigatorConfig {
            ar: ArConfig {
                use_aux: true,
                ..MitigatorConfig::default().ar
            },
            rate_tolerance: 0.0,
            ..MitigatorConfig::default()
        };
        let mut m = Mitigator::new(cfg).unwrap();
        let mut noise = fdi_rng::Rng::new(3);
        let d: Vec<f64> = (0..100_000)
            .map(|_| m.step(0.02 * noise.normal(), 0.0))
            .filter(|e| !e.alarm && e.drift.is_finite())
            .map(|e| e.drift)
            .collect();
        assert!(d.len() > 99_000, "{} trusted samples", d.len());
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let cov = |lag: usize| {
            d.iter()
                .zip(&d[lag..])
                .map(|(a, b)| (a - mean) * (b - mean))
                .sum::<f64>()
                / (d.len() - lag) as f64
        };
        let (rho1, rho2) = (cov(1) / cov(0), cov(2) / cov(0));
        let factor = 1.0 + 2.0 * (rho1 + rho2);
        assert!(
            (factor - DRIFT_LONG_RUN).abs() < 0.05,
            "ρ₁ = {rho1:.3}, ρ₂ = {rho2:.3}: long-run factor {factor:.3}, DRIFT_LONG_RUN = {DRIFT_LONG_RUN}"
        );
    }

    /// The mean output error, over whole periods, a symmetric wideband attack leaves on a
    /// line the free run follows exactly [m] (measured 0.0048, from the range widening
    /// between a period's two samples; clamped into the envelope itself, which reaches back
    /// to "standing", it was 0.069 towards the anchor).
    const WIDEBAND_MEAN_ERROR: f64 = 0.006;

    #[test]
    fn a_wideband_attack_is_clamped_symmetrically_about_the_free_run() {
        // Changes side at every sample: from the third measurement in alarm on, the output
        // is the measurement clamped into the range about the free run that holds the whole
        // envelope, not the free run's side of it.
        let seen = in_alarm(|k| if k % 2 == 0 { 1.0 } else { -1.0 });
        assert!(seen.len() > 90, "the attack holds the alarm ({} samples)", seen.len());
        let mut errors = Vec::new();
        for (i, &(y, free, out, (lo, hi), g)) in seen.iter().enumerate() {
            assert_eq!(g.sided, i + 1);
            assert_eq!(g.crossings, i);
            if g.sided >= WIDEBAND_MIN_SAMPLES {
                let w = (hi - free).max(free - lo);
                assert!(free - w <= lo && hi <= free + w);
                assert_eq!(out, y.clamp(free - w, free + w), "sample {i} of the alarm");
                // The line's own value: the free run is exact on it.
                errors.push(out - free);
            }
        }
        // Whole periods of the attack.
        let n = errors.len() / 2 * 2;
        let mean = errors[..n].iter().sum::<f64>() / n as f64;
        assert!(mean.abs() <= WIDEBAND_MEAN_ERROR, "mean output error {mean}");
    }

    /// The mean output error over the alarm of a wideband attack that stays on one side of
    /// a line the free run follows exactly, 0.6 ± 0.5 m alternating [m] (measured 0.519:
    /// the measurement clamped about the free run, which the envelope's growth soon lets
    /// pass; followed at the plant's pace, as before the increments' test, 0.585; `cargo
    /// test -p fdi-pipeline --lib one_side -- --nocapture` prints it).
    const ONE_SIDED_NOISE_MEAN_ERROR: f64 = 0.519;

    #[test]
    fn noise_on_one_side_of_the_free_run_is_wideband_by_its_increments() {
        // Noise about a truth the free run lags (a robot speeding up) stays on one side of
        // the free run; here it never crosses it. Its increments (±1 m) are beyond the
        // plant's step and turn sign at every sample.
        let seen = in_alarm_with(true, |k| 0.6 + if k % 2 == 0 { 0.5 } else { -0.5 });
        assert!(seen.len() > 90, "the attack holds the alarm ({} samples)", seen.len());
        let mean = seen.iter().map(|&(_, free, out, _, _)| out - free).sum::<f64>() / seen.len() as f64;
        println!("mean output error {mean:.4} over {} samples", seen.len());
        for (i, &(_, _, _, _, g)) in seen.iter().enumerate() {
            assert_eq!(g.crossings, 0, "sample {i}: the side test does not see it");
            assert_eq!(g.wideband_held, i + 1 >= WIDEBAND_MIN_INCREMENTS, "sample {i}");
        }
        assert!(
            (mean - ONE_SIDED_NOISE_MEAN_ERROR).abs() <= 0.05 * ONE_SIDED_NOISE_MEAN_ERROR,
            "mean output error {mean}"
        );
    }

    #[test]
    fn with_pass_wideband_noise_passes_once_found_wideband_and_is_judged_as_before_until_then() {
        // The one-sided noise above: clamped about the free run once its increments find it
        // wideband, or passed with `pass_wideband`; before that, and in what the history
        // keeps, the two are the same.
        let noise = |k: usize| 0.6 + if k % 2 == 0 { 0.5 } else { -0.5 };
        let clamp = in_alarm_with(true, noise);
        let pass = in_alarm_on(
            MitigatorConfig {
                max_alarm: 0,
                pass_wideband: true,
                ..MitigatorConfig::default()
            },
            noise,
        );
        assert_eq!(pass.len(), clamp.len());
        for (i, (p, c)) in pass.iter().zip(&clamp).enumerate() {
            assert_eq!(
                (p.0, p.1, p.3, p.4),
                (c.0, c.1, c.3, c.4),
                "sample {i}: the same judgement"
            );
            if p.4.wideband_held {
                assert_eq!(p.2, p.0, "sample {i}: the measurement passes");
            } else {
                assert_eq!(p.2, c.2, "sample {i}: before the test decides, as with the clamp");
            }
        }
        assert!(pass.iter().filter(|p| p.4.wideband_held).count() > 80);
        assert!(
            clamp.iter().any(|c| c.4.wideband_held && c.2 != c.0),
            "the clamp takes samples off"
        );
    }

    /// A 0.5 Hz sine of 2 from sample 100, at 20 Hz: it changes side about once a second.
    fn sine(k: usize) -> f64 {
        2.0 * (std::f64::consts::TAU * 0.5 * 0.05 * (k - 100) as f64 + 0.3).sin()
    }

    /// The largest change of the output from one sample to the next while [`sine`] is in
    /// alarm, followed at the plant's pace (measured 0.299 m: the envelope's hypotheses
    /// and, on this noise-free line, the pace's floor of 0.15 m per sample; 0.249 m with
    /// the floor at the plant's top speed, 0.1 m per sample, and 0.153 m with the noise of
    /// an increment instead, before any floor) and judged as measured (0.378 m: the sine's
    /// own steps pass inside the envelope; `cargo test -p fdi-pipeline --lib narrowband --
    /// --nocapture` prints both).
    const PACED_LARGEST_STEP: f64 = 0.299;
    const MEASURED_LARGEST_STEP: f64 = 0.378;

    fn largest_step(seen: &[(f64, f64, f64, (f64, f64), GateState)]) -> f64 {
        seen.windows(2).map(|w| (w[1].2 - w[0].2).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn a_narrowband_attack_followed_at_the_plant_s_pace_moves_the_output_no_faster_than_the_plant() {
        let paced = in_alarm_with(true, sine);
        let measured = in_alarm(sine);
        assert!(paced.len() > 90 && measured.len() > 90);
        let (p, m) = (largest_step(&paced), largest_step(&measured));
        println!("largest output step in alarm: paced {p:.3}, as measured {m:.3}");
        assert!((p - PACED_LARGEST_STEP).abs() <= 0.2 * PACED_LARGEST_STEP, "paced {p}");
        assert!(
            (m - MEASURED_LARGEST_STEP).abs() <= 0.2 * MEASURED_LARGEST_STEP,
            "as measured {m}"
        );
        // The paced value moves by no more than the envelope's hypotheses and the noise of
        // an increment allow, or the pace's floor where that is larger: on this noise-free
        // line, the floor.
        let m = Mitigator::new(MitigatorConfig::default()).unwrap();
        let cfg = m.config();
        let top = cfg.pace_floor * cfg.ar.rate_gain;
        let mut at_top = 0;
        for w in paced.windows(2) {
            let (g0, g1) = (w[0].4, w[1].4);
            let step = g1.paced.unwrap() - g0.paced.unwrap();
            let n = (g1.anchor_lead + g1.alarm_len) as f64;
            let speed_up = cfg.accel_limit * n * cfg.ar.rate_gain * cfg.ar.rate_gain;
            let (up, down) = (g1.slope.max(0.0) + speed_up + top, g1.slope.min(0.0) - speed_up - top);
            assert!(step <= up + 1e-12 && step >= down - 1e-12, "step {step}");
            at_top += usize::from((step - up).abs() < 1e-12 || (step - down).abs() < 1e-12);
        }
        assert!(at_top > 10, "{at_top} steps at the pace's bound");
    }

    /// A short chirp-like burst: 0.5 s of a 2 Hz sine of 4 from sample 100, far beyond the
    /// envelope of the alarm's first half second.
    fn burst(k: usize) -> f64 {
        if k < 110 {
            4.0 * (std::f64::consts::TAU * 2.0 * 0.05 * (k - 100) as f64 + 0.3).sin()
        } else {
            0.0
        }
    }

    /// The alarm's samples after [`burst`] has ended, and their largest |output − truth|.
    fn error_after_burst(seen: &[(f64, f64, f64, (f64, f64), GateState)]) -> (usize, f64) {
        let after: Vec<f64> = seen
            .iter()
            .filter(|s| s.4.alarm_len > 10)
            .map(|s| (s.2 - s.0).abs())
            .collect();
        (after.len(), after.iter().copied().fold(0.0, f64::max))
    }

    #[test]
    fn a_paced_burst_far_beyond_the_envelope_is_removed_as_measured_and_the_pace_restarts() {
        let paced = in_alarm_with(true, burst);
        let measured = in_alarm(burst);
        let mut restarts = 0;
        for &(y, free, out, (lo, hi), g) in &paced {
            let width = hi - lo;
            if y > hi + width || y < lo - width {
                let judged = if y > hi {
                    free.clamp(lo.max(2.0 * hi - y), hi)
                } else {
                    free.clamp(lo, hi.min(2.0 * lo - y))
                };
                assert_eq!(out, judged);
                assert_eq!(g.paced, Some(out));
                restarts += 1;
            }
        }
        assert!(restarts >= 5, "{restarts} samples beyond the envelope by its width");
        // On this noise-free line the free run is exact: once the burst has ended, the
        // output is the truth, paced as measured. Followed at the pace from the envelope's
        // edge, it came back from there at the pace instead.
        for (rule, seen) in [("paced", &paced), ("as measured", &measured)] {
            let (n, error) = error_after_burst(seen);
            assert!(n >= 5, "{rule}: {n} samples in alarm after the burst");
            assert!(error < 1e-9, "{rule}: error {error} after the burst");
        }
    }

    #[test]
    fn a_narrowband_attack_is_taken_off_towards_the_free_run() {
        // Judged as measured: beyond the envelope the output is the free run clamped into
        // the range the measurement allows.
        let seen = in_alarm(sine);
        assert!(seen.len() > 90, "the attack holds the alarm ({} samples)", seen.len());
        let mut beyond = 0;
        for &(y, free, out, (lo, hi), g) in &seen {
            assert!((g.crossings as f64) < WIDEBAND_CROSSINGS * (g.sided - 1).max(1) as f64);
            if y > hi {
                assert_eq!(out, free.clamp(lo.max(2.0 * hi - y), hi));
                beyond += usize::from((out - hi).abs() > 0.1);
            }
        }
        assert!(beyond > 10, "{beyond} samples taken off beyond the projection");
    }
}
