//! The base forecasters of the stack behind one call: a window in, ŷ_t out.

use fdi_pipeline::estimator::{ArConfig, ArForecaster, History, Sample};

use crate::config::{BaseModel, ForecasterSpec, WindowStandardise};
use crate::error::{ModelError, Result};
use crate::onnx::OnnxModel;

#[derive(Debug)]
pub enum Forecaster {
    Onnx {
        model: OnnxModel,
        normalisation: WindowStandardise,
    },
    LeastSquaresAr {
        order: usize,
    },
    Persistence,
    Line {
        window: usize,
    },
}

impl Forecaster {
    /// Builds the model of `spec`; `onnx` is the ONNX file's bytes when it has one.
    pub fn new(spec: &ForecasterSpec, onnx: Option<&[u8]>) -> Result<Self> {
        Ok(match &spec.model {
            BaseModel::Onnx { normalisation, .. } => {
                let bytes = onnx.ok_or_else(|| ModelError::Config(format!("{}: no ONNX bytes given", spec.name)))?;
                Forecaster::Onnx {
                    model: OnnxModel::from_bytes(&spec.name, bytes)?,
                    normalisation: *normalisation,
                }
            }
            BaseModel::LeastSquaresAr { order } => Forecaster::LeastSquaresAr { order: *order },
            BaseModel::Persistence => Forecaster::Persistence,
            BaseModel::Line { window } => Forecaster::Line { window: *window },
        })
    }

    /// The one-step prediction of the sample after `window` (oldest sample first).
    ///
    /// # Errors
    /// When `window` does not have the length the model reads, or tract fails.
    pub fn predict(&self, window: &[f64]) -> Result<f64> {
        let last = *window
            .last()
            .ok_or_else(|| ModelError::Config("empty window".to_string()))?;
        match self {
            Forecaster::Persistence => Ok(last),
            Forecaster::LeastSquaresAr { order } => Ok(least_squares_ar(window, *order)),
            Forecaster::Line { window: n } => Ok(line(&window[window.len().saturating_sub(*n)..])),
            Forecaster::Onnx { model, normalisation } => {
                let (mean, spread) = standardisation(window, normalisation.std_floor);
                let input: Vec<f32> = window.iter().map(|x| ((x - mean) / spread) as f32).collect();
                let out = model.run(&input)?;
                Ok(mean + spread * f64::from(out[0]))
            }
        }
    }
}

/// Mean and population spread of a window, the spread floored at `floor`.
pub fn standardisation(window: &[f64], floor: f64) -> (f64, f64) {
    let n = window.len() as f64;
    let mean = window.iter().sum::<f64>() / n;
    let var = window.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    (mean, var.sqrt().max(floor))
}

/// The newest sample plus the least-squares slope of `tail` (per sample).
pub fn line(tail: &[f64]) -> f64 {
    let n = tail.len();
    let last = tail[n - 1];
    if n < 2 {
        return last;
    }
    let centre = (n - 1) as f64 / 2.0;
    let mean = tail.iter().sum::<f64>() / n as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for (i, &z) in tail.iter().enumerate() {
        let d = i as f64 - centre;
        num += d * (z - mean);
        den += d * d;
    }
    last + num / den
}

/// The least-squares AR(p) of `fdi_pipeline::estimator`, fitted on the rows of this one
/// window (the runtime estimator refits on its trusted history every sample).
pub fn least_squares_ar(window: &[f64], order: usize) -> f64 {
    let cfg = ArConfig {
        order,
        window: window.len() - order - 1,
        use_aux: false,
        rate_gain: 0.0,
    };
    let mut history = History::with_capacity(window.len());
    for &z in window {
        history.push(Sample {
            z,
            u: 0.0,
            measured: true,
            raw: z,
        });
    }
    let mut ar = ArForecaster::new(cfg);
    ar.fit(&history);
    if !ar.is_fitted() {
        return window[window.len() - 1];
    }
    ar.predict(|i| (history.get(i).z, 0.0), 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_window_keeps_the_floor() {
        assert_eq!(standardisation(&[2.0; 60], 1e-6), (2.0, 1e-6));
        let (mean, spread) = standardisation(&[1.0, 3.0], 1e-6);
        assert_eq!((mean, spread), (2.0, 1.0));
    }

    #[test]
    fn ar2_continues_a_tone_and_persistence_repeats() {
        // The increments of a tone are a tone, which AR(2) describes exactly; the estimator's
        // ridge (1e-9 of the mean diagonal) leaves about 1e-7 here.
        let tone: Vec<f64> = (0..60).map(|i| (0.1 * i as f64).sin()).collect();
        let got = least_squares_ar(&tone, 2);
        assert!(
            (got - 6.0f64.sin()).abs() < 1e-6,
            "AR(2) gave {got}, expected {}",
            6.0f64.sin()
        );
        assert_eq!(Forecaster::Persistence.predict(&tone).unwrap(), tone[59]);
    }

    #[test]
    fn the_line_continues_a_ramp_from_its_newest_samples_only() {
        // A ramp of slope 0.5 over the newest 20 samples, after 40 samples at rest.
        let window: Vec<f64> = (0..60)
            .map(|i| if i < 40 { 0.0 } else { 0.5 * (i - 39) as f64 })
            .collect();
        let got = Forecaster::Line { window: 20 }.predict(&window).unwrap();
        assert!((got - 10.5).abs() < 1e-12, "line gave {got}, expected 10.5");
        // Over the whole window the rest bends the slope down.
        assert!(Forecaster::Line { window: 60 }.predict(&window).unwrap() < 10.5);
    }
}
