//! The whole stack as the FMU holds it: config read and checked, every file verified
//! against its sha256, every model made runnable once.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::classifier::Classifier;
use crate::config::{OnnxFile, SelectionConfig};
use crate::error::{read, ModelError, Result};
use crate::forecaster::Forecaster;

pub const CONFIG_FILE: &str = "selection.json";

#[derive(Debug)]
pub struct ModelStack {
    pub config: SelectionConfig,
    pub classifier: Classifier,
    /// In the config's order.
    pub forecasters: Vec<(String, Forecaster)>,
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Reads a file the config names and checks its hash.
pub fn verified_bytes(dir: &Path, file: &OnnxFile) -> Result<Vec<u8>> {
    let bytes = read(&dir.join(&file.file))?;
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

impl ModelStack {
    /// Loads `dir/selection.json` and the models it names (the FMU's `resources/`).
    pub fn load(dir: &Path) -> Result<Self> {
        let path: PathBuf = dir.join(CONFIG_FILE);
        let text = String::from_utf8(read(&path)?)
            .map_err(|_| ModelError::Config(format!("{} is not UTF-8", path.display())))?;
        let config = SelectionConfig::from_json(&text)?;
        let spec = config.classifier(&config.classifier).expect("validated");
        let classifier = Classifier::new(spec, &verified_bytes(dir, &spec.onnx)?)?;
        check_shapes(&spec.name, &spec.onnx, classifier.model())?;
        let mut forecasters = Vec::new();
        for spec in &config.forecasters {
            let onnx = match &spec.model {
                crate::config::BaseModel::Onnx { onnx, .. } => Some(verified_bytes(dir, onnx)?),
                _ => None,
            };
            let forecaster = Forecaster::new(spec, onnx.as_deref())?;
            if let (Forecaster::Onnx { model, .. }, crate::config::BaseModel::Onnx { onnx, .. }) =
                (&forecaster, &spec.model)
            {
                check_shapes(&spec.name, onnx, model)?;
            }
            forecasters.push((spec.name.clone(), forecaster));
        }
        Ok(ModelStack {
            config,
            classifier,
            forecasters,
        })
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
