//! `FdiMitigation.fmu`: the FMI 2.0 Co-Simulation C ABI around [`model::FdiMitigation`].
#![allow(non_snake_case)] // the library name is the FMI modelIdentifier
#![deny(unsafe_code)] // the only unsafe is in fmi-export's macro expansion below

pub mod model;

pub use model::{FdiMitigation, MODELS_DIR};

#[allow(unsafe_code)]
mod exports {
    fmi_export::export_fmu!(crate::model::FdiMitigation);
}
