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

use super::ar::{ArConfig, ArForecaster, MAX_ORDER};
use super::gate::{GateConfig, GateState};
use super::history::{History, Sample};
use super::window::{fill_window, ForecastChoice, WindowForecaster};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
    trusted: bool,
    /// Samples before this one that are replaced by predictions (the alarm's leak).
    replace: usize,
    gate: GateState,
    /// The plugged-in forecaster's residual `ỹ_t − ŷ_t` on a trusted sample, for its σ̂
    /// (NaN otherwise).
    residual: f64,
}

impl Evaluation {
    /// The measurement is trusted and passes through.
    fn trusted(y: f64, prediction: f64, score: f64, gate: GateState, drift: f64) -> Self {
        Evaluation {
            output: y,
            attack_estimate: 0.0,
            prediction,
            alarm: false,
            score,
            drift,
            trusted: true,
            replace: 0,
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
            trusted: false,
            replace: 0,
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
    window_buf: Vec<f64>,
    resid_var: f64,
    resid_count: u64,
    cached: Option<(u64, f64)>,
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
        let capacity = cfg.ar.window.max(cfg.drift_window).max(needed) + cfg.ar.context() + 2;
        Ok(Mitigator {
            history: History::with_capacity(capacity),
            ar: ArForecaster::new(cfg.ar),
            gate: GateState::default(),
            samples: 0,
            scratch: vec![0.0; capacity],
            drift_var: 0.0,
            drift_count: 0,
            window_buf: vec![0.0; learned.as_ref().map_or(0, |f| f.window())],
            learned,
            resid_var: 0.0,
            resid_count: 0,
            cached: None,
            cfg,
        })
    }

    /// The plugged-in forecaster's current choice (None with the AR forecaster).
    pub fn choice(&self) -> Option<ForecastChoice> {
        self.learned.as_ref().map(|f| f.choice())
    }

    pub fn config(&self) -> &MitigatorConfig {
        &self.cfg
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

    fn drift_active(&self) -> bool {
        self.cfg.ar.use_aux && self.cfg.drift_window > 0
    }

    /// The drift residual `ỹ_t − ŷ_{t|t−n}` (forecast chained over the newest n samples).
    fn drift_residual(&mut self, y: f64, u: f64) -> f64 {
        let n = self.cfg.drift_window;
        if !self.drift_active() || self.history.len() < n + self.cfg.ar.context() {
            return f64::NAN;
        }
        y - self.predict_replacing(n, u)
    }

    /// The drift test acts once its spread is estimated from a window's worth of samples.
    fn drift_ready(&self) -> bool {
        self.drift_active() && self.drift_count >= self.cfg.drift_window as u64
    }

    fn drift_sigma(&self) -> f64 {
        self.drift_var.sqrt().max(self.cfg.gate.sigma_floor)
    }

    /// The measurement's own one-step prediction from the raw history (NaN if unavailable).
    fn raw_prediction(&self, u: f64) -> f64 {
        let h = &self.history;
        self.ar.predict(|i| (h.get(i).raw, h.get(i).u), u)
    }

    /// Evaluates sample `y` (rate `u`) without committing it. `&mut` only for scratch space:
    /// evaluating twice gives the same result.
    pub fn evaluate(&mut self, y: f64, u: f64) -> Evaluation {
        let cfg = self.cfg;
        let u = if cfg.ar.use_aux && u.is_finite() { u } else { 0.0 };
        let mut gate = self.gate;
        if !self.ready() {
            // Warm-up: nothing to test against yet; a non-finite sample holds the last value.
            // A plugged-in forecaster collects the residuals of its σ̂ meanwhile.
            let last = if self.history.is_empty() {
                0.0
            } else {
                self.history.get(0).z
            };
            return if y.is_finite() {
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
        }
        let prediction = self.prediction(u);
        let sigma = self.sigma();
        let residual = if self.learned.is_some() {
            y - prediction
        } else {
            f64::NAN
        };
        if !y.is_finite() {
            if !gate.alarm {
                gate.raise();
            }
            gate.alarm_len += 1;
            gate.clear_count = 0;
            return Evaluation::untrusted(prediction, f64::NAN, 0.0, gate);
        }
        let score = (y - prediction) / sigma;
        if cfg.mode == Mode::Paper {
            // Eqs 3.15–3.16 literally; the CUSUM only reports.
            gate.accumulate(&cfg.gate, score);
            let alarm = gate.step.largest() > cfg.gate.threshold;
            return Evaluation {
                alarm,
                attack_estimate: y - prediction,
                residual,
                ..Evaluation::trusted(prediction, prediction, score, gate, f64::NAN)
            };
        }
        if !gate.alarm {
            let drift = self.drift_residual(y, u);
            let drift_fires = self.drift_ready() && gate.drift.update(&cfg.gate, drift / self.drift_sigma());
            if !(gate.accumulate(&cfg.gate, score) | drift_fires) {
                return Evaluation {
                    residual,
                    ..Evaluation::trusted(y, prediction, score, gate, drift)
                };
            }
            // Raised: the samples the firing CUSUM had been accumulating were attacked too.
            let run = if drift_fires {
                gate.step.run.max(gate.drift.run)
            } else {
                gate.step.run
            };
            let leaked = run.saturating_sub(1).min(self.history.len() - cfg.ar.context());
            gate.raise();
            gate.alarm_len = 1;
            let prediction = self.predict_replacing(leaked, u);
            let score = (y - prediction) / sigma;
            return Evaluation {
                replace: leaked,
                drift,
                ..Evaluation::untrusted(prediction, y, score, gate)
            };
        }
        gate.alarm_len += 1;
        let band = cfg.gate.clear * sigma * (1.0 + gate.alarm_len as f64 / cfg.gate.drift_horizon).sqrt();
        let own = (y - self.raw_prediction(u)).abs();
        let mut consistent = (y - prediction).abs() <= band && own <= cfg.gate.clear * sigma;
        if self.drift_ready() {
            // With a trustworthy rate the free-run forecast does not drift: a residual that
            // keeps one sign (a slow ramp still running) blocks clearing. The sums are capped
            // at 2h so they drain within a few dozen samples once the residual is small.
            gate.drift.update(&cfg.gate, (y - prediction) / self.drift_sigma());
            gate.drift.pos = gate.drift.pos.min(2.0 * cfg.gate.threshold);
            gate.drift.neg = gate.drift.neg.min(2.0 * cfg.gate.threshold);
            consistent &= gate.drift.largest() < cfg.gate.threshold;
        }
        gate.clear_count = if consistent { gate.clear_count + 1 } else { 0 };
        if gate.clear_count >= cfg.gate.clear_samples {
            gate.clear();
            return Evaluation::trusted(y, prediction, score, gate, f64::NAN);
        }
        Evaluation::untrusted(prediction, y, score, gate)
    }

    /// Commits an evaluation of `(y, u)` made by [`Mitigator::evaluate`] on this state.
    pub fn commit(&mut self, e: &Evaluation, y: f64, u: f64) {
        let u = if self.cfg.ar.use_aux && u.is_finite() { u } else { 0.0 };
        if e.replace > 0 {
            for b in 0..e.replace {
                let s = self.history.get_mut(b);
                s.z = self.scratch[b];
                s.measured = false;
            }
        }
        let paper = self.cfg.mode == Mode::Paper && y.is_finite();
        let (z, measured) = if paper || e.trusted {
            (y, true)
        } else {
            (e.output, false)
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
        self.gate = e.gate;
        self.samples += 1;
        self.cached = None;
        if measured || e.replace > 0 {
            self.ar.fit(&self.history);
        }
        if let Some(f) = self.learned.as_mut() {
            f.observe(&self.history, self.samples);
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
            forecaster: self.learned.as_ref().map(|f| f.export_state()),
        }
    }

    pub fn import_state(&mut self, s: &MitigatorState) -> Result<(), ConfigError> {
        if s.history.len() > self.history.capacity() || s.coef.len() != self.ar.coefficients().len() {
            return Err(ConfigError(format!(
                "state does not match the configuration ({} samples for capacity {}, {} coefficients for {})",
                s.history.len(),
                self.history.capacity(),
                s.coef.len(),
                self.ar.coefficients().len()
            )));
        }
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
        self.cached = None;
        Ok(())
    }
}

/// A plain copy of the mitigator's state, for FMU state snapshots.
#[derive(Clone, Debug, PartialEq)]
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
    pub forecaster: Option<Vec<f64>>,
}
