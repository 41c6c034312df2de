//! Deterministic noise: each sample is a pure function of (seed, stream, index), so a run
//! is reproducible, needs no generator state in the FMU state, and is the same whatever
//! the communication step size. The samples come from the project's one generator crate.

pub use fdi_rng::{gaussian_at, uniform_at};
