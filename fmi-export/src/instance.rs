//! One FMU instance: the model, its place in the state machine, its clock and its logger.
//! Everything here is safe Rust; `abi` turns C arguments into these calls.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::logger::Logger;
use crate::model::{
    Causality, Experiment, FmuModel, InstantiateContext, ModelError, ValueKind, VarType, Variability, Variable, TIME_VR,
};
use crate::state::{Call, State};
use crate::types::fmi2Status;
use crate::variables;

/// Errors of the export layer; [`FmiError::status`] is the one mapping to `fmi2Status`.
#[derive(Debug)]
pub enum FmiError {
    WrongState {
        call: Call,
        state: State,
    },
    UnknownReference {
        vr: u32,
        kind: &'static str,
    },
    NotSettable {
        name: String,
        vr: u32,
        reason: &'static str,
    },
    OutOfRange {
        name: String,
        value: String,
        bound: String,
    },
    Argument(String),
    Unsupported(&'static str),
    Model(ModelError),
    /// Refused before it had any effect: the instance stays exactly as it was, state
    /// included (a bad FMU state), so the importer may go on or try another one.
    Refused(Box<FmiError>),
    /// Not an error of the instance: the requested information does not exist.
    Discard(String),
}

impl FmiError {
    pub fn status(&self) -> fmi2Status {
        match self {
            FmiError::Discard(_) => fmi2Status::Discard,
            _ => fmi2Status::Error,
        }
    }
}

impl FmiError {
    /// This error as a refusal without effect (the instance keeps its state).
    pub fn refused(self) -> Self {
        match self {
            FmiError::Refused(_) => self,
            e => FmiError::Refused(Box::new(e)),
        }
    }
}

impl From<ModelError> for FmiError {
    fn from(e: ModelError) -> Self {
        FmiError::Model(e)
    }
}

impl fmt::Display for FmiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FmiError::WrongState { call, state } => {
                write!(f, "{} must not be called in state {state}.", call.c_name())
            }
            FmiError::UnknownReference { vr, kind } => write!(f, "Unknown value reference {vr} for {kind}."),
            FmiError::NotSettable { name, vr, reason } => {
                write!(f, "Variable '{name}' (vr {vr}) cannot be set: {reason}.")
            }
            FmiError::OutOfRange { name, value, bound } => {
                write!(f, "Value {value} for '{name}' is out of range: {bound}.")
            }
            FmiError::Argument(m) | FmiError::Discard(m) => f.write_str(m),
            FmiError::Unsupported(what) => write!(f, "{what} is not supported by this FMU."),
            FmiError::Model(e) => write!(f, "{e}"),
            FmiError::Refused(e) => write!(f, "{e} The instance is unchanged."),
        }
    }
}

/// The first bytes of every serialized FMU state (format 2: derived codec, versioned).
const STATE_MAGIC: &[u8; 8] = b"FDIFMUS2";

/// An `fmi2FMUstate`: a serialized state, owned by the instance that made it.
pub struct FmuState {
    pub bytes: Vec<u8>,
}

/// The FMU state as encoded (postcard) after the header: the layer's fields, the values of
/// every parameter and input in table order, and the model's [`FmuModel::Dynamic`].
#[derive(Serialize, Deserialize)]
struct Saved<D> {
    time: f64,
    state: u8,
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    model: Option<D>,
}

/// A decoded and validated FMU state, ready to be swapped in.
struct Restored<M> {
    model: M,
    time: f64,
    state: State,
    experiment: Experiment,
}

/// `repr(C)`: `magic` is the first field, so the layer can read it through a raw pointer
/// before it forms any reference to an instance.
#[repr(C)]
pub struct Instance<M: FmuModel> {
    pub(crate) magic: u64,
    pub(crate) logger: Logger,
    pub(crate) state: State,
    model: M,
    ctx: InstantiateContext,
    table: variables::Table,
    guid: String,
    time: f64,
    experiment: Experiment,
    /// The FMU states this instance handed out and that were not freed yet; freed with it.
    states: Vec<Box<FmuState>>,
}

fn bad_state(message: impl Into<String>) -> FmiError {
    FmiError::Model(ModelError::BadState(message.into()))
}

/// Whether the FMU state saves this variable's value (parameters and inputs: the rest is
/// computed from them and the model's dynamic state).
fn is_saved(v: &Variable) -> bool {
    matches!(v.causality, Causality::Parameter | Causality::Input)
}

/// The setters' check of a Real value against its declaration.
fn check_real(v: &Variable, x: f64) -> Result<(), FmiError> {
    let out_of_range = |bound: String| FmiError::OutOfRange {
        name: v.name.clone(),
        value: x.to_string(),
        bound,
    };
    if v.causality == Causality::Parameter && !x.is_finite() {
        return Err(out_of_range("a parameter must be finite".into()));
    }
    if let VarType::Real { min, max, .. } = v.var_type {
        if let Some(lo) = min.filter(|&lo| x < lo) {
            return Err(out_of_range(format!("min = {lo}")));
        }
        if let Some(hi) = max.filter(|&hi| x > hi) {
            return Err(out_of_range(format!("max = {hi}")));
        }
    }
    Ok(())
}

/// Checks the arguments of `fmi2SetupExperiment` (also for a restored state).
fn checked_experiment(tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Result<Experiment, FmiError> {
    if !start_time.is_finite() {
        return Err(FmiError::Argument(format!(
            "startTime must be finite but was {start_time}."
        )));
    }
    if let Some(stop) = stop_time {
        if !(stop.is_finite() && stop >= start_time) {
            return Err(FmiError::Argument(format!(
                "Expected stopTime >= startTime = {start_time} but was {stop}."
            )));
        }
    }
    if let Some(tol) = tolerance {
        if !(tol.is_finite() && tol > 0.0) {
            return Err(FmiError::Argument(format!("Expected tolerance > 0 but was {tol}.")));
        }
    }
    Ok(Experiment {
        start_time,
        stop_time,
        tolerance,
    })
}

/// How far `currentCommunicationPoint` may be from the FMU's own time: 1e-8 relative to
/// the time (at least 1 s) plus 1e-6 of the step, so that a master accumulating `t += h`
/// over a working day is accepted while a step from the wrong time is not.
pub fn communication_point_tolerance(time: f64, h: f64) -> f64 {
    1e-8 * time.abs().max(1.0) + 1e-6 * h.abs()
}

impl<M: FmuModel> Instance<M> {
    /// Builds the model and applies every start value of the table.
    pub fn new(logger: Logger, ctx: InstantiateContext) -> Result<Self, FmiError> {
        let table = variables::Table::of::<M>();
        let model = Self::fresh_model(&table, &ctx, None)?;
        Ok(Instance {
            magic: variables::instance_magic::<M>(),
            logger,
            state: State::Instantiated,
            model,
            ctx,
            guid: variables::guid::<M>(),
            table,
            time: 0.0,
            experiment: Experiment {
                start_time: 0.0,
                stop_time: None,
                tolerance: None,
            },
            states: Vec::new(),
        })
    }

    /// `model` (a new one from [`FmuModel::new`], or `renewed` from the current one) with
    /// every start value applied.
    fn fresh_model(table: &variables::Table, ctx: &InstantiateContext, renewed: Option<&M>) -> Result<M, FmiError> {
        let mut model = match renewed {
            Some(m) => m.renew(ctx)?,
            None => M::new(ctx)?,
        };
        for v in table.variables() {
            match v.var_type {
                VarType::Real { start: Some(s), .. } if v.vr != TIME_VR => model.set_real(v.vr, s)?,
                VarType::Integer { start: Some(s), .. } | VarType::Enumeration { start: Some(s), .. } => {
                    model.set_integer(v.vr, s)?
                }
                VarType::Boolean { start: Some(s) } => model.set_boolean(v.vr, s)?,
                _ => {}
            }
        }
        Ok(model)
    }

    pub fn check_state(&self, call: Call) -> Result<(), FmiError> {
        if call.is_allowed_in(self.state) {
            Ok(())
        } else {
            Err(FmiError::WrongState {
                call,
                state: self.state,
            })
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmiError> {
        self.experiment = checked_experiment(tolerance, start_time, stop_time)?;
        self.time = start_time;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) {
        self.state = State::InitializationMode;
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.model.exit_initialization_mode(&self.experiment)?;
        self.state = State::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) {
        self.state = State::Terminated;
    }

    /// Back to the state right after instantiation, start values included.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.model = Self::fresh_model(&self.table, &self.ctx, Some(&self.model))?;
        self.time = 0.0;
        self.experiment = Experiment {
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
        };
        self.state = State::Instantiated;
        Ok(())
    }

    fn lookup(&self, vr: u32, kind: ValueKind) -> Result<&Variable, FmiError> {
        let kind_name = match kind {
            ValueKind::Real => "Real",
            ValueKind::Integer => "Integer",
            ValueKind::Boolean => "Boolean",
        };
        match self.table.get(vr) {
            Some(v) if v.var_type.kind() == kind => Ok(v),
            _ => Err(FmiError::UnknownReference { vr, kind: kind_name }),
        }
    }

    /// Whether `v` may be set now (FMI 2.0 CS, §2.2.7 and §4.2.4).
    fn check_settable(&self, v: &Variable) -> Result<(), FmiError> {
        let reason = match (v.causality, v.variability, self.state) {
            (Causality::Output, ..) => Some("it is an output"),
            (Causality::Independent, ..) => Some("it is the independent variable"),
            (Causality::Parameter, Variability::Tunable, _) | (Causality::Input, ..) => None,
            (Causality::Parameter, _, State::Instantiated | State::InitializationMode) => None,
            (Causality::Parameter, ..) => Some("a fixed parameter can only be set before fmi2ExitInitializationMode"),
        };
        match reason {
            Some(reason) => Err(FmiError::NotSettable {
                name: v.name.clone(),
                vr: v.vr,
                reason,
            }),
            None => Ok(()),
        }
    }

    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            self.lookup(vr, ValueKind::Real)?;
            *o = if vr == TIME_VR {
                self.time
            } else {
                self.model.get_real(vr)
            };
        }
        Ok(())
    }

    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            self.lookup(vr, ValueKind::Integer)?;
            *o = self.model.get_integer(vr);
        }
        Ok(())
    }

    pub fn get_boolean(&self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiError> {
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            self.lookup(vr, ValueKind::Boolean)?;
            *o = self.model.get_boolean(vr);
        }
        Ok(())
    }

    /// Sets Real values; all references are checked before the first one is applied.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.lookup(vr, ValueKind::Real)?;
            self.check_settable(v)?;
            check_real(v, x)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.model.set_real(vr, x)?;
        }
        Ok(())
    }

    /// The setters' check of an Integer (or Enumeration) value against its declaration.
    fn check_integer(&self, v: &Variable, x: i32) -> Result<(), FmiError> {
        match &v.var_type {
            VarType::Integer { min, max, .. } if min.is_some_and(|lo| x < lo) || max.is_some_and(|hi| x > hi) => {
                let bounds: Vec<String> = [min.map(|m| format!("min = {m}")), max.map(|m| format!("max = {m}"))]
                    .into_iter()
                    .flatten()
                    .collect();
                Err(FmiError::OutOfRange {
                    name: v.name.clone(),
                    value: x.to_string(),
                    bound: bounds.join(", "),
                })
            }
            VarType::Enumeration { type_name, .. } => {
                let items = self.table.enumeration(type_name);
                if items.iter().any(|&(_, value, _)| value == x) {
                    return Ok(());
                }
                let names: Vec<String> = items.iter().map(|(n, value, _)| format!("{value}={n}")).collect();
                Err(FmiError::OutOfRange {
                    name: v.name.clone(),
                    value: x.to_string(),
                    bound: format!("expected one of {}", names.join(", ")),
                })
            }
            _ => Ok(()),
        }
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.lookup(vr, ValueKind::Integer)?;
            self.check_settable(v)?;
            self.check_integer(v, x)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.model.set_integer(vr, x)?;
        }
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiError> {
        for &vr in vrs {
            let v = self.lookup(vr, ValueKind::Boolean)?;
            self.check_settable(v)?;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.model.set_boolean(vr, x)?;
        }
        Ok(())
    }

    /// `fmi2DoStep`, with the communication point and step size checked first.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmiError> {
        let tol = communication_point_tolerance(self.time, h);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return Err(FmiError::Argument(format!(
                "Expected currentCommunicationPoint = {} (within {tol:.3e} s) but was {t}.",
                self.time
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(FmiError::Argument(format!(
                "Expected communicationStepSize > 0 but was {h}."
            )));
        }
        if let Some(stop) = self.experiment.stop_time {
            if t + h > stop + tol {
                return Err(FmiError::Argument(format!(
                    "The step to {} goes past stopTime = {stop} (currentCommunicationPoint = {t}, communicationStepSize = {h}).",
                    t + h
                )));
            }
        }
        self.model.do_step(t, h, &self.logger)?;
        self.time = t + h;
        Ok(())
    }

    /// The complete state as bytes: a header naming the FMU and the model's state version,
    /// then the layer's fields, every parameter and input value, and the model's state.
    pub fn save_state(&self) -> Vec<u8> {
        let (mut reals, mut integers, mut booleans) = (Vec::new(), Vec::new(), Vec::new());
        for v in self.table.variables().iter().filter(|v| is_saved(v)) {
            match v.var_type.kind() {
                ValueKind::Real => reals.push(self.model.get_real(v.vr)),
                ValueKind::Integer => integers.push(self.model.get_integer(v.vr)),
                ValueKind::Boolean => booleans.push(self.model.get_boolean(v.vr)),
            }
        }
        let saved = Saved {
            time: self.time,
            state: self.state as u8,
            start_time: self.experiment.start_time,
            stop_time: self.experiment.stop_time,
            tolerance: self.experiment.tolerance,
            reals,
            integers,
            booleans,
            model: self.model.dynamic(),
        };
        let mut bytes = STATE_MAGIC.to_vec();
        bytes.extend_from_slice(&(self.guid.len() as u16).to_le_bytes());
        bytes.extend_from_slice(self.guid.as_bytes());
        bytes.extend_from_slice(&M::STATE_VERSION.to_le_bytes());
        // Encoding plain data into a Vec cannot fail.
        bytes.extend(postcard::to_allocvec(&saved).expect("an FMU state encodes"));
        bytes
    }

    /// The encoded body of `bytes` once its header says it is a state of this FMU, in this
    /// model's state version.
    fn state_body<'b>(&self, bytes: &'b [u8]) -> Result<&'b [u8], FmiError> {
        let Some(rest) = bytes.strip_prefix(&STATE_MAGIC[..]) else {
            return Err(FmiError::Argument(
                "The FMU state was not written by this FMU (bad header).".into(),
            ));
        };
        let truncated = || bad_state(format!("truncated header ({} bytes)", bytes.len()));
        let len = u16::from_le_bytes(rest.get(..2).ok_or_else(truncated)?.try_into().expect("2 bytes")) as usize;
        let guid = rest.get(2..2 + len).ok_or_else(truncated)?;
        if guid != self.guid.as_bytes() {
            return Err(FmiError::Argument(format!(
                "The FMU state belongs to GUID {} but this FMU is {}.",
                String::from_utf8_lossy(guid),
                self.guid
            )));
        }
        let rest = &rest[2 + len..];
        let version = u32::from_le_bytes(rest.get(..4).ok_or_else(truncated)?.try_into().expect("4 bytes"));
        if version != M::STATE_VERSION {
            return Err(bad_state(format!(
                "it has state version {version}, this FMU reads version {}",
                M::STATE_VERSION
            )));
        }
        Ok(&rest[4..])
    }

    /// Decodes `bytes` into a fresh model and checks it as `fmi2Set*` and initialisation
    /// would, without touching this instance.
    fn decode_state(&self, bytes: &[u8]) -> Result<Restored<M>, FmiError> {
        let body = self.state_body(bytes)?;
        let (saved, rest): (Saved<M::Dynamic>, &[u8]) =
            postcard::take_from_bytes(body).map_err(|e| bad_state(format!("the body does not decode ({e})")))?;
        if !rest.is_empty() {
            return Err(bad_state(format!("{} bytes left over", rest.len())));
        }
        let state = match saved.state {
            0 => State::Instantiated,
            1 => State::InitializationMode,
            2 => State::StepComplete,
            3 => State::StepFailed,
            4 => State::Terminated,
            5 => State::Error,
            s => return Err(bad_state(format!("unknown instance state {s}"))),
        };
        let experiment = checked_experiment(saved.tolerance, saved.start_time, saved.stop_time)?;
        let time = saved.time;
        let past_stop = experiment
            .stop_time
            .is_some_and(|stop| time > stop + communication_point_tolerance(stop, 0.0));
        if !time.is_finite() || time < experiment.start_time || past_stop {
            return Err(bad_state(format!(
                "time {time} is outside the experiment [{}, {:?}]",
                experiment.start_time, experiment.stop_time
            )));
        }
        let mut model = Self::fresh_model(&self.table, &self.ctx, Some(&self.model))?;
        let (mut reals, mut integers, mut booleans) =
            (saved.reals.iter(), saved.integers.iter(), saved.booleans.iter());
        let missing = |v: &Variable| bad_state(format!("no value for '{}'", v.name));
        for v in self.table.variables().iter().filter(|v| is_saved(v)) {
            match v.var_type.kind() {
                ValueKind::Real => {
                    let &x = reals.next().ok_or_else(|| missing(v))?;
                    check_real(v, x)?;
                    model.set_real(v.vr, x)?;
                }
                ValueKind::Integer => {
                    let &x = integers.next().ok_or_else(|| missing(v))?;
                    self.check_integer(v, x)?;
                    model.set_integer(v.vr, x)?;
                }
                ValueKind::Boolean => {
                    let &x = booleans.next().ok_or_else(|| missing(v))?;
                    model.set_boolean(v.vr, x)?;
                }
            }
        }
        if reals.next().is_some() || integers.next().is_some() || booleans.next().is_some() {
            return Err(bad_state("more values than the FMU has parameters and inputs"));
        }
        let initialised = matches!(state, State::StepComplete | State::StepFailed | State::Terminated);
        match saved.model {
            Some(dynamic) if state != State::Instantiated && state != State::InitializationMode => {
                model.exit_initialization_mode(&experiment)?;
                model.restore(dynamic)?;
            }
            None if !initialised => {}
            Some(_) => return Err(bad_state(format!("a model state in state {state}"))),
            None => return Err(bad_state(format!("no model state in state {state}"))),
        }
        for v in self.table.variables() {
            if v.causality == Causality::Output && v.var_type.kind() == ValueKind::Real {
                let x = model.get_real(v.vr);
                if !x.is_finite() {
                    return Err(bad_state(format!("it gives '{}' = {x}", v.name)));
                }
            }
        }
        Ok(Restored {
            model,
            time,
            state,
            experiment,
        })
    }

    /// Checks that `bytes` is a complete, valid state of this FMU, without applying it.
    pub fn check_state_bytes(&self, bytes: &[u8]) -> Result<(), FmiError> {
        self.decode_state(bytes).map(|_| ()).map_err(FmiError::refused)
    }

    /// Restores a state written by [`Instance::save_state`]: all or nothing.
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), FmiError> {
        let r = self.decode_state(bytes).map_err(FmiError::refused)?;
        self.model = r.model;
        self.time = r.time;
        self.state = r.state;
        self.experiment = r.experiment;
        Ok(())
    }

    /// A new FMU state object holding `bytes`, owned by this instance until freed.
    pub fn new_state(&mut self, bytes: Vec<u8>) -> *mut FmuState {
        let mut boxed = Box::new(FmuState { bytes });
        let ptr: *mut FmuState = &mut *boxed;
        self.states.push(boxed);
        ptr
    }

    /// The state object behind `ptr`, if this instance made it and it was not freed; the
    /// pointer is compared, never dereferenced, before it is found.
    pub fn state_mut(&mut self, ptr: *const FmuState) -> Option<&mut FmuState> {
        self.states
            .iter_mut()
            .find(|s| std::ptr::eq(&***s, ptr))
            .map(|s| &mut **s)
    }

    /// Frees the state object behind `ptr`; false when this instance does not own it.
    pub fn free_state(&mut self, ptr: *const FmuState) -> bool {
        match self.states.iter().position(|s| std::ptr::eq(&**s, ptr)) {
            Some(i) => {
                self.states.swap_remove(i);
                true
            }
            None => false,
        }
    }

    /// Records an error: it goes to the logger, and the instance to Error (or Fatal).
    pub fn fail(&mut self, call: Call, e: &FmiError) -> fmi2Status {
        let status = e.status();
        match status {
            fmi2Status::Discard => self
                .logger
                .log(status, "logStatusWarning", &format!("{}: {e}", call.c_name())),
            _ => {
                self.logger.error(&format!("{}: {e}", call.c_name()));
                if self.state != State::Fatal && !matches!(e, FmiError::Refused(_)) {
                    self.state = State::Error;
                }
            }
        }
        status
    }

    pub fn guid(&self) -> &str {
        &self.guid
    }
}
