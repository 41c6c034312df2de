//! The selection config (`selection.json`): which models exist, how their inputs are
//! normalised, which model serves which complexity level (eq 3.12), the confidence
//! thresholds τ_c (eq 3.13) and the inference times measured by `measure-times`.
//!
//! The training package (`python -m models.train select`) writes it; the FMU reads it
//! from its `resources/` folder beside the ONNX files it names.

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, Result};

/// The `format_version` this crate reads.
pub const FORMAT_VERSION: u32 = 1;

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct SelectionConfig {
    pub format_version: u32,
    /// k, the samples a forecaster reads.
    pub window: usize,
    /// q, the steps ahead it predicts.
    pub horizon: usize,
    /// The complexity levels in classifier output order (level 1 first).
    pub levels: Vec<Level>,
    /// Name of the classifier the pipeline uses, one of `classifiers`.
    pub classifier: String,
    pub classifiers: Vec<ClassifierSpec>,
    pub forecasters: Vec<ForecasterSpec>,
    pub assignment: Assignment,
    pub selection: Selection,
    pub times: TimeSource,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Level {
    pub level: usize,
    pub name: String,
}

/// An ONNX file as committed: path relative to the config, its sha256, its shapes.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct OnnxFile {
    pub file: String,
    pub sha256: String,
    pub input_shape: Vec<usize>,
    pub output_shape: Vec<usize>,
}

/// Stored PyTorch inputs and outputs for the parity test (paths relative to the config).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ParityTensors {
    pub input: String,
    pub output: String,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ClassifierSpec {
    pub name: String,
    pub onnx: OnnxFile,
    /// ζ, the image side.
    pub zeta: usize,
    /// c', the stacked scalogram frames.
    pub channels: usize,
    /// M, the samples of one scalogram frame (the paper's 60 when absent).
    #[serde(default = "paper_frame_len")]
    pub frame_len: usize,
    /// L, the samples two consecutive frames share (the paper's 54 when absent); a new
    /// image every M − L samples.
    #[serde(default = "paper_overlap")]
    pub overlap: usize,
    pub normalisation: Affine,
    pub tensors: ParityTensors,
    /// Mean single-image inference time in tract, µs.
    pub time_us: f64,
}

fn paper_frame_len() -> usize {
    60
}

fn paper_overlap() -> usize {
    54
}

/// `x' = (x − offset) / scale`, applied to every pixel.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
pub struct Affine {
    pub offset: f64,
    pub scale: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ForecasterSpec {
    pub name: String,
    /// The signals the model reads, in order ("signal" is the measured series itself).
    pub inputs: Vec<String>,
    /// Mean single-prediction time in the Rust runtime, µs.
    pub time_us: f64,
    #[serde(flatten)]
    pub model: BaseModel,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BaseModel {
    /// A learned network in ONNX, fed a standardised window.
    Onnx {
        onnx: OnnxFile,
        normalisation: WindowStandardise,
        tensors: ParityTensors,
    },
    /// The least-squares AR(p) of `fdi_pipeline::estimator`, refitted every sample.
    LeastSquaresAr { order: usize },
    /// `ŷ_t = z_{t−1}`.
    Persistence,
    /// The straight line: the newest sample plus the least-squares slope of the newest
    /// `window` samples (the free run the mitigator's own gate uses by default).
    Line { window: usize },
}

/// Each window is standardised by its own mean and spread (population std, floored at
/// `std_floor` signal units); the prediction is mapped back with the same two numbers.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
pub struct WindowStandardise {
    pub std_floor: f64,
}

/// Eq 3.12: per level, argmin over base models of ε·R̃ + (1 − ε)·T̃ (normalised terms).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Assignment {
    pub epsilon: f64,
    /// How R̃ and T̃ are made dimensionless, in words.
    pub normalisation: String,
    pub per_level: Vec<LevelAssignment>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct LevelAssignment {
    pub level: usize,
    pub model: String,
    /// Validation RMSE of the assigned model on this level, signal units.
    pub rmse: f64,
}

/// Eq 3.13: the assigned model when the top confidence reaches τ_c of its level, else
/// the mean of the models in `fallback`.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct Selection {
    pub tau_c: Vec<f64>,
    pub fallback: Vec<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct TimeSource {
    pub command: String,
    pub unit: String,
}

impl SelectionConfig {
    pub fn from_json(text: &str) -> Result<Self> {
        let config: SelectionConfig = serde_json::from_str(text).map_err(|e| ModelError::Config(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// Checks the references inside the config; the files themselves are checked by
    /// [`crate::ModelStack::load`].
    pub fn validate(&self) -> Result<()> {
        let fail = |m: String| Err(ModelError::Config(m));
        if self.format_version != FORMAT_VERSION {
            return fail(format!(
                "Expected format_version = {FORMAT_VERSION}, got {}",
                self.format_version
            ));
        }
        let r = self.levels.len();
        for (i, level) in self.levels.iter().enumerate() {
            if level.level != i + 1 {
                return fail(format!("Expected level {} at position {i}, got {}", i + 1, level.level));
            }
        }
        if self.classifier(&self.classifier).is_none() {
            return fail(format!("classifier {:?} is not among the classifiers", self.classifier));
        }
        for c in &self.classifiers {
            let expected = vec![1, c.channels, c.zeta, c.zeta];
            if c.onnx.input_shape != expected {
                return fail(format!(
                    "{}: expected input_shape {expected:?}, got {:?}",
                    c.name, c.onnx.input_shape
                ));
            }
            if c.frame_len < 4 || c.overlap >= c.frame_len {
                return fail(format!(
                    "{}: expected frame_len >= 4 and overlap < frame_len, got {} and {}",
                    c.name, c.frame_len, c.overlap
                ));
            }
            if c.onnx.output_shape != [1, r] {
                return fail(format!(
                    "{}: expected output_shape [1, {r}], got {:?}",
                    c.name, c.onnx.output_shape
                ));
            }
        }
        for f in &self.forecasters {
            if let BaseModel::Line { window } = f.model {
                if window < 2 || window > self.window {
                    return fail(format!(
                        "{}: expected a line window in 2..={}, got {window}",
                        f.name, self.window
                    ));
                }
            }
            if let BaseModel::Onnx { onnx, .. } = &f.model {
                let expected = vec![1, self.window, f.inputs.len()];
                if onnx.input_shape != expected {
                    return fail(format!(
                        "{}: expected input_shape {expected:?}, got {:?}",
                        f.name, onnx.input_shape
                    ));
                }
                if onnx.output_shape != [1, self.horizon] {
                    return fail(format!(
                        "{}: expected output_shape [1, {}], got {:?}",
                        f.name, self.horizon, onnx.output_shape
                    ));
                }
            }
        }
        if self.assignment.per_level.len() != r || self.selection.tau_c.len() != r {
            return fail(format!(
                "Expected {r} assignments and {r} thresholds, got {} and {}",
                self.assignment.per_level.len(),
                self.selection.tau_c.len()
            ));
        }
        for (i, a) in self.assignment.per_level.iter().enumerate() {
            if a.level != i + 1 || self.forecaster(&a.model).is_none() {
                return fail(format!(
                    "assignment {i}: level {} model {:?} is not a forecaster",
                    a.level, a.model
                ));
            }
        }
        if let Some(tau) = self.selection.tau_c.iter().find(|t| !(0.0..=1.0).contains(*t)) {
            return fail(format!("Expected every tau_c in [0, 1], got {tau}"));
        }
        if self.selection.fallback.is_empty() {
            return fail("the fallback of eq 3.13 names no model".to_string());
        }
        if let Some(m) = self.selection.fallback.iter().find(|m| self.forecaster(m).is_none()) {
            return fail(format!("fallback model {m:?} is not a forecaster"));
        }
        Ok(())
    }

    pub fn forecaster(&self, name: &str) -> Option<&ForecasterSpec> {
        self.forecasters.iter().find(|f| f.name == name)
    }

    pub fn classifier(&self, name: &str) -> Option<&ClassifierSpec> {
        self.classifiers.iter().find(|c| c.name == name)
    }

    /// Every ONNX file the config names, with the model's name.
    pub fn onnx_files(&self) -> Vec<(&str, &OnnxFile)> {
        let classifiers = self.classifiers.iter().map(|c| (c.name.as_str(), &c.onnx));
        let forecasters = self.forecasters.iter().filter_map(|f| match &f.model {
            BaseModel::Onnx { onnx, .. } => Some((f.name.as_str(), onnx)),
            _ => None,
        });
        classifiers.chain(forecasters).collect()
    }
}
