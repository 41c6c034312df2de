"""The paper's closed-loop Scenarios I and II (§4.B) through fmpy: RobotFormation,
AttackSource and FdiMitigation coupled by the master in cosim/scenario.py, with the
chirp attack (amplitude 4, 0.2 -> 2 Hz over 7 s, from 3 s to 10 s) and 0.02 m sensor noise.

The deviations are pinned to the figures `scripts/demo.sh` prints (README, Results) under
the named tolerances of `tolerances.py`."""

import numpy as np
import pytest

from cosim.scenario import Setup, attacked_robot, deviation, formation_error, run
from tolerances import EXACT_M, no_worse

T_STOP_ATTACK = 10.0
# The free run bounded at 10 s instead of the default 5 s: on the paper's straight line
# nothing maneuvers during the attack, so the whole chirp is mitigated.
LONG_FREE_RUN = {"max_mitigation": 10.0}
# The same without the plausibility envelope (the output is the free run itself).
NO_ENVELOPE = {"max_mitigation": 10.0, "accel_limit": 0.0}

# Largest deviation of the attacked robot from the no-attack run [m], from the demo.
REFERENCE = {
    (1, "attacked"): 1.361,
    (1, "mitigated"): 0.007,
    (1, "mitigated, long free run"): 0.007,
    (1, "mitigated, signal only"): 0.415,
    (1, "mitigated, signal only, long free run"): 0.469,
    (2, "attacked"): 1.416,
    (2, "mitigated"): 0.374,
    (2, "mitigated, long free run"): 0.338,
    (2, "mitigated, long free run, no envelope"): 0.042,
    (2, "mitigated, relative to robot 2"): 0.309,
}
# Scenario II's link relative to the receiving robot: robot 2's own sensor as y_reference,
# on FdiMitigation's defaults (a connected reference takes relative_rate_limit and
# relative_pass_wideband: README, "Relative links").


@pytest.fixture(scope="module")
def runs(dist):
    out = {}
    for sc in (1, 2):
        out[sc, "clean"] = run(Setup(scenario=sc, attack=False, mitigation=False), dist)
        out[sc, "attacked"] = run(Setup(scenario=sc, attack=True, mitigation=False), dist)
        out[sc, "mitigated"] = run(Setup(scenario=sc, attack=True, mitigation=True), dist)
        out[sc, "mitigated, long free run"] = run(Setup(scenario=sc, mitigation_parameters=LONG_FREE_RUN), dist)
        out[sc, "mitigation only"] = run(Setup(scenario=sc, attack=False, mitigation=True), dist)
    out[2, "mitigated, long free run, no envelope"] = run(Setup(scenario=2, mitigation_parameters=NO_ENVELOPE), dist)
    out[2, "mitigated, relative to robot 2"] = run(Setup(scenario=2, relative=True), dist)
    out[2, "relative, mitigation only"] = run(Setup(scenario=2, attack=False, relative=True), dist)
    out[1, "mitigated, signal only"] = run(Setup(scenario=1, use_aux=False), dist)
    out[1, "mitigated, signal only, long free run"] = run(Setup(scenario=1, use_aux=False, mitigation_parameters=LONG_FREE_RUN), dist)
    return out


def rms(x):
    return float(np.sqrt(np.mean(x**2)))


def test_clean_run_settles_into_the_square_along_the_reference(runs):
    r = runs[1, "clean"]
    late = r.time >= 12.0
    assert formation_error(r)[late].max() < 0.1
    leader_to_reference = np.hypot(*(r.pose[:, 0, :2] - r.reference[:, 0, :]).T)
    assert leader_to_reference[late].max() < 0.1
    # it moves along the path towards the destination
    assert np.hypot(r.pose[-1, 0, 0] - 4.0, r.pose[-1, 0, 1] - 7.0) < np.hypot(40 - 4.0, 45 - 7.0) - 9.0


@pytest.mark.parametrize("key", sorted(REFERENCE))
def test_deviation_is_no_worse_than_the_reference(runs, key):
    scenario, _ = key
    d = deviation(runs[key], runs[scenario, "clean"], attacked_robot(scenario))
    assert no_worse(d.max(), REFERENCE[key]), f"{key}: {d.max():.4f} m, reference {REFERENCE[key]} m"


@pytest.mark.parametrize("scenario", [1, 2])
def test_the_unmitigated_chirp_is_the_reference_chirp(runs, scenario):
    # The plant and the attack are deterministic: this figure is the yardstick of the others.
    d = deviation(runs[scenario, "attacked"], runs[scenario, "clean"], attacked_robot(scenario))
    assert abs(d.max() - REFERENCE[scenario, "attacked"]) <= EXACT_M


@pytest.mark.parametrize("scenario", [1, 2])
def test_the_default_bound_lets_the_chirp_pass_after_five_seconds(runs, scenario):
    r = runs[scenario, "mitigated"]
    status = r.link["status"]
    t = r.time
    if scenario == 1:
        # With odometry the forecast is dead reckoning, unbounded by default.
        assert not (status == 2).any()
        return
    degraded = t[status == 2]
    assert degraded.size and abs(degraded[0] - 8.05) < 0.06, degraded[:3]
    np.testing.assert_array_equal(r.link["y_corrected"][status == 2], r.link["y_attacked"][status == 2])


@pytest.mark.parametrize("scenario", [1, 2])
def test_mitigation_without_attack_changes_little(runs, scenario):
    d = deviation(runs[scenario, "mitigation only"], runs[scenario, "clean"], attacked_robot(scenario))
    assert d.max() < 0.05


@pytest.mark.parametrize("scenario", [1, 2])
def test_alarm_covers_the_attack_and_clears_after_it(runs, scenario):
    r = runs[scenario, "mitigated, long free run"]
    link, t = r.link, r.time
    alarm = link["alarm"] > 0.5
    attack_on = np.abs(link["a"]) > 0.5
    assert alarm[attack_on].all(), "every sample with |a| > 0.5 is flagged"
    assert not alarm[t < 3.0].any()
    cleared = t[(t > T_STOP_ATTACK) & ~alarm]
    assert cleared.size and cleared[0] < T_STOP_ATTACK + 1.5, "alarm clears within 1.5 s of the attack's end"
    after = t >= cleared[0]
    assert not alarm[after].any()
    np.testing.assert_array_equal(link["y_corrected"][after], link["y_attacked"][after])


def test_attack_estimate_reconstructs_the_injection(runs):
    r = runs[2, "mitigated, long free run, no envelope"]
    window = (r.time >= 3.1) & (r.time < T_STOP_ATTACK)
    err = r.link["attack_estimate"][window] - r.link["a"][window]
    # Reference from the run that gives REFERENCE[2, "mitigated, long free run, no envelope"]: the free
    # run's straight line drifts by a few centimetres over the 7 s.
    assert no_worse(rms(err), 0.082)


def test_runs_are_bit_identical(dist):
    a = run(Setup(scenario=2), dist)
    b = run(Setup(scenario=2), dist)
    np.testing.assert_array_equal(a.pose, b.pose)
    np.testing.assert_array_equal(a.link["y_corrected"], b.link["y_corrected"])


@pytest.mark.parametrize("rate", [0.1, 0.2])
def test_odometry_catches_a_slow_ramp(dist, runs, rate):
    """A ramp looks like motion to a signal-only forecaster; dead reckoning from the robot's
    own odometry exposes it (the drift test of the gate)."""
    ramp = {"kind": 2, "ramp_rate": rate, "t_start": 3.0, "t_stop": 10.0}
    r = run(Setup(scenario=1, attack_parameters=ramp), dist)
    first = r.time[(r.link["alarm"] > 0.5) & (r.time >= 3.0)][0]
    assert first - 3.0 < 1.0
    d = deviation(r, runs[1, "clean"], 0)
    assert d.max() < 0.05


def test_relative_to_the_receiver_scenario_ii_is_mitigated_better_and_untouched_without_attack(runs):
    clean = runs[2, "clean"]
    dev = {k: deviation(runs[2, k], clean, 1).max() for k in ("mitigated", "mitigated, relative to robot 2")}
    assert dev["mitigated, relative to robot 2"] < dev["mitigated"]
    r = runs[2, "relative, mitigation only"]
    assert not r.link["alarm"].any()
    # A sample that passes is the measurement itself, not (y - r) + r.
    np.testing.assert_array_equal(r.link["y_corrected"], r.link["y_attacked"])
    np.testing.assert_array_equal(r.pose, clean.pose)
