//! FMU states through the C ABI, against a model whose state has a buffer sized by a
//! parameter: a state is restored all or nothing, every damaged state is refused with the
//! instance left exactly as it was, and handles that are not live instances are refused.

use std::ffi::CString;
use std::ptr;

use fmi_export::abi;
use fmi_export::types::{fmi2Component, fmi2FMUstate, fmi2Status, FMI2_CO_SIMULATION, FMI2_FALSE, FMI2_TRUE};
use fmi_export::{DefaultExperiment, Experiment, FmuModel, InstantiateContext, Log, ModelError, ModelInfo, Variable};

/// A moving average over `length` samples of its input.
struct Average {
    length: i32,
    gain: f64,
    u: f64,
    buffer: Option<Vec<f64>>,
    k: u64,
}

impl FmuModel for Average {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "Average",
            model_identifier: "Average",
            description: "moving average",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 0.1,
            },
            needs_resources: false,
            enumerations: Vec::new(),
        }
    }
    fn variables() -> Vec<Variable> {
        vec![
            Variable::integer_parameter("length", 1, 4, "samples averaged").integer_range(Some(1), Some(64)),
            Variable::real_parameter("gain", 2, 1.0, "", "gain").real_range(Some(-10.0), Some(10.0)),
            Variable::real_input("u", 3, 0.0, "", "input"),
            Variable::real_output("y", 4, "", "gain times the mean of the last samples"),
        ]
    }
    fn new(_: &InstantiateContext) -> Result<Self, ModelError> {
        Ok(Average {
            length: 4,
            gain: 1.0,
            u: 0.0,
            buffer: None,
            k: 0,
        })
    }
    fn get_real(&self, vr: u32) -> f64 {
        match vr {
            2 => self.gain,
            3 => self.u,
            _ => self
                .buffer
                .as_ref()
                .map_or(0.0, |b| self.gain * b.iter().sum::<f64>() / b.len() as f64),
        }
    }
    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        match vr {
            2 => self.gain = v,
            _ => self.u = v,
        }
        Ok(())
    }
    fn get_integer(&self, _: u32) -> i32 {
        self.length
    }
    fn set_integer(&mut self, _: u32, v: i32) -> Result<(), ModelError> {
        self.length = v;
        Ok(())
    }
    fn exit_initialization_mode(&mut self, _: &Experiment) -> Result<(), ModelError> {
        self.buffer = Some(vec![0.0; self.length as usize]);
        self.k = 0;
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64, _: &dyn Log) -> Result<(), ModelError> {
        let b = self.buffer.as_mut().expect("initialised");
        let n = b.len() as u64;
        b[(self.k % n) as usize] = self.u;
        self.k += 1;
        Ok(())
    }
    const STATE_VERSION: u32 = 3;
    type Dynamic = (Vec<f64>, u64);
    fn dynamic(&self) -> Option<(Vec<f64>, u64)> {
        self.buffer.clone().map(|b| (b, self.k))
    }
    fn restore(&mut self, (buffer, k): (Vec<f64>, u64)) -> Result<(), ModelError> {
        if Some(buffer.len()) != self.buffer.as_ref().map(Vec::len) || buffer.iter().any(|x| !x.is_finite()) {
            return Err(ModelError::BadState(format!("a buffer of {} values", buffer.len())));
        }
        self.buffer = Some(buffer);
        self.k = k;
        Ok(())
    }
}

/// A second model type, for handles and states of another FMU.
struct Other;

impl FmuModel for Other {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "Other",
            model_name: "Other",
            ..Average::info()
        }
    }
    fn variables() -> Vec<Variable> {
        vec![Variable::real_input("u", 3, 0.0, "", "input")]
    }
    fn new(_: &InstantiateContext) -> Result<Self, ModelError> {
        Ok(Other)
    }
    fn get_real(&self, _: u32) -> f64 {
        0.0
    }
    fn set_real(&mut self, _: u32, _: f64) -> Result<(), ModelError> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self, _: &Experiment) -> Result<(), ModelError> {
        Ok(())
    }
    fn do_step(&mut self, _: f64, _: f64, _: &dyn Log) -> Result<(), ModelError> {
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

const H: f64 = 0.1;

/// An initialised instance of `M`, stepped `steps` times with input `u = k`.
fn running<M: FmuModel>(steps: usize) -> fmi2Component {
    let name = CString::new("t").unwrap();
    let guid = CString::new(fmi_export::variables::guid::<M>()).unwrap();
    // SAFETY: valid C strings; NULL callbacks and resources are accepted by the layer; the
    // instance is used by one thread until the test frees it.
    unsafe {
        let c = abi::instantiate::<M>(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            abi::setup_experiment::<M>(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            fmi2Status::OK
        );
        assert_eq!(abi::enter_initialization_mode::<M>(c), fmi2Status::OK);
        assert_eq!(abi::exit_initialization_mode::<M>(c), fmi2Status::OK);
        for k in 0..steps {
            step::<M>(c, k, k as f64);
        }
        c
    }
}

/// Sets `u`, steps from `k·H` and returns the status.
fn step<M: FmuModel>(c: fmi2Component, k: usize, u: f64) -> fmi2Status {
    // SAFETY: `c` is a live instance (callers' contract); the arrays hold one element.
    unsafe {
        abi::set_real::<M>(c, [3u32].as_ptr(), 1, [u].as_ptr());
        abi::do_step::<M>(c, k as f64 * H, H, FMI2_TRUE)
    }
}

fn output(c: fmi2Component) -> f64 {
    let mut y = [f64::NAN];
    // SAFETY: `c` is a live instance; one element in and out.
    assert_eq!(
        unsafe { abi::get_real::<Average>(c, [4u32].as_ptr(), 1, y.as_mut_ptr()) },
        fmi2Status::OK
    );
    y[0]
}

/// The serialized state of `c`.
fn serialized<M: FmuModel>(c: fmi2Component) -> Vec<u8> {
    // SAFETY: `c` is live; the state object is made and freed here; the buffer has `size` bytes.
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(abi::get_fmu_state::<M>(c, &mut s), fmi2Status::OK);
        let mut size = 0;
        assert_eq!(abi::serialized_fmu_state_size::<M>(c, s, &mut size), fmi2Status::OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            abi::serialize_fmu_state::<M>(c, s, bytes.as_mut_ptr() as *mut _, size),
            fmi2Status::OK
        );
        assert_eq!(abi::free_fmu_state::<M>(c, &mut s), fmi2Status::OK);
        bytes
    }
}

/// `fmi2DeSerializeFMUstate` then, if it was accepted, `fmi2SetFMUstate`.
fn restore(c: fmi2Component, bytes: &[u8]) -> fmi2Status {
    // SAFETY: `c` is live; `bytes` has its stated length; the state object is freed here.
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        let mut status = abi::deserialize_fmu_state::<Average>(c, bytes.as_ptr() as *const _, bytes.len(), &mut s);
        if status == fmi2Status::OK {
            status = abi::set_fmu_state::<Average>(c, s);
            abi::free_fmu_state::<Average>(c, &mut s);
        }
        status
    }
}

fn free<M: FmuModel>(c: fmi2Component) {
    // SAFETY: frees `c`; a handle that is not live is ignored by the layer.
    unsafe { abi::free_instance::<M>(c) }
}

/// The outputs of `c` over the next steps after sample `from`, consuming a clone of inputs.
fn continuation(c: fmi2Component, from: usize) -> Vec<u64> {
    (from..from + 10)
        .map(|k| {
            assert_eq!(step::<Average>(c, k, (k * k) as f64), fmi2Status::OK);
            output(c).to_bits()
        })
        .collect()
}

#[test]
fn a_restored_state_continues_bit_identically() {
    let a = running::<Average>(7);
    let bytes = serialized::<Average>(a);
    let b = running::<Average>(2);
    assert_eq!(restore(b, &bytes), fmi2Status::OK);
    assert_eq!(continuation(a, 7), continuation(b, 7));
    free::<Average>(a);
    free::<Average>(b);
}

#[test]
fn every_truncation_is_refused_and_changes_nothing() {
    let good = serialized::<Average>(running::<Average>(7));
    let victim = running::<Average>(7);
    for len in 0..good.len() {
        assert_eq!(restore(victim, &good[..len]), fmi2Status::Error, "length {len}");
    }
    let twin = running::<Average>(7);
    assert_eq!(continuation(victim, 7), continuation(twin, 7));
}

#[test]
fn every_flipped_byte_is_refused_or_gives_a_usable_instance() {
    let good = serialized::<Average>(running::<Average>(7));
    let header = 8 + 2 + u16::from_le_bytes([good[8], good[9]]) as usize + 4;
    let (mut refused, mut accepted) = (0, 0);
    for pos in 0..good.len() {
        for mask in [0x01u8, 0x80, 0xff] {
            let mut bad = good.clone();
            bad[pos] ^= mask;
            let victim = running::<Average>(7);
            match restore(victim, &bad) {
                fmi2Status::OK => {
                    assert!(
                        pos >= header,
                        "a flip in the header (byte {pos} ^ {mask:#x}) was accepted"
                    );
                    accepted += 1;
                    assert!(output(victim).is_finite(), "byte {pos} ^ {mask:#x}");
                }
                status => {
                    assert_eq!(status, fmi2Status::Error, "byte {pos} ^ {mask:#x}");
                    refused += 1;
                    // Refused: the instance is exactly as before, state included.
                    let twin = running::<Average>(7);
                    assert_eq!(continuation(victim, 7), continuation(twin, 7), "byte {pos} ^ {mask:#x}");
                    free::<Average>(twin);
                }
            }
            free::<Average>(victim);
        }
    }
    // Flips inside the f64 of an input or of the buffer make another valid state; the
    // header, the counts, the lengths and the parameter ranges refuse the rest.
    assert!(
        refused >= 3 * header && accepted > 0,
        "refused {refused}, accepted {accepted}"
    );
}

#[test]
fn a_state_with_a_parameter_out_of_range_is_refused() {
    let c = running::<Average>(3);
    let good = serialized::<Average>(c);
    // The Real values are the first f64 after the header's fixed fields: find `gain` = 1.0
    // and make it 100 (its declared max is 10).
    let one = 1.0f64.to_le_bytes();
    let at = good.windows(8).position(|w| w == one).expect("gain is in the state");
    let mut bad = good.clone();
    bad[at..at + 8].copy_from_slice(&100.0f64.to_le_bytes());
    assert_eq!(restore(c, &bad), fmi2Status::Error);
    assert_eq!(restore(c, &good), fmi2Status::OK);
    free::<Average>(c);
}

#[test]
fn a_state_of_another_fmu_or_version_is_refused() {
    let other = running::<Other>(1);
    let foreign = serialized::<Other>(other);
    let c = running::<Average>(3);
    assert_eq!(restore(c, &foreign), fmi2Status::Error);
    let mut newer = serialized::<Average>(c);
    let guid_len = u16::from_le_bytes([newer[8], newer[9]]) as usize;
    newer[10 + guid_len] = 4; // state version 4; this FMU reads 3
    assert_eq!(restore(c, &newer), fmi2Status::Error);
    free::<Average>(c);
    free::<Other>(other);
}

#[test]
fn handles_that_are_not_live_instances_are_refused() {
    let c = running::<Average>(1);
    let other = running::<Other>(1);
    let mut zeros = vec![0u64; 512];
    // SAFETY: the layer looks every handle up among its live instances before it reads it,
    // so a foreign, made-up or freed handle is never dereferenced.
    unsafe {
        assert_eq!(abi::do_step::<Average>(other, 0.1, H, FMI2_TRUE), fmi2Status::Error);
        let fake = zeros.as_mut_ptr() as fmi2Component;
        assert_eq!(abi::do_step::<Average>(fake, 0.0, H, FMI2_TRUE), fmi2Status::Error);
        abi::free_instance::<Average>(fake);
        // Outstanding states go with their instance.
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(abi::get_fmu_state::<Average>(c, &mut s), fmi2Status::OK);
        abi::free_instance::<Average>(c);
        abi::free_instance::<Average>(c);
        assert_eq!(abi::do_step::<Average>(c, 0.1, H, FMI2_TRUE), fmi2Status::Error);
        assert_eq!(abi::free_fmu_state::<Average>(c, &mut s), fmi2Status::Error);
    }
    assert_eq!(zeros.iter().sum::<u64>(), 0, "the fake handle was not written");
    free::<Other>(other);
}
