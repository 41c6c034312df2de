"""Scenario II (cosim/scenario.py: the leader's x as robot 2 receives it, link[1,2].x, runs
through AttackSource and FdiMitigation) co-simulated by two third-party masters, libcosim
(PyPI libcosimpy) and ecos (PyPI ecospy; needs Debian's libtbb12, installed by scripts/setup.sh),
and the full-scenario SSP cosim-tests/ssp/Scenario2.ssd run by libcosim, ecos and fmpy.ssp;
libcosim and ecos also run the relative wiring (robot 2's own sensor as y_reference), through
their APIs and as an SSD.

Each master is given the FMUs, the connections and the parameters through its own API (no
code of this project runs in between); the attack kind (AttackSource `kind`) and the
forecaster (FdiMitigation `forecaster`) are chosen through the master's parameter-setting
call, and the result is checked against the project's own fmpy master
(cosim.scenario.run) on the same configuration.

What the masters do differently from cosim.scenario.run: both are Jacobi-type fixed-step
masters. They step every FMU, then move the outputs along the connections, so the direct
feedthrough of AttackSource and FdiMitigation is not used within a communication point: the
attacked link reaches robot 2 two steps (0.1 s) later than in the project's master, where
y -> y_attacked -> y_corrected is evaluated at the same instant. The plant's own links
(robot[j] -> link[j,i]) have no such delay (RobotFormation's outputs depend on no input), so
the plant alone runs bit for bit as under fmpy. Each master's outputs after the step from t_k
are those fmpy reads at t_{k+1}: the traces are compared one sample apart.

What the masters cannot do, or do otherwise:
- Both ignore FMI 2.0 Enumeration variables. libcosim logs "FMI 2.0 Enumeration variable type
  not supported, variable with name kind will be ignored" and has no value reference for it;
  ecos only warns "No variable named 'kind' of type int registered" for a parameter-set entry
  and initialises anyway, with the default kind. The FMUs therefore declare `kind`, `mode` and
  `forecaster` as Integer (test_the_kinds_are_integer_parameters_to_the_master), and every
  run checks that the chosen kind and forecaster really took effect.
- libcosim's FMI Library logs "[FMI2XML] Start attribute is required for this causality,
  variability and initial combination" for the `time` variable (causality independent, which
  by FMI 2.0 must have no start); parsing goes on and nothing else follows from it.
- Both pass the FMU's resources/ location: the learned stack loads its models there
  (checked through complexity_level, which only the learned stack sets).
"""

import os
import zipfile

import numpy as np
import pytest

from cosim.scenario import LINKS, SCENARIO_LINK, Setup, attacked_robot, deviation, run

# ---- Tolerances -------------------------------------------------------------------------
# Largest deviation of the attacked robot from its no-attack twin: master against fmpy's
# cosim.scenario.run [m]. The two extra steps of delay on the attacked link (see above) move
# the figure. Measured |libcosim - fmpy| and |ecos - fmpy| (the two agree to 1e-3 m):
#   chirp + least_squares 0.6797 vs 0.6489 -> 0.031    bias + least_squares 2.3950/2.3958 vs 2.3659 -> 0.030
#   chirp + learned_stack 0.6872 vs 0.6477 -> 0.040    no attack            0.0287 vs 0.0    -> 0.029
# (the learned stack's figure with the plant-trained set, models/plant, and its own Stage I;
# all measured before the signal-only changes of commit bf6f336, after which fmpy's chirp
# figures are 0.655 m with least_squares and 0.649 m with the learned stack, the demo's,
# and at commit c58a68c 0.374 and 0.375 m; the tolerances still hold).
# Relative (robot 2's own sensor as y_reference), measured at commit c58a68c with
# rate_limit 4 and pass_wideband bound, the settings a connected reference now takes by
# default: libcosim and ecos 0.3262 vs fmpy 0.3095 -> 0.017, where the paper wiring gives
# 0.3869 vs 0.3741 -> 0.013.
MASTER_DEVIATION_M = {"least_squares": 0.04, "learned_stack": 0.05}
# The same for fmpy.ssp's runner on Scenario2.ssd, twin = the same SSD with kind = none. It
# also starts every input at 0 instead of the connected output (the robots see their
# neighbours at the origin for the first step). Measured: chirp 0.6574 vs 0.6614 -> 0.004,
# bias 2.4058 vs 2.3659 -> 0.040.
FMPY_SSP_DEVIATION_M = 0.05
# Signals that depend on time alone (the injection `a` of bias and chirp): the masters' and
# fmpy's agree to rounding (measured 0.0 for libcosim, < 1e-12 for ecos and fmpy.ssp).
SIGNAL_EXACT = 1e-9
# ecos and fmpy.ssp keep time as a running float sum of the step (sixty additions of 0.05
# give 2.9999999999999973); libcosim counts integer nanoseconds and cosim.scenario.run takes
# k x step. A switch of the injection at t_start = 3 s may so come one sample late; this many
# samples of `a` may lag fmpy's by one step (measured: ecos 1, fmpy.ssp 1 (the bias onset),
# libcosim 0).
LATE_SWITCH_SAMPLES = {"libcosim": 0, "ecos": 1, "fmpy.ssp": 1}

STEP = 0.05
STOP = 15.0
STEPS = int(round(STOP / STEP))
SCENARIO = 2
FROM, TO, AXIS = SCENARIO_LINK[SCENARIO]  # link[1,2].x
ROBOT = attacked_robot(SCENARIO)  # robot 2, 0-based

KIND = {"none": 0, "bias": 1, "ramp": 2, "chirp": 3}
FORECASTER = {"least_squares": 0, "learned_stack": 1}
CONFIGS = [("chirp", "least_squares"), ("bias", "least_squares"), ("chirp", "learned_stack"), ("none", "least_squares")]
MASTERS = ["libcosim", "ecos"]
FMUS = {"robots": "RobotFormation", "attack": "AttackSource", "mitigation": "FdiMitigation"}
SSD = os.path.join(os.path.dirname(__file__), "ssp", "Scenario2.ssd")


# The relative wiring ("Relative links" in the README): the receiving robot's own sensor as
# y_reference, on FdiMitigation's defaults (relative_rate_limit, relative_pass_wideband).
# Parameters each master run reads back after its last step: the Integer ones its parameter
# call chose, and pass_wideband, a Boolean (which on Scenario II's chirp changes no sample).
READ_BACK = [("attack", "kind"), ("mitigation", "forecaster"), ("mitigation", "pass_wideband")]


def connections(coupled, relative=False):
    """(from instance, output, to instance, input) of Scenario II as cosim.scenario.run wires
    it; without coupling, the plant alone with every link direct (the no-attack twin);
    relative, with robot 2's own sensor as the mitigation's y_reference."""
    out = []
    for j, i in LINKS:
        for ax in "xy":
            if coupled and (j, i, ax) == (FROM, TO, AXIS):
                continue
            out.append(("robots", f"robot[{j}].{ax}_meas", "robots", f"link[{j},{i}].{ax}"))
    if coupled:
        out += [
            ("robots", f"robot[{FROM}].{AXIS}_meas", "attack", "y"),
            ("attack", "y_attacked", "mitigation", "y_measured"),
            ("robots", f"robot[{FROM}].v{AXIS}_odom", "mitigation", "aux_rate"),
            ("mitigation", "y_corrected", "robots", f"link[{FROM},{TO}].{AXIS}"),
        ]
    if coupled and relative:
        out.append(("robots", f"robot[{TO}].{AXIS}_meas", "mitigation", "y_reference"))
    return out


def parameters(kind=None, forecaster=None, relative=False):
    """Per instance, the parameters cosim.scenario.run sets for Scenario II; kind None: the
    plant alone."""
    p = {"robots": {"noise_std": 0.02, "seed": 1, "sample_period": STEP}}
    if kind is not None:
        p["attack"] = {"sample_period": STEP, "kind": KIND[kind]}
        p["mitigation"] = {"sample_period": STEP, "use_aux_rate": False, "forecaster": FORECASTER[forecaster]}
    return p


def assert_same_injection(a, reference, master):
    """`a` after each step of a master is fmpy's `a` one sample later, but for up to
    LATE_SWITCH_SAMPLES[master] samples that still hold fmpy's value of the sample before."""
    got, now, before = a[:-1], reference[1:], reference[:-1]
    differs = np.abs(got - now) > SIGNAL_EXACT
    late = differs & (np.abs(got - before) <= SIGNAL_EXACT)
    assert not (differs & ~late).any(), f"{master}: `a` differs from fmpy's at t = {STEP * (1 + np.flatnonzero(differs & ~late))}"
    assert late.sum() <= LATE_SWITCH_SAMPLES[master], f"{master}: `a` lags fmpy's at t = {STEP * (1 + np.flatnonzero(late))}"
    return int(late.sum())


class Trace:
    """What a master recorded after each of its STEPS steps (times STEP, 2 STEP, ..., STOP)."""

    def __init__(self):
        self.pose, self.a, self.level, self.model, self.read_back = [], [], [], [], {}

    def done(self):
        for k in ("pose", "a", "level", "model"):
            setattr(self, k, np.array(getattr(self, k)))
        return self


# ---- libcosim ---------------------------------------------------------------------------


def _libcosim_quiet():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)


def _libcosim_record(execution, coupled, read_back=()):
    """Steps a libcosim execution STEPS times, recording through a last-value observer."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimObserver import CosimObserver

    index = {name: execution.slave_index_from_instance_name(name) for name in (FMUS if coupled else ["robots"])}
    vr = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)} for name, i in index.items()}
    types = {name: {v.name.decode(): CosimVariableType(v.type) for v in execution.slave_variables(i)} for name, i in index.items()}
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer)
    pose_vrs = [vr["robots"][f"robot[{ROBOT + 1}].x"], vr["robots"][f"robot[{ROBOT + 1}].y"]]
    t = Trace()
    for _ in range(STEPS):
        assert execution.step(), "libcosim step failed"
        t.pose.append(observer.last_real_values(index["robots"], pose_vrs))
        if coupled:
            t.a.append(observer.last_real_values(index["attack"], [vr["attack"]["a"]])[0])
            level, model = observer.last_integer_values(index["mitigation"], [vr["mitigation"]["complexity_level"], vr["mitigation"]["selected_model"]])
            t.level.append(level)
            t.model.append(model)
    for instance, name in read_back:
        kind = types[instance][name]
        if kind == CosimVariableType.BOOLEAN:
            t.read_back[instance, name] = observer.last_boolean_values(index[instance], [vr[instance][name]])[0]
        else:
            assert kind == CosimVariableType.INTEGER, f"{instance}.{name}: {kind}"
            t.read_back[instance, name] = observer.last_integer_values(index[instance], [vr[instance][name]])[0]
    return t.done()


def run_libcosim(dist, kind=None, forecaster=None, relative=False):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    _libcosim_quiet()
    coupled = kind is not None
    execution = CosimExecution.from_step_size(int(round(STEP * 1e9)))  # nanoseconds
    slaves, index, variables = [], {}, {}
    for name in FMUS if coupled else ["robots"]:
        slaves.append(CosimLocalSlave(fmu_path=os.path.join(dist, FMUS[name] + ".fmu"), instance_name=name))
        index[name] = execution.add_local_slave(slaves[-1])
        assert index[name] >= 0, f"libcosim could not add {name}"
        variables[name] = {v.name.decode(): v for v in execution.slave_variables(index[name])}
    for a, out, b, inp in connections(coupled, relative):
        rc = execution.connect_real_variables(index[a], variables[a][out].reference, index[b], variables[b][inp].reference)
        assert rc == 0, f"libcosim: {a}.{out} -> {b}.{inp} not connected"
    setters = {
        CosimVariableType.REAL: execution.real_initial_value,
        CosimVariableType.INTEGER: execution.integer_initial_value,
        CosimVariableType.BOOLEAN: execution.boolean_initial_value,
    }
    for instance, values in parameters(kind, forecaster, relative).items():
        for name, value in values.items():
            # An Enumeration is missing from libcosim's variables: KeyError here.
            v = variables[instance][name]
            assert setters[CosimVariableType(v.type)](index[instance], v.reference, value), f"libcosim: {instance}.{name} = {value} refused"
    read_back = READ_BACK if coupled else []
    return _libcosim_record(execution, coupled, read_back)


def run_libcosim_ssp(ssp):
    from libcosimpy.CosimExecution import CosimExecution

    _libcosim_quiet()
    execution = CosimExecution.from_ssp_file(ssp, int(round(STEP * 1e9)))
    assert execution.num_slaves() == 3
    return _libcosim_record(execution, True, READ_BACK)


# ---- ecos -------------------------------------------------------------------------------


def _ecos_record(sim, coupled, parameter_set):
    from ecospy import EcosLib

    try:
        assert sim.init(parameter_set=parameter_set), EcosLib.get_last_error()
        t = Trace()
        for _ in range(STEPS):
            sim.step()
            t.pose.append([sim.get_real(f"robots::robot[{ROBOT + 1}].x"), sim.get_real(f"robots::robot[{ROBOT + 1}].y")])
            if coupled:
                t.a.append(sim.get_real("attack::a"))
                t.level.append(sim.get_integer("mitigation::complexity_level"))
                t.model.append(sim.get_integer("mitigation::selected_model"))
        assert abs(sim.get_time() - STOP) < 1e-9
        if coupled:
            for instance, name in READ_BACK:
                get = sim.get_bool if name == "pass_wideband" else sim.get_integer
                t.read_back[instance, name] = get(f"{instance}::{name}")
        sim.terminate()
    finally:
        sim.free()
    return t.done()


def run_ecos(dist, kind=None, forecaster=None, relative=False):
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure

    EcosLib.set_log_level("err")
    coupled = kind is not None
    structure = EcosSimulationStructure()
    try:
        for name in FMUS if coupled else ["robots"]:
            structure.add_model(name, os.path.join(dist, FMUS[name] + ".fmu"))
        for a, out, b, inp in connections(coupled, relative):
            structure.make_real_connection(f"{a}::{out}", f"{b}::{inp}")
        # ecos maps a Python float to Real, int to Integer and bool to Boolean. A name it does
        # not know (an Enumeration) is only warned about: the read-back catches that.
        flat = {f"{i}::{n}": v for i, values in parameters(kind, forecaster, relative).items() for n, v in values.items()}
        assert structure.add_parameter_set("scenario", flat)
        return _ecos_record(EcosSimulation(structure=structure, step_size=STEP), coupled, "scenario")
    finally:
        structure.free()


def run_ecos_ssp(ssp):
    from ecospy import EcosLib, EcosSimulation

    EcosLib.set_log_level("err")
    # ecos applies the SSD's inline bindings only as the parameter set named at init.
    return _ecos_record(EcosSimulation(ssp_path=ssp, step_size=STEP), True, "initialValues")


RUNNERS = {"libcosim": run_libcosim, "ecos": run_ecos}
SSP_RUNNERS = {"libcosim": run_libcosim_ssp, "ecos": run_ecos_ssp}


# ---- runs, cached per module ------------------------------------------------------------


@pytest.fixture(scope="module")
def fmpy_runs(dist):
    cache = {}

    def get(config):
        if config not in cache:
            if config is None:
                cache[config] = run(Setup(scenario=SCENARIO, attack=False, mitigation=False), dist)
            else:
                kind, forecaster, *wiring = config
                relative = wiring == ["relative"]
                mitigation = {"forecaster": FORECASTER[forecaster]}
                s = Setup(scenario=SCENARIO, relative=relative, attack_parameters={"kind": KIND[kind]}, mitigation_parameters=mitigation)
                cache[config] = run(s, dist)
        return cache[config]

    return get


@pytest.fixture(scope="module")
def master_runs(dist):
    cache = {}

    def get(master, config):
        if (master, config) not in cache:
            cache[master, config] = RUNNERS[master](dist, *(config or (None, None)))
        return cache[master, config]

    return get


def master_deviation(trace, twin):
    return float(np.hypot(*(trace.pose - twin.pose).T).max())


# ---- the masters through their APIs ---------------------------------------------------


@pytest.mark.parametrize("master", MASTERS)
def test_the_plant_alone_runs_bit_for_bit_as_under_fmpy(master, master_runs, fmpy_runs):
    twin, reference = master_runs(master, None), fmpy_runs(None)
    # the master's sample after step k is fmpy's at step k + 1
    np.testing.assert_array_equal(twin.pose[:-1], reference.pose[1:, ROBOT, :2])


@pytest.mark.parametrize("master", MASTERS)
@pytest.mark.parametrize("config", CONFIGS, ids="+".join)
def test_the_chosen_kind_and_forecaster_take_effect(master, config, master_runs, fmpy_runs):
    kind, forecaster = config
    t, reference = master_runs(master, config), fmpy_runs(config)
    assert t.read_back == {("attack", "kind"): KIND[kind], ("mitigation", "forecaster"): FORECASTER[forecaster], ("mitigation", "pass_wideband"): False}
    # The injection depends on time alone: the same as under fmpy, one sample apart.
    assert_same_injection(t.a, reference.link["a"], master)
    if kind == "none":
        assert not t.a.any()
    elif kind == "bias":
        np.testing.assert_array_equal(np.unique(t.a), [0.0, 4.0])
    else:  # the chirp sweeps +-amplitude
        assert t.a.max() > 3.5 and t.a.min() < -3.5
    if forecaster == "least_squares":
        # no Stage I classification; selected_model 1 = least squares
        assert not t.level.any() and (t.model == 1).all()
    else:
        # Stage I classifies once a full image of the signal is in: the models from
        # resources/ were found and run (also under fmpy).
        assert t.level.max() >= 1 and reference.link["complexity_level"].max() >= 1
        assert (t.model != 1).all()


@pytest.mark.parametrize("master", MASTERS)
@pytest.mark.parametrize("config", CONFIGS, ids="+".join)
def test_deviation_of_the_attacked_robot_agrees_with_fmpy(master, config, master_runs, fmpy_runs):
    measured = master_deviation(master_runs(master, config), master_runs(master, None))
    reference = float(deviation(fmpy_runs(config), fmpy_runs(None), ROBOT).max())
    assert abs(measured - reference) <= MASTER_DEVIATION_M[config[1]], f"{master} {config}: {measured:.4f} m, fmpy {reference:.4f} m"


@pytest.mark.parametrize("master", MASTERS)
def test_the_configurations_rank_as_under_fmpy(master, master_runs, fmpy_runs):
    # bias (mitigated for max_mitigation = 2 s only) > chirp > no attack, under fmpy and
    # under the master. Two configurations whose fmpy figures lie within the sum of their
    # tolerances are not ranked: the chirp with least squares and with the learned stack
    # differ by 0.001–0.006 m under fmpy (0.6489 / 0.6477 m before commit bf6f336, 0.655 /
    # 0.649 m since), less than the masters' delay moves them.
    order = [("bias", "least_squares"), ("chirp", "learned_stack"), ("chirp", "least_squares"), ("none", "least_squares")]
    d = [master_deviation(master_runs(master, c), master_runs(master, None)) for c in order]
    f = [float(deviation(fmpy_runs(c), fmpy_runs(None), ROBOT).max()) for c in order]
    ranked = 0
    for i in range(len(order)):
        for j in range(i + 1, len(order)):
            if abs(f[i] - f[j]) > MASTER_DEVIATION_M[order[i][1]] + MASTER_DEVIATION_M[order[j][1]]:
                assert (d[i] > d[j]) == (f[i] > f[j]), (order[i], order[j], d, f)
                ranked += 1
    # bias > both chirps > no attack: five of the six pairs are far enough apart to rank.
    assert ranked == 5, (d, f)


def test_the_kinds_are_integer_parameters_to_the_master(dist):
    """libcosim lists no Enumeration variable at all; the FMUs declare these as Integer."""
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    _libcosim_quiet()
    execution = CosimExecution.from_step_size(int(round(STEP * 1e9)))
    slaves = []
    for instance, names in [("attack", ["kind"]), ("mitigation", ["mode", "forecaster"])]:
        slaves.append(CosimLocalSlave(fmu_path=os.path.join(dist, FMUS[instance] + ".fmu"), instance_name=instance))
        index = execution.add_local_slave(slaves[-1])
        seen = {v.name.decode(): v for v in execution.slave_variables(index)}
        for name in names:
            assert name in seen, f"{instance}.{name} is not visible to libcosim"
            assert CosimVariableType(seen[name].type) == CosimVariableType.INTEGER
            assert CosimVariableCausality(seen[name].causality) == CosimVariableCausality.PARAMETER


# ---- the full-scenario SSP -------------------------------------------------------------


def _insert_after(text, line, addition):
    assert text.count(line) == 1, line
    return text.replace(line, line + addition)


def make_ssp(dist, directory, kind="chirp", relative=False):
    """Scenario2.ssd and the three FMUs as an .ssp archive (what `cargo xtask package` does
    for the two-FMU system); another attack kind by rewriting the SSD's binding; relative,
    with robot 2's own sensor wired to y_reference."""
    text = open(SSD, encoding="utf-8").read()
    binding = '<ssv:Parameter name="kind"><ssv:Integer value="3"/></ssv:Parameter>'
    assert text.count(binding) == 1
    text = text.replace(binding, binding.replace('"3"', f'"{KIND[kind]}"'))
    if relative:
        text = _insert_after(text, '<ssd:Connector name="aux_rate" kind="input"><ssc:Real/></ssd:Connector>', '\n          <ssd:Connector name="y_reference" kind="input"><ssc:Real/></ssd:Connector>')
        text = _insert_after(
            text,
            '<ssd:Connection startElement="mitigation" startConnector="y_corrected" endElement="robots" endConnector="link[1,2].x"/>',
            f'\n      <ssd:Connection startElement="robots" startConnector="robot[{TO}].{AXIS}_meas" endElement="mitigation" endConnector="y_reference"/>',
        )
    path = os.path.join(directory, f"Scenario2-{kind}{'-relative' if relative else ''}.ssp")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as z:
        z.writestr("SystemStructure.ssd", text)
        for name in FMUS.values():
            z.write(os.path.join(dist, name + ".fmu"), f"resources/{name}.fmu")
    return path


def test_the_ssd_describes_the_scenario_ii_coupling(tmp_path):
    from fmpy.ssp.ssd import read_ssd

    archive = str(tmp_path / "ssd-only.ssp")  # read_ssd opens archives only
    with zipfile.ZipFile(archive, "w") as z:
        z.write(SSD, "SystemStructure.ssd")
    ssd = read_ssd(archive)  # validates against the SSP 1.0 schemas fmpy ships
    names = {e.name: e.source for e in ssd.system.elements}
    assert names == {k: f"resources/{v}.fmu" for k, v in FMUS.items()}
    wired = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    assert wired == set(connections(True))
    bound = {e.name: {p.name: p.value for p in e.parameterBindings[0].parameterValues[0].parameters} for e in ssd.system.elements}
    expected = parameters("chirp", "least_squares")
    expected["mitigation"].pop("use_aux_rate")  # its default (false) already
    assert bound == {i: {n: str(v) for n, v in values.items()} for i, values in expected.items()}


@pytest.mark.parametrize("master", MASTERS)
@pytest.mark.parametrize("kind", ["chirp", "bias"])
def test_the_master_runs_the_ssp_as_it_runs_the_api_coupling(dist, tmp_path, master, kind, master_runs):
    """libcosim (cosim_ssp_fixed_step_execution_create) and ecos (EcosSimulation(ssp_path=))
    load the .ssp archive directly, apply the SSD's inline parameter bindings (Real and
    Integer; ecos only when the set's name, "initialValues" in all three components, is given
    to init) and pass each FMU its resources/: the run is bit for bit the one the same master
    gives through its API. The bias variant shows the Integer binding is applied (chirp is
    the default kind)."""
    t = SSP_RUNNERS[master](make_ssp(dist, str(tmp_path), kind))
    api = master_runs(master, (kind, "least_squares"))
    assert t.read_back == {("attack", "kind"): KIND[kind], ("mitigation", "forecaster"): 0, ("mitigation", "pass_wideband"): False}
    np.testing.assert_array_equal(t.a, api.a)
    np.testing.assert_array_equal(t.pose, api.pose)


def _fmpy_ssp(ssp):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    # simulate_ssp does not apply the SSD's parameter bindings: hand it the same values as its
    # parameter_set (names "<component>.<variable>").
    bindings = ParameterSet(name="bindings")
    for element in read_ssd(ssp).system.elements:
        for p in element.parameterBindings[0].parameterValues[0].parameters:
            q = Parameter(name=f"{element.name}.{p.name}")
            q.type, q.value = p.type, p.value
            bindings.parameters.append(q)
    r = simulate_ssp(ssp, stop_time=STOP, step_size=STEP, parameter_set=bindings)
    assert len(r) == STEPS
    return r


def test_fmpy_ssp_runs_the_ssp(dist, tmp_path, fmpy_runs):
    """fmpy.ssp.simulation.simulate_ssp can run Scenario2.ssp, with three limits:
    - it reads the SSD's ParameterBindings but does not apply them; only a `parameter_set`
      argument reaches the FMUs (passed here, built from the SSD's own bindings; its Boolean
      conversion, `value != 0.0` on the string, would turn "false" into true);
    - every connector starts at 0.0, not at the connected output: in the first step the robots
      see their neighbours at the origin, so the twin is this runner's own run with kind none;
    - like libcosim and ecos it steps all components, then moves values (two steps of delay on
      the attacked link)."""
    pose, a = {}, {}
    for kind in ("none", "chirp", "bias"):
        r = _fmpy_ssp(make_ssp(dist, str(tmp_path), kind))
        pose[kind] = np.stack([r[f"robots.robot[{ROBOT + 1}].x"], r[f"robots.robot[{ROBOT + 1}].y"]], axis=1)
        a[kind] = r["attack.a"]
    assert not a["none"].any()
    for kind in ("chirp", "bias"):
        reference = fmpy_runs((kind, "least_squares"))
        assert_same_injection(a[kind], reference.link["a"], "fmpy.ssp")
        measured = float(np.hypot(*(pose[kind] - pose["none"]).T).max())
        expected = float(deviation(reference, fmpy_runs(None), ROBOT).max())
        assert abs(measured - expected) <= FMPY_SSP_DEVIATION_M, f"{kind}: {measured:.4f} m, fmpy {expected:.4f} m"


# ---- the relative wiring ---------------------------------------------------------------


@pytest.mark.parametrize("master", MASTERS)
def test_the_relative_wiring_agrees_with_fmpy(master, master_runs, fmpy_runs):
    """Robot 2's own sensor as y_reference, through the master's API: its deviation agrees
    with fmpy's relative run as the paper wiring's does with fmpy's, and the run is not the
    paper wiring's (the reference took effect)."""
    config = ("chirp", "least_squares", "relative")
    t, twin = master_runs(master, config), master_runs(master, None)
    measured = master_deviation(t, twin)
    reference = float(deviation(fmpy_runs(config), fmpy_runs(None), ROBOT).max())
    assert abs(measured - reference) <= MASTER_DEVIATION_M["least_squares"], f"{master}: {measured:.4f} m, fmpy {reference:.4f} m"
    assert not np.array_equal(t.pose, master_runs(master, ("chirp", "least_squares")).pose)


@pytest.mark.parametrize("master", MASTERS)
def test_the_master_runs_the_relative_ssp_as_it_runs_the_api_coupling(dist, tmp_path, master, master_runs):
    """The relative wiring as an SSD (the y_reference connection): bit for bit the
    master's API run of it."""
    t = SSP_RUNNERS[master](make_ssp(dist, str(tmp_path), "chirp", relative=True))
    api = master_runs(master, ("chirp", "least_squares", "relative"))
    assert t.read_back == api.read_back == {("attack", "kind"): 3, ("mitigation", "forecaster"): 0, ("mitigation", "pass_wideband"): False}
    np.testing.assert_array_equal(t.a, api.a)
    np.testing.assert_array_equal(t.pose, api.pose)
