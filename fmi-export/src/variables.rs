//! The variable table of a model with the independent variable `time` added, indexed by
//! value reference, and the GUID derived from it.

use crate::model::{Causality, EnumerationType, FmuModel, VarType, Variability, Variable, TIME_VR};

pub struct Table {
    variables: Vec<Variable>,
    /// `by_vr[vr]` is the position of that variable in `variables`.
    by_vr: Vec<Option<usize>>,
    enumerations: Vec<EnumerationType>,
}

impl Table {
    /// # Panics
    /// When the model's table is malformed (a duplicate value reference or name, or one
    /// that collides with `time`); `table_is_well_formed` tests catch this for every model.
    pub fn of<M: FmuModel>() -> Self {
        let mut variables = vec![time_variable()];
        variables.extend(M::variables());
        let max_vr = variables.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
        let mut by_vr = vec![None; max_vr + 1];
        for (i, v) in variables.iter().enumerate() {
            assert!(
                by_vr[v.vr as usize].is_none(),
                "duplicate value reference {} ({})",
                v.vr,
                v.name
            );
            by_vr[v.vr as usize] = Some(i);
        }
        let mut names: Vec<&str> = variables.iter().map(|v| v.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            panic!("duplicate variable name {}", w[0]);
        }
        Table {
            variables,
            by_vr,
            enumerations: M::info().enumerations,
        }
    }

    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.by_vr
            .get(vr as usize)
            .copied()
            .flatten()
            .map(|i| &self.variables[i])
    }

    /// The items of an enumeration type.
    ///
    /// # Panics
    /// When a variable names a type the model does not declare.
    pub fn enumeration(&self, name: &str) -> &[(&'static str, i32, &'static str)] {
        &self
            .enumerations
            .iter()
            .find(|e| e.name == name)
            .unwrap_or_else(|| panic!("undeclared enumeration type {name}"))
            .items
    }

    pub fn enumerations(&self) -> &[EnumerationType] {
        &self.enumerations
    }
}

fn time_variable() -> Variable {
    Variable {
        name: "time".into(),
        vr: TIME_VR,
        causality: Causality::Independent,
        variability: Variability::Continuous,
        var_type: VarType::Real {
            start: None,
            unit: Some("s"),
            min: None,
            max: None,
        },
        description: "Simulation time".into(),
        depends_on: Vec::new(),
    }
}

/// The way the variable table is written to `modelDescription.xml`, part of the GUID: 2 since
/// enumeration-valued parameters are declared as Integers.
const INTERFACE_FORMAT: u32 = 2;

/// The GUID: a hash of everything that defines the interface (names, references, types,
/// start values, enumerations), so it changes exactly when the interface does.
pub fn guid<M: FmuModel>() -> String {
    let info = M::info();
    let text = format!(
        "{}|{}|{}|{:?}|{:?}",
        INTERFACE_FORMAT,
        info.model_name,
        info.model_identifier,
        info.enumerations,
        M::variables()
    );
    let a = fnv1a64(text.as_bytes(), 0xcbf2_9ce4_8422_2325);
    let b = fnv1a64(text.as_bytes(), 0x6c62_272e_07bb_0142);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// The magic number every live instance of `M` carries: derived from the GUID, so the
/// instances of different FMUs (and of different versions of one) never share it.
pub fn instance_magic<M: FmuModel>() -> u64 {
    fnv1a64(guid::<M>().as_bytes(), 0x9e37_79b9_7f4a_7c15) | 1
}

fn fnv1a64(bytes: &[u8], seed: u64) -> u64 {
    bytes
        .iter()
        .fold(seed, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}
