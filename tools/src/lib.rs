//! What the command-line tools share, outside the crates the FMUs link.

pub mod benchmark_data;
pub mod labelling;
pub mod npy;
