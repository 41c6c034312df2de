//! What a model provides: its variable table and one safe trait. A model never sees a
//! raw pointer, a C string or the call-sequence rules; the layer around it does.

use std::fmt;
use std::path::PathBuf;

use serde::de::DeserializeOwned;
use serde::Serialize;

/// Value reference of the independent variable `time`, answered by the layer itself.
pub const TIME_VR: u32 = 0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// The type of a scalar variable and its start value (inputs and parameters need one).
#[derive(Clone, Debug, PartialEq)]
pub enum VarType {
    Real {
        start: Option<f64>,
        unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    /// An FMI `Enumeration` of the named type in [`ModelInfo::enumerations`].
    Enumeration {
        type_name: &'static str,
        start: Option<i32>,
    },
}

/// The four C-level value kinds (Enumeration travels as Integer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    Real,
    Integer,
    Boolean,
}

impl VarType {
    pub fn kind(&self) -> ValueKind {
        match self {
            VarType::Real { .. } => ValueKind::Real,
            VarType::Integer { .. } | VarType::Enumeration { .. } => ValueKind::Integer,
            VarType::Boolean { .. } => ValueKind::Boolean,
        }
    }
}

/// One row of the variable table, from which both the C-level checks and
/// `modelDescription.xml` are derived.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub var_type: VarType,
    pub description: String,
    /// For outputs: value references of the inputs it depends on at the same instant
    /// (direct feedthrough). Empty: the output depends only on the internal state.
    pub depends_on: Vec<u32>,
}

impl Variable {
    fn new(
        name: impl Into<String>,
        vr: u32,
        causality: Causality,
        variability: Variability,
        var_type: VarType,
        description: impl Into<String>,
    ) -> Self {
        Variable {
            name: name.into(),
            vr,
            causality,
            variability,
            var_type,
            description: description.into(),
            depends_on: Vec::new(),
        }
    }

    /// A fixed Real parameter with a unit.
    pub fn real_parameter(
        name: impl Into<String>,
        vr: u32,
        start: f64,
        unit: &'static str,
        description: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            vr,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Real {
                start: Some(start),
                unit: unit_of(unit),
                min: None,
                max: None,
            },
            description,
        )
    }

    pub fn integer_parameter(name: impl Into<String>, vr: u32, start: i32, description: impl Into<String>) -> Self {
        Self::new(
            name,
            vr,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Integer {
                start: Some(start),
                min: None,
                max: None,
            },
            description,
        )
    }

    pub fn boolean_parameter(name: impl Into<String>, vr: u32, start: bool, description: impl Into<String>) -> Self {
        Self::new(
            name,
            vr,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Boolean { start: Some(start) },
            description,
        )
    }

    pub fn enum_parameter(
        name: impl Into<String>,
        vr: u32,
        type_name: &'static str,
        start: i32,
        description: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            vr,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Enumeration {
                type_name,
                start: Some(start),
            },
            description,
        )
    }

    /// A sampled Real input.
    pub fn real_input(
        name: impl Into<String>,
        vr: u32,
        start: f64,
        unit: &'static str,
        description: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            vr,
            Causality::Input,
            Variability::Discrete,
            VarType::Real {
                start: Some(start),
                unit: unit_of(unit),
                min: None,
                max: None,
            },
            description,
        )
    }

    /// A sampled Real output (its value is calculated, so it has no start value).
    pub fn real_output(name: impl Into<String>, vr: u32, unit: &'static str, description: impl Into<String>) -> Self {
        Self::new(
            name,
            vr,
            Causality::Output,
            Variability::Discrete,
            VarType::Real {
                start: None,
                unit: unit_of(unit),
                min: None,
                max: None,
            },
            description,
        )
    }

    pub fn integer_output(name: impl Into<String>, vr: u32, description: impl Into<String>) -> Self {
        Self::new(
            name,
            vr,
            Causality::Output,
            Variability::Discrete,
            VarType::Integer {
                start: None,
                min: None,
                max: None,
            },
            description,
        )
    }

    pub fn boolean_output(name: impl Into<String>, vr: u32, description: impl Into<String>) -> Self {
        Self::new(
            name,
            vr,
            Causality::Output,
            Variability::Discrete,
            VarType::Boolean { start: None },
            description,
        )
    }

    /// Declares the inputs this output reads at the same instant.
    pub fn depends_on(mut self, inputs: &[u32]) -> Self {
        self.depends_on = inputs.to_vec();
        self
    }

    /// Bounds of a Real variable, written to the XML and checked on every set.
    pub fn real_range(mut self, lo: Option<f64>, hi: Option<f64>) -> Self {
        if let VarType::Real { min, max, .. } = &mut self.var_type {
            *min = lo;
            *max = hi;
        }
        self
    }

    pub fn integer_range(mut self, lo: Option<i32>, hi: Option<i32>) -> Self {
        if let VarType::Integer { min, max, .. } = &mut self.var_type {
            *min = lo;
            *max = hi;
        }
        self
    }

    pub fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }
}

/// `""` declares a Real without a unit (a generic signal).
fn unit_of(unit: &'static str) -> Option<&'static str> {
    (!unit.is_empty()).then_some(unit)
}

/// An FMI `Enumeration` type: its name, a description, and `(name, value, description)` items.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumerationType {
    pub name: &'static str,
    pub items: Vec<(&'static str, i32, &'static str)>,
}

/// The default experiment written to `modelDescription.xml`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Static facts about a model.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// Also the file stem of the shared library and of the `.fmu`.
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub default_experiment: DefaultExperiment,
    /// Whether instantiation must fail without a usable resource location.
    pub needs_resources: bool,
    pub enumerations: Vec<EnumerationType>,
}

/// What the experiment set up by the importer says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start_time: f64,
    /// `None` when the importer said `stopTimeDefined = fmi2False`.
    pub stop_time: Option<f64>,
    /// `None` when the importer said `toleranceDefined = fmi2False`.
    pub tolerance: Option<f64>,
}

/// What a model gets at instantiation.
#[derive(Clone, Debug, Default)]
pub struct InstantiateContext {
    /// The `resources/` folder of the unpacked FMU, when the importer gave one.
    pub resources: Option<PathBuf>,
}

/// Messages a model may send through the importer's logger.
pub trait Log {
    /// An event worth reporting under the `logEvents` category (e.g. an alarm edge).
    fn event(&self, message: fmt::Arguments<'_>);
    /// Something suspicious that does not stop the step.
    fn warning(&self, message: fmt::Arguments<'_>);
}

/// Errors a model reports; the layer maps every one to `fmi2Error` with its message.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// A value that the variable cannot take.
    InvalidValue {
        variable: String,
        value: String,
        reason: String,
    },
    /// The model cannot go on (a failed step, a bad resource).
    Failed(String),
    /// A serialized state that does not decode.
    BadState(String),
}

impl ModelError {
    pub fn invalid(variable: impl Into<String>, value: impl fmt::Display, reason: impl Into<String>) -> Self {
        ModelError::InvalidValue {
            variable: variable.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::InvalidValue {
                variable,
                value,
                reason,
            } => write!(f, "Invalid value {value} for {variable}: {reason}."),
            ModelError::Failed(m) => write!(f, "{m}"),
            ModelError::BadState(m) => write!(f, "Cannot restore FMU state: {m}"),
        }
    }
}

/// The one trait a model implements.
///
/// The layer calls `set_*`/`get_*` only with value references that exist in
/// [`FmuModel::variables`] with that value kind and whose causality allows the call in the
/// current state; it applies every start value through `set_*` after [`FmuModel::new`]
/// (so defaults live only in the table), and calls [`FmuModel::do_step`] only with a checked
/// communication point and a positive step.
pub trait FmuModel: Sized + Send + 'static {
    fn info() -> ModelInfo;
    /// The variable table, without `time` (value reference [`TIME_VR`], added by the layer).
    fn variables() -> Vec<Variable>;

    fn new(ctx: &InstantiateContext) -> Result<Self, ModelError>;

    /// The model `fmi2Reset` starts again from, as after instantiation (start values are
    /// applied afterwards, as after [`FmuModel::new`]). The default builds a new one; a model
    /// that loaded resources at instantiation hands them on instead of reading them again.
    fn renew(&self, ctx: &InstantiateContext) -> Result<Self, ModelError> {
        Self::new(ctx)
    }

    fn get_real(&self, vr: u32) -> f64;
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelError>;
    fn get_integer(&self, _vr: u32) -> i32 {
        0
    }
    fn set_integer(&mut self, _vr: u32, _value: i32) -> Result<(), ModelError> {
        Ok(())
    }
    fn get_boolean(&self, _vr: u32) -> bool {
        false
    }
    fn set_boolean(&mut self, _vr: u32, _value: bool) -> Result<(), ModelError> {
        Ok(())
    }

    /// Checks the parameters as a whole and prepares the state (buffers are allocated
    /// here, never in `do_step`).
    fn exit_initialization_mode(&mut self, experiment: &Experiment) -> Result<(), ModelError>;

    /// Advances from `t` to `t + h`.
    fn do_step(&mut self, t: f64, h: f64, log: &dyn Log) -> Result<(), ModelError>;

    /// Version of the encoding of [`FmuModel::Dynamic`], written into every FMU state; raise
    /// it whenever that type changes, so that an older state is refused with a message.
    const STATE_VERSION: u32;

    /// What the model computed since initialisation: everything an FMU state carries beyond
    /// the values of the parameters and inputs, which the layer saves itself and restores
    /// through the same checks as `fmi2Set*`. Encoded by serde (postcard), never by hand.
    type Dynamic: Serialize + DeserializeOwned;

    /// `None` before [`FmuModel::exit_initialization_mode`].
    fn dynamic(&self) -> Option<Self::Dynamic>;

    /// Takes a decoded state. Called on a fresh model whose parameters and inputs were set
    /// through the checked setters and that was initialised from them, so its buffers are
    /// sized by checked parameters: `restore` checks `state` against them (lengths, ranges,
    /// finite values) and refuses what does not fit.
    fn restore(&mut self, state: Self::Dynamic) -> Result<(), ModelError>;
}
