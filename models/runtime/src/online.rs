//! The learned stack as the mitigator's forecaster (DESIGN §4.5 items 1–5): Stage I
//! classifies the trusted window every `M − L` samples, eq 3.13 turns the classifier's
//! confidence into the base model to use (or the mean of the fallback models), and that
//! model forecasts the next sample from the newest `k` trusted samples.

use std::collections::VecDeque;
use std::sync::Arc;

use fdi_pipeline::estimator::{ConfigError, ForecastChoice, History, WindowForecaster};
use fdi_pipeline::stage1::{Stage1Config, Stage1Stream};

use crate::classifier::predicted_level;
use crate::error::{ModelError, Result};
use crate::stack::ModelStack;

/// The number `selected_model` reports for each base model of the stack; 0 is the eq 3.13
/// fallback (the mean of the fallback models) and 1 the mitigator's own least-squares AR.
pub const MODEL_NUMBERS: [(&str, i32); 7] = [
    ("gru", 2),
    ("lstm", 3),
    ("cnn_lstm", 4),
    ("resnet50_lstm", 5),
    ("xception_lstm", 6),
    ("ar", 7),
    ("persistence", 8),
];

/// `selected_model` of the eq 3.13 fallback.
pub const FALLBACK_MEAN: i32 = 0;

pub fn model_number(name: &str) -> Option<i32> {
    MODEL_NUMBERS.iter().find(|(n, _)| *n == name).map(|&(_, i)| i)
}

pub struct StackForecaster {
    stack: Arc<ModelStack>,
    stage1: Stage1Stream,
    /// Per level (0-based), the index into `stack.forecasters` of the assigned model.
    assigned: Vec<usize>,
    fallback: Vec<usize>,
    numbers: Vec<i32>,
    /// The last classification: 1-based level and its confidence.
    classified: Option<(usize, f64)>,
    /// One base model used whatever Stage I says (index into `stack.forecasters`).
    fixed: Option<usize>,
    /// The values Stage I was last given, oldest first (the newest image span of the
    /// history at the last classification), and `samples` then: when the history has only
    /// moved on by one hop since, Stage I is streamed one frame instead of re-imaged.
    fed: VecDeque<f64>,
    fed_at: u64,
    /// Classifications that re-imaged the whole span (the others streamed one frame).
    reimaged: u64,
}

impl StackForecaster {
    /// # Errors
    /// When the config names a model without a `selected_model` number, or a classifier
    /// image too small for Stage I.
    pub fn new(stack: Arc<ModelStack>) -> Result<Self> {
        let c = &stack.config;
        let spec = c.classifier(&c.classifier).expect("validated");
        if spec.zeta < 4 || spec.channels == 0 {
            return Err(ModelError::Config(format!(
                "{}: Stage I needs zeta >= 4 and channels >= 1, got {} and {}",
                spec.name, spec.zeta, spec.channels
            )));
        }
        let stage1 = Stage1Stream::new(Stage1Config {
            image_size: spec.zeta,
            channels: spec.channels,
            ..Stage1Config::paper()
        });
        let index = |name: &str| {
            stack
                .forecasters
                .iter()
                .position(|(n, _)| n == name)
                .expect("validated")
        };
        let assigned = c.assignment.per_level.iter().map(|a| index(&a.model)).collect();
        let fallback = c.selection.fallback.iter().map(|n| index(n)).collect();
        let numbers = stack
            .forecasters
            .iter()
            .map(|(n, _)| {
                model_number(n)
                    .ok_or_else(|| ModelError::Config(format!("forecaster {n:?} has no selected_model number")))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(StackForecaster {
            stage1,
            assigned,
            fallback,
            numbers,
            classified: None,
            fixed: None,
            fed: VecDeque::new(),
            fed_at: 0,
            reimaged: 0,
            stack,
        })
    }

    /// The stack reduced to the one base model whose `selected_model` number is `number`:
    /// Stage I still classifies and reports, but eq 3.13 is bypassed (for comparing the
    /// base models in closed loop).
    ///
    /// # Errors
    /// When no base model has that number.
    pub fn fixed(stack: Arc<ModelStack>, number: i32) -> Result<Self> {
        let mut f = Self::new(stack)?;
        let i = f
            .numbers
            .iter()
            .position(|&n| n == number)
            .ok_or_else(|| ModelError::Config(format!("no base model has selected_model number {number}")))?;
        f.fixed = Some(i);
        Ok(f)
    }

    /// Eq 3.13: the assigned model of the classified level when its confidence reaches
    /// τ_c, else None (the mean of the fallback models). None before any classification.
    /// Always the fixed model of [`StackForecaster::fixed`].
    pub fn selected(&self) -> Option<usize> {
        if self.fixed.is_some() {
            return self.fixed;
        }
        let (level, confidence) = self.classified?;
        let tau = self.stack.config.selection.tau_c[level - 1];
        (confidence >= tau).then(|| self.assigned[level - 1])
    }

    /// How many classifications re-imaged the whole image span; the others streamed one
    /// frame.
    pub fn reimaged(&self) -> u64 {
        self.reimaged
    }

    /// Stage I on the newest image span of the trusted history. When the history has moved
    /// on by exactly one hop since the last classification and its older samples are the
    /// ones Stage I was given then (no sample accepted back or replaced in between), only
    /// the hop's new samples are pushed: one new frame is transformed instead of `c'`, and
    /// the image is the same, bit for bit (`streamed_stage1_equals_reimaging`). Otherwise
    /// the stream is reset and given the whole span.
    fn classify(&mut self, history: &History, samples: u64) {
        let cfg = self.stage1.config();
        let (span, hop) = (cfg.image_span(), cfg.hop());
        let finite = (0..span).all(|age| history.get(age).z.is_finite());
        let streams = finite
            && self.fed.len() == span
            && samples.checked_sub(self.fed_at) == Some(hop as u64)
            && (hop..span).all(|age| history.get(age).z.to_bits() == self.fed[span - 1 - (age - hop)].to_bits());
        let pushed = if streams { hop } else { span };
        if !streams {
            self.stage1.reset();
            self.reimaged += 1;
        }
        self.classified = None;
        for age in (0..pushed).rev() {
            // Only the last push completes an image; a classifier failure leaves the choice
            // unclassified, so the fallback mean is used.
            let z = history.get(age).z;
            if let Some(input) = self.stage1.push(z) {
                self.classified = self
                    .stack
                    .classifier
                    .confidences(&input.image)
                    .ok()
                    .map(|c| predicted_level(&c));
            }
        }
        self.fed.clear();
        if finite {
            self.fed.extend((0..span).rev().map(|age| history.get(age).z));
            self.fed_at = samples;
        }
    }
}

impl WindowForecaster for StackForecaster {
    fn window(&self) -> usize {
        self.stack.config.window
    }

    fn history_needed(&self) -> usize {
        self.stage1.config().image_span()
    }

    fn predict(&mut self, window: &[f64]) -> f64 {
        let run = |i: usize| self.stack.forecasters[i].1.predict(window).unwrap_or(f64::NAN);
        match self.selected() {
            Some(i) => run(i),
            None => self.fallback.iter().map(|&i| run(i)).sum::<f64>() / self.fallback.len() as f64,
        }
    }

    fn observe(&mut self, history: &History, samples: u64) {
        let cfg = self.stage1.config();
        let (span, m, hop) = (cfg.image_span() as u64, cfg.frame_len as u64, cfg.hop() as u64);
        // Stage I's frame grid: a frame completes every M − L samples once M exist.
        if samples >= span && (samples - m) % hop == 0 && history.len() as u64 >= span {
            self.classify(history, samples);
        }
    }

    fn choice(&self) -> ForecastChoice {
        let (level, confidence) = self.classified.map_or((0, 0.0), |(l, c)| (l as i32, c));
        ForecastChoice {
            level,
            confidence,
            model: self.selected().map_or(FALLBACK_MEAN, |i| self.numbers[i]),
        }
    }

    fn export_state(&self) -> Vec<f64> {
        match self.classified {
            Some((level, confidence)) => vec![level as f64, confidence],
            None => Vec::new(),
        }
    }

    fn import_state(&mut self, state: &[f64]) -> std::result::Result<(), ConfigError> {
        // The next classification re-images the whole span.
        self.fed.clear();
        self.classified = match *state {
            [] => None,
            [level, confidence]
                if level.fract() == 0.0
                    && level >= 1.0
                    && level as usize <= self.assigned.len()
                    && (0.0..=1.0).contains(&confidence) =>
            {
                Some((level as usize, confidence))
            }
            _ => return Err(ConfigError(format!("invalid Stage I state {state:?}"))),
        };
        Ok(())
    }
}
