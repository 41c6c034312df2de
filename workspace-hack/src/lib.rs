//! No code: a dependency of the FMU crates whose manifest turns on the features that the
//! workspace's test build turns on, so that both builds share their artifacts (see its
//! `Cargo.toml`).
