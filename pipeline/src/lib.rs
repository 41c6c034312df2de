//! The FDI mitigation pipeline as a plain Rust library.
//!
//! Everything here is safe Rust without FFI, so the same code runs inside the
//! `FdiMitigation` FMU, in the zenoh field bridge and in offline tools.
//!
//! - [`stage1`]: scalo-temporal features (Morse-wavelet scalograms) and OIPE
//!   complexity labels (paper Section II).
//! - [`estimator`]: online forecasters and the residual gate that decides which
//!   measurements are trusted (paper Section III, Algorithm 3).
#![forbid(unsafe_code)]

pub mod estimator;
pub mod stage1;
