"""Hostile tests of the three packaged FMUs through raw ctypes (see hostile/).

Every case runs in a child process (hostile.harness.run_category): a crash or a hang fails
the category's test and names the case index. Per category the test asserts no crash, no
hang, no non-finite output and no violation of the contract (hostile/cases.py), prints the
counts and writes them to out/hostile/summary.json.

Run: FDI_DIST=/tmp/hostile-dist .venv/bin/python -m pytest -q cosim-tests/test_hostile.py
"""

import json
import os
import shutil
import tempfile
import time
import zipfile

import pytest

from conftest import DIST, NAMES
from hostile import harness

SUMMARY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "out", "hostile", "summary.json")
CATEGORIES = [f"state:{n}" for n in ("AttackSource", "FdiMitigation", "RobotFormation")] + [
    "params", "inputs", "handles", "messages", "models", "commpoint"]


@pytest.fixture(scope="module")
def root():
    """The three FMUs unzipped once into a temp folder, shared by all child processes, and the
    genuine FMU states the state cases are made from (computed in a child)."""
    d = tempfile.mkdtemp(prefix="hostile-fmus-")
    for name in NAMES:
        path = os.path.join(DIST, name + ".fmu")
        assert os.path.isfile(path), f"{path} is missing: run `cargo xtask package` first"
        with zipfile.ZipFile(path) as z:
            z.extractall(os.path.join(d, name))
        so = os.path.join(d, name, "binaries", "linux64", name + ".so")
        os.chmod(so, 0o755)
    os.environ["HOSTILE_ROOT"] = d
    harness.prepare(d)
    started = time.perf_counter()
    yield d
    _write_summary({"_suite": {"dist": os.path.abspath(DIST), "wall_s": time.perf_counter() - started}})
    shutil.rmtree(d, ignore_errors=True)


def _write_summary(entry):
    os.makedirs(os.path.dirname(SUMMARY), exist_ok=True)
    try:
        with open(SUMMARY) as f:
            data = json.load(f)
    except (OSError, ValueError):
        data = {}
    data.update(entry)
    with open(SUMMARY + ".tmp", "w") as f:
        json.dump(data, f, indent=1, default=str)
    os.replace(SUMMARY + ".tmp", SUMMARY)


def _report(s):
    lines = [f"{s['category']}: {s['cases']} cases, ran {s['ran']}, skipped {s['skipped']}, accepted {s['accepted']}, refused {s['refused']}, "
             f"crashes {s['crashes']}, hangs {s['hangs']}, non-finite {s['nonfinite']}, slow {s['slow']}, "
             f"violations {s['violations']}, max case {s['max_case_s']:.2f} s, wall {s['wall_s']:.1f} s"]
    for e in s["crash_examples"] + s["hang_examples"]:
        lines.append(f"  {e['kind']} at case {e['i']} ({e.get('case')}): rc {e.get('rc')}, "
                     f"confirmed alone: {e.get('confirmed_alone')} {e.get('stderr', '')[-300:]}")
    for v in s["violation_examples"]:
        lines.append(f"  case {v['i']} ({v['case']}): {v['what'][:400]}")
    for n in s["notes"][:8]:
        lines.append(f"  note: {n[:300]}")
    return "\n".join(lines)


@pytest.mark.parametrize("category", CATEGORIES)
def test_hostile(root, category, capsys):
    """No crash, no hang, no non-finite output, no contract violation in the category."""
    s = harness.run_category(category, root)
    _write_summary({category: s})
    text = _report(s)
    with capsys.disabled():  # the counts are shown whether the test passes or not
        print("\n" + text.split("\n")[0])
    assert s["crashes"] == 0, text
    assert s["hangs"] == 0, text
    assert s["skipped"] == 0, text
    assert s["nonfinite"] == 0, text
    assert s["slow"] == 0, text
    assert s["violations"] == 0, text
