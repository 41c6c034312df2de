//! Runtime of the learned models of the FDI mitigation pipeline (DESIGN §4.3–4.4).
//!
//! The complexity classifier CNN and the learned base forecasters are ONNX files run by
//! tract; the least-squares AR(p) and persistence complete the heterogeneous stack. The
//! selection config (`selection.json`, written by `models/train`) names every model with
//! its sha256, input channels and normalisation, the per-level assignment (eq 3.12), the
//! confidence thresholds τ_c (eq 3.13) and the inference times measured here by
//! `cargo run --release -p fdi-tools --bin measure-times`.
//!
//! Models are parsed and optimised once ([`ModelStack::load`]), never per step; each
//! prediction runs on a fresh tract state, so no recurrent state leaks between windows.
#![forbid(unsafe_code)]

pub mod classifier;
pub mod config;
pub mod costs;
pub mod error;
pub mod filter;
pub mod forecaster;
pub mod kernels;
pub mod online;
pub mod onnx;
#[cfg(feature = "ort")]
pub mod ort_backend;
pub mod stack;

pub use classifier::{predicted_level, Classifier};
pub use config::SelectionConfig;
pub use error::{ModelError, Result};
pub use filter::{Filter, FilterConfig, ForecasterKind, Models};
pub use forecaster::Forecaster;
pub use online::StackForecaster;
pub use onnx::OnnxModel;
pub use stack::{ModelFiles, ModelStack};
