//! One online filter per measured stream: the composition that the FMU and the zenoh
//! bridge both wrap (issue 10, item 1).
//!
//! A [`FilterConfig`] holds the user's settings in the user's units (seconds, per second),
//! under the names of the FMU's parameters; [`Models`] is a handle on the learned models,
//! read and checked once and shared by every filter built from it; a [`Filter`] is the
//! mitigator with the forecaster the config chooses, fed one sample per `sample_period`.
//! Nothing here knows about FMI or zenoh.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use fdi_pipeline::estimator::{
    model_index, ArConfig, DegradedPolicy, Evaluation, ForecastChoice, GateConfig, LevelShift, Mitigator,
    MitigatorConfig, MitigatorState, Mode, Status,
};
use serde::{Deserialize, Serialize};

use crate::online::{model_number, StackForecaster, MODEL_NUMBERS};
use crate::stack::{ModelFiles, ModelStack, CONFIG_FILE};

/// Default `max_mitigation` [s], chosen from the campaign (README, "No harm").
pub const DEFAULT_MAX_MITIGATION: f64 = 5.0;

/// Default `reckon_horizon` [s], chosen from the campaign (README, "No harm").
pub const DEFAULT_RECKON_HORIZON: f64 = 20.0;

/// Default `reckon_test_horizon` [s] (README, "With the rate").
pub const DEFAULT_RECKON_TEST_HORIZON: f64 = 3.0;

/// The forecaster behind the residual gate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForecasterKind {
    /// The least-squares AR(p), ARX with the rate.
    LeastSquares,
    /// Stage I and eq 3.13 selection among the base models of the stack.
    LearnedStack,
    /// One base model of the stack alone, by its `selected_model` number (2..=9).
    Base(i32),
}

impl ForecasterKind {
    /// The FMU's `forecaster` code: 0, 1, or the base model's number.
    pub fn code(self) -> i32 {
        match self {
            ForecasterKind::LeastSquares => 0,
            ForecasterKind::LearnedStack => 1,
            ForecasterKind::Base(n) => n,
        }
    }

    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(ForecasterKind::LeastSquares),
            1 => Some(ForecasterKind::LearnedStack),
            n if MODEL_NUMBERS.iter().any(|&(_, m)| m == n) => Some(ForecasterKind::Base(n)),
            _ => None,
        }
    }

    /// The name of the FMU's enumeration item.
    pub fn name(self) -> &'static str {
        match self {
            ForecasterKind::LeastSquares => "least_squares",
            ForecasterKind::LearnedStack => "learned_stack",
            ForecasterKind::Base(n) => MODEL_NUMBERS
                .iter()
                .find(|&&(_, m)| m == n)
                .map_or("unknown", |&(name, _)| name),
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "least_squares" => Some(ForecasterKind::LeastSquares),
            "learned_stack" => Some(ForecasterKind::LearnedStack),
            other => model_number(other).map(ForecasterKind::Base),
        }
    }
}

impl Serialize for ForecasterKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for ForecasterKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        ForecasterKind::from_name(&name).ok_or_else(|| {
            let mut known = vec!["least_squares", "learned_stack"];
            known.extend(MODEL_NUMBERS.iter().map(|&(n, _)| n));
            serde::de::Error::custom(format!("unknown forecaster {name:?}, expected one of {known:?}"))
        })
    }
}

/// The settings of one filter, named and in the units of the FMU's parameters (the FMU's
/// `modelDescription.xml` documents each one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterConfig {
    /// Seconds between samples.
    pub sample_period: f64,
    pub ar_order: usize,
    pub window: usize,
    pub use_aux_rate: bool,
    pub mode: Mode,
    pub forecaster: ForecasterKind,
    pub cusum_drift: f64,
    pub cusum_threshold: f64,
    pub jump_threshold: f64,
    pub clear_threshold: f64,
    pub clear_samples: usize,
    pub residual_floor: f64,
    pub drift_horizon: f64,
    pub drift_window: usize,
    /// Seconds (0 = unbounded).
    pub max_mitigation: f64,
    /// Seconds (0 = unbounded).
    pub max_dead_reckoning: f64,
    /// Seconds (0 = off).
    pub reckon_horizon: f64,
    /// Relative gain error of the rate above which it is taken as miscalibrated (0 = never).
    pub rate_tolerance: f64,
    /// Seconds (0 = off).
    pub reckon_test_horizon: f64,
    /// Relative gain error of the rate the alarm's dead reckoning allows for (0 = off).
    pub gain_band: f64,
    pub degraded_policy: DegradedPolicy,
    /// Per second.
    pub rate_limit: f64,
    /// Per second squared.
    pub accel_limit: f64,
    /// Signal only: the envelope judges the measurement as followed at the plant's pace
    /// ([`MitigatorConfig::follow_at_plant_pace`]).
    pub follow_at_plant_pace: bool,
    /// Per second ([`MitigatorConfig::pace_floor`]).
    pub pace_floor: f64,
    /// Signal only: a wideband alarm passes the measurement
    /// ([`MitigatorConfig::pass_wideband`]).
    pub pass_wideband: bool,
    /// Per second: `rate_limit` once a stream is taken relative to a reference
    /// ([`Filter::take_relative`]), the bound of the difference's rate.
    pub relative_rate_limit: f64,
    /// `pass_wideband` once a stream is taken relative to a reference.
    pub relative_pass_wideband: bool,
    pub trend_window: usize,
    pub level_shift: LevelShift,
    pub warmup: usize,
    /// The learned stack: samples each classification is spread over
    /// ([`StackForecaster::spread_classifier`]).
    pub classifier_steps: usize,
}

/// The learned stack's default spread of a classification: three samples, so that a
/// step carries a third of the classifier (its cost measured by `cargo xtask bench-steps`).
pub const DEFAULT_CLASSIFIER_STEPS: usize = 3;

impl Default for FilterConfig {
    fn default() -> Self {
        let d = MitigatorConfig::default();
        FilterConfig {
            sample_period: 0.05,
            ar_order: d.ar.order,
            window: d.ar.window,
            use_aux_rate: d.ar.use_aux,
            mode: d.mode,
            forecaster: ForecasterKind::LeastSquares,
            cusum_drift: d.gate.drift,
            cusum_threshold: d.gate.threshold,
            jump_threshold: d.gate.jump,
            clear_threshold: d.gate.clear,
            clear_samples: d.gate.clear_samples,
            residual_floor: d.gate.sigma_floor,
            drift_horizon: d.gate.drift_horizon,
            drift_window: d.drift_window,
            max_mitigation: DEFAULT_MAX_MITIGATION,
            max_dead_reckoning: 0.0,
            reckon_horizon: DEFAULT_RECKON_HORIZON,
            rate_tolerance: d.rate_tolerance,
            reckon_test_horizon: DEFAULT_RECKON_TEST_HORIZON,
            gain_band: d.gain_band,
            degraded_policy: d.degraded_policy,
            rate_limit: d.rate_limit,
            accel_limit: d.accel_limit,
            follow_at_plant_pace: d.follow_at_plant_pace,
            pace_floor: d.pace_floor,
            pass_wideband: d.pass_wideband,
            relative_rate_limit: RELATIVE_RATE_LIMIT,
            relative_pass_wideband: true,
            trend_window: d.trend_window,
            level_shift: d.level_shift,
            warmup: d.warmup,
            classifier_steps: DEFAULT_CLASSIFIER_STEPS,
        }
    }
}

/// `relative_rate_limit`'s default.
pub use fdi_pipeline::estimator::RELATIVE_RATE_LIMIT;

impl FilterConfig {
    /// A bound in seconds as samples (0 = unbounded).
    fn samples_of(&self, seconds: f64) -> usize {
        (seconds / self.sample_period).round().min(1e9) as usize
    }

    /// The mitigator's settings, in samples.
    ///
    /// # Errors
    /// A sample period or a bound in seconds that is not a finite number in range; the
    /// mitigator's own checks follow in [`Filter::new`].
    pub fn mitigator_config(&self) -> Result<MitigatorConfig, String> {
        if !(self.sample_period.is_finite() && self.sample_period > 0.0) {
            return Err(format!("Expected sample_period > 0, got {}", self.sample_period));
        }
        for (name, v) in [
            ("max_mitigation", self.max_mitigation),
            ("max_dead_reckoning", self.max_dead_reckoning),
            ("reckon_horizon", self.reckon_horizon),
            ("reckon_test_horizon", self.reckon_test_horizon),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("Expected {name} >= 0, got {v}"));
            }
        }
        if !(self.relative_rate_limit.is_finite() && self.relative_rate_limit >= 0.0) {
            return Err(format!(
                "Expected relative_rate_limit >= 0, got {}",
                self.relative_rate_limit
            ));
        }
        Ok(MitigatorConfig {
            ar: ArConfig {
                order: self.ar_order,
                window: self.window,
                use_aux: self.use_aux_rate,
                // aux_rate is per second: one sample moves the signal by T_s times the rate.
                rate_gain: self.sample_period,
            },
            gate: GateConfig {
                drift: self.cusum_drift,
                threshold: self.cusum_threshold,
                jump: self.jump_threshold,
                clear: self.clear_threshold,
                clear_samples: self.clear_samples,
                drift_horizon: self.drift_horizon,
                sigma_floor: self.residual_floor,
            },
            mode: self.mode,
            warmup: self.warmup,
            drift_window: self.drift_window,
            max_alarm: self.samples_of(self.max_mitigation),
            max_alarm_aux: self.samples_of(self.max_dead_reckoning),
            degraded_policy: self.degraded_policy,
            trend_window: self.trend_window,
            rate_limit: self.rate_limit,
            level_shift: self.level_shift,
            accel_limit: self.accel_limit,
            follow_at_plant_pace: self.follow_at_plant_pace,
            pace_floor: self.pace_floor,
            pass_wideband: self.pass_wideband,
            reckon_horizon: self.samples_of(self.reckon_horizon),
            rate_tolerance: self.rate_tolerance,
            reckon_test_horizon: self.samples_of(self.reckon_test_horizon),
            gain_band: self.gain_band,
        })
    }
}

/// The learned models of a deployment: read and checked against their sha256 once
/// ([`Models::read`]); tract parses and optimises them the first time a filter asks for a
/// learned forecaster, once for every filter built from the handle.
pub struct Models {
    files: ModelFiles,
    stack: OnceLock<Result<Arc<ModelStack>, String>>,
}

impl Models {
    /// Reads `dir/selection.json` and the files it names.
    ///
    /// # Errors
    /// A missing config, a missing or changed file, a bad config.
    pub fn read(dir: &Path) -> Result<Arc<Models>, String> {
        if !dir.join(CONFIG_FILE).is_file() {
            return Err(format!("{} has no {CONFIG_FILE}", dir.display()));
        }
        ModelFiles::read(dir)
            .map(|files| {
                Arc::new(Models {
                    files,
                    stack: OnceLock::new(),
                })
            })
            .map_err(|e| format!("Cannot load the learned models: {e}"))
    }

    fn stack(&self) -> Result<Arc<ModelStack>, String> {
        self.stack
            .get_or_init(|| {
                ModelStack::build(&self.files)
                    .map(Arc::new)
                    .map_err(|e| format!("Cannot build the learned models: {e}"))
            })
            .clone()
    }
}

/// What one sample gives: the values of the FMU's signal outputs. The field order is part
/// of the FMU's state format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Output {
    pub y_corrected: f64,
    pub attack_estimate: f64,
    pub alarm: bool,
    pub score: f64,
    /// [`Status`] as its number.
    pub status: i32,
}

impl From<&Evaluation> for Output {
    fn from(e: &Evaluation) -> Self {
        Output {
            y_corrected: e.output,
            attack_estimate: e.attack_estimate,
            alarm: e.alarm,
            score: e.score,
            status: e.status as i32,
        }
    }
}

impl Output {
    /// Whether `status` is a [`Status`] number.
    pub fn status_is_known(&self) -> bool {
        (Status::Trusted as i32..=Status::WarmingUp as i32).contains(&self.status)
    }

    /// What an evaluation of the sample `y − r` gives back in the measurement's own terms
    /// (README, "Relative links"): `y` itself where the filter passed the sample (exactly,
    /// not `(y − r) + r`), its output plus `r` otherwise. The attack estimate is the same
    /// difference either way.
    pub fn relative(e: &Evaluation, y: f64, r: f64) -> Output {
        let mut o = Output::from(e);
        if e.output != y - r {
            o.y_corrected += r;
        } else if y.is_finite() {
            o.y_corrected = y;
        }
        o
    }

    /// A sample passed on as it is, before the filter has what it needs to test it
    /// (status warming up).
    pub fn warming_up(y: f64) -> Output {
        Output {
            y_corrected: y,
            attack_estimate: 0.0,
            alarm: false,
            score: 0.0,
            status: Status::WarmingUp as i32,
        }
    }
}

/// The trusted reading a stream is taken relative to (`y_reference`: the receiving robot's
/// own position where the stream is a neighbour's; README, "Relative links"). A non-finite
/// reading stands for the last finite one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference {
    held: Option<f64>,
}

impl Reference {
    /// One that holds the finite reading `r`.
    pub fn holding(r: f64) -> Reference {
        Reference {
            held: r.is_finite().then_some(r),
        }
    }

    /// The reading a sample is taken against: `r`, or the last one held where `r` is not
    /// finite; None while none was ever finite.
    pub fn resolve(&self, r: f64) -> Option<f64> {
        if r.is_finite() {
            Some(r)
        } else {
            self.held
        }
    }

    /// Holds `r` where it is finite.
    pub fn hold(&mut self, r: f64) {
        if r.is_finite() {
            self.held = Some(r);
        }
    }

    /// The last finite reading held.
    pub fn held(&self) -> Option<f64> {
        self.held
    }
}

/// The online pipeline of one measured stream.
pub struct Filter {
    mitigator: Mitigator,
    /// `rate_limit` and `pass_wideband`, and `relative_rate_limit` and
    /// `relative_pass_wideband`, both checked in [`Filter::new`].
    limits: (f64, bool),
    relative_limits: (f64, bool),
    /// The stream is taken relative to a reference ([`Filter::take_relative`]).
    relative: bool,
}

impl std::fmt::Debug for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Filter")
            .field("samples", &self.samples())
            .field("choice", &self.choice())
            .finish_non_exhaustive()
    }
}

impl Filter {
    /// # Errors
    /// Settings out of range, or a learned forecaster without usable models (`models`
    /// says why there are none).
    pub fn new(cfg: &FilterConfig, models: Result<&Arc<Models>, &str>) -> Result<Filter, String> {
        let mc = cfg.mitigator_config()?;
        let built = match (cfg.forecaster, models) {
            (ForecasterKind::LeastSquares, _) => Mitigator::new(mc),
            (kind, Ok(models)) => {
                let stack = models.stack()?;
                let f = match kind {
                    ForecasterKind::Base(n) => StackForecaster::fixed(stack, n),
                    _ => StackForecaster::new(stack),
                }
                .and_then(|f| f.spread_classifier(cfg.classifier_steps));
                Mitigator::with_forecaster(mc, Box::new(f.map_err(|e| e.to_string())?))
            }
            (kind, Err(why)) => return Err(format!("forecaster = {} needs the learned models: {why}", kind.name())),
        };
        Ok(Filter {
            mitigator: built.map_err(|e| e.to_string())?,
            limits: (cfg.rate_limit, cfg.pass_wideband),
            relative_limits: (cfg.relative_rate_limit, cfg.relative_pass_wideband),
            relative: false,
        })
    }

    /// From the next sample on, the stream is a difference `y − r` of two positions (README,
    /// "Relative links"): signal only, `rate_limit` and `pass_wideband` become
    /// `relative_rate_limit` and `relative_pass_wideband`. Once is enough; the state is kept.
    pub fn take_relative(&mut self) {
        self.set_relative(true);
    }

    /// Whether the stream is taken relative to a reference from the next sample on (an FMU
    /// state restored says which).
    pub fn set_relative(&mut self, relative: bool) {
        if relative != self.relative {
            let (rate_limit, pass_wideband) = if relative { self.relative_limits } else { self.limits };
            // Both checked in `new` (`mitigator_config`): the setter cannot refuse them.
            if self.mitigator.set_signal_limits(rate_limit, pass_wideband).is_ok() {
                self.relative = relative;
            }
        }
    }

    /// Whether the stream is taken relative to a reference ([`Filter::take_relative`]).
    pub fn is_relative(&self) -> bool {
        self.relative
    }

    /// What the sample `y` (with the rate `aux`) gives against the committed state; the
    /// state does not change, so evaluating again gives the same result.
    pub fn evaluate(&mut self, y: f64, aux: f64) -> Evaluation {
        self.mitigator.evaluate(y, aux)
    }

    /// Commits an evaluation of the same `y` and `aux` into the state.
    pub fn commit(&mut self, e: &Evaluation, y: f64, aux: f64) {
        self.mitigator.commit(e, y, aux)
    }

    /// Evaluates and commits one sample. A non-finite `y` is an untrusted sample (a lost
    /// one).
    pub fn step(&mut self, y: f64, aux: f64) -> Output {
        let e = self.mitigator.evaluate(y, aux);
        self.mitigator.commit(&e, y, aux);
        Output::from(&e)
    }

    /// Evaluates and commits the sample `y` taken relative to the finite reading `r`: the
    /// filter runs on `y − r` with the relative settings ([`Filter::take_relative`]), and the
    /// output is back in `y`'s terms ([`Output::relative`]).
    pub fn step_relative(&mut self, y: f64, r: f64, aux: f64) -> Output {
        self.take_relative();
        let e = self.mitigator.evaluate(y - r, aux);
        self.mitigator.commit(&e, y - r, aux);
        Output::relative(&e, y, r)
    }

    /// Stage I's classification and the model in use (learned forecasters).
    pub fn choice(&self) -> Option<ForecastChoice> {
        self.mitigator.choice()
    }

    /// `complexity_level`: 0 when not classified or for the least-squares AR.
    pub fn complexity_level(&self) -> i32 {
        self.choice().map_or(0, |c| c.level)
    }

    /// `confidence`: 0 when not classified.
    pub fn confidence(&self) -> f64 {
        self.choice().map_or(0.0, |c| c.confidence)
    }

    /// `selected_model`: 1 for the least-squares AR.
    pub fn selected_model(&self) -> i32 {
        self.choice().map_or(model_index::LEAST_SQUARES_AR, |c| c.model)
    }

    /// With the rate: whether the rate was found miscalibrated, so that the outputs are
    /// signal-only for the rest of the run ([`Mitigator::rate_miscalibrated`]).
    pub fn rate_miscalibrated(&self) -> bool {
        self.mitigator.rate_miscalibrated()
    }

    /// With the rate: the rate's gain as the check fits it (1 without the rate).
    pub fn rate_gain(&self) -> f64 {
        self.mitigator.rate_gain()
    }

    /// Samples committed.
    pub fn samples(&self) -> u64 {
        self.mitigator.samples()
    }

    pub fn export_state(&self) -> MitigatorState {
        self.mitigator.export_state()
    }

    /// # Errors
    /// A state that does not fit these settings or holds values out of range.
    pub fn import_state(&mut self, s: &MitigatorState) -> Result<(), String> {
        self.mitigator.import_state(s).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reference_stands_for_its_last_finite_reading_and_none_before_any() {
        let mut r = Reference::default();
        assert_eq!(r.resolve(f64::NAN), None);
        r.hold(f64::INFINITY);
        assert_eq!(r.held(), None);
        r.hold(2.5);
        assert_eq!((r.resolve(f64::NAN), r.resolve(-1.0)), (Some(2.5), Some(-1.0)));
        assert_eq!(Reference::holding(f64::NAN), Reference::default());
    }

    #[test]
    fn a_relative_step_is_the_step_on_the_difference_with_the_reference_added_back() {
        let cfg = FilterConfig::default();
        // The difference itself, on the settings a relative stream takes.
        let difference = FilterConfig {
            rate_limit: cfg.relative_rate_limit,
            pass_wideband: cfg.relative_pass_wideband,
            ..FilterConfig::default()
        };
        let (mut on_difference, mut relative) = (
            Filter::new(&difference, Err("none")).unwrap(),
            Filter::new(&cfg, Err("none")).unwrap(),
        );
        let mut corrected = 0;
        for k in 0..400 {
            let r = 0.03 * k as f64 + 0.1 * (0.2 * k as f64).sin();
            let d = 0.8
                + 0.01 * (1.3 * k as f64).sin()
                + if (200..280).contains(&k) {
                    (0.6 * k as f64).sin()
                } else {
                    0.0
                };
            let y = d + r;
            let (a, b) = (on_difference.step(y - r, 0.0), relative.step_relative(y, r, 0.0));
            if a.y_corrected == y - r {
                assert_eq!(b.y_corrected, y, "k = {k}: a passed sample is the measurement itself");
            } else {
                corrected += 1;
                assert_eq!(b.y_corrected, a.y_corrected + r, "k = {k}");
            }
            assert_eq!(
                (b.alarm, b.status, b.attack_estimate),
                (a.alarm, a.status, a.attack_estimate)
            );
        }
        assert!(corrected > 20, "the 1 m oscillation is corrected: {corrected} samples");
        assert!(relative.is_relative() && !on_difference.is_relative());
    }

    #[test]
    fn taking_a_stream_relative_switches_the_signal_limits_and_back() {
        let cfg = FilterConfig {
            relative_rate_limit: 3.5,
            ..FilterConfig::default()
        };
        let mut f = Filter::new(&cfg, Err("none")).unwrap();
        let limits = |f: &Filter| (f.mitigator.config().rate_limit, f.mitigator.config().pass_wideband);
        assert_eq!(limits(&f), (2.0, false));
        f.take_relative();
        assert_eq!(limits(&f), (3.5, true));
        f.set_relative(false);
        assert_eq!((limits(&f), f.is_relative()), ((2.0, false), false));
        let bad = FilterConfig {
            relative_rate_limit: f64::NAN,
            ..FilterConfig::default()
        };
        assert!(Filter::new(&bad, Err("none"))
            .unwrap_err()
            .contains("relative_rate_limit"));
    }

    #[test]
    fn the_config_reads_the_fmu_parameter_names_and_rejects_unknown_ones() {
        let c: FilterConfig = serde_json::from_str(
            r#"{"sample_period": 0.1, "use_aux_rate": true, "forecaster": "gru", "level_shift": "remove",
                "max_mitigation": 3}"#,
        )
        .unwrap();
        assert_eq!(c.sample_period, 0.1);
        assert!(c.use_aux_rate);
        assert_eq!(c.forecaster, ForecasterKind::Base(2));
        assert_eq!(c.level_shift, LevelShift::Remove);
        let m = c.mitigator_config().unwrap();
        assert_eq!((m.max_alarm, m.reckon_horizon, m.ar.rate_gain), (30, 200, 0.1));
        let e = serde_json::from_str::<FilterConfig>(r#"{"sample_perod": 0.1}"#).unwrap_err();
        assert!(e.to_string().contains("sample_perod"), "{e}");
        let e = serde_json::from_str::<FilterConfig>(r#"{"forecaster": "grue"}"#).unwrap_err();
        assert!(e.to_string().contains("grue"), "{e}");
    }

    #[test]
    fn bad_settings_and_missing_models_are_errors_not_panics() {
        let bad = FilterConfig {
            sample_period: 0.0,
            ..FilterConfig::default()
        };
        assert!(Filter::new(&bad, Err("none")).unwrap_err().contains("sample_period"));
        let bad = FilterConfig {
            window: 1,
            ..FilterConfig::default()
        };
        assert!(Filter::new(&bad, Err("none")).unwrap_err().contains("window"));
        let learned = FilterConfig {
            forecaster: ForecasterKind::LearnedStack,
            ..FilterConfig::default()
        };
        let e = Filter::new(&learned, Err("no models here")).unwrap_err();
        assert!(e.contains("learned_stack") && e.contains("no models here"), "{e}");
    }

    #[test]
    fn forecaster_codes_and_names_round_trip() {
        for code in 0..=9 {
            let k = ForecasterKind::from_code(code).unwrap();
            assert_eq!(k.code(), code);
            assert_eq!(ForecasterKind::from_name(k.name()), Some(k));
        }
        assert_eq!(ForecasterKind::from_code(10), None);
        assert_eq!(ForecasterKind::from_code(-1), None);
    }

    #[test]
    fn step_is_evaluate_then_commit() {
        let cfg = FilterConfig::default();
        let mut a = Filter::new(&cfg, Err("none")).unwrap();
        let mut b = Filter::new(&cfg, Err("none")).unwrap();
        for k in 0..200 {
            let y = 0.035 * k as f64 + if (100..120).contains(&k) { 1.0 } else { 0.0 };
            let e = b.evaluate(y, 0.0);
            // Debug, since NaN fields compare unequal.
            assert_eq!(
                format!("{:?}", b.evaluate(y, 0.0)),
                format!("{e:?}"),
                "evaluating twice changes nothing"
            );
            b.commit(&e, y, 0.0);
            assert_eq!(a.step(y, 0.0), Output::from(&e));
        }
        assert_eq!(a.samples(), 200);
        assert_eq!(format!("{:?}", a.export_state()), format!("{:?}", b.export_state()));
    }
}
