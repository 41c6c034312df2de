"""Benchmark: wall time per simulated second of the co-simulation through fmpy.

Prints a table for Scenario I with FdiMitigation in the attacked link (and, for
comparison, without it), each the median of several 15 s runs. The time includes fmpy's
ctypes calls, the Python master and unpacking and loading each FMU once per run; the
last lines time that start-up of each FMU on its own. `cargo xtask bench-steps` gives the
FMUs' own cost per step.

Usage: python cosim-tests/bench_cosim.py [--dist dist] [--repeat 5]
"""

import argparse
import os
import shutil
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cosim.scenario import Setup, run  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--dist", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "dist"))
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    cases = [
        ("Scenario I, attack, FdiMitigation (aux_rate)", Setup(scenario=1)),
        ("Scenario I, attack, no mitigation", Setup(scenario=1, mitigation=False)),
        ("Scenario II, attack, FdiMitigation (signal only)", Setup(scenario=2)),
    ]
    print(f"Wall time per simulated second (15 s runs at 50 ms steps, median of {args.repeat}):\n")
    print("| case | wall per simulated s [ms] | real-time factor |")
    print("|---|---:|---:|")
    for label, setup in cases:
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            run(setup, args.dist)
            times.append(time.perf_counter() - t0)
        per_s = float(np.median(times)) / setup.stop_time
        print(f"| {label} | {per_s * 1e3:.1f} | {1.0 / per_s:.0f}x |")
    print("\nStart-up per run (fmpy's extract, then load and fmi2Instantiate), median of the repeats:\n")
    for name in ("RobotFormation", "AttackSource", "FdiMitigation"):
        path = os.path.join(args.dist, name + ".fmu")
        unpack, load = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            md = read_model_description(path)
            folder = extract(path)
            t1 = time.perf_counter()
            slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=name, instanceName="bench")
            slave.instantiate()
            t2 = time.perf_counter()
            slave.freeInstance()
            shutil.rmtree(folder, ignore_errors=True)
            unpack.append(t1 - t0)
            load.append(t2 - t1)
        size = os.path.getsize(path) / 2**20
        print(f"- {name} ({size:.1f} MiB): unpack {np.median(unpack) * 1e3:.1f} ms, load + instantiate {np.median(load) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
