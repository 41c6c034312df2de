//! The selection config against the committed model files: a hash or a shape that
//! disagrees fails here, and so does an ONNX file that the config does not name.

mod common;

use std::collections::BTreeSet;

use common::{config, model_sets, models_dir};
use fdi_models::stack::{check_shapes, sha256_hex, verified_bytes};
use fdi_models::{ModelError, ModelStack, OnnxModel, SelectionConfig};

#[test]
fn every_named_file_has_its_hash_and_shapes() {
    for (dir, config) in model_sets() {
        for (name, file) in config.onnx_files() {
            let bytes = verified_bytes(&dir, file).unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()));
            let model = OnnxModel::from_bytes(name, &bytes).unwrap();
            check_shapes(name, file, &model).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn every_committed_model_and_tensor_is_named_by_the_config() {
    for (dir, config) in model_sets() {
        let named: BTreeSet<String> = config.onnx_files().iter().map(|(_, f)| f.file.clone()).collect();
        let on_disk: BTreeSet<String> = std::fs::read_dir(dir.join("onnx"))
            .unwrap()
            .map(|e| format!("onnx/{}", e.unwrap().file_name().to_string_lossy()))
            .collect();
        assert_eq!(named, on_disk, "{}: onnx/ and selection.json disagree", dir.display());
        for c in &config.classifiers {
            for t in [&c.tensors.input, &c.tensors.output] {
                assert!(dir.join(t).is_file(), "{}: {t} is missing", dir.display());
            }
        }
    }
}

#[test]
fn the_stack_loads_and_times_are_measured() {
    for (dir, _) in model_sets() {
        stack_times_are_measured(&dir);
    }
}

fn stack_times_are_measured(dir: &std::path::Path) {
    let stack = ModelStack::load(dir).unwrap();
    assert_eq!(stack.forecasters.len(), stack.config.forecasters.len());
    // Every time the selection uses (eq 3.12's tie-break, Table 4.8) is a mean measured by
    // `measure-times` into models/times.json, not a number typed in.
    let times: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("times.json")).unwrap()).unwrap();
    let measured: Vec<f64> = times["models"]
        .as_object()
        .unwrap()
        .values()
        .map(|m| m["mean_us"].as_f64().unwrap())
        .collect();
    let named = stack
        .config
        .forecasters
        .iter()
        .map(|f| (&f.name, f.time_us))
        .chain(stack.config.classifiers.iter().map(|c| (&c.name, c.time_us)));
    for (name, time_us) in named {
        assert!(
            measured.contains(&time_us),
            "{name}: time_us {time_us} is not a mean of {}/times.json",
            dir.display()
        );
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

#[test]
fn model_files_are_read_only_from_inside_the_folder() {
    use fdi_models::stack::read_inside;
    use std::os::unix::fs::symlink;

    let dir = std::env::temp_dir().join(format!("fdi-read-inside-{}", std::process::id()));
    let inner = dir.join("models");
    std::fs::create_dir_all(inner.join("onnx")).unwrap();
    std::fs::write(inner.join("onnx/a.onnx"), b"abc").unwrap();
    std::fs::write(dir.join("outside.onnx"), b"secret").unwrap();
    symlink(inner.join("onnx/a.onnx"), inner.join("link.onnx")).unwrap();
    symlink(dir.join("outside.onnx"), inner.join("escape.onnx")).unwrap();
    symlink("/dev/zero", inner.join("zero.onnx")).unwrap();
    let fifo = std::ffi::CString::new(inner.join("fifo.onnx").to_str().unwrap()).unwrap();
    // SAFETY: a NUL-terminated path; mkfifo only creates the node.
    assert_eq!(unsafe { libc::mkfifo(fifo.as_ptr(), 0o600) }, 0);

    assert_eq!(read_inside(&inner, "onnx/a.onnx").unwrap(), b"abc");
    assert_eq!(
        read_inside(&inner, "link.onnx").unwrap(),
        b"abc",
        "a link inside the folder is fine"
    );
    let outside = dir.join("outside.onnx");
    for (name, why) in [
        (outside.to_str().unwrap(), "must be relative"),
        ("../outside.onnx", "must not contain '..'"),
        ("onnx/../../outside.onnx", "must not contain '..'"),
        ("escape.onnx", "outside"),
        ("zero.onnx", "outside"),
        ("fifo.onnx", "not a regular file"),
        ("onnx", "not a regular file"),
        ("", "must be relative"),
    ] {
        let e = read_inside(&inner, name).unwrap_err().to_string();
        assert!(e.contains(why), "{name:?}: {e}");
    }
    assert!(read_inside(&inner, "missing.onnx").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
