//! The seeded generator of Stage I's data sets: the project's one generator crate
//! (xoshiro256** seeded by SplitMix64, Box–Muller normals), so that every data set is
//! reproducible from its seed alone.

pub use fdi_rng::Rng;
