//! The sample clock the models share, and the bound on the work one call may do.

use crate::model::ModelError;

/// The most sample instants one `fmi2DoStep` may process. A step over more (a huge step
/// size, a tiny sample period) is refused with a message instead of running for minutes:
/// at the models' cost of about 1.3 µs per sample this bounds a step to about 0.13 s on the
/// default forecaster (about 40 s on the learned stack, whose sample costs ~0.4 ms).
pub const MAX_SAMPLES_PER_STEP: u64 = 100_000;

/// The smallest sample period any model accepts [s], declared as `min` in every
/// `modelDescription.xml`.
pub const MIN_SAMPLE_PERIOD: f64 = 1e-6;

/// How many sample instants `t0 + n·ts`, `n >= k`, lie before `t_end` (with a tolerance of
/// 1e-9 sample periods): the samples a step to `t_end` processes, counted before any of
/// them is, so that a refused step changes nothing.
pub fn samples_until(t0: f64, k: u64, ts: f64, t_end: f64) -> Result<u64, ModelError> {
    let end = t_end - 1e-9 * ts;
    let ahead = (end - t0) / ts - k as f64;
    if !ahead.is_finite() || ahead > MAX_SAMPLES_PER_STEP as f64 + 1.0 {
        return Err(ModelError::Failed(format!(
            "The step to t = {t_end} spans about {ahead:.3e} sample periods of {ts} s; at most {MAX_SAMPLES_PER_STEP} are processed in one fmi2DoStep (take smaller steps)."
        )));
    }
    let mut n = 0;
    while t0 + (k + n) as f64 * ts < end {
        n += 1;
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_the_instants_a_step_covers() {
        assert_eq!(samples_until(0.0, 0, 0.05, 0.05).unwrap(), 1);
        assert_eq!(samples_until(0.0, 1, 0.05, 0.25).unwrap(), 4);
        assert_eq!(samples_until(0.0, 3, 0.05, 0.1).unwrap(), 0);
        assert_eq!(samples_until(0.0, 0, 0.05, 0.0).unwrap(), 0);
    }

    #[test]
    fn refuses_unbounded_steps() {
        for (ts, t_end) in [(0.05, 1e6), (0.05, 1e300), (1e-12, 0.05), (0.05, f64::INFINITY)] {
            let e = samples_until(0.0, 0, ts, t_end).unwrap_err().to_string();
            assert!(e.contains("at most 100000"), "{e}");
        }
        assert_eq!(samples_until(0.0, 0, 0.05, 5000.0).unwrap(), 100_000);
    }
}
