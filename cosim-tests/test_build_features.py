"""The FMU build (`cargo xtask package`: the three FMU crates) and the test build
(`cargo test --workspace`, dev-dependencies included) must resolve every shared
dependency with the same features, or the test build compiles tract and what depends on
it a second time. `workspace-hack/Cargo.toml` lists the features the test build adds;
this test fails when a change makes the two drift apart, and names what to add there."""

import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FMU_CRATES = ["robot-formation-fmu", "attack-source-fmu", "fdi-mitigation-fmu"]


def features(args):
    """`{"name version": set(features)}` of `cargo tree` with the given selection."""
    out = subprocess.run(
        ["cargo", "tree", "--offline", *args, "-f", "{p} {f}", "--prefix", "none"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    found = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) < 2:
            continue
        feats = set(parts[2].split(",")) if len(parts) > 2 and not parts[2].startswith("(") else set()
        found.setdefault(f"{parts[0]} {parts[1]}", set()).update(feats)
    return found


def test_the_fmu_build_and_the_test_build_resolve_the_same_features():
    fmu = features([a for c in FMU_CRATES for a in ("-p", c)] + ["-e", "normal,build"])
    tests = features(["--workspace", "-e", "normal,build,dev"])
    assert "tract-core" in " ".join(fmu), "the FMU build includes tract"
    drift = {k: sorted(tests[k] - fmu[k]) for k in fmu if k in tests and tests[k] != fmu[k]}
    assert not drift, f"add these features to workspace-hack/Cargo.toml: {drift}"
