//! The C ABI: every function of the FMI 2.0 common and Co-Simulation API, generic over the
//! model. Each turns raw arguments into safe calls on [`Instance`], inside `catch_unwind`,
//! after the call-sequence check. The `export_fmu!` macro gives them their C names.
//!
//! # Safety
//! Every function here is `unsafe` because it trusts the FMI 2.0 calling contract: a
//! non-null `fmi2Component` is one this model's `fmi2Instantiate` returned and that was not
//! freed, arrays hold the stated number of elements, strings are NUL-terminated, and one
//! instance is not called from two threads at the same time.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use libc::size_t;

use crate::instance::{FmiError, Instance, INSTANCE_MAGIC};
use crate::logger::Logger;
use crate::model::{FmuModel, InstantiateContext};
use crate::resources::resource_path;
use crate::state::{Call, State};
use crate::types::*;

static TYPES_PLATFORM: &[u8] = b"default\0";
static VERSION: &[u8] = b"2.0\0";

/// An `fmi2FMUstate`: the serialized state, owned by Rust.
struct FmuState {
    magic: u64,
    bytes: Vec<u8>,
}

const FMU_STATE_MAGIC: u64 = 0x464d_5553_5441_5445;

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance behind `c` after the state check, catching panics.
///
/// # Safety
/// `c` is null or a live instance of `M` (module contract).
unsafe fn with_instance<M: FmuModel>(
    c: fmi2Component,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> Result<fmi2Status, FmiError>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    // SAFETY: non-null `c` came from `instantiate::<M>` (a `Box<Instance<M>>`) and was not
    // freed (module contract); the magic check below refuses the most common misuse.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if inst.magic != INSTANCE_MAGIC {
        return fmi2Status::Error;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        inst.check_state(call)?;
        f(inst)
    }));
    match result {
        Ok(Ok(status)) => status,
        Ok(Err(e)) => inst.fail(call, &e),
        Err(p) => {
            inst.state = State::Fatal;
            inst.logger.log(
                fmi2Status::Fatal,
                "logStatusFatal",
                &format!("{}: internal error: {}", call.c_name(), panic_message(&*p)),
            );
            fmi2Status::Fatal
        }
    }
}

/// # Safety
/// `n == 0` or `p` points to `n` readable elements.
unsafe fn slice<'a, T>(p: *const T, n: size_t, what: &str) -> Result<&'a [T], FmiError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FmiError::Argument(format!("{what} is NULL but its length is {n}.")));
    }
    // SAFETY: non-null, and the caller guarantees `n` elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// `n == 0` or `p` points to `n` writable elements.
unsafe fn slice_mut<'a, T>(p: *mut T, n: size_t, what: &str) -> Result<&'a mut [T], FmiError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FmiError::Argument(format!("{what} is NULL but its length is {n}.")));
    }
    // SAFETY: non-null, and the caller guarantees `n` writable elements not aliased elsewhere.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// # Safety
/// `s` is null or NUL-terminated.
unsafe fn string<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

pub fn get_types_platform() -> fmi2String {
    TYPES_PLATFORM.as_ptr() as *const c_char
}

pub fn get_version() -> fmi2String {
    VERSION.as_ptr() as *const c_char
}

/// # Safety
/// Module contract; `functions` is null or points to a valid `fmi2CallbackFunctions` that
/// outlives the instance.
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or a valid struct (contract above); copied, so no borrow is kept.
        let functions = unsafe { functions.as_ref() }.copied();
        // SAFETY: the strings are null or NUL-terminated (module contract).
        let (name, guid, location) = unsafe { (string(instance_name), string(guid), string(resource_location)) };
        let logger = Logger::new(functions.as_ref(), name.unwrap_or(""), logging_on != FMI2_FALSE);
        let fail = |message: String| {
            logger.error(&format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        };
        let info = M::info();
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail("instanceName must be a non-empty string.".into());
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return fail(format!(
                "{} supports only fmi2CoSimulation (1) but fmuType was {fmu_type}.",
                info.model_identifier
            ));
        }
        let expected = crate::variables::guid::<M>();
        if guid != Some(expected.as_str()) {
            return fail(format!("Expected GUID {expected} but was {}.", guid.unwrap_or("NULL")));
        }
        let resources = match resource_path(location) {
            Ok(p) => p,
            Err(e) if info.needs_resources => return fail(e),
            Err(e) => {
                logger.log(
                    fmi2Status::Warning,
                    "logStatusWarning",
                    &format!("fmi2Instantiate: {e} (ignored: no resources needed)"),
                );
                None
            }
        };
        if info.needs_resources && !resources.as_ref().is_some_and(|p| p.is_dir()) {
            return fail(format!(
                "{} needs its resources folder, but the resource location {:?} is not a folder.",
                info.model_identifier,
                location.unwrap_or("NULL")
            ));
        }
        match Instance::<M>::new(logger, InstantiateContext { resources }) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
            Err(e) => {
                // The logger moved into the failed construction; report with a fresh one.
                let logger = Logger::new(functions.as_ref(), name, true);
                logger.error(&format!("fmi2Instantiate: {e}"));
                std::ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Module contract.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is a live `Box<Instance<M>>` (module contract); the magic guards
        // against a double free, and is cleared before the box is dropped.
        unsafe {
            let inst = c as *mut Instance<M>;
            if (*inst).magic == INSTANCE_MAGIC {
                (*inst).magic = 0;
                drop(Box::from_raw(inst));
            }
        }
    }));
}

/// # Safety
/// Module contract.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SetDebugLogging, |inst| {
            let cats = slice(categories, n, "categories")?;
            let cats: Vec<String> = cats.iter().map(|&s| string(s).unwrap_or("").to_string()).collect();
            inst.logger
                .set_debug_logging(logging_on != FMI2_FALSE, &cats)
                .map_err(|bad| FmiError::Argument(format!("Unknown log category '{bad}'.")))?;
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SetupExperiment, |inst| {
            let tol = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
            let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
            inst.setup_experiment(tol, start_time, stop)?;
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn enter_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::EnterInitializationMode, |inst| {
            inst.enter_initialization_mode();
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::ExitInitializationMode, |inst| {
            inst.exit_initialization_mode().map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn terminate<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Terminate, |inst| {
            inst.terminate();
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn reset<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { with_instance::<M>(c, Call::Reset, |inst| inst.reset().map(|_| fmi2Status::OK)) }
}

/// # Safety
/// Module contract.
pub unsafe fn get_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Get, |inst| {
            inst.get_real(slice(vr, n, "vr")?, slice_mut(value, n, "value")?)
                .map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn get_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Get, |inst| {
            inst.get_integer(slice(vr, n, "vr")?, slice_mut(value, n, "value")?)
                .map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Get, |inst| {
            let vrs = slice(vr, n, "vr")?;
            let out = slice_mut(value, n, "value")?;
            // One at a time into the C array: no allocation on this per-step path.
            for (&r, o) in vrs.iter().zip(out.iter_mut()) {
                let mut b = [false];
                inst.get_boolean(&[r], &mut b)?;
                *o = if b[0] { FMI2_TRUE } else { FMI2_FALSE };
            }
            Ok(fmi2Status::OK)
        })
    }
}

/// No model here has String variables, so every reference is unknown.
///
/// # Safety
/// Module contract.
pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    _value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Get, |_| match slice(vr, n, "vr")?.first() {
            Some(&vr) => Err(FmiError::UnknownReference { vr, kind: "String" }),
            None => Ok(fmi2Status::OK),
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Set, |inst| {
            inst.set_real(slice(vr, n, "vr")?, slice(value, n, "value")?)
                .map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Set, |inst| {
            inst.set_integer(slice(vr, n, "vr")?, slice(value, n, "value")?)
                .map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Set, |inst| {
            let values: Vec<bool> = slice(value, n, "value")?.iter().map(|&b| b != FMI2_FALSE).collect();
            inst.set_boolean(slice(vr, n, "vr")?, &values).map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: size_t,
    _value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::Set, |_| match slice(vr, n, "vr")?.first() {
            Some(&vr) => Err(FmiError::UnknownReference { vr, kind: "String" }),
            None => Ok(fmi2Status::OK),
        })
    }
}

/// Stores `bytes` in `*state`, reusing an existing state object when there is one.
///
/// # Safety
/// `state` is non-null and `*state` is null or an `FmuState` made here.
unsafe fn store_state(state: *mut fmi2FMUstate, bytes: Vec<u8>) -> Result<(), FmiError> {
    if state.is_null() {
        return Err(FmiError::Argument("FMUstate is NULL.".into()));
    }
    // SAFETY: `state` is non-null and points to an `fmi2FMUstate` slot (contract above).
    unsafe {
        let existing = (*state) as *mut FmuState;
        if !existing.is_null() && (*existing).magic == FMU_STATE_MAGIC {
            (*existing).bytes = bytes;
        } else {
            *state = Box::into_raw(Box::new(FmuState {
                magic: FMU_STATE_MAGIC,
                bytes,
            })) as fmi2FMUstate;
        }
    }
    Ok(())
}

/// # Safety
/// `state` is null or an `FmuState` made here and not freed.
unsafe fn state_ref<'a>(state: fmi2FMUstate) -> Result<&'a FmuState, FmiError> {
    // SAFETY: null or a live `FmuState` (contract above).
    match unsafe { (state as *const FmuState).as_ref() } {
        Some(s) if s.magic == FMU_STATE_MAGIC => Ok(s),
        Some(_) => Err(FmiError::Argument(
            "FMUstate was not made by this FMU or was freed.".into(),
        )),
        None => Err(FmiError::Argument("FMUstate is NULL.".into())),
    }
}

/// # Safety
/// Module contract.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::GetFmuState, |inst| {
            store_state(state, inst.save_state()).map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SetFmuState, |inst| {
            let s = state_ref(state)?;
            inst.load_state(&s.bytes).map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::FreeFmuState, |_| {
            if state.is_null() || (*state).is_null() {
                return Ok(fmi2Status::OK);
            }
            state_ref(*state)?;
            let boxed = Box::from_raw(*state as *mut FmuState);
            drop(boxed);
            *state = std::ptr::null_mut();
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SerializedFmuStateSize, |_| {
            let s = state_ref(state)?;
            let size = size
                .as_mut()
                .ok_or_else(|| FmiError::Argument("size is NULL.".into()))?;
            *size = s.bytes.len();
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SerializeFmuState, |_| {
            let s = state_ref(state)?;
            if size < s.bytes.len() {
                return Err(FmiError::Argument(format!(
                    "Expected size >= {} but was {size}.",
                    s.bytes.len()
                )));
            }
            let out = slice_mut(out as *mut u8, s.bytes.len(), "serializedState")?;
            out.copy_from_slice(&s.bytes);
            Ok(fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: size_t,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::DeSerializeFmuState, |inst| {
            let bytes = slice(bytes as *const u8, size, "serializedState")?;
            inst.check_state_bytes(bytes)?;
            store_state(state, bytes.to_vec()).map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn get_directional_derivative<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::GetDirectionalDerivative, |_| {
            Err(FmiError::Unsupported("fmi2GetDirectionalDerivative"))
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_real_input_derivatives<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SetRealInputDerivatives, |_| {
            Err(FmiError::Unsupported(
                "fmi2SetRealInputDerivatives (canInterpolateInputs is false)",
            ))
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn get_real_output_derivatives<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::GetRealOutputDerivatives, |_| {
            Err(FmiError::Unsupported(
                "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)",
            ))
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { with_instance::<M>(c, Call::DoStep, |inst| inst.do_step(t, h).map(|_| fmi2Status::OK)) }
}

/// # Safety
/// Module contract.
pub unsafe fn cancel_step<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { with_instance::<M>(c, Call::CancelStep, |_| Ok(fmi2Status::OK)) }
}

/// The status queries: only `fmi2LastSuccessfulTime` and `fmi2Terminated` exist here,
/// since steps never run asynchronously; the rest answer `fmi2Discard`.
///
/// # Safety
/// Module contract.
pub unsafe fn get_status<M: FmuModel, T>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    out: *mut T,
    answer: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::GetStatus, |inst| {
            let out = out
                .as_mut()
                .ok_or_else(|| FmiError::Argument("value is NULL.".into()))?;
            match answer(inst, kind) {
                Some(v) => {
                    *out = v;
                    Ok(fmi2Status::OK)
                }
                None => Err(FmiError::Discard(format!(
                    "Status kind {kind} is not available for this query (no asynchronous steps)."
                ))),
            }
        })
    }
}

pub fn real_status<M: FmuModel>(inst: &Instance<M>, kind: fmi2StatusKind) -> Option<fmi2Real> {
    (kind == FMI2_LAST_SUCCESSFUL_TIME).then(|| inst.time())
}

pub fn boolean_status<M: FmuModel>(inst: &Instance<M>, kind: fmi2StatusKind) -> Option<fmi2Boolean> {
    (kind == FMI2_TERMINATED).then(|| if inst.is_terminated() { FMI2_TRUE } else { FMI2_FALSE })
}

pub fn no_status<M: FmuModel, T>(_: &Instance<M>, _: fmi2StatusKind) -> Option<T> {
    None
}
