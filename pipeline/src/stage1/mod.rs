//! Stage I: scalo-temporal features and complexity labels (paper Section II).
//!
//! Phase I (Algorithm 1) turns a measurement series into multi-channel scalogram
//! images: frames of `M` samples with overlap `L` ([`framing`], eq 4), a
//! generalized Morse wavelet CWT per frame ([`cwt`], eqs 6–8), `|W|²` through a
//! colormap to grayscale and nearest-neighbour resizing ([`scalogram`], eqs 9–15).
//! Phase II (Algorithm 2) labels each image by its complexity: binarisation,
//! column sums and the fused series, then the optimally improved permutation
//! entropy and the `r` levels ([`entropy`], eqs 17–29).
//!
//! [`Stage1`] runs both phases over a recorded series (the offline path that
//! makes training data), [`Stage1Stream`] runs them one sample at a time (the
//! FMU path); the two produce bit-identical [`Stage1Input`]s.
//! The paper's synthetic benchmark (§4.A), the labelling of a data set and the
//! `stage1 generate` command that writes them for the Python training code are tools,
//! outside the runtime: crate `fdi-tools`.

pub mod config;
pub mod cwt;
pub mod entropy;
pub mod framing;
pub mod pipeline;
pub mod scalogram;
pub mod streaming;

pub use config::{BinarizeThreshold, QuantizationChoice, Stage1Config};
pub use cwt::{Cwt, MorseWavelet, ScaleRule};
pub use entropy::{improved_permutation_entropy, permutation_entropy};
pub use framing::{complete_frames, frame_count};
pub use pipeline::{Stage1, Stage1Input};
pub use streaming::Stage1Stream;
