//! The selection config against the committed model files: a hash or a shape that
//! disagrees fails here, and so does an ONNX file that the config does not name.

mod common;

use std::collections::BTreeSet;

use common::{config, models_dir};
use fdi_models::stack::{check_shapes, sha256_hex, verified_bytes};
use fdi_models::{ModelError, ModelStack, OnnxModel, SelectionConfig};

#[test]
fn every_named_file_has_its_hash_and_shapes() {
    let config = config();
    for (name, file) in config.onnx_files() {
        let bytes = verified_bytes(&models_dir(), file).unwrap_or_else(|e| panic!("{name}: {e}"));
        let model = OnnxModel::from_bytes(name, &bytes).unwrap();
        check_shapes(name, file, &model).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn every_committed_model_and_tensor_is_named_by_the_config() {
    let config = config();
    let named: BTreeSet<String> = config.onnx_files().iter().map(|(_, f)| f.file.clone()).collect();
    let on_disk: BTreeSet<String> = std::fs::read_dir(models_dir().join("onnx"))
        .unwrap()
        .map(|e| format!("onnx/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    assert_eq!(named, on_disk, "models/onnx/ and selection.json disagree");
    for c in &config.classifiers {
        for t in [&c.tensors.input, &c.tensors.output] {
            assert!(models_dir().join(t).is_file(), "{t} is missing");
        }
    }
}

#[test]
fn the_stack_loads_and_times_are_measured() {
    let stack = ModelStack::load(&models_dir()).unwrap();
    assert_eq!(stack.forecasters.len(), stack.config.forecasters.len());
    for f in &stack.config.forecasters {
        assert!(
            f.time_us > 0.0 && f.time_us.is_finite(),
            "{}: time_us {}",
            f.name,
            f.time_us
        );
    }
    for c in &stack.config.classifiers {
        assert!(c.time_us > 0.0, "{}: time_us {}", c.name, c.time_us);
    }
}

fn config_text() -> String {
    std::fs::read_to_string(models_dir().join("selection.json")).unwrap()
}

#[test]
fn a_wrong_hash_is_refused() {
    let config = config();
    let (name, file) = config.onnx_files()[0];
    let mut file = file.clone();
    let real = file.sha256.clone();
    file.sha256 = sha256_hex(b"not the model");
    match verified_bytes(&models_dir(), &file) {
        Err(ModelError::Hash { expected, found, .. }) => {
            assert_eq!(found, real, "{name}");
            assert_ne!(expected, found);
        }
        other => panic!("{name}: expected a hash error, got {other:?}"),
    }
}

#[test]
fn a_wrong_shape_is_refused() {
    let config = config();
    let (name, file) = config.onnx_files()[0];
    let model = OnnxModel::from_bytes(name, &verified_bytes(&models_dir(), file).unwrap()).unwrap();
    let mut file = file.clone();
    file.input_shape[0] = 2;
    assert!(matches!(
        check_shapes(name, &file, &model),
        Err(ModelError::Shape { .. })
    ));
}

#[test]
fn inconsistent_configs_are_refused() {
    let good: serde_json::Value = serde_json::from_str(&config_text()).unwrap();
    let mutate = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        f(&mut v);
        SelectionConfig::from_json(&v.to_string())
    };
    assert!(mutate(&|_| {}).is_ok());
    assert!(mutate(&|v| v["format_version"] = 2.into()).is_err());
    assert!(mutate(&|v| v["classifier"] = "nope".into()).is_err());
    assert!(mutate(&|v| v["assignment"]["per_level"][0]["model"] = "nope".into()).is_err());
    assert!(mutate(&|v| v["selection"]["tau_c"][1] = 1.5.into()).is_err());
    assert!(mutate(&|v| v["window"] = 59.into()).is_err());
}
