//! The mitigator with a plugged-in window forecaster (the learned stack's interface):
//! its predictions replace the AR's, σ̂ comes from its own residuals, it observes every
//! committed sample, and its state travels with the mitigator's.

use std::sync::{Arc, Mutex};

use fdi_pipeline::estimator::{
    ArConfig, ConfigError, ForecastChoice, History, LevelShift, Mitigator, MitigatorConfig, WindowForecaster,
};

/// Linear extrapolation of the last two window samples plus a fixed `bias`, counting the
/// samples it observed (its "choice" reports that count) and, when asked, keeping every
/// window it was given.
struct Extrapolate {
    k: usize,
    bias: f64,
    observed: u64,
    windows: Option<Arc<Mutex<Vec<Vec<f64>>>>>,
}

impl Extrapolate {
    fn new(k: usize, bias: f64) -> Self {
        Extrapolate {
            k,
            bias,
            observed: 0,
            windows: None,
        }
    }
}

impl WindowForecaster for Extrapolate {
    fn window(&self) -> usize {
        self.k
    }

    fn history_needed(&self) -> usize {
        2 * self.k
    }

    fn predict(&mut self, w: &[f64]) -> f64 {
        if let Some(log) = &self.windows {
            log.lock().unwrap().push(w.to_vec());
        }
        let n = w.len();
        2.0 * w[n - 1] - w[n - 2] + self.bias
    }

    fn observe(&mut self, history: &History, samples: u64) {
        assert!(history.len() as u64 == samples.min(history.capacity() as u64));
        self.observed = samples;
    }

    fn choice(&self) -> ForecastChoice {
        ForecastChoice {
            level: 1,
            confidence: 0.5,
            model: self.observed as i32,
        }
    }

    fn export_state(&self) -> Vec<f64> {
        vec![self.observed as f64]
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), ConfigError> {
        match state {
            [n] => {
                self.observed = *n as u64;
                Ok(())
            }
            _ => Err(ConfigError("expected one value".into())),
        }
    }
}

fn ramp(k: usize) -> f64 {
    10.0 - 0.025 * k as f64
}

/// Deterministic noise of about 0.01 in amplitude.
fn wiggle(k: usize) -> f64 {
    0.01 * ((k as f64 * 2.3).sin() + (k as f64 * 0.7).cos()) / 2.0
}

fn cfg() -> MitigatorConfig {
    MitigatorConfig::default()
}

#[test]
fn the_plugged_forecaster_predicts_and_carries_a_bias_attack_through() {
    // Level shifts removed and the free run unbounded: the bias stays flagged throughout.
    let cfg = MitigatorConfig {
        level_shift: LevelShift::Remove,
        max_alarm: 0,
        ..cfg()
    };
    let mut m = Mitigator::with_forecaster(cfg, Box::new(Extrapolate::new(60, 0.0))).unwrap();
    for k in 0..100 {
        let e = m.step(ramp(k) + wiggle(k), 0.0);
        assert!(!e.alarm, "false alarm at sample {k}");
    }
    assert_eq!(m.choice().unwrap().model, 100, "observe runs once per committed sample");
    // A 1.0 bias from sample 100: flagged at once, and the output continues the ramp.
    let mut worst: f64 = 0.0;
    for k in 100..140 {
        let e = m.step(ramp(k) + wiggle(k) + 1.0, 0.0);
        assert!(e.alarm, "bias not flagged at sample {k}");
        worst = worst.max((e.output - ramp(k)).abs());
        assert!((e.attack_estimate - (ramp(k) + wiggle(k) + 1.0 - e.output)).abs() < 1e-12);
    }
    // Linear extrapolation of noisy samples: the slope error grows with the free run.
    assert!(worst < 0.5, "free run left the ramp by {worst}");
}

#[test]
fn sigma_is_the_forecasters_own_residual_spread() {
    // A forecaster that is off by 0.2 on every sample: its σ̂ absorbs the bias (RMS), so a
    // residual of 0.2 is about 1 σ, no alarm; with the AR's σ̂ it would be many σ.
    let mut m = Mitigator::with_forecaster(cfg(), Box::new(Extrapolate::new(60, 0.2))).unwrap();
    let mut scores = Vec::new();
    for k in 0..200 {
        let e = m.step(ramp(k), 0.0);
        assert!(!e.alarm, "false alarm at sample {k}");
        scores.push(e.score);
    }
    let last = *scores.last().unwrap();
    assert!((last + 1.0).abs() < 0.05, "score {last}, expected about -1");
}

#[test]
fn windows_are_edge_padded_before_k_samples_exist() {
    let log = Arc::new(Mutex::new(Vec::new()));
    let f = Extrapolate {
        windows: Some(Arc::clone(&log)),
        ..Extrapolate::new(60, 0.0)
    };
    let mut m = Mitigator::with_forecaster(cfg(), Box::new(f)).unwrap();
    for k in 0..5 {
        let e = m.step(ramp(k), 0.0);
        assert_eq!(e.output, ramp(k));
    }
    // From the second sample on, each prediction reads k samples: the oldest one repeated
    // in front of the k' that exist.
    let windows = log.lock().unwrap();
    assert_eq!(windows.len(), 4);
    for (i, w) in windows.iter().enumerate() {
        let have = i + 1;
        assert_eq!(w.len(), 60);
        assert!(w[..60 - have].iter().all(|&x| x == ramp(0)), "window {i}: {w:?}");
        let tail: Vec<f64> = (0..have).map(ramp).collect();
        assert_eq!(&w[60 - have..], &tail[..], "window {i}");
    }
}

#[test]
fn evaluate_is_repeatable_and_the_state_round_trips() {
    let mut a = Mitigator::with_forecaster(cfg(), Box::new(Extrapolate::new(60, 0.0))).unwrap();
    for k in 0..120 {
        let y = ramp(k) + wiggle(k) + if k >= 110 { 2.0 } else { 0.0 };
        // Debug text: NaN fields (the drift residual) compare equal there.
        assert_eq!(format!("{:?}", a.evaluate(y, 0.0)), format!("{:?}", a.evaluate(y, 0.0)));
        a.step(y, 0.0);
    }
    let state = a.export_state();
    assert_eq!(state.forecaster.as_deref(), Some(&[120.0][..]));
    let mut b = Mitigator::with_forecaster(cfg(), Box::new(Extrapolate::new(60, 0.0))).unwrap();
    b.import_state(&state).unwrap();
    assert_eq!(b.choice(), a.choice());
    for k in 120..160 {
        let y = ramp(k) + wiggle(k) + if k < 130 { 2.0 } else { 0.0 };
        let (ea, eb) = (a.step(y, 0.0), b.step(y, 0.0));
        assert_eq!(format!("{ea:?}"), format!("{eb:?}"), "diverged at sample {k}");
    }
    // A state without the forecaster's part does not fit a mitigator with one.
    let plain = Mitigator::new(cfg()).unwrap().export_state();
    assert!(b.import_state(&plain).is_err());
}

#[test]
fn the_learned_forecaster_refuses_the_rate_input() {
    let with_aux = MitigatorConfig {
        ar: ArConfig {
            use_aux: true,
            ..cfg().ar
        },
        ..cfg()
    };
    let err = Mitigator::with_forecaster(with_aux, Box::new(Extrapolate::new(60, 0.0)))
        .err()
        .unwrap();
    assert!(err.0.contains("use_aux_rate"), "{}", err.0);
}

/// A forecaster that runs away when fed its own predictions: twice the last increment on
/// top of the last sample, so a free run's slope doubles every sample.
struct Runaway;

impl WindowForecaster for Runaway {
    fn window(&self) -> usize {
        60
    }
    fn history_needed(&self) -> usize {
        60
    }
    fn predict(&mut self, w: &[f64]) -> f64 {
        let n = w.len();
        w[n - 1] + 2.0 * (w[n - 1] - w[n - 2])
    }
    fn observe(&mut self, _: &History, _: u64) {}
    fn choice(&self) -> ForecastChoice {
        ForecastChoice {
            level: 0,
            confidence: 0.0,
            model: 0,
        }
    }
    fn export_state(&self) -> Vec<f64> {
        Vec::new()
    }
    fn import_state(&mut self, _: &[f64]) -> Result<(), ConfigError> {
        Ok(())
    }
}

/// Runs the ramp with a 1.0 oscillating attack on samples 100..140 (a jump every sample),
/// returning the largest excess of |output − truth| over |measurement − truth|.
fn worst_excess(cfg: MitigatorConfig) -> f64 {
    let mut m = Mitigator::with_forecaster(cfg, Box::new(Runaway)).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..200 {
        let truth = ramp(k) + wiggle(k);
        let attack = if (100..140).contains(&k) {
            if k % 2 == 0 {
                1.0
            } else {
                -1.0
            }
        } else {
            0.0
        };
        let e = m.step(truth + attack, 0.0);
        assert!(e.output.is_finite());
        worst = worst.max((e.output - truth).abs() - attack.abs());
    }
    worst
}

#[test]
fn the_envelope_bounds_a_plugged_forecasters_free_run() {
    // Signal only, the plausibility envelope holds whatever runs free: while the plant
    // stays in it, no output is farther from the truth than the measurement.
    let bounded = worst_excess(cfg());
    assert!(
        bounded <= 1e-9,
        "an output was {bounded} farther from the truth than the measurement"
    );
    // Without the envelope the same free run leaves the ramp for good.
    let free = worst_excess(MitigatorConfig {
        accel_limit: 0.0,
        ..cfg()
    });
    assert!(
        free > 1.0,
        "the free run stayed within {free} of the measurement's error"
    );
}
