//! The C ABI: every function of the FMI 2.0 common and Co-Simulation API, generic over the
//! model. Each turns raw arguments into safe calls on [`Instance`], inside `catch_unwind`,
//! after the call-sequence check. The `export_fmu!` macro gives them their C names.
//!
//! # Safety
//! Every function here is `unsafe` because it trusts the FMI 2.0 calling contract: a
//! non-null `fmi2Component` is one this model's `fmi2Instantiate` returned and that was not
//! freed, arrays hold the stated number of elements, strings are NUL-terminated, and one
//! instance is not called from two threads at the same time.

use std::any::TypeId;
use std::collections::HashMap;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{PoisonError, RwLock};

use libc::size_t;

use crate::instance::{FmiError, FmuState, Instance};
use crate::logger::Logger;
use crate::model::{FmuModel, InstantiateContext};
use crate::resources::resource_path;
use crate::state::{Call, State};
use crate::types::*;

static TYPES_PLATFORM: &[u8] = b"default\0";
static VERSION: &[u8] = b"2.0\0";

/// Every live instance of this library: its address, its model type and its magic. A
/// handle is used only when it is found here, so a freed, foreign or made-up pointer is
/// refused without being read, and a second `fmi2FreeInstance` does nothing.
static LIVE: RwLock<Option<HashMap<usize, (TypeId, u64)>>> = RwLock::new(None);

fn register<M: FmuModel>(ptr: *mut Instance<M>, magic: u64) {
    let mut live = LIVE.write().unwrap_or_else(PoisonError::into_inner);
    live.get_or_insert_with(HashMap::new)
        .insert(ptr as usize, (TypeId::of::<M>(), magic));
}

/// Removes `c` from the live instances; false when it was not there.
fn unregister<M: FmuModel>(c: fmi2Component) -> bool {
    let mut live = LIVE.write().unwrap_or_else(PoisonError::into_inner);
    match live.as_mut().and_then(|l| l.get(&(c as usize)).copied()) {
        Some((ty, _)) if ty == TypeId::of::<M>() => {
            live.as_mut().map(|l| l.remove(&(c as usize)));
            true
        }
        _ => false,
    }
}

/// The instance behind `c` when it is a live instance of `M` whose magic is intact.
fn live_instance<M: FmuModel>(c: fmi2Component) -> Option<*mut Instance<M>> {
    let live = LIVE.read().unwrap_or_else(PoisonError::into_inner);
    let &(ty, magic) = live.as_ref()?.get(&(c as usize))?;
    if ty != TypeId::of::<M>() {
        return None;
    }
    let ptr = c as *mut Instance<M>;
    // SAFETY: `c` is a live `Box<Instance<M>>` (it is registered and of type M); `magic` is
    // its first field (`repr(C)`), read through the raw pointer before any reference exists.
    let found = unsafe { std::ptr::addr_of!((*ptr).magic).read() };
    (found == magic).then_some(ptr)
}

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
    let Some(ptr) = live_instance::<M>(c) else {
        return fmi2Status::Error;
    };
    // SAFETY: a live instance of `M` (checked above), not used from another thread at the
    // same time (module contract).
    let inst = unsafe { &mut *ptr };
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

/// How a C string argument reads in a message: its text (lossily, when it is not UTF-8) or
/// NULL.
///
/// # Safety
/// `s` is null or NUL-terminated.
unsafe fn describe(s: fmi2String) -> String {
    if s.is_null() {
        return "NULL".into();
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    let bytes = unsafe { CStr::from_ptr(s) }.to_bytes();
    format!("{:?}", String::from_utf8_lossy(bytes))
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
    // SAFETY: null or a valid struct (contract above); copied, so no borrow is kept.
    let functions = unsafe { functions.as_ref() }.copied();
    // SAFETY: null or NUL-terminated (module contract).
    let name_text = unsafe { describe(instance_name) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the strings are null or NUL-terminated (module contract).
        let (name, guid_text, location) = unsafe { (lossy(instance_name), describe(guid), lossy(resource_location)) };
        let logger = Logger::new(
            functions.as_ref(),
            name.as_deref().unwrap_or(""),
            logging_on != FMI2_FALSE,
        );
        let fail = |message: String| {
            logger.error(&format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        };
        let info = M::info();
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return fail(format!("instanceName must be a non-empty string but was {name_text}."));
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return fail(format!(
                "{} supports only fmi2CoSimulation (1) but fmuType was {fmu_type}.",
                info.model_identifier
            ));
        }
        let expected = crate::variables::guid::<M>();
        // SAFETY: null or NUL-terminated (module contract).
        if unsafe { string(guid) } != Some(expected.as_str()) {
            return fail(format!("Expected GUID {expected} but was {guid_text}."));
        }
        let resources = match resource_path(location.as_deref()) {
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
                location.as_deref().unwrap_or("NULL")
            ));
        }
        match Instance::<M>::new(logger, InstantiateContext { resources }) {
            Ok(inst) => {
                let magic = inst.magic;
                let ptr = Box::into_raw(Box::new(inst));
                register::<M>(ptr, magic);
                ptr as fmi2Component
            }
            Err(e) => {
                // The logger moved into the failed construction; report with a fresh one.
                let logger = Logger::new(functions.as_ref(), &name, true);
                logger.error(&format!("fmi2Instantiate: {e}"));
                std::ptr::null_mut()
            }
        }
    }));
    result.unwrap_or_else(|p| {
        let logger = Logger::new(functions.as_ref(), "", true);
        logger.log(
            fmi2Status::Fatal,
            "logStatusFatal",
            &format!("fmi2Instantiate of {name_text}: internal error: {}", panic_message(&*p)),
        );
        std::ptr::null_mut()
    })
}

/// A C string argument as text, lossily when it is not UTF-8; `None` for NULL.
///
/// # Safety
/// `s` is null or NUL-terminated.
unsafe fn lossy(s: fmi2String) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    Some(String::from_utf8_lossy(unsafe { CStr::from_ptr(s) }.to_bytes()).into_owned())
}

/// # Safety
/// Module contract.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    // Only a registered instance is freed, once: a second call, or a handle of another FMU,
    // finds nothing to free. The FMU states it still owns go with it.
    if !unregister::<M>(c) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` was a live `Box<Instance<M>>` and nobody else can reach it any more.
        unsafe {
            let inst = c as *mut Instance<M>;
            (*inst).magic = 0;
            drop(Box::from_raw(inst));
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

/// Stores `bytes` in `*state`: into the state object already there when this instance
/// owns it, else into a new one.
///
/// # Safety
/// `state` is null or points to a writable `fmi2FMUstate` slot.
unsafe fn store_state<M: FmuModel>(
    inst: &mut Instance<M>,
    state: *mut fmi2FMUstate,
    bytes: Vec<u8>,
) -> Result<(), FmiError> {
    if state.is_null() {
        return Err(FmiError::Argument("FMUstate is NULL.".into()));
    }
    // SAFETY: non-null slot (contract above); its value is only compared, not dereferenced.
    let existing = unsafe { *state } as *const FmuState;
    match inst.state_mut(existing) {
        Some(s) => s.bytes = bytes,
        // SAFETY: as above.
        None => unsafe { *state = inst.new_state(bytes) as fmi2FMUstate },
    }
    Ok(())
}

/// The bytes of the state object `state`, if this instance owns it.
fn state_bytes<M: FmuModel>(inst: &mut Instance<M>, state: fmi2FMUstate) -> Result<Vec<u8>, FmiError> {
    if state.is_null() {
        return Err(FmiError::Argument("FMUstate is NULL.".into()));
    }
    inst.state_mut(state as *const FmuState)
        .map(|s| s.bytes.clone())
        .ok_or_else(|| FmiError::Argument("FMUstate was not made by this instance or was freed.".into()))
}

/// # Safety
/// Module contract.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::GetFmuState, |inst| {
            let bytes = inst.save_state();
            store_state(inst, state, bytes).map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::SetFmuState, |inst| {
            let bytes = state_bytes(inst, state).map_err(FmiError::refused)?;
            inst.load_state(&bytes).map(|_| fmi2Status::OK)
        })
    }
}

/// # Safety
/// Module contract.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<M>(c, Call::FreeFmuState, |inst| {
            if state.is_null() || (*state).is_null() {
                return Ok(fmi2Status::OK);
            }
            if !inst.free_state(*state as *const FmuState) {
                return Err(FmiError::Argument(
                    "FMUstate was not made by this instance or was freed.".into(),
                ));
            }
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
        with_instance::<M>(c, Call::SerializedFmuStateSize, |inst| {
            let bytes = state_bytes(inst, state)?;
            let size = size
                .as_mut()
                .ok_or_else(|| FmiError::Argument("size is NULL.".into()))?;
            *size = bytes.len();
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
        with_instance::<M>(c, Call::SerializeFmuState, |inst| {
            let bytes = state_bytes(inst, state)?;
            if size < bytes.len() {
                return Err(FmiError::Argument(format!(
                    "Expected size >= {} but was {size}.",
                    bytes.len()
                )));
            }
            let out = slice_mut(out as *mut u8, bytes.len(), "serializedState")?;
            out.copy_from_slice(&bytes);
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
            // Nothing here changes the instance before it succeeds: every error is a refusal.
            let bytes = slice(bytes as *const u8, size, "serializedState").map_err(FmiError::refused)?;
            inst.check_state_bytes(bytes)?;
            store_state(inst, state, bytes.to_vec())
                .map(|_| fmi2Status::OK)
                .map_err(FmiError::refused)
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

/// `fmi2Terminated` asks whether the slave wants the simulation to end (FMI 2.0 §4.2.3):
/// these models never do.
pub fn boolean_status<M: FmuModel>(_: &Instance<M>, kind: fmi2StatusKind) -> Option<fmi2Boolean> {
    (kind == FMI2_TERMINATED).then_some(FMI2_FALSE)
}

pub fn no_status<M: FmuModel, T>(_: &Instance<M>, _: fmi2StatusKind) -> Option<T> {
    None
}
