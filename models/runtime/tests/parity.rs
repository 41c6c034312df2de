//! tract against PyTorch on the stored input/output tensors of every committed model.
//! The tensors were written by `python -m models.train` from the trained PyTorch
//! models (the GRU's from the unpadded GRU, so this also checks the padding is exact).

mod common;

use common::{model_sets, tensor_in, CONFIDENCE_CLOSE, FORECAST_CLOSE};
use fdi_models::config::BaseModel;
use fdi_models::forecaster::standardisation;
use fdi_models::stack::verified_bytes;
use fdi_models::{Classifier, Forecaster};

#[test]
fn every_onnx_forecaster_matches_pytorch() {
    for (dir, config) in model_sets() {
        let mut checked = 0;
        let tensor = |rel: &str| tensor_in(&dir, rel);
        for spec in &config.forecasters {
            let BaseModel::Onnx {
                onnx,
                tensors,
                normalisation,
            } = &spec.model
            else {
                continue;
            };
            let forecaster = Forecaster::new(spec, Some(&verified_bytes(&dir, onnx).unwrap())).unwrap();
            let x = tensor(&tensors.input);
            let y = tensor(&tensors.output);
            let (n, k) = (x.shape[0], x.shape[1]);
            assert_eq!(k, config.window, "{}: window length", spec.name);
            assert_eq!(y.data.len(), n, "{}: one output per window", spec.name);
            let mut worst: f64 = 0.0;
            for (window, &expected) in x.data.chunks(k).zip(&y.data) {
                let (_, spread) = standardisation(window, normalisation.std_floor);
                let got = forecaster.predict(window).unwrap();
                worst = worst.max((got - expected).abs() / spread);
            }
            println!(
                "{}/{}: worst |tract − PyTorch| / spread = {worst:.2e} over {n} windows",
                dir.display(),
                spec.name
            );
            assert!(worst <= FORECAST_CLOSE, "{}: {worst:e} > {FORECAST_CLOSE:e}", spec.name);
            checked += 1;
        }
        assert_eq!(checked, 5, "{}: the five learned forecasters", dir.display());
    }
}

#[test]
fn every_classifier_matches_pytorch() {
    for (dir, config) in model_sets() {
        let tensor = |rel: &str| tensor_in(&dir, rel);
        assert!(!config.classifiers.is_empty());
        for spec in &config.classifiers {
            let classifier = Classifier::new(spec, &verified_bytes(&dir, &spec.onnx).unwrap()).unwrap();
            let x = tensor(&spec.tensors.input);
            let y = tensor(&spec.tensors.output);
            let per_image = spec.channels * spec.zeta * spec.zeta;
            assert_eq!(x.data.len() % per_image, 0, "{}: image size", spec.name);
            let levels = config.levels.len();
            let mut worst: f64 = 0.0;
            for (image, expected) in x.data.chunks(per_image).zip(y.data.chunks(levels)) {
                let image: Vec<f32> = image.iter().map(|&v| v as f32).collect();
                let got = classifier.confidences(&image).unwrap();
                assert!((got.iter().sum::<f64>() - 1.0).abs() < 1e-9, "eq 33 sums to one");
                for (g, e) in got.iter().zip(expected) {
                    worst = worst.max((g - e).abs());
                }
            }
            println!(
                "{}: worst |tract − PyTorch| = {worst:.2e} over {} images",
                spec.name, x.shape[0]
            );
            assert!(
                worst <= CONFIDENCE_CLOSE,
                "{}: {worst:e} > {CONFIDENCE_CLOSE:e}",
                spec.name
            );
        }
    }
}

/// A window's prediction must not depend on the windows run before it (recurrent state
/// is fresh every call): A, then B, then A again gives A's value bit for bit.
#[test]
fn recurrent_state_does_not_leak_between_windows() {
    for (dir, config) in model_sets() {
        for spec in &config.forecasters {
            let BaseModel::Onnx { onnx, tensors, .. } = &spec.model else {
                continue;
            };
            let forecaster = Forecaster::new(spec, Some(&verified_bytes(&dir, onnx).unwrap())).unwrap();
            let x = tensor_in(&dir, &tensors.input);
            let k = x.shape[1];
            let a = &x.data[..k];
            let b = &x.data[x.data.len() - k..];
            let first = forecaster.predict(a).unwrap();
            let other = forecaster.predict(b).unwrap();
            let again = forecaster.predict(a).unwrap();
            assert_ne!(first.to_bits(), other.to_bits(), "{}: distinct windows", spec.name);
            assert_eq!(first.to_bits(), again.to_bits(), "{}: state leaked", spec.name);
        }
    }
}
