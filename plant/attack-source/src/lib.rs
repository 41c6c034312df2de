//! `AttackSource.fmu`: the FMI 2.0 C ABI around [`plant::AttackSource`].
#![allow(non_snake_case)] // the library name is the FMI modelIdentifier
fmi_export::export_fmu!(plant::AttackSource);
