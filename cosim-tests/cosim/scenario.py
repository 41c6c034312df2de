"""The paper's closed-loop experiments (§4.B): four robots, an attack on one position
link, with or without the mitigation FMU in that link.

- Scenario I: the leader's own x sensor -> controller link, `link[1,1].x`. The mitigation
  may use the leader's wheel odometry `robot[1].vx_odom` as `aux_rate`.
- Scenario II: the leader's x as received by robot 2, `link[1,2].x`. Signal only: the
  receiver has nothing but what the link carries.

The master runs at the robots' sample period. At each communication point it reads the
robots' sensors, routes the attacked link through AttackSource and (optionally)
FdiMitigation — both have direct feedthrough, so their outputs answer the inputs set at
the same instant — wires every other link directly, then steps all FMUs.
"""

import os
from dataclasses import dataclass, field

import numpy as np

from .fmu import Fmu

N = 4
# The links of RobotFormation: every edge of the adjacency matrix and each robot's own sensor.
ADJACENCY = [[0, 0, 0, 0], [1, 0, 1, 1], [1, 1, 0, 1], [1, 1, 1, 0]]
LINKS = [(j, i) for i in range(1, N + 1) for j in range(1, N + 1) if i == j or ADJACENCY[i - 1][j - 1]]
SCENARIO_LINK = {1: (1, 1, "x"), 2: (1, 2, "x")}


@dataclass
class Run:
    """What one co-simulation recorded (arrays over time)."""

    time: np.ndarray
    pose: np.ndarray  # (T, N, 3): x, y, theta
    reference: np.ndarray  # (T, N, 2): each robot's reference point
    link: dict = field(default_factory=dict)  # y, y_attacked, y_corrected, a, attack_estimate, alarm, ...


@dataclass
class Setup:
    scenario: int = 1
    attack: bool = True
    mitigation: bool = True
    use_aux: bool = True
    noise_std: float = 0.02
    seed: int = 1
    stop_time: float = 15.0
    step: float = 0.05
    attack_parameters: dict = field(default_factory=dict)
    mitigation_parameters: dict = field(default_factory=dict)
    plant_parameters: dict = field(default_factory=dict)
    # Another attacked link than the scenario's: (from, to, "x" or "y"), 1-based robots.
    link: tuple = None
    # A link between two robots relative to the receiver: its own position sensor (same
    # axis) is FdiMitigation's `y_reference`, its odometry is taken off `aux_rate` (README,
    # "Relative links"; set `rate_limit` to the difference's, 4, and `pass_wideband` in
    # mitigation_parameters).
    relative: bool = False


def run(setup: Setup, dist: str, link_filter=None) -> Run:
    """`link_filter`, when given, replaces the FdiMitigation FMU in the attacked link: an
    object whose `correct(k, t, y_attacked, aux_rate, y_reference)` returns `y_corrected`,
    `attack_estimate`, `alarm`, `residual_score` and `status` of sample k (the field
    simulator passes the link through the zenoh bridge this way); `y_reference` is None
    unless the link is relative."""
    plant = Fmu(
        os.path.join(dist, "RobotFormation.fmu"),
        "robots",
        {"noise_std": setup.noise_std, "seed": setup.seed, "sample_period": setup.step, **setup.plant_parameters},
        stop_time=setup.stop_time,
    )
    attack = mitigation = None
    j, i, axis = setup.link or SCENARIO_LINK[setup.scenario]
    if setup.attack:
        attack = Fmu(os.path.join(dist, "AttackSource.fmu"), "attack", {"sample_period": setup.step, **setup.attack_parameters}, stop_time=setup.stop_time)
    if setup.mitigation and link_filter is None:
        own_sensor = j == i if setup.link else setup.scenario == 1
        params = {"sample_period": setup.step, "use_aux_rate": setup.use_aux and own_sensor, **setup.mitigation_parameters}
        mitigation = Fmu(os.path.join(dist, "FdiMitigation.fmu"), "mitigation", params, stop_time=setup.stop_time)
    try:
        fields = ["x", "y", "theta", "x_meas", "y_meas", "vx_odom", "vy_odom", "ref_x", "ref_y"]
        out_vrs = [plant.vr(f"robot[{r}].{f}") for r in range(1, N + 1) for f in fields]
        link_vrs = [plant.vr(f"link[{a},{b}].{ax}") for (a, b) in LINKS for ax in "xy"]
        attacked_index = LINKS.index((j, i)) * 2 + "xy".index(axis)
        steps = int(round(setup.stop_time / setup.step))
        time = np.arange(steps) * setup.step
        pose = np.zeros((steps, N, 3))
        reference = np.zeros((steps, N, 2))
        rec = {k: np.zeros(steps) for k in ["y", "y_attacked", "y_corrected", "a", "attack_estimate", "alarm", "aux_rate", "residual_score", "complexity_level", "selected_model", "status"]}
        for k in range(steps):
            t = k * setup.step
            out = np.array(plant.get_reals(out_vrs)).reshape(N, len(fields))
            pose[k] = out[:, 0:3]
            reference[k] = out[:, 7:9]
            meas = out[:, 3:5]
            values = [meas[a - 1][0 if ax == "x" else 1] for (a, b) in LINKS for ax in "xy"]
            y = values[attacked_index]
            y_att, a = y, 0.0
            if attack is not None:
                attack.set({"y": y})
                y_att, a = attack.get("y_attacked"), attack.get("a")
            y_cor, a_hat, alarm, score, level, model, status = y_att, 0.0, False, 0.0, 0, 0, 0
            aux = out[j - 1][5 if axis == "x" else 6]
            inputs = {"y_measured": y_att}
            if setup.relative and j != i:
                inputs["y_reference"] = meas[i - 1][0 if axis == "x" else 1]
                aux -= out[i - 1][5 if axis == "x" else 6]
            inputs["aux_rate"] = aux
            if link_filter is not None and setup.mitigation:
                y_cor, a_hat, alarm, score, status = link_filter.correct(k, t, y_att, aux, inputs.get("y_reference"))
            elif mitigation is not None:
                mitigation.set(inputs)
                y_cor, a_hat, alarm = mitigation.get("y_corrected"), mitigation.get("attack_estimate"), mitigation.get("alarm")
                score = mitigation.get("residual_score")
                level, model = mitigation.get("complexity_level"), mitigation.get("selected_model")
                status = mitigation.get("status")
            values[attacked_index] = y_cor
            plant.set_reals(link_vrs, values)
            for key, val in zip(rec, [y, y_att, y_cor, a, a_hat, alarm, aux, score, level, model, status]):
                rec[key][k] = val
            for f in (plant, attack, mitigation):
                if f is not None:
                    f.step(t, setup.step)
        return Run(time=time, pose=pose, reference=reference, link=rec)
    finally:
        for f in (plant, attack, mitigation):
            if f is not None:
                f.close()


def attacked_robot(scenario: int) -> int:
    """Index (0-based) of the robot whose controller reads the attacked link."""
    return SCENARIO_LINK[scenario][1] - 1


def deviation(a: Run, b: Run, robot: int) -> np.ndarray:
    """Distance between the true paths of one robot in two runs, per sample."""
    return np.hypot(*(a.pose[:, robot, :2] - b.pose[:, robot, :2]).T)


def formation_error(r: Run) -> np.ndarray:
    """Per sample, the largest distance of a follower from its place in the square
    relative to the leader, (T,)."""
    offsets = np.array([[0, 0], [3, 0], [3, 3], [0, 3]], float)
    rel = r.pose[:, 1:, :2] - r.pose[:, :1, :2] - offsets[1:]
    return np.hypot(rel[..., 0], rel[..., 1]).max(axis=1)
