"""`python -m models.train all` reproduces every committed model and number:

1. `forecasters`   the five networks, AR(p), persistence; ONNX + parity tensors
2. `classifier`    the complexity classifier CNN at ζ = 32, 64, 128 and 227 (227 with --threads 1)
3. `times`         `cargo run --release -p fdi-tools --bin measure-times` (Rust/tract)
4. `sweep-times`   tract time at ζ = 227 on an untrained export (not committed; measured before
                   ζ = 227 was trained, kept in results.json for comparison)
5. `select`        assignment (eq 3.12), τ_c, selection (eq 3.13) -> models/selection.json
6. `overlap`       Table 4.8: a classifier per overlap L, RMSE and time split in Rust (overlap-times)
7. `literature`    Table 4.9: the literature's mitigators, Bagging, XGBoost, Kalman filters, AR, persistence
8. `report`        models/REPORT.md, from the committed results of both variants (no torch needed;
                   `report --check` compares instead of writing, as the test suite does)

`tables` runs `all` for both benchmark variants and skips every step whose inputs did not
change (content hash; see tables.py), then the report.

And, apart from those: `plant` trains the base forecasters on the plant's own signals
(`cargo xtask plant-data`) into models/plant/ (issue 11), `plant-stage1` its Stage I
classifier (frames at the plant's rate, levels = the base model that wins the window in
hindsight), `plant-select` writes its selection.json (after `measure-times -- --models
models/plant`).

Each step is also `python -m models.train STEP [args]`. The data comes from the Rust
generator (`stage1 generate`), run by the steps that need it.

`python -m models.train --benchmark faithful STEP ...` runs a step on the benchmark variant
that follows the paper's text (band-limited class 3, no parameter jumps; its set lives in
models/faithful/, its data in out/models/faithful/). On that variant `all` trains the
classifier at ζ = 32 only.
"""

import os
import subprocess
import sys

# The variant is read by `common` when the steps are imported, so it is set first.
if len(sys.argv) > 2 and sys.argv[1] == "--benchmark":
    os.environ["FDI_BENCHMARK"] = sys.argv[2]
    del sys.argv[1:3]

import importlib

from .common import BENCHMARK, MODELS, REPO

# step -> (module, function); a step's module is imported when it runs, so that the steps
# that need no torch (report) run without it.
STEPS = {
    "forecasters": ("train_forecasters", "main"),
    "classifier": ("train_classifier", "main"),
    "sweep-times": ("sweep", "main"),
    "select": ("select", "main"),
    "report": ("report", "main"),
    "plant": ("plant", "main"),
    "plant-stage1": ("plant_stage1", "main"),
    "plant-select": ("plant", "select_main"),
    "overlap": ("overlap", "main"),
    "literature": ("literature", "main"),
    "tables": ("tables", "main"),
}


def step(name):
    module, function = STEPS[name]
    return getattr(importlib.import_module(f"{__package__}.{module}"), function)


def times(argv):
    cmd = ["cargo", "run", "--release", "-q", "-p", "fdi-tools", "--bin", "measure-times", "--", *argv]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=REPO, check=True, env=os.environ.copy())


def main():
    if len(sys.argv) < 2 or sys.argv[1] not in [*STEPS, "times", "all"]:
        print(__doc__)
        sys.exit(2)
    name, argv = sys.argv[1], sys.argv[2:]
    if name == "times":
        times(argv)
        return
    if name != "all":
        step(name)(argv)
        return
    step("forecasters")([])
    if BENCHMARK != "segments":
        step("classifier")(["--zeta", "32"])
        times(["--models", str(MODELS), "--out", str(MODELS / "times.json")])
        step("select")(["--zeta", "32"])
        step("overlap")([])
        step("literature")([])
        step("report")([])
        return
    for zeta in ("32", "64", "128"):
        step("classifier")(["--zeta", zeta])
    # ζ = 227 on one torch thread, the other core left to other work (as committed).
    step("classifier")(["--zeta", "227", "--threads", "1"])
    times([])
    step("sweep-times")(["--zeta", "227"])
    step("select")([])
    step("overlap")([])
    step("literature")([])
    step("report")([])


if __name__ == "__main__":
    main()
