//! `fdi-bridge`: the online FDI-mitigation pipeline as a native zenoh node (issue 10).
//!
//! The bridge subscribes to the measurements of many streams (one per robot and quantity),
//! runs one [`fdi_models::Filter`] per stream — the same composition the FdiMitigation FMU
//! wraps — and publishes the corrected values, the alarm and the status. See the README,
//! "Field bridge", for the key layout and the payloads.
#![forbid(unsafe_code)]

pub mod config;
pub mod node;
pub mod payload;
pub mod ros2;

pub use config::BridgeConfig;
pub use node::Bridge;
