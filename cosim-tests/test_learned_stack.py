"""FdiMitigation with `forecaster = learned_stack`: the models travel in the FMU's
resources/models/, are loaded and verified in fmi2Instantiate, and drive Stage I and the
eq 3.13 selection online; without them, or with a changed file, the FMU says why."""

import ctypes
import json
import os

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from cosim.scenario import Setup, attacked_robot, deviation, run

# The model set the FMU carries (xtask FMU_MODELS).
SELECTION = os.path.join(os.path.dirname(__file__), "..", "models", "plant", "selection.json")
# `selected_model` of each base model, as the modelDescription documents it.
MODEL_NUMBERS = {"gru": 2, "lstm": 3, "cnn_lstm": 4, "resnet50_lstm": 5, "xception_lstm": 6, "ar": 7, "persistence": 8,
                 "line": 9}
CONFIG = json.load(open(SELECTION))
CLASSIFIER = next(c for c in CONFIG["classifiers"] if c["name"] == CONFIG["classifier"])
# Samples one Stage I image spans: M + (c' - 1)(M - L), the set's frames.
SPAN = CLASSIFIER["frame_len"] + (CLASSIFIER["channels"] - 1) * (CLASSIFIER["frame_len"] - CLASSIFIER["overlap"])
# classifier_steps' default: a classification runs over the sample completing its image and
# the next two, and its level is reported from the third.
STEPS = 3


def errors(r):
    return [m for status, _, m in r.messages if status >= fmi2Error]


def tones(n, ts=0.01):
    t = np.arange(n) * ts
    return 3.0 * np.sin(2 * np.pi * 1.1 * t) + 2.0 * np.sin(2 * np.pi * 0.6 * t + 0.4)


def outputs(m):
    s, vr = m.slave, m.vr
    return (
        s.getInteger([vr["complexity_level"]])[0],
        s.getReal([vr["confidence"]])[0],
        s.getInteger([vr["selected_model"]])[0],
    )


def test_stage1_and_the_selection_drive_the_outputs(raw):
    m = raw("FdiMitigation").instantiate().initialize(parameters={"forecaster": 1, "sample_period": 0.01})
    assert m.slave.getInteger([m.vr["forecaster"]]) == [1]
    y, yc = m.vr["y_measured"], m.vr["y_corrected"]
    assigned = [a["model"] for a in CONFIG["assignment"]["per_level"]]
    taus = CONFIG["selection"]["tau_c"]
    seen = []
    for k, v in enumerate(tones(SPAN + 30)):
        m.slave.setReal([y], [v])
        assert m.slave.getReal([yc]) == [v]  # no attack: the measurement passes
        m.slave.doStep(k * 0.01, 0.01)
        seen.append(outputs(m))
    # Before the first image: unclassified, the eq 3.13 fallback (mean of the stack).
    assert all(s == (0, 0.0, 0) for s in seen[: SPAN - 1])
    # From then on, eq 3.13 on every sample: the level's model when its confidence reaches
    # tau_c, else the fallback mean (0).
    for level, confidence, model in seen[SPAN - 1 + STEPS - 1:]:
        assert level in (1, 2, 3) and 1 / 3 <= confidence <= 1.0
        assert model == (MODEL_NUMBERS[assigned[level - 1]] if confidence >= taus[level - 1] else 0)
    assert not errors(m)


@pytest.mark.parametrize("steps", [1, STEPS, 6])
def test_a_classification_spread_over_samples_reports_after_its_last_part(raw, steps):
    params = {"forecaster": 1, "sample_period": 0.01}
    if steps != STEPS:
        params["classifier_steps"] = steps
    m = raw("FdiMitigation").instantiate().initialize(parameters=params)
    assert m.slave.getInteger([m.vr["classifier_steps"]]) == [steps]
    seen = []
    for k, v in enumerate(tones(SPAN + 6)):
        m.slave.setReal([m.vr["y_measured"]], [v])
        m.slave.doStep(k * 0.01, 0.01)
        seen.append(outputs(m))
    # The image completes at sample SPAN (index SPAN - 1); its last part runs steps - 1
    # samples later.
    first = next(i for i, s in enumerate(seen) if s[0] != 0)
    assert first == SPAN - 1 + steps - 1
    assert not errors(m)


@pytest.mark.parametrize("steps", [0, 7])
def test_classifier_steps_beyond_the_samples_between_images_are_refused(raw, steps):
    m = raw("FdiMitigation").instantiate()
    m.slave.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        m.slave.setInteger([m.vr["classifier_steps"]], [steps])
    assert any("classifier_steps" in e for e in errors(m)), m.messages


def test_least_squares_reports_no_classification(raw):
    m = raw("FdiMitigation").instantiate().initialize()
    for k, v in enumerate(tones(SPAN + 10)):
        m.slave.setReal([m.vr["y_measured"]], [v])
        m.slave.doStep(k * 0.05, 0.05)
    assert outputs(m) == (0, 0.0, 1)


def test_without_resources_the_stack_is_refused_with_a_message(raw):
    r = raw("FdiMitigation")
    s = r.slave
    c = s.fmi2Instantiate(b"bare", 1, r.md.guid.encode(), None, ctypes.byref(r.callbacks), 0, 0)
    assert c
    s.component = c
    s.setupExperiment(startTime=0.0)
    s.setInteger([r.vr["forecaster"]], [1])
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert any("learned models" in e and "no resource location" in e for e in errors(r)), r.messages


def test_a_changed_model_file_fails_only_the_learned_forecasters(raw):
    """A model file that no longer matches its sha256 makes every learned forecaster refuse
    to initialise with a message naming the file; least_squares, which needs no model,
    still runs on the same damaged resources."""
    def damaged():
        r = raw("FdiMitigation")
        path = os.path.join(r.dir, "resources", "models", "onnx", "gru.onnx")
        with open(path, "ab") as f:
            f.write(b"\0")
        return r.instantiate()

    r = damaged()
    r.slave.setupExperiment(startTime=0.0)
    r.slave.setInteger([r.vr["forecaster"]], [1])
    r.slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        r.slave.exitInitializationMode()
    text = r.text()
    assert "gru.onnx" in text and "sha256" in text, r.messages

    ok = damaged().initialize(parameters={"forecaster": 0})
    ok.slave.setReal([ok.vr["y_measured"]], [1.0])
    ok.slave.doStep(0.0, 0.05)
    assert ok.slave.getReal([ok.vr["y_corrected"]]) == [1.0]


def test_models_are_read_once_at_instantiation_never_per_step(raw):
    import shutil

    m = raw("FdiMitigation").instantiate()
    # Gone after fmi2Instantiate: initialisation, steps, reset and state restore go on.
    shutil.rmtree(os.path.join(m.dir, "resources", "models"))
    m.initialize(parameters={"forecaster": 1, "sample_period": 0.01})
    y = m.vr["y_measured"]
    for k, v in enumerate(tones(SPAN + STEPS - 1)):
        m.slave.setReal([y], [v])
        m.slave.doStep(k * 0.01, 0.01)
    before = outputs(m)
    assert before[0] != 0
    state = m.slave.getFMUstate()
    m.slave.reset()
    m.initialize(parameters={"forecaster": 1, "sample_period": 0.01})
    m.slave.setFMUstate(state)
    assert outputs(m) == before
    m.slave.freeFMUstate(state)
    assert not errors(m)


def test_closed_loop_is_transparent_without_attack_and_deterministic(dist):
    stack = {"forecaster": 1}
    clean = run(Setup(scenario=2, attack=False, mitigation=False), dist)
    quiet = run(Setup(scenario=2, attack=False, use_aux=False, mitigation_parameters=stack), dist)
    robot = attacked_robot(2)
    assert deviation(quiet, clean, robot).max() == 0.0
    assert quiet.link["alarm"].max() == 0.0
    a = run(Setup(scenario=2, use_aux=False, mitigation_parameters=stack), dist)
    b = run(Setup(scenario=2, use_aux=False, mitigation_parameters=stack), dist)
    assert np.array_equal(a.link["y_corrected"], b.link["y_corrected"])
    # The chirp is flagged within two samples of its start (3 s).
    first = a.time[a.link["alarm"] > 0.5].min()
    assert 3.0 <= first <= 3.1 + 1e-9


@pytest.mark.parametrize("name", sorted(MODEL_NUMBERS))
def test_a_base_model_alone_is_used_whatever_stage1_says(raw, name):
    number = MODEL_NUMBERS[name]
    m = raw("FdiMitigation").instantiate().initialize(parameters={"forecaster": number, "sample_period": 0.01})
    seen = []
    for k, v in enumerate(tones(SPAN + 6)):
        m.slave.setReal([m.vr["y_measured"]], [v])
        m.slave.doStep(k * 0.01, 0.01)
        seen.append(outputs(m))
    assert all(model == number for _, _, model in seen)
    assert seen[SPAN - 2][0] == 0 and seen[-1][0] != 0  # Stage I still classifies and reports
    assert not errors(m)


def test_an_unknown_forecaster_lists_the_kinds(raw):
    m = raw("FdiMitigation").instantiate()
    m.slave.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        m.slave.setInteger([m.vr["forecaster"]], [10])
    assert any("learned_stack" in e and "persistence" in e for e in errors(m)), m.messages
