"""The field simulator (issue 10, item 4): the robots played live at 20 Hz, their attacked
link carried over zenoh through `fdi-bridge`.

The RobotFormation FMU runs in real time through fmpy (one step per 50 ms of wall-clock
time); the attacked measurement link is published on `robot/<id>/pose/measured` (with the
odometry rate on `robot/<id>/odom/rate` where the scenario uses it, and, on a relative link,
the receiving robot's own position sensor on `robot/<id>/own/x` as the reference) after the
attack source has changed it, as an attacker on the wire would; the bridge's corrected value
for that sample goes back into the plant. A correction that has not come back within `deadline`
seconds of the put is late: the plant keeps the last corrected value it had, and the
sample is counted.

Usage: python cosim-tests/field_sim.py [--dist dist] [--scenario 2] [--relative]
"""

import argparse
import os
import sys
import tempfile
import threading
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bridge_peer import BridgeProcess, measurement, record, session  # noqa: E402
from cosim.scenario import SCENARIO_LINK, Setup, attacked_robot, deviation, run  # noqa: E402


class BridgeLink:
    """The attacked link through the bridge, paced at the sample period."""

    def __init__(self, z, stream, use_rate, period, deadline=0.04):
        self.z, self.stream, self.use_rate, self.period, self.deadline = z, stream, use_rate, period, deadline
        self.records = {}
        self.cond = threading.Condition()
        self.sub = z.declare_subscriber(f"robot/{stream}/pose/record", self._on)
        self.late = 0
        self.latencies = []
        self.last = None
        self.t0 = None

    def _on(self, sample):
        r = record(sample.payload)
        with self.cond:
            self.records[r[0]] = r
            self.cond.notify_all()

    def correct(self, k, t, y_attacked, aux, reference=None):
        if self.t0 is None:
            self.t0 = time.monotonic()
        wait = self.t0 + k * self.period - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        sent = time.monotonic()
        if self.use_rate:
            self.z.put(f"robot/{self.stream}/odom/rate", measurement(k, t, aux))
        if reference is not None:
            self.z.put(f"robot/{self.stream}/own/x", measurement(k, t, reference))
        self.z.put(f"robot/{self.stream}/pose/measured", measurement(k, t, y_attacked))
        with self.cond:
            got = self.cond.wait_for(lambda: k in self.records, timeout=self.deadline)
            r = self.records.get(k)
        if not got:
            self.late += 1
            if self.last is None:
                return y_attacked, 0.0, False, 0.0, 3
            return self.last
        self.latencies.append(time.monotonic() - sent)
        _, _, _, y_cor, est, alarm, status, score = r
        self.last = (y_cor, est, alarm, score, status)
        return self.last


def through_the_bridge(setup, dist, workdir):
    """Runs `setup` with the attacked link through a fresh bridge; returns the run and the
    link (its counts of late samples and its latencies)."""
    j, i, _ = setup.link or SCENARIO_LINK[setup.scenario]
    use_rate = setup.use_aux and (j == i if setup.link else setup.scenario == 1)
    config = {
        "name": "field",
        "keys": {"rate": "robot/*/odom/rate", **({"reference": "robot/*/own/x"} if setup.relative else {})},
        "filter": {"sample_period": setup.step, "use_aux_rate": use_rate, **setup.mitigation_parameters},
        "stale_after": 5.0,
    }
    b = BridgeProcess(workdir, config)
    z = session([b.endpoint])
    try:
        link = BridgeLink(z, f"r{i}", use_rate, setup.step)
        time.sleep(0.5)
        r = run(setup, dist, link_filter=link)
        link.stats = b.stats(z)
        return r, link
    finally:
        z.close()
        b.stop()


def setup(scenario, relative=False):
    """Scenario `scenario` with its chirp, mitigated; relative: Scenario II's link taken
    relative to robot 2's own sensor, on the settings a connected reference takes
    (README, "Relative links")."""
    if relative:
        return Setup(scenario=scenario, relative=True)
    return Setup(scenario=scenario)


def compare(scenario, dist, workdir, relative=False):
    """Scenario `scenario` (chirp, mitigated) through the co-simulation and through the
    bridge: the attacked robot's deviation from the no-attack run in both."""
    clean = run(Setup(scenario=scenario, attack=False, mitigation=False), dist)
    cosim = run(setup(scenario, relative), dist)
    field, link = through_the_bridge(setup(scenario, relative), dist, workdir)
    robot = attacked_robot(scenario)
    return {
        "cosim": float(deviation(cosim, clean, robot).max()),
        "field": float(deviation(field, clean, robot).max()),
        "late": link.late,
        "samples": len(field.time),
        "same_corrections": bool(np.array_equal(cosim.link["y_corrected"], field.link["y_corrected"])),
        "latency_ms_p50": 1e3 * float(np.percentile(link.latencies, 50)) if link.latencies else float("nan"),
        "latency_ms_max": 1e3 * float(np.max(link.latencies)) if link.latencies else float("nan"),
        "cosim_run": cosim,
        "field_run": field,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dist", default="dist")
    ap.add_argument("--scenario", type=int, default=2)
    ap.add_argument("--relative", action="store_true", help="the link relative to the receiver's own sensor (Scenario II)")
    a = ap.parse_args()
    if a.relative and a.scenario != 2:
        ap.error("--relative: Scenario II's link is between two robots, Scenario I's is the leader's own")
    with tempfile.TemporaryDirectory() as tmp:
        c = compare(a.scenario, a.dist, tmp, a.relative)
    wiring = ", relative to robot 2's own sensor" if a.relative else ""
    print(f"Scenario {a.scenario}{wiring}, chirp, mitigated: the attacked robot's largest deviation from its no-attack path")
    print("| run | deviation [m] | late samples | correction latency p50 / max [ms] | corrections identical to the co-simulation |")
    print("|---|---:|---:|---:|---|")
    print(f"| co-simulation (fmpy, FdiMitigation.fmu) | {c['cosim']:.3f} | | | |")
    print(f"| field simulator through fdi-bridge (real time, 20 Hz) | {c['field']:.3f} | {c['late']} of {c['samples']} | {c['latency_ms_p50']:.2f} / {c['latency_ms_max']:.2f} | {'yes' if c['same_corrections'] else 'no'} |")


if __name__ == "__main__":
    main()
