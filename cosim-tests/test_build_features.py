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
    """`{("name version", host): set(features)}` of `cargo tree` with the given selection.
    Host units (build scripts' dependencies, proc macros and what they use) are compiled
    apart from the target's, with features of their own: a host crate whose features drift
    rebuilds every build script under it (tract-linalg's, hence tract)."""
    out = subprocess.run(
        ["cargo", "tree", "--offline", *args, "-f", "{p}|{f}", "--prefix", "indent"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    found = {}
    host_at = {}  # level -> whether the node there is a host unit
    section = {}  # level -> the header ([build-dependencies], ...) the nodes there fall under
    for line in out.splitlines():
        body = line.lstrip("│├└─ \u00a0")
        level = (len(line) - len(body)) // 4
        if body.startswith("["):
            # A header is indented like its parent and holds the parent's next children.
            section[level + 1] = body
            continue
        for deeper in [k for k in section if k > level]:
            del section[deeper]
        name, _, feats = body.partition("|")
        parts = name.split()
        if len(parts) < 2:
            continue
        parent_host = host_at.get(level - 1, False) if level else False
        host = parent_host or section.get(level) == "[build-dependencies]" or "(proc-macro)" in name
        host_at[level] = host
        feats = feats.replace(" (*)", "").strip()
        found.setdefault((f"{parts[0]} {parts[1]}", host), set()).update(f for f in feats.split(",") if f)
    return found


def test_the_fmu_build_and_the_test_build_resolve_the_same_features():
    fmu = features([a for c in FMU_CRATES for a in ("-p", c)] + ["-e", "normal,build"])
    tests = features(["--workspace", "-e", "normal,build,dev"])
    assert any(k[0].startswith("tract-core") for k in fmu), "the FMU build includes tract"
    assert any(host for (_, host) in fmu), "build dependencies are told apart"
    drift = {k: sorted(tests[k] - fmu[k]) for k in fmu if k in tests and tests[k] != fmu[k]}
    assert not drift, f"add these features to workspace-hack/Cargo.toml ([build-dependencies] for host = True): {drift}"
