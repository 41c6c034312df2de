"""A second coupling path: the committed two-FMU system (cosim-tests/ssp/SystemStructure.ssd,
packaged with the FMUs as dist/AttackMitigation.ssp) run by fmpy.ssp."""

import os

import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from tolerances import no_worse


def test_ssp_attack_then_mitigation(dist):
    ramp = lambda t: 0.3 * t  # the genuine signal: a steady motion
    r = simulate_ssp(os.path.join(dist, "AttackMitigation.ssp"), stop_time=12.0, step_size=0.05, input={"y": ramp})
    t = r["time"]
    # fmpy.ssp steps all components, then moves values along the connections: each link adds
    # one step of delay, so the mitigation sees the attacked signal of the previous step.
    attack = (t >= 3.2) & (t < 10.0)
    assert np.abs(r["a"][attack]).max() > 3.5
    assert r["alarm"][attack].all()
    truth = 0.3 * (t - 0.1)  # the ramp as it arrives, two steps late
    # One more step of delay from AttackSource's output to FdiMitigation's.
    passed = np.roll(r["y_attacked"], 1)
    # The default bound (max_mitigation = 5 s): the free run bounded by the plausibility
    # envelope for 5 s, the measurement followed no faster than the plant can move, then the
    # measurement passes (degraded) until the chirp ends. The chirp is outside the envelope
    # for its first second (removed); over the 5 s the output stays within 1.637 m of the
    # truth (measured) while the measurement is up to 4 m off. This signal is noise-free, so
    # the pace's floor sets the pace: 1.255 m at a floor of 2 /s, 0.658 m without a floor
    # (README, "The pace's floor" and "Sensor noise").
    removed = (t >= 3.2) & (t < 4.2)
    assert np.abs(r["y_corrected"][removed] - truth[removed]).max() < 0.05
    mitigating = (t >= 3.2) & (t < 8.0)
    error = np.abs(r["y_corrected"] - truth)[mitigating].max()
    assert np.abs(passed - truth)[mitigating].max() > 3.5
    assert no_worse(error, 1.637), error
    degraded = (t >= 8.2) & (t < 10.0)
    np.testing.assert_array_equal(r["y_corrected"][degraded], passed[degraded])
    late = t > 11.0
    assert not r["alarm"][late].any()
