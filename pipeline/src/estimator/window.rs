//! A forecaster that reads a fixed window of trusted history, plugged into the mitigator
//! in place of the least-squares AR prediction: the learned stack of Stage II (Stage I
//! classification, eq 3.13 selection, the selected base model) implements it in the crate
//! `fdi-models`.

use super::history::History;
use super::mitigator::ConfigError;

/// What the forecaster reports about its current choice (the FMU's Stage I outputs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForecastChoice {
    /// Stage I complexity level, 1-based; 0 before the first classification.
    pub level: i32,
    /// The classifier's top normalised confidence; 0 before the first classification.
    pub confidence: f64,
    /// Index of the base model in use (the implementor's numbering).
    pub model: i32,
}

pub trait WindowForecaster: Send {
    /// k, the samples one prediction reads.
    fn window(&self) -> usize;

    /// Samples of history the forecaster needs in [`WindowForecaster::observe`] (≥ `window`).
    fn history_needed(&self) -> usize;

    /// `ŷ` of the sample after `window` (oldest first, `window()` samples), under the
    /// current choice. It must not change what later calls return; NaN when it cannot
    /// predict (the mitigator then falls back to its least-squares AR prediction).
    fn predict(&mut self, window: &[f64]) -> f64;

    /// Called once after each committed sample; `samples` counts the committed samples,
    /// `history` holds their trusted values. The place to reclassify (every `M − L`
    /// samples for Stage I).
    fn observe(&mut self, history: &History, samples: u64);

    fn choice(&self) -> ForecastChoice;

    /// The state behind [`WindowForecaster::choice`], for FMU state snapshots.
    fn export_state(&self) -> Vec<f64>;

    fn import_state(&mut self, state: &[f64]) -> Result<(), ConfigError>;
}

/// Fills `window` oldest first with the values `value_at(age)` (0 = newest) of the newest
/// `available` samples; when fewer than `window.len()` exist, the oldest available value
/// is repeated in front (edge padding), so a prediction exists from the first sample on.
pub fn fill_window(window: &mut [f64], available: usize, value_at: impl Fn(usize) -> f64) {
    let k = window.len();
    let oldest = available.saturating_sub(1);
    for (j, slot) in window.iter_mut().enumerate() {
        *slot = value_at((k - 1 - j).min(oldest));
    }
}

#[cfg(test)]
mod tests {
    use super::fill_window;

    #[test]
    fn a_short_history_is_edge_padded() {
        let mut w = [0.0; 4];
        // Ages 0, 1 exist with values 10 (newest) and 11.
        fill_window(&mut w, 2, |age| 10.0 + age as f64);
        assert_eq!(w, [11.0, 11.0, 11.0, 10.0]);
        fill_window(&mut w, 9, |age| age as f64);
        assert_eq!(w, [3.0, 2.0, 1.0, 0.0]);
    }
}
