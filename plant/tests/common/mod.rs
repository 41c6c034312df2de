//! Helpers shared by the plant's integration tests: a silent logger and a model started
//! the way an importer starts it.

#![allow(dead_code)] // each test file uses its own part

use fmi_export::{Experiment, FmuModel, InstantiateContext, Log, VarType, Variable};

pub struct NoLog;
impl Log for NoLog {
    fn event(&self, _: std::fmt::Arguments<'_>) {}
    fn warning(&self, _: std::fmt::Arguments<'_>) {}
}

pub fn vr_of(vars: &[Variable], name: &str) -> u32 {
    vars.iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

/// A model with its start values applied, `set` run, and initialised at t = 0.
pub fn start<M: FmuModel>(set: impl FnOnce(&mut M)) -> M {
    let mut m = M::new(&InstantiateContext::default()).unwrap();
    for v in M::variables() {
        match v.var_type {
            VarType::Real { start: Some(s), .. } => m.set_real(v.vr, s).unwrap(),
            VarType::Integer { start: Some(s), .. } | VarType::Enumeration { start: Some(s), .. } => {
                m.set_integer(v.vr, s).unwrap()
            }
            _ => {}
        }
    }
    set(&mut m);
    m.exit_initialization_mode(&Experiment {
        start_time: 0.0,
        stop_time: None,
        tolerance: None,
    })
    .unwrap();
    m
}
