//! Where the learned stack's time goes, per thread: nanoseconds spent in Stage I (frames
//! transformed and imaged), in the classifier and in the base forecasters' inferences,
//! summed since the last [`take`]. The stack adds to them as it runs; a benchmark takes
//! them after each step to break a step's cost down. Reading the clock costs tens of
//! nanoseconds against the hundreds of microseconds of one inference.

use std::cell::Cell;
use std::time::Instant;

/// Time spent since the last [`take`] on this thread, by part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Costs {
    pub stage1_ns: u64,
    pub classifier_ns: u64,
    pub forecast_ns: u64,
    /// Base-model inferences run (the fallback mean runs each of its models).
    pub forecasts: u64,
}

thread_local! {
    static COSTS: Cell<Costs> = const { Cell::new(Costs { stage1_ns: 0, classifier_ns: 0, forecast_ns: 0, forecasts: 0 }) };
}

/// The costs summed on this thread since the last call, which starts a new sum.
pub fn take() -> Costs {
    COSTS.with(|c| c.replace(Costs::default()))
}

/// Which part a timed call counts towards.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Part {
    Stage1,
    Classifier,
    Forecast,
}

/// Runs `f`, adding its duration to `part`.
pub(crate) fn timed<T>(part: Part, f: impl FnOnce() -> T) -> T {
    let t0 = Instant::now();
    let out = f();
    let ns = u64::try_from(t0.elapsed().as_nanos()).unwrap_or(u64::MAX);
    COSTS.with(|c| {
        let mut v = c.get();
        match part {
            Part::Stage1 => v.stage1_ns = v.stage1_ns.saturating_add(ns),
            Part::Classifier => v.classifier_ns = v.classifier_ns.saturating_add(ns),
            Part::Forecast => {
                v.forecast_ns = v.forecast_ns.saturating_add(ns);
                v.forecasts += 1;
            }
        }
        c.set(v);
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn take_returns_the_sum_and_starts_over() {
        let _ = take();
        timed(Part::Forecast, || {
            std::thread::sleep(std::time::Duration::from_millis(2))
        });
        timed(Part::Forecast, || ());
        timed(Part::Stage1, || ());
        let c = take();
        assert_eq!(c.forecasts, 2);
        assert!(c.forecast_ns >= 2_000_000, "{c:?}");
        assert_eq!(c.classifier_ns, 0);
        assert_eq!(take(), Costs::default());
    }
}
