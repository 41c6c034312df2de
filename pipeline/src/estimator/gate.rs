//! The residual gate: a two-sided CUSUM with a jump threshold that raises the alarm, and
//! a consistency test with hysteresis that clears it.

/// Settings of the gate; residuals are in units of the forecaster's residual spread σ̂.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GateConfig {
    /// CUSUM drift κ: residuals below κ·σ̂ never accumulate.
    pub drift: f64,
    /// CUSUM decision threshold h.
    pub threshold: f64,
    /// A single residual beyond this many σ̂ raises the alarm at once.
    pub jump: f64,
    /// Clearing: residuals against the prediction within `clear·σ̂·√(1 + n/drift_horizon)`
    /// (n: samples in alarm; a free-running prediction drifts) and against the
    /// measurement's own one-step prediction within `clear·σ̂` …
    pub clear: f64,
    /// … for this many consecutive samples.
    pub clear_samples: usize,
    /// Samples in alarm after which the clearing band has grown by √2. Larger values keep
    /// a persistent small bias flagged longer; smaller ones re-synchronise sooner after a
    /// long attack on a signal-only forecaster that has drifted.
    pub drift_horizon: f64,
    /// Lower bound of σ̂ in signal units (a noise-free signal would otherwise make every
    /// rounding error an attack).
    pub sigma_floor: f64,
}

impl Default for GateConfig {
    fn default() -> Self {
        GateConfig {
            drift: 1.0,
            threshold: 5.0,
            jump: 6.0,
            clear: 3.0,
            clear_samples: 10,
            drift_horizon: 100.0,
            sigma_floor: 1e-3,
        }
    }
}

/// The gate's state between samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GateState {
    pub alarm: bool,
    pub g_pos: f64,
    pub g_neg: f64,
    /// Consecutive samples with a non-zero CUSUM sum (what leaked in before an alarm).
    pub run: usize,
    /// Samples since the alarm was raised.
    pub alarm_len: usize,
    /// Consecutive consistent samples while in alarm.
    pub clear_count: usize,
    /// The CUSUM of the multi-step (drift) residual, and its run length.
    pub d_pos: f64,
    pub d_neg: f64,
    pub d_run: usize,
}

impl GateState {
    /// The CUSUM update for a normalised residual `e`; returns whether it fires.
    pub fn accumulate(&mut self, cfg: &GateConfig, e: f64) -> bool {
        self.g_pos = (self.g_pos + e - cfg.drift).max(0.0);
        self.g_neg = (self.g_neg - e - cfg.drift).max(0.0);
        self.run = if self.g_pos > 0.0 || self.g_neg > 0.0 {
            self.run + 1
        } else {
            0
        };
        self.g_pos > cfg.threshold || self.g_neg > cfg.threshold || e.abs() > cfg.jump
    }

    /// The CUSUM update for a normalised multi-step residual; returns whether it fires.
    pub fn accumulate_drift(&mut self, cfg: &GateConfig, e: f64) -> bool {
        self.d_pos = (self.d_pos + e - cfg.drift).max(0.0);
        self.d_neg = (self.d_neg - e - cfg.drift).max(0.0);
        self.d_run = if self.d_pos > 0.0 || self.d_neg > 0.0 {
            self.d_run + 1
        } else {
            0
        };
        self.d_pos > cfg.threshold || self.d_neg > cfg.threshold
    }

    pub fn raise(&mut self) {
        *self = GateState {
            alarm: true,
            ..GateState::default()
        };
    }

    pub fn clear(&mut self) {
        *self = GateState::default();
    }
}
