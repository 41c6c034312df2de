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
            threshold: 6.0,
            jump: 6.0,
            clear: 3.0,
            clear_samples: 10,
            drift_horizon: 100.0,
            sigma_floor: 1e-3,
        }
    }
}

/// Share of side changes of the measurement about the free run above which an attack is
/// taken as wideband ([`GateState::note_side`]); chosen on the campaign, with the count
/// below (README, "No harm").
pub const WIDEBAND_CROSSINGS: f64 = 0.4;
/// Measurements in alarm before the wideband test decides.
pub const WIDEBAND_MIN_SAMPLES: usize = 3;
/// Share of the alarm's increments beyond what the plant can move in one sample, and share
/// of sign changes between consecutive increments, at or above which an attack is taken as
/// wideband by its increments ([`GateState::note_increment`]). White noise far above the
/// sensor's turns its increments at two thirds of the samples, a chirp at most twice a
/// period (0.3 at 3 Hz and 20 Hz), and a square's steps are too few to count.
pub const WIDEBAND_INCREMENTS: f64 = 0.5;
/// Increments in alarm before the increments' wideband test decides: 0.3 s at 20 Hz. At
/// the third increment a chirp's first turn is already one turn in two chances, and was
/// taken for noise.
pub const WIDEBAND_MIN_INCREMENTS: usize = 6;

/// A two-sided CUSUM on a normalised residual, with the length of its current run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cusum {
    pub pos: f64,
    pub neg: f64,
    /// Consecutive samples with a non-zero sum (what leaked in before an alarm).
    pub run: usize,
}

impl Cusum {
    /// Adds residual `e` (drift κ subtracted); returns whether a sum exceeds h.
    pub fn update(&mut self, cfg: &GateConfig, e: f64) -> bool {
        self.pos = (self.pos + e - cfg.drift).max(0.0);
        self.neg = (self.neg - e - cfg.drift).max(0.0);
        self.run = if self.pos > 0.0 || self.neg > 0.0 {
            self.run + 1
        } else {
            0
        };
        self.pos > cfg.threshold || self.neg > cfg.threshold
    }

    pub fn largest(&self) -> f64 {
        self.pos.max(self.neg)
    }
}

/// The gate's state between samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GateState {
    pub alarm: bool,
    /// In this alarm a finite measurement was found implausible (an alarm raised by lost
    /// samples alone has none: the next finite sample is judged as a trusted one would be).
    pub evidence: bool,
    /// The alarm outlasted its bound: the output follows the degraded policy.
    pub degraded: bool,
    /// Samples of this alarm whose output was extrapolated (free run), not carried along
    /// the measurement's own increments.
    pub free_len: usize,
    /// Signal only: the rate per sample the free run extrapolates with, the slope of the
    /// trusted samples just before the alarm.
    pub slope: f64,
    /// CUSUM of the one-step residual.
    pub step: Cusum,
    /// CUSUM of the multi-step (drift) residual; in alarm, of the free-run residual.
    pub drift: Cusum,
    /// With the rate: CUSUM of the reckoning test's residual.
    #[serde(default)]
    pub near: Cusum,
    /// Samples since the alarm was raised.
    pub alarm_len: usize,
    /// Consecutive consistent samples while in alarm.
    pub clear_count: usize,
    /// The last value before the alarm, where the plausibility envelope and the free run
    /// (signal only; the trend line's value there, when its window is all measurements)
    /// and the gain band (with the rate) start, and the samples between it and the alarm's
    /// first sample (leaked ones).
    pub anchor: f64,
    pub anchor_lead: usize,
    /// Signal only, in alarm: the side of the free run the last measurement lay on (+1,
    /// −1; 0 before the first), the measurements compared with it, and how often the side
    /// changed (the envelope's test of a wideband attack).
    #[serde(default)]
    pub side: i8,
    #[serde(default)]
    pub sided: usize,
    #[serde(default)]
    pub crossings: usize,
    /// With the rate, in alarm: the rate integrated (times its gain) over the samples
    /// since the anchor, the motion whose scale the gain band widens with.
    #[serde(default)]
    pub motion: f64,
    /// Signal only, in alarm: the sample after the jump moved as the plant can, and the
    /// next one decides whether the jump was a level shift ([`LevelShift`]).
    ///
    /// [`LevelShift`]: super::mitigator::LevelShift
    #[serde(default)]
    pub shift_pending: bool,
    /// Signal only, in alarm, with `follow_at_plant_pace`: the measurement as followed no
    /// faster than the plant can move ([`Mitigator::follow_at_plant_pace`]); None before the
    /// first sample the envelope judged.
    ///
    /// [`Mitigator::follow_at_plant_pace`]: super::mitigator::Mitigator::follow_at_plant_pace
    #[serde(default)]
    pub paced: Option<f64>,
    /// Signal only, in alarm, with `follow_at_plant_pace`: the wideband test held at a sample
    /// of this alarm, so the alarm is taken as wideband to its end.
    #[serde(default)]
    pub wideband_held: bool,
    /// Signal only, in alarm, with `follow_at_plant_pace`: the sign of the last increment
    /// between finite measurements (+1, −1; 0 before the first), the increments seen, those
    /// beyond the plant's step, and how often the sign turned (the increments' wideband
    /// test).
    #[serde(default)]
    pub rising: i8,
    #[serde(default)]
    pub increments: usize,
    #[serde(default)]
    pub steep: usize,
    #[serde(default)]
    pub turns: usize,
}

impl GateState {
    /// The one-step test: the CUSUM, or a single residual beyond the jump threshold.
    pub fn accumulate(&mut self, cfg: &GateConfig, e: f64) -> bool {
        self.step.update(cfg, e) | (e.abs() > cfg.jump)
    }

    /// Signal only, in alarm: notes on which side of the free run the measurement lies and
    /// returns whether the attack is wideband: after at least [`WIDEBAND_MIN_SAMPLES`]
    /// measurements, the side changed at [`WIDEBAND_CROSSINGS`] or more of the chances.
    /// White noise about the truth changes side at about half of them, a chirp at most
    /// twice a period (0.3 of the samples at 3 Hz and 20 Hz).
    pub fn note_side(&mut self, above: bool) -> bool {
        let side = if above { 1 } else { -1 };
        if self.side != 0 && side != self.side {
            self.crossings += 1;
        }
        self.side = side;
        self.sided += 1;
        self.sided >= WIDEBAND_MIN_SAMPLES && self.crossings as f64 >= WIDEBAND_CROSSINGS * (self.sided - 1) as f64
    }

    /// Signal only, in alarm, with `follow_at_plant_pace`: notes an increment `d` between
    /// consecutive finite measurements, steep where it is beyond `plant_step` (what the
    /// plant and the sensor's noise can move in one sample), and returns whether the attack
    /// is wideband by its increments: after at least [`WIDEBAND_MIN_INCREMENTS`] of them,
    /// [`WIDEBAND_INCREMENTS`] or more are steep and turned sign. Unlike
    /// [`note_side`](Self::note_side) it does not depend on the free run: noise about a
    /// truth the free run lags by a fraction of the noise stays on one side of it too long
    /// for that test (README, "No harm").
    pub fn note_increment(&mut self, d: f64, plant_step: f64) -> bool {
        let sign = if d > 0.0 { 1 } else { -1 };
        if self.rising != 0 && sign != self.rising {
            self.turns += 1;
        }
        self.rising = sign;
        self.increments += 1;
        if d.abs() > plant_step {
            self.steep += 1;
        }
        let n = self.increments as f64;
        self.increments >= WIDEBAND_MIN_INCREMENTS
            && self.steep as f64 >= WIDEBAND_INCREMENTS * n
            && self.turns as f64 >= WIDEBAND_INCREMENTS * (n - 1.0)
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
