//! The whole stack as the FMU holds it: config read and checked, every file verified
//! against its sha256 ([`ModelFiles`]), every model made runnable once ([`ModelStack`]).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Component, Path};
use std::sync::Mutex;

use sha2::{Digest, Sha256};

use crate::classifier::Classifier;
use crate::config::{BaseModel, OnnxFile, SelectionConfig};
use crate::error::{ModelError, Result};
use crate::forecaster::Forecaster;

pub const CONFIG_FILE: &str = "selection.json";

#[derive(Debug)]
pub struct ModelStack {
    pub config: SelectionConfig,
    pub classifier: Classifier,
    /// In the config's order.
    pub forecasters: Vec<(String, Forecaster)>,
    /// The classifier's plan cut into parts, per number of parts, timed once for every
    /// filter built on the stack ([`ModelStack::classifier_split`]).
    splits: Mutex<BTreeMap<usize, Vec<usize>>>,
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The largest model file read [bytes]; the largest shipped model is far smaller.
pub const MAX_MODEL_FILE: u64 = 128 << 20;

/// Reads `name` from inside `dir` only: a relative path without `..`, which resolves (links
/// followed) to a regular file under `dir` of at most [`MAX_MODEL_FILE`] bytes. A FIFO, a
/// device, a link out of the folder or an absolute path is refused before it is opened.
pub fn read_inside(dir: &Path, name: &str) -> Result<Vec<u8>> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ModelError::Io { path, source }
    };
    let rel = Path::new(name);
    if name.is_empty() || rel.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(ModelError::Config(format!(
            "the model path {name:?} must be relative to {} and must not contain '..'",
            dir.display()
        )));
    }
    let root = dir.canonicalize().map_err(io(dir))?;
    let path = root.join(rel).canonicalize().map_err(io(&root.join(rel)))?;
    if !path.starts_with(&root) {
        return Err(ModelError::Config(format!(
            "the model path {name:?} leads to {}, outside {}",
            path.display(),
            root.display()
        )));
    }
    let meta = std::fs::metadata(&path).map_err(io(&path))?;
    if !meta.is_file() {
        return Err(ModelError::Config(format!("{} is not a regular file", path.display())));
    }
    if meta.len() > MAX_MODEL_FILE {
        return Err(ModelError::Config(format!(
            "{} has {} bytes, more than the {MAX_MODEL_FILE} a model file may have",
            path.display(),
            meta.len()
        )));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(&path)
        .and_then(|f| f.take(MAX_MODEL_FILE + 1).read_to_end(&mut bytes))
        .map_err(io(&path))?;
    if bytes.len() as u64 > MAX_MODEL_FILE {
        return Err(ModelError::Config(format!(
            "{} grew past {MAX_MODEL_FILE} bytes",
            path.display()
        )));
    }
    Ok(bytes)
}

/// Reads a file the config names and checks its hash.
pub fn verified_bytes(dir: &Path, file: &OnnxFile) -> Result<Vec<u8>> {
    let bytes = read_inside(dir, &file.file)?;
    let found = sha256_hex(&bytes);
    if found != file.sha256 {
        return Err(ModelError::Hash {
            file: file.file.clone(),
            expected: file.sha256.clone(),
            found,
        });
    }
    Ok(bytes)
}

/// What the FMU reads at instantiation: the config and the bytes of every ONNX file the
/// stack uses (the default classifier, the learned forecasters), each checked against its
/// sha256. Making them runnable is [`ModelStack::build`].
#[derive(Clone, Debug)]
pub struct ModelFiles {
    pub config: SelectionConfig,
    classifier: Vec<u8>,
    /// Per forecaster of the config, in its order; None for AR(p) and persistence.
    forecasters: Vec<Option<Vec<u8>>>,
}

impl ModelFiles {
    /// Reads `dir/selection.json` and the files it names for the stack (the FMU's
    /// `resources/models/`).
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(CONFIG_FILE);
        let text = String::from_utf8(read_inside(dir, CONFIG_FILE)?)
            .map_err(|_| ModelError::Config(format!("{} is not UTF-8", path.display())))?;
        let config = SelectionConfig::from_json(&text)?;
        let spec = config.classifier(&config.classifier).expect("validated");
        let classifier = verified_bytes(dir, &spec.onnx)?;
        let forecasters = config
            .forecasters
            .iter()
            .map(|f| match &f.model {
                BaseModel::Onnx { onnx, .. } => verified_bytes(dir, onnx).map(Some),
                _ => Ok(None),
            })
            .collect::<Result<_>>()?;
        Ok(ModelFiles {
            config,
            classifier,
            forecasters,
        })
    }
}

impl ModelStack {
    /// Reads and builds the stack of `dir` ([`ModelFiles::read`], then [`ModelStack::build`]).
    pub fn load(dir: &Path) -> Result<Self> {
        Self::build(&ModelFiles::read(dir)?)
    }

    /// Parses, type-checks and optimises every model once.
    pub fn build(files: &ModelFiles) -> Result<Self> {
        let config = files.config.clone();
        let spec = config.classifier(&config.classifier).expect("validated");
        let classifier = Classifier::new(spec, &files.classifier)?;
        check_shapes(&spec.name, &spec.onnx, classifier.model())?;
        let mut forecasters = Vec::new();
        for (spec, onnx) in config.forecasters.iter().zip(&files.forecasters) {
            let forecaster = Forecaster::new(spec, onnx.as_deref())?;
            if let (Forecaster::Onnx { model, .. }, BaseModel::Onnx { onnx, .. }) = (&forecaster, &spec.model) {
                check_shapes(&spec.name, onnx, model)?;
            }
            forecasters.push((spec.name.clone(), forecaster));
        }
        Ok(ModelStack {
            config,
            classifier,
            forecasters,
            splits: Mutex::new(BTreeMap::new()),
        })
    }

    /// [`crate::OnnxModel::split`] of the classifier into `parts`, timed at the first call
    /// for that number only: a filter built later (an FMU reset, a new stream of the
    /// bridge) takes the same cut points without running the classifier again.
    pub fn classifier_split(&self, parts: usize) -> Vec<usize> {
        let mut splits = self.splits.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        splits
            .entry(parts)
            .or_insert_with(|| self.classifier.model().split(parts))
            .clone()
    }
}

/// The shapes the config states must be the ones the ONNX file declares.
pub fn check_shapes(name: &str, file: &OnnxFile, model: &crate::onnx::OnnxModel) -> Result<()> {
    for (port, stated, actual) in [
        ("input", &file.input_shape, model.input_shape()),
        ("output", &file.output_shape, model.output_shape()),
    ] {
        if stated.as_slice() != actual {
            return Err(ModelError::Shape {
                what: format!("the {port} of {name} in {}", file.file),
                expected: stated.clone(),
                found: actual.to_vec(),
            });
        }
    }
    Ok(())
}
