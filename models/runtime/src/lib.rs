//! Runtime of the learned models: not built yet (see models/README.md).
#![forbid(unsafe_code)]
