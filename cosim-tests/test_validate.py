"""Each FMU is valid for fmpy's validator and simulates through FMU2Slave."""

import os

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import NAMES
from cosim.fmu import Fmu


@pytest.mark.parametrize("name", NAMES)
def test_validate_fmu_finds_no_problems(dist, name):
    problems = validate_fmu(os.path.join(dist, name + ".fmu"))
    assert not problems, problems


def test_attack_source_simulates_the_default_chirp(dist):
    r = simulate_fmu(os.path.join(dist, "AttackSource.fmu"), stop_time=12.0, step_size=0.05, output_interval=0.05)
    t, a = r["time"], r["a"]
    assert np.all(a[t < 3.0] == 0.0)
    assert np.all(a[t >= 10.0 + 1e-9] == 0.0)
    window = (t >= 3.0) & (t < 10.0)
    assert 3.9 < np.abs(a[window]).max() <= 4.0
    np.testing.assert_allclose(r["y_attacked"], a)  # the input y keeps its start value 0


def test_robot_formation_simulates_with_unconnected_inputs(dist):
    r = simulate_fmu(os.path.join(dist, "RobotFormation.fmu"), stop_time=2.0, step_size=0.05, output=["robot[1].x", "robot[1].y"])
    # The leader starts at (40, 45) and moves towards the destination (4, 7).
    assert r["robot[1].x"][0] == 40.0 and r["robot[1].y"][0] == 45.0
    assert r["robot[1].x"][-1] < 39.5 and r["robot[1].y"][-1] < 44.5


def test_mitigation_passes_a_clean_signal_through(dist):
    m = Fmu(os.path.join(dist, "FdiMitigation.fmu"), "m")
    rng = np.random.default_rng(3)
    try:
        for k in range(300):
            t = 0.05 * k
            y = 0.3 * t + 0.2 * np.sin(2 * t) + 0.01 * rng.standard_normal()
            m.set({"y_measured": y})
            assert m.get("y_corrected") == y
            assert not m.get("alarm")
            m.step(t, 0.05)
    finally:
        m.close()
