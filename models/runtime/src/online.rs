//! The learned stack as the mitigator's forecaster (DESIGN §4.5 items 1–5): Stage I
//! classifies the trusted window every `M − L` samples, eq 3.13 turns the classifier's
//! confidence into the base model to use (or the mean of the fallback models), and that
//! model forecasts the next sample from the newest `k` trusted samples.

use std::collections::VecDeque;
use std::sync::Arc;

use fdi_pipeline::estimator::{ConfigError, ForecastChoice, History, WindowForecaster};
use fdi_pipeline::stage1::{Stage1Config, Stage1Stream};

use crate::classifier::predicted_level;
use crate::costs::{self, Part};
use crate::error::{ModelError, Result};
use crate::onnx::PartialRun;
use crate::stack::ModelStack;

/// The number `selected_model` reports for each base model of the stack; 0 is the eq 3.13
/// fallback (the mean of the fallback models) and 1 the mitigator's own least-squares AR.
pub const MODEL_NUMBERS: [(&str, i32); 8] = [
    ("gru", 2),
    ("lstm", 3),
    ("cnn_lstm", 4),
    ("resnet50_lstm", 5),
    ("xception_lstm", 6),
    ("ar", 7),
    ("persistence", 8),
    ("line", 9),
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
    /// history then, or all of it before a span existed), and `samples` then: when the
    /// history has only moved on by one hop since, Stage I is streamed one frame instead of
    /// re-imaged.
    fed: VecDeque<f64>,
    fed_at: u64,
    /// Classifications that re-imaged the whole span (the others streamed one frame).
    reimaged: u64,
    /// Where each of the samples a classification is spread over ends its part of the
    /// classifier's plan ([`crate::OnnxModel::split`]); one part: at once.
    parts: Vec<usize>,
    /// The classification under way and its parts done; the image last classified (for
    /// the state while one is under way).
    pending: Option<(PartialRun, usize)>,
    pending_image: Vec<f32>,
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
            frame_len: spec.frame_len,
            overlap: spec.overlap,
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
            parts: vec![usize::MAX],
            pending: None,
            pending_image: Vec::new(),
            stack,
        })
    }

    /// Spreads each classification over `steps` samples: the classifier's plan is cut into
    /// `steps` parts of about equal time, one run at each sample from the one that
    /// completes the image, and the level found applies from the sample after the last part
    /// (with 1, the default, from the sample after the image, as offline). Until then the
    /// previous classification stays in force. Bounds the cost of a step, not of a
    /// classification. At most the `M − L` samples between images.
    ///
    /// # Errors
    /// When `steps` is 0 or more than Stage I's hop.
    pub fn spread_classifier(mut self, steps: usize) -> Result<Self> {
        let hop = self.stage1.config().hop();
        if steps == 0 || steps > hop {
            return Err(ModelError::Config(format!(
                "classifier_steps: expected 1..={hop} (the samples between two images), got {steps}"
            )));
        }
        self.parts = if steps == 1 {
            vec![usize::MAX]
        } else {
            self.stack.classifier_split(steps)
        };
        Ok(self)
    }

    /// The samples a classification is spread over.
    pub fn classifier_steps(&self) -> usize {
        self.parts.len()
    }

    /// Runs the next part of the classification under way; after the last one its level
    /// is the one in force. A classifier failure leaves the choice unclassified, so the
    /// fallback mean is used.
    fn advance_pending(&mut self) {
        let Some((mut run, done)) = self.pending.take() else {
            return;
        };
        let (classifier, end) = (&self.stack.classifier, self.parts[done]);
        if costs::timed(Part::Classifier, || classifier.model().advance(&mut run, end)).is_err() {
            self.classified = None;
        } else if done + 1 == self.parts.len() {
            self.classified = costs::timed(Part::Classifier, || classifier.finish(run))
                .ok()
                .map(|c| predicted_level(&c));
        } else {
            self.pending = Some((run, done + 1));
        }
    }

    /// Starts the classification of the image in `pending_image` (at once with one step).
    fn start_classification(&mut self) {
        // One under way still (only with more steps than samples between images) ends first.
        while self.pending.is_some() {
            self.advance_pending();
        }
        let (classifier, image) = (&self.stack.classifier, &self.pending_image);
        if self.parts.len() == 1 {
            self.classified = costs::timed(Part::Classifier, || classifier.confidences(image))
                .ok()
                .map(|c| predicted_level(&c));
            return;
        }
        match costs::timed(Part::Classifier, || classifier.start(image)) {
            Ok(run) => {
                self.pending = Some((run, 0));
                self.advance_pending();
            }
            Err(_) => self.classified = None,
        }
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
    /// frame (the first one included, when the history was not rewritten before it).
    pub fn reimaged(&self) -> u64 {
        self.reimaged
    }

    /// Stage I on the newest image span of the trusted history (all of it while it is
    /// shorter than a span). When the history has moved on by exactly one hop since Stage I
    /// was last given samples and its older samples are the ones given then (no sample
    /// accepted back or replaced in between), only the hop's new samples are pushed: one
    /// new frame is transformed instead of `c'`, and the image is the same, bit for bit
    /// (`streamed_stage1_equals_reimaging`). Otherwise the stream is reset and given the
    /// whole span. Before the first image the frames are pushed as they complete, so the
    /// first image too transforms one frame. Only a push that completes an image
    /// classifies.
    fn classify(&mut self, history: &History, samples: u64) {
        let cfg = self.stage1.config();
        let (span, hop) = (cfg.image_span(), cfg.hop());
        let n = span.min(samples as usize);
        let finite = (0..n).all(|age| history.get(age).z.is_finite());
        let fed = self.fed.len();
        let streams = finite
            && fed + hop >= n
            && samples.checked_sub(self.fed_at) == Some(hop as u64)
            && (hop..n).all(|age| history.get(age).z.to_bits() == self.fed[fed - 1 - (age - hop)].to_bits());
        let pushed = if streams { hop } else { n };
        if !streams {
            self.stage1.reset();
        }
        if n == span && !streams {
            self.reimaged += 1;
        }
        let mut imaged = false;
        for age in (0..pushed).rev() {
            // Only the last push of a whole span completes an image.
            let z = history.get(age).z;
            let stage1 = &mut self.stage1;
            imaged = costs::timed(Part::Stage1, || stage1.push(z)).is_some();
        }
        match self.stage1.last().filter(|_| imaged) {
            Some(input) => {
                self.pending_image.clear();
                self.pending_image.extend_from_slice(&input.image);
                self.start_classification();
            }
            // A whole span that completes no image: not classified.
            None if n == span => self.classified = None,
            None => {}
        }
        self.fed.clear();
        if finite {
            self.fed.extend((0..n).rev().map(|age| history.get(age).z));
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
        let run =
            |i: usize| costs::timed(Part::Forecast, || self.stack.forecasters[i].1.predict(window)).unwrap_or(f64::NAN);
        match self.selected() {
            Some(i) => run(i),
            None => self.fallback.iter().map(|&i| run(i)).sum::<f64>() / self.fallback.len() as f64,
        }
    }

    fn observe(&mut self, history: &History, samples: u64) {
        let cfg = self.stage1.config();
        let (span, m, hop) = (cfg.image_span() as u64, cfg.frame_len as u64, cfg.hop() as u64);
        self.advance_pending();
        // Stage I's frame grid: a frame completes every M − L samples once M exist, an
        // image once a span does.
        if samples >= m && (samples - m) % hop == 0 && history.len() as u64 >= span.min(samples) {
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

    /// `[]` or `[level, confidence]`; while a classification is under way, `[level,
    /// confidence, parts done, its image…]` with level 0 for none yet.
    fn export_state(&self) -> Vec<f64> {
        let (level, confidence) = self.classified.map_or((0.0, 0.0), |(l, c)| (l as f64, c));
        match (&self.pending, self.classified) {
            (Some((_, done)), _) => [level, confidence, *done as f64]
                .into_iter()
                .chain(self.pending_image.iter().map(|&x| f64::from(x)))
                .collect(),
            (None, Some(_)) => vec![level, confidence],
            (None, None) => Vec::new(),
        }
    }

    fn import_state(&mut self, state: &[f64]) -> std::result::Result<(), ConfigError> {
        let invalid = || ConfigError(format!("invalid Stage I state of {} values", state.len()));
        let levels = self.assigned.len();
        let classification = |level: f64, confidence: f64, none_allowed: bool| match (level, confidence) {
            (l, c) if none_allowed && l == 0.0 && c == 0.0 => Ok(None),
            (l, c) if l.fract() == 0.0 && l >= 1.0 && l as usize <= levels && (0.0..=1.0).contains(&c) => {
                Ok(Some((l as usize, c)))
            }
            _ => Err(invalid()),
        };
        let cfg = self.stage1.config();
        let image_len = cfg.channels * cfg.image_size * cfg.image_size;
        let (classified, pending) = match *state {
            [] => (None, None),
            [level, confidence] => (classification(level, confidence, false)?, None),
            [level, confidence, done, ref image @ ..] if image.len() == image_len => {
                let steps = self.parts.len();
                if !(done.fract() == 0.0 && done >= 1.0 && (done as usize) < steps)
                    || !image.iter().all(|x| x.is_finite())
                {
                    return Err(invalid());
                }
                (classification(level, confidence, true)?, Some((done as usize, image)))
            }
            _ => return Err(invalid()),
        };
        // The next classification re-images the whole span.
        self.fed.clear();
        self.classified = classified;
        self.pending = None;
        if let Some((done, image)) = pending {
            // The parts done are run again now, so the rest complete as they would have.
            self.pending_image.clear();
            self.pending_image.extend(image.iter().map(|&x| x as f32));
            let model = self.stack.classifier.model();
            let restarted = self
                .stack
                .classifier
                .start(&self.pending_image)
                .and_then(|mut run| model.advance(&mut run, self.parts[done - 1]).map(|()| run));
            match restarted {
                Ok(run) => self.pending = Some((run, done)),
                Err(_) => self.classified = None,
            }
        }
        Ok(())
    }
}
