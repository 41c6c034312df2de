//! What the command-line tools share, outside the crates the FMUs link.

pub mod npy;
