//! Shared support of the Stage I integration tests: named tolerances and fixtures.
#![allow(dead_code)]

/// Round-off of a few f64 operations done in a different order.
pub const CLOSE: f64 = 1e-12;
/// Different FFT algorithms and summation orders over a whole transform.
pub const APPROXIMATE: f64 = 1e-9;
/// Quantities computed by numerical quadrature or root finding on one side.
pub const VERY_APPROXIMATE: f64 = 1e-6;

/// Reads a committed fixture of `tests/fixtures/stage1`.
pub fn fixture(name: &str) -> serde_json::Value {
    let path = format!("{}/tests/fixtures/stage1/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A JSON array of numbers as f64.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Largest absolute difference, relative to the largest magnitude of `b`.
pub fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}
