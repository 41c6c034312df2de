"""The FMI 2.0 interface through fmpy's FMU2Slave: misuse, the call sequence, state
snapshots, feedthrough, time, logging and many instances at once."""

import ctypes
import os
import shutil
import subprocess
import sys
import threading

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error, fmi2LastSuccessfulTime, fmi2Terminated

from conftest import NAMES


def errors(r):
    return [m for status, _, m in r.messages if status >= fmi2Error]


@pytest.mark.parametrize("name", NAMES)
def test_wrong_guid_gives_null_and_a_message(raw, name):
    r = raw(name, guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        r.instantiate()
    assert any("Expected GUID" in m and "00000000-0000" in m for m in errors(r)), r.messages


def test_types_platform_and_version(raw):
    r = raw("FdiMitigation")
    assert r.slave.getTypesPlatform() == "default"
    assert r.slave.getVersion() == "2.0"


@pytest.mark.parametrize("name", NAMES)
def test_do_step_before_initialisation_is_a_call_sequence_error(raw, name):
    r = raw(name).instantiate()
    with pytest.raises(FMICallException) as e:
        r.slave.doStep(0.0, 0.05)
    assert e.value.status == fmi2Error
    assert any("fmi2DoStep must not be called in state Instantiated" in m for m in errors(r)), r.messages


def test_unknown_value_reference_is_named(raw):
    r = raw("FdiMitigation").instantiate().initialize()
    with pytest.raises(FMICallException):
        r.slave.getReal([4242])
    assert any("Unknown value reference 4242" in m for m in errors(r)), r.messages


def test_setting_an_output_is_refused(raw):
    r = raw("FdiMitigation").instantiate().initialize()
    with pytest.raises(FMICallException):
        r.slave.setReal([r.vr["y_corrected"]], [1.0])
    assert any("'y_corrected'" in m and "output" in m for m in errors(r)), r.messages


@pytest.mark.parametrize("name, variable", [("FdiMitigation", "sample_period"), ("RobotFormation", "sample_period"), ("AttackSource", "sample_period")])
@pytest.mark.parametrize("value", [0.0, -0.05, float("nan")])
def test_bad_sample_period_is_an_error_with_a_message(raw, name, variable, value):
    r = raw(name).instantiate()
    r.slave.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        r.slave.setReal([r.vr[variable]], [value])
    text = "\n".join(errors(r))
    assert "sample_period" in text and ("min = 0.000001" in text or "must be finite" in text), text


# Real parameters with a range of their own: (name, values outside it, its default, a value
# in it). `pace_floor`'s 2 /s is the floor before it was a parameter.
RANGED = [
    ("gain_band", [-0.01, 0.6, float("nan")], 0.005, 0.02),
    ("pace_floor", [-0.5, float("nan"), float("inf")], 3.0, 2.0),
]


def initialised_with(raw, name, value=None):
    """A fresh FdiMitigation in initialisation mode, `name` set to `value` first if given."""
    r = raw("FdiMitigation").instantiate()
    r.slave.setupExperiment(startTime=0.0)
    if value is not None:
        r.slave.setReal([r.vr[name]], [value])
    r.slave.enterInitializationMode()
    return r


@pytest.mark.parametrize("name, value", [(n, v) for n, bad, _, _ in RANGED for v in bad])
def test_a_parameter_outside_its_range_is_an_error_with_a_message(raw, name, value):
    r = raw("FdiMitigation").instantiate()
    r.slave.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        r.slave.setReal([r.vr[name]], [value])
    assert any(name in m for m in errors(r)), r.messages


@pytest.mark.parametrize("name, default, good", [(n, d, g) for n, _, d, g in RANGED])
def test_a_parameter_in_its_range_is_taken_and_read_back(raw, name, default, good):
    # Fresh instances: an error ends an instance, and a parameter is fixed once initialised.
    r = initialised_with(raw, name)
    assert r.slave.getReal([r.vr[name]]) == [default]
    r = initialised_with(raw, name, good)
    assert r.slave.getReal([r.vr[name]]) == [good]


def test_nan_parameter_is_an_error(raw):
    r = raw("FdiMitigation").instantiate()
    with pytest.raises(FMICallException):
        r.slave.setReal([r.vr["cusum_threshold"]], [float("nan")])
    assert any("cusum_threshold" in m and "finite" in m for m in errors(r))


def test_fixed_parameter_cannot_change_after_initialisation(raw):
    r = raw("FdiMitigation").instantiate().initialize()
    with pytest.raises(FMICallException):
        r.slave.setReal([r.vr["sample_period"]], [0.1])
    assert any("fixed parameter" in m for m in errors(r))


def test_unknown_enumeration_value_lists_the_kinds(raw):
    r = raw("AttackSource").instantiate()
    with pytest.raises(FMICallException):
        r.slave.setInteger([r.vr["kind"]], [42])
    assert any("3=chirp" in m for m in errors(r)), r.messages


def test_communication_point_mismatch_gives_expected_and_actual(raw):
    r = raw("AttackSource").instantiate().initialize()
    r.slave.doStep(0.0, 0.05)
    with pytest.raises(FMICallException):
        r.slave.doStep(0.2, 0.05)
    assert any("Expected currentCommunicationPoint = 0.05 (within " in m and "but was 0.2" in m for m in errors(r)), r.messages


@pytest.mark.parametrize("h", [0.0, -0.05])
def test_non_positive_step_is_rejected(raw, h):
    r = raw("FdiMitigation").instantiate().initialize()
    with pytest.raises(FMICallException):
        r.slave.doStep(0.0, h)
    assert any("Expected communicationStepSize > 0" in m for m in errors(r))


def test_stop_time_is_honoured_only_when_defined(raw):
    r = raw("AttackSource").instantiate().initialize(stop=0.1)
    r.slave.doStep(0.0, 0.1)
    with pytest.raises(FMICallException):
        r.slave.doStep(0.1, 0.05)
    assert any("past stopTime = 0.1" in m for m in errors(r))
    # stopTimeDefined = false: the value is ignored.
    r2 = raw("AttackSource").instantiate()
    r2.slave.fmi2SetupExperiment(r2.slave.component, 0, 0.0, 0.0, 0, 0.1)
    r2.slave.enterInitializationMode()
    r2.slave.exitInitializationMode()
    r2.slave.doStep(0.0, 1.0)


def test_time_is_readable_and_status_queries_answer(raw):
    r = raw("RobotFormation").instantiate().initialize(start=2.0)
    assert r.slave.getReal([0]) == [2.0]
    r.slave.doStep(2.0, 0.25)
    assert r.slave.getReal([0]) == [2.25]
    assert r.slave.getRealStatus(fmi2LastSuccessfulTime) == 2.25
    assert r.slave.getBooleanStatus(fmi2Terminated) is False


def test_feedthrough_without_do_step(raw):
    r = raw("AttackSource").instantiate().initialize(parameters={"kind": 1, "amplitude": 0.5, "t_start": 0.0})
    r.slave.setReal([r.vr["y"]], [2.0])
    assert r.slave.getReal([r.vr["y_attacked"]]) == [2.5]
    r.slave.setReal([r.vr["y"]], [3.0])
    assert r.slave.getReal([r.vr["y_attacked"]]) == [3.5]
    m = raw("FdiMitigation").instantiate().initialize()
    m.slave.setReal([m.vr["y_measured"]], [1.25])
    assert m.slave.getReal([m.vr["y_corrected"]]) == [1.25]


def test_nan_measurement_raises_the_alarm_and_no_nan_comes_out(raw):
    m = raw("FdiMitigation").instantiate().initialize()
    y, yc, al = m.vr["y_measured"], m.vr["y_corrected"], m.vr["alarm"]
    for k in range(60):
        m.slave.setReal([y], [0.1 * k])
        m.slave.doStep(0.05 * k, 0.05)
    for bad in (float("nan"), float("inf"), -float("inf")):
        m.slave.setReal([y], [bad])
        out = m.slave.getReal([yc])[0]
        assert np.isfinite(out) and abs(out - 6.0) < 0.05
        assert m.slave.getBoolean([al]) == [True]


def drive(slave, vr_in, values, t0=0.0, h=0.05):
    for k, v in enumerate(values):
        slave.setReal([vr_in], [v])
        slave.doStep(t0 + k * h, h)


@pytest.mark.parametrize("serialize", [False, True])
# least_squares, learned_stack; the stack's state taken before its first image (10
# samples), between two images (100) and while an image's classification is under way
# (its first of three parts ran at sample 102: images complete at 18, 24, ... 102)
@pytest.mark.parametrize("forecaster,taken", [(0, 100), (1, 10), (1, 100), (1, 102)])
def test_fmu_state_round_trip_is_exact(raw, serialize, forecaster, taken):
    m = raw("FdiMitigation").instantiate().initialize(parameters={"forecaster": forecaster})
    y, yc, level = m.vr["y_measured"], m.vr["y_corrected"], m.vr["complexity_level"]
    rng = np.random.default_rng(0)
    signal = np.cumsum(rng.standard_normal(200)) * 0.05
    signal[150:170] += 3.0  # an attack inside the compared stretch
    drive(m.slave, y, signal[:taken])
    state = m.slave.getFMUstate()
    if serialize:
        blob = m.slave.serializeFMUstate(state)
        m.slave.freeFMUstate(state)
        state = m.slave.deSerializeFMUstate(blob)

    def rest():
        out = []
        for k, v in enumerate(signal[taken:], start=taken):
            m.slave.setReal([y], [v])
            out.append((m.slave.getReal([yc])[0], m.slave.getInteger([level])[0]))
            m.slave.doStep(k * 0.05, 0.05)
        return out

    first = rest()
    m.slave.setFMUstate(state)
    assert m.slave.getReal([0]) == [pytest.approx(taken * 0.05)]
    second = rest()
    assert first == second
    # The stack has classified by the end of the compared stretch.
    assert (first[-1][1] != 0) == (forecaster == 1)
    m.slave.freeFMUstate(state)


def test_state_of_another_fmu_is_refused(raw):
    a = raw("AttackSource").instantiate().initialize()
    m = raw("FdiMitigation").instantiate().initialize()
    blob = a.slave.serializeFMUstate(a.slave.getFMUstate())
    with pytest.raises(FMICallException):
        m.slave.deSerializeFMUstate(blob)
    assert any("GUID" in msg or "header" in msg for msg in errors(m))


def test_reset_returns_to_the_start_values(raw):
    m = raw("FdiMitigation").instantiate().initialize(parameters={"ar_order": 3})
    drive(m.slave, m.vr["y_measured"], [0.0, 1.0, 2.0])
    m.slave.reset()
    m.initialize()
    assert m.slave.getInteger([m.vr["ar_order"]]) == [2]
    assert m.slave.getReal([0]) == [0.0]


def test_event_messages_go_through_the_logger(raw):
    m = raw("FdiMitigation").instantiate(logging_on=True).initialize()
    signal = [0.01 * k for k in range(80)]
    signal[60] += 5.0
    drive(m.slave, m.vr["y_measured"], signal)
    assert any(cat == "logEvents" and "Alarm raised at t = 3" in msg for _, cat, msg in m.messages), m.messages


@pytest.mark.parametrize("connected", [False, True])
def test_a_connected_reference_takes_the_relative_settings_and_says_so_once(raw, connected):
    """Through the logger, once, as an event (not a warning): from the first non-zero
    y_reference on, the difference is mitigated on relative_rate_limit and
    relative_pass_wideband."""
    m = raw("FdiMitigation").instantiate(logging_on=True).initialize(parameters={"relative_rate_limit": 3.5})
    for k in range(40):
        own = 0.7 * 0.05 * k if connected else 0.0
        m.slave.setReal([m.vr["y_reference"], m.vr["y_measured"]], [own, 1.5 + 0.7 * 0.05 * k])
        m.slave.doStep(k * 0.05, 0.05)
    said = [(cat, msg) for _, cat, msg in m.messages if "y_reference is connected" in msg]
    assert len(said) == (1 if connected else 0), m.messages
    if connected:
        # The first sample's reference is 0: connected from the second on.
        assert said[0][0] == "logEvents" and "t = 0.05" in said[0][1], said
        assert "relative_rate_limit 3.5 and relative_pass_wideband true" in said[0][1], said


def test_unknown_log_category_is_an_error(raw):
    m = raw("FdiMitigation").instantiate()
    with pytest.raises(FMICallException):
        m.slave.setDebugLogging(True, ["logNonsense"])
    assert any("logNonsense" in msg for msg in errors(m))


def test_many_instances_in_threads_agree(raw):
    signal = np.sin(np.arange(300) * 0.1) + np.where((np.arange(300) > 100) & (np.arange(300) < 150), 2.0, 0.0)
    results = {}

    def work(i):
        m = raw("FdiMitigation", instance_name=f"m{i}").instantiate().initialize()
        out = []
        for k, v in enumerate(signal):
            m.slave.setReal([m.vr["y_measured"]], [v])
            out.append(m.slave.getReal([m.vr["y_corrected"]])[0])
            m.slave.doStep(k * 0.05, 0.05)
        results[i] = out

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 8
    assert all(results[i] == results[0] for i in results)


def _initialise_raw(r, c, forecaster):
    """setup, forecaster, enter and exit initialisation on the raw component `c`; the status
    of fmi2ExitInitializationMode (the learned models are needed there)."""
    s = r.slave
    assert s.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    vr = (ctypes.c_uint * 1)(r.vr["forecaster"])
    assert s.fmi2SetInteger(c, vr, 1, (ctypes.c_int * 1)(forecaster)) == 0
    assert s.fmi2EnterInitializationMode(c) == 0
    try:
        return s.fmi2ExitInitializationMode(c)
    except FMICallException as e:  # fmpy raises for status > fmi2Warning
        return e.status


@pytest.mark.parametrize("spelling", ["file://{}", "file://{}/", "file:{}", "file://localhost{}", "percent"])
def test_resource_locations_are_interpreted(raw, tmp_path, spelling):
    """A location naming the real resources/ folder (in every accepted spelling) is where the
    learned models are read from: forecaster = learned_stack initialises."""
    r = raw("FdiMitigation")
    folder = os.path.join(r.dir, "resources")
    if spelling == "percent":  # a folder name with a space, percent-encoded in the URI
        spaced = tmp_path / "x y"
        shutil.copytree(folder, spaced / "resources")
        location = "file://" + str(spaced).replace(" ", "%20") + "/resources"
    else:
        location = spelling.format(folder)
    c = r.slave.fmi2Instantiate(b"loc", 1, r.md.guid.encode(), location.encode(), ctypes.byref(r.callbacks), 0, 0)
    assert c, r.messages
    try:
        assert _initialise_raw(r, c, 1) == 0, r.messages
    finally:
        r.slave.fmi2FreeInstance(c)


@pytest.mark.parametrize("location", [None, b"", b"file:///tmp/fdi-no-such-folder/resources", b"file:/tmp/fdi-no-such-folder"])
def test_missing_resources_fail_with_a_message_naming_the_models(raw, location):
    """No location, or one naming a folder that does not exist: least_squares needs no
    resources (instantiation succeeds), learned_stack fails at initialisation with an error
    that says the learned models are missing (and names the folder looked in)."""
    r = raw("FdiMitigation")
    c = r.slave.fmi2Instantiate(b"loc", 1, r.md.guid.encode(), location, ctypes.byref(r.callbacks), 0, 0)
    assert c, r.messages
    try:
        assert _initialise_raw(r, c, 1) == fmi2Error
        text = "\n".join(errors(r))
        assert "learned models" in text, r.messages
        if location and b"no-such-folder" in location:
            assert "fdi-no-such-folder" in text, r.messages
    finally:
        r.slave.fmi2FreeInstance(c)
    # The same location is fine for least_squares.
    c = r.slave.fmi2Instantiate(b"loc", 1, r.md.guid.encode(), location, ctypes.byref(r.callbacks), 0, 0)
    assert c and _initialise_raw(r, c, 0) == 0, r.messages
    r.slave.fmi2FreeInstance(c)


def test_model_exchange_is_refused(raw):
    r = raw("FdiMitigation")
    c = r.slave.fmi2Instantiate(b"me", 0, r.md.guid.encode(), None, ctypes.byref(r.callbacks), 0, 0)
    assert not c
    assert any("fmi2CoSimulation" in m for m in errors(r))


def test_unsupported_functions_answer_error(raw):
    m = raw("FdiMitigation").instantiate().initialize()
    with pytest.raises(FMICallException):
        m.slave.getDirectionalDerivative([m.vr["y_corrected"]], [m.vr["y_measured"]], [1.0])
    assert any("not supported" in msg for msg in errors(m))


DOUBLE_CALLS = r"""
import ctypes, sys
so, guid = sys.argv[1], sys.argv[2].encode()
lib = ctypes.CDLL(so)
lib.fmi2Instantiate.restype = ctypes.c_void_p
lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
for f in ("fmi2FreeInstance", "fmi2Terminate", "fmi2Reset", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode"):
    getattr(lib, f).argtypes = [ctypes.c_void_p]
lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_int, ctypes.c_double]
lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
out = []
c = lib.fmi2Instantiate(b"twice", 1, guid, None, None, 0, 0)
assert c
out.append(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0))
out.append(lib.fmi2EnterInitializationMode(c))
out.append(lib.fmi2EnterInitializationMode(c))  # twice: a call-sequence error
out.append(lib.fmi2Reset(c))
out.append(lib.fmi2Reset(c))  # twice: fine
out.append(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0))
out.append(lib.fmi2EnterInitializationMode(c))
out.append(lib.fmi2ExitInitializationMode(c))
out.append(lib.fmi2ExitInitializationMode(c))  # twice: a call-sequence error
c2 = lib.fmi2Instantiate(b"twice2", 1, guid, None, None, 0, 0)
lib.fmi2SetupExperiment(c2, 0, 0.0, 0.0, 0, 0.0)
lib.fmi2EnterInitializationMode(c2)
lib.fmi2ExitInitializationMode(c2)
out.append(lib.fmi2DoStep(c2, 0.0, 0.05, 1))
out.append(lib.fmi2Terminate(c2))
out.append(lib.fmi2Terminate(c2))  # twice
out.append(lib.fmi2DoStep(c2, 0.05, 0.05, 1))  # after terminate: an error
lib.fmi2FreeInstance(c)
lib.fmi2FreeInstance(c)  # twice on the same handle
lib.fmi2FreeInstance(c2)
lib.fmi2FreeInstance(c2)
lib.fmi2FreeInstance(None)
c3 = lib.fmi2Instantiate(b"after", 1, guid, None, None, 0, 0)  # the library still works
assert c3
lib.fmi2FreeInstance(c3)
print(" ".join(map(str, out)))
"""


@pytest.mark.parametrize("name", NAMES)
def test_free_after_error_and_double_calls_do_not_crash(raw, name):
    """After an error only reset and free remain; double calls (enter/exit initialisation,
    reset, terminate twice, fmi2FreeInstance twice on the same handle, free of NULL) never
    crash and never go Fatal. The double free runs in a child process, so a crash is a
    failure here and not the end of pytest."""
    m = raw(name).instantiate()
    with pytest.raises(FMICallException):
        m.slave.exitInitializationMode()
    # In Error state only getters, reset and free remain allowed.
    with pytest.raises(FMICallException):
        m.slave.doStep(0.0, 0.05)
    m.slave.reset()
    m.initialize()
    m.slave.doStep(0.0, 0.05)
    so = os.path.join(m.dir, "binaries", "linux64", name + ".so")
    p = subprocess.run([sys.executable, "-c", DOUBLE_CALLS, so, m.md.guid], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, f"rc {p.returncode}: {p.stderr[-2000:]}"
    (setup, enter, enter2, reset, reset2, setup2, enter3, exit_, exit2, step, term, term2, step_after) = map(int, p.stdout.split())
    assert (setup, enter, reset, reset2, setup2, enter3, exit_, step, term) == (0,) * 9
    assert enter2 == fmi2Error and exit2 == fmi2Error and step_after == fmi2Error
    assert term2 in (0, fmi2Error)  # a second terminate: harmless either way, never Fatal
