"""The campaign's harness (`cosim-tests/campaign`, driving the models through their safe
trait) against the packaged FMUs in fmpy: the same case gives the same samples, bit for
bit, so the campaign's figures are the FMUs' figures."""

import json
import os
import subprocess

import numpy as np
import pytest

from cosim.scenario import Setup, run

ROOT = os.path.join(os.path.dirname(__file__), "..")

# Smoke case numbers (`cargo xtask campaign --trace N`) and what they must be.
CASES = {
    88: "straight / leader -> follower / chirp A4 0.2-2Hz / t=3s / seed 1",
    27: "straight / leader sensor (odometry) / ramp 0.1 / at maneuver / seed 1",
    323: "stop_and_dwell / follower -> follower / bias 1 / at maneuver / seed 1",
    133: "straight / follower -> follower / chirp A4 0.2-2Hz / at maneuver / seed 1",
    155: "straight / follower -> follower / bias never ends / at maneuver / seed 1",
}


# Smoke cases run with the links between two robots relative to the receiver
# (`--relative-links`: its own position sensor is FdiMitigation's y_reference).
RELATIVE_CASES = {
    133: "straight / follower -> follower / chirp A4 0.2-2Hz / at maneuver / seed 1",
    88: "straight / leader -> follower / chirp A4 0.2-2Hz / t=3s / seed 1",
    # A noise attack that goes wideband: `relative_pass_wideband` passes it (0.137 m, where
    # the clamp did harm, 0.168 m against 0.137 m unmitigated).
    171: "straight / follower -> follower / noise 0.5 / at maneuver / seed 1",
}


def harness_trace(n, tmp_path, *flags):
    out = tmp_path / f"case{n}.json"
    cargo = os.environ.get("CARGO", "cargo")
    subprocess.run([cargo, "xtask", "campaign", *flags, "--trace", str(n), str(out)], cwd=ROOT, check=True)
    return json.loads(out.read_text())


@pytest.mark.parametrize("n,relative", [(n, False) for n in sorted(CASES)] + [(n, True) for n in sorted(RELATIVE_CASES)])
def test_harness_and_fmpy_give_the_same_samples(dist, tmp_path, n, relative):
    h = harness_trace(n, tmp_path, *(["--relative-links"] if relative else []))
    assert h["case"] == (RELATIVE_CASES if relative else CASES)[n]
    # The relative wiring gives FdiMitigation a reference and no settings of its own: the
    # FMU takes relative_rate_limit and relative_pass_wideband by itself.
    assert ("y_reference" in h) == relative
    assert not {"rate_limit", "pass_wideband", "relative_rate_limit", "relative_pass_wideband"} & set(h["mitigation"])
    frm, to, axis = h["link"]
    r = run(
        Setup(
            link=(frm, to, "xy"[axis]),
            plant_parameters=h["plant"],
            attack_parameters=h["attack"],
            mitigation_parameters=h["mitigation"],
            stop_time=h["stop_time"],
            relative=relative,
        ),
        dist,
    )
    np.testing.assert_array_equal(r.link["y_attacked"], h["y_attacked"])
    np.testing.assert_array_equal(r.link["y_corrected"], h["y_corrected"])
    np.testing.assert_array_equal(r.link["alarm"] > 0.5, h["alarm"])
    np.testing.assert_array_equal(r.link["status"], h["status"])
    np.testing.assert_array_equal(r.pose[:, to - 1, 0], h["robot_x"])
    np.testing.assert_array_equal(r.pose[:, to - 1, 1], h["robot_y"])
    # The case exercises the gate: an alarm is raised in it.
    assert any(h["alarm"])
