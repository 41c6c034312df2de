//! Stage II online correction (paper Algorithm 3, eqs 3.15–3.16) with the gate that makes
//! it work in closed loop (DESIGN §4.5):
//!
//! 1. the forecaster reads a window of *trusted* history `z` (`z_t = y̆_t`);
//! 2. `ŷ_t` is its one-step prediction and `â_t = ỹ_t − ŷ_t` (eq 3.15);
//! 3. a two-sided CUSUM on `â_t / σ̂` (σ̂: the forecaster's residual spread on trusted
//!    history) with a jump threshold decides whether `ỹ_t` is trusted;
//! 4. `y̆_t = ỹ_t` when trusted, `ŷ_t` when not (eq 3.16 with a gate); the samples that
//!    the CUSUM had already accumulated when it fired are replaced by predictions;
//! 5. the alarm clears (re-synchronisation) once the measurement is consistent both with
//!    the prediction and with itself for a number of samples.
//!
//! [`Mode::Paper`] keeps the literal equations (`y̆_t = ŷ_t` from the compromised series)
//! for benchmark reproduction.

mod ar;
mod gate;
mod history;
mod least_squares;
mod mitigator;
mod rate_check;
mod window;

pub use ar::{ArConfig, ArForecaster, MAX_ORDER};
pub use gate::GateConfig;
pub use gate::{Cusum, GateState};
pub use history::History;
pub use history::Sample;
pub use mitigator::{
    ConfigError, DegradedPolicy, Evaluation, LevelShift, Mitigator, MitigatorConfig, MitigatorState, Mode, Status,
    MAX_ABS_INPUT, MAX_ABS_SCORE, MAX_GAIN_BAND, RELATIVE_RATE_LIMIT,
};
pub use rate_check::RateCheck;
pub use window::{fill_window, ForecastChoice, WindowForecaster};

/// Index of each base model in the stack, as reported by `selected_model`.
pub mod model_index {
    /// The least-squares AR(p) / ARX forecaster of this module.
    pub const LEAST_SQUARES_AR: i32 = 1;
}
