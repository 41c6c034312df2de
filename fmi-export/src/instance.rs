//! One FMU instance: the model, its place in the state machine, its clock and its logger.
//! Everything here is safe Rust; `abi` turns C arguments into these calls.

use std::fmt;

use crate::logger::Logger;
use crate::model::{
    Causality, Experiment, FmuModel, InstantiateContext, ModelError, ValueKind, VarType, Variability, Variable, TIME_VR,
};
use crate::snapshot::{SnapshotReader, SnapshotWriter};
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
        }
    }
}

/// Marks live instances, so that an obviously foreign or freed pointer is refused.
pub const INSTANCE_MAGIC: u64 = 0x464d_4932_4353_0001;
const STATE_MAGIC: &[u8; 8] = b"FDIFMUS1";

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
}

impl<M: FmuModel> Instance<M> {
    /// Builds the model and applies every start value of the table.
    pub fn new(logger: Logger, ctx: InstantiateContext) -> Result<Self, FmiError> {
        let table = variables::Table::of::<M>();
        let model = Self::fresh_model(&table, &ctx, None)?;
        Ok(Instance {
            magic: INSTANCE_MAGIC,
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

    pub fn is_terminated(&self) -> bool {
        self.state == State::Terminated
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmiError> {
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
        self.experiment = Experiment {
            start_time,
            stop_time,
            tolerance,
        };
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
            if v.causality == Causality::Parameter && !x.is_finite() {
                return Err(FmiError::OutOfRange {
                    name: v.name.clone(),
                    value: x.to_string(),
                    bound: "a parameter must be finite".into(),
                });
            }
            if let VarType::Real { min, max, .. } = v.var_type {
                if let Some(lo) = min.filter(|&lo| x < lo) {
                    return Err(FmiError::OutOfRange {
                        name: v.name.clone(),
                        value: x.to_string(),
                        bound: format!("min = {lo}"),
                    });
                }
                if let Some(hi) = max.filter(|&hi| x > hi) {
                    return Err(FmiError::OutOfRange {
                        name: v.name.clone(),
                        value: x.to_string(),
                        bound: format!("max = {hi}"),
                    });
                }
            }
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.model.set_real(vr, x)?;
        }
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.lookup(vr, ValueKind::Integer)?;
            self.check_settable(v)?;
            match &v.var_type {
                VarType::Integer { min, max, .. } if min.is_some_and(|lo| x < lo) || max.is_some_and(|hi| x > hi) => {
                    let bounds: Vec<String> = [min.map(|m| format!("min = {m}")), max.map(|m| format!("max = {m}"))]
                        .into_iter()
                        .flatten()
                        .collect();
                    return Err(FmiError::OutOfRange {
                        name: v.name.clone(),
                        value: x.to_string(),
                        bound: bounds.join(", "),
                    });
                }
                VarType::Enumeration { type_name, .. } => {
                    let items = self.table.enumeration(type_name);
                    if !items.iter().any(|&(_, value, _)| value == x) {
                        let names: Vec<String> = items.iter().map(|(n, value, _)| format!("{value}={n}")).collect();
                        return Err(FmiError::OutOfRange {
                            name: v.name.clone(),
                            value: x.to_string(),
                            bound: format!("expected one of {}", names.join(", ")),
                        });
                    }
                }
                _ => {}
            }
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
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return Err(FmiError::Argument(format!(
                "Expected currentCommunicationPoint = {} but was {t}.",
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

    /// The complete state as bytes: a header naming the FMU, the layer's fields, the model's.
    pub fn save_state(&self) -> Vec<u8> {
        let mut w = SnapshotWriter::new();
        w.raw(STATE_MAGIC);
        w.bytes(self.guid.as_bytes());
        w.f64(self.time);
        w.i32(self.state as i32);
        w.f64(self.experiment.start_time);
        w.bool(self.experiment.stop_time.is_some());
        w.f64(self.experiment.stop_time.unwrap_or(0.0));
        w.bool(self.experiment.tolerance.is_some());
        w.f64(self.experiment.tolerance.unwrap_or(0.0));
        self.model.save(&mut w);
        w.into_bytes()
    }

    /// Checks that `bytes` is a state of this FMU (magic and GUID), without applying it.
    pub fn check_state_bytes(&self, bytes: &[u8]) -> Result<(), FmiError> {
        self.read_header(&mut SnapshotReader::new(bytes))
    }

    fn read_header(&self, r: &mut SnapshotReader<'_>) -> Result<(), FmiError> {
        if r.raw(STATE_MAGIC.len()).ok() != Some(&STATE_MAGIC[..]) {
            return Err(FmiError::Argument(
                "The FMU state was not written by this FMU (bad header).".into(),
            ));
        }
        let guid = r.bytes()?;
        if guid != self.guid.as_bytes() {
            return Err(FmiError::Argument(format!(
                "The FMU state belongs to GUID {} but this FMU is {}.",
                String::from_utf8_lossy(guid),
                self.guid
            )));
        }
        Ok(())
    }

    /// Restores a state written by [`Instance::save_state`].
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), FmiError> {
        let mut r = SnapshotReader::new(bytes);
        self.read_header(&mut r)?;
        let time = r.f64()?;
        let state = match r.i32()? {
            0 => State::Instantiated,
            1 => State::InitializationMode,
            2 => State::StepComplete,
            3 => State::StepFailed,
            4 => State::Terminated,
            5 => State::Error,
            s => return Err(ModelError::BadState(format!("unknown instance state {s}")).into()),
        };
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let has_tol = r.bool()?;
        let tol = r.f64()?;
        self.model.load(&mut r).inspect_err(|_| self.state = State::Error)?;
        if r.remaining() != 0 {
            self.state = State::Error;
            return Err(ModelError::BadState(format!("{} bytes left over", r.remaining())).into());
        }
        self.time = time;
        self.state = state;
        self.experiment = Experiment {
            start_time,
            stop_time: has_stop.then_some(stop),
            tolerance: has_tol.then_some(tol),
        };
        Ok(())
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
                if self.state != State::Fatal {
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
