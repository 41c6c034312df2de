//! The C ABI driven directly, with a model that misbehaves on purpose: a panic inside the
//! model must come back as `fmi2Fatal`, never unwind into the importer, and leave the
//! instance usable only for `fmi2FreeInstance`.

use std::ffi::CString;
use std::ptr;

use fmi_export::abi;
use fmi_export::types::{fmi2Status, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_TRUE};
use fmi_export::{DefaultExperiment, Experiment, FmuModel, InstantiateContext, Log, ModelError, ModelInfo, Variable};

struct Fragile {
    x: f64,
}

impl FmuModel for Fragile {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "Fragile",
            model_identifier: "Fragile",
            description: "panics when x is negative",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
            },
            needs_resources: false,
            enumerations: Vec::new(),
        }
    }
    fn variables() -> Vec<Variable> {
        vec![Variable::real_input("x", 1, 0.0, "", "input")]
    }
    fn new(_: &InstantiateContext) -> Result<Self, ModelError> {
        Ok(Fragile { x: 0.0 })
    }
    fn get_real(&self, _: u32) -> f64 {
        self.x
    }
    fn set_real(&mut self, _: u32, v: f64) -> Result<(), ModelError> {
        self.x = v;
        Ok(())
    }
    fn exit_initialization_mode(&mut self, _: &Experiment) -> Result<(), ModelError> {
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64, _: &dyn Log) -> Result<(), ModelError> {
        assert!(self.x >= 0.0, "x must not be negative");
        Ok(())
    }
    const STATE_VERSION: u32 = 1;
    type Dynamic = ();
    fn dynamic(&self) -> Option<()> {
        Some(())
    }
    fn restore(&mut self, _: ()) -> Result<(), ModelError> {
        Ok(())
    }
}

/// The instance name and GUID as C strings.
fn names() -> (CString, CString) {
    (
        CString::new("fragile").unwrap(),
        CString::new(fmi_export::variables::guid::<Fragile>()).unwrap(),
    )
}

/// `fmi2Instantiate` for Co-Simulation without callbacks or resources.
///
/// # Safety
/// The returned component must be freed once and not used afterwards.
unsafe fn instantiate(name: &CString, guid: &CString) -> fmi_export::types::fmi2Component {
    // SAFETY: both strings are NUL-terminated and outlive the call; NULL callbacks and
    // resource location are accepted by the layer.
    unsafe {
        abi::instantiate::<Fragile>(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        )
    }
}

#[test]
fn a_panic_in_the_model_becomes_fatal_and_only_free_remains() {
    let (name, guid) = names();
    // SAFETY: valid C strings, no callbacks (NULL is accepted: nothing is logged), and the
    // component is used only until fmi2FreeInstance below.
    unsafe {
        let c = instantiate(&name, &guid);
        assert!(!c.is_null());
        assert_eq!(
            abi::setup_experiment::<Fragile>(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            fmi2Status::OK
        );
        assert_eq!(abi::enter_initialization_mode::<Fragile>(c), fmi2Status::OK);
        assert_eq!(abi::exit_initialization_mode::<Fragile>(c), fmi2Status::OK);
        assert_eq!(abi::do_step::<Fragile>(c, 0.0, 0.1, FMI2_TRUE), fmi2Status::OK);
        let vr = [1u32];
        assert_eq!(
            abi::set_real::<Fragile>(c, vr.as_ptr(), 1, [-1.0].as_ptr()),
            fmi2Status::OK
        );
        assert_eq!(abi::do_step::<Fragile>(c, 0.1, 0.1, FMI2_TRUE), fmi2Status::Fatal);
        let mut out = [0.0];
        assert_eq!(
            abi::get_real::<Fragile>(c, vr.as_ptr(), 1, out.as_mut_ptr()),
            fmi2Status::Error
        );
        assert_eq!(abi::reset::<Fragile>(c), fmi2Status::Error);
        abi::free_instance::<Fragile>(c);
    }
}

#[test]
fn null_pointers_are_refused_not_dereferenced() {
    let (name, guid) = names();
    // SAFETY: as above; the NULL arrays are what is under test and must not be read.
    unsafe {
        assert_eq!(
            abi::do_step::<Fragile>(ptr::null_mut(), 0.0, 0.1, FMI2_TRUE),
            fmi2Status::Error
        );
        abi::free_instance::<Fragile>(ptr::null_mut());
        assert!(abi::instantiate::<Fragile>(
            ptr::null(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0
        )
        .is_null());
        let c = instantiate(&name, &guid);
        abi::enter_initialization_mode::<Fragile>(c);
        assert_eq!(
            abi::get_real::<Fragile>(c, ptr::null(), 1, ptr::null_mut()),
            fmi2Status::Error
        );
        assert_eq!(abi::get_fmu_state::<Fragile>(c, ptr::null_mut()), fmi2Status::Error);
        abi::free_instance::<Fragile>(c);
    }
}
