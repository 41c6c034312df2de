"""Seeded random call sequences against each FMU: whatever the order and the values, every
call answers OK, Warning, Discard or Error (never Fatal, which would mean a panic inside),
the process survives, and each instance can still be freed."""

import ctypes
import random

import pytest
from fmpy.fmi1 import FMICallException

from conftest import NAMES

ERROR = 3
FATAL = 4


def random_calls(r, rnd, n):
    s = r.slave
    vrs = list(r.vr.values()) + [9999, 0, 4242]
    reals = [0.0, 1.0, -1.0, 0.05, 1e300, -1e-300, float("nan"), float("inf"), -float("inf")]
    state = [None]
    t = [0.0]

    def do_step():
        h = rnd.choice([0.05, 0.1, 0.0, -0.05, 0.025, 1e-12, float("nan")])
        cur = t[0] if rnd.random() < 0.8 else rnd.choice([0.0, 1.0, -1.0, float("nan")])
        s.doStep(cur, h)
        t[0] = cur + h

    def get_state():
        state[0] = s.getFMUstate()

    def set_state():
        if state[0] is not None:
            s.setFMUstate(state[0])

    def serialize():
        if state[0] is not None:
            blob = s.serializeFMUstate(state[0])
            cut = rnd.choice([len(blob), len(blob) // 2, 3])
            try:
                s.deSerializeFMUstate(blob[:cut])
            except FMICallException as e:
                # A truncated state is refused with fmi2Error (not Discard, not Fatal).
                assert cut == len(blob) or e.status == ERROR, f"truncated state answered {e.status}"
                raise
            if cut < len(blob):
                pytest.fail(f"a state truncated to {cut} of {len(blob)} bytes was accepted")

    actions = [
        lambda: s.setupExperiment(startTime=rnd.choice([0.0, 1.0, float("nan")]), stopTime=rnd.choice([None, 10.0, -1.0])),
        s.enterInitializationMode,
        s.exitInitializationMode,
        do_step,
        lambda: s.setReal([rnd.choice(vrs)], [rnd.choice(reals)]),
        lambda: s.getReal([rnd.choice(vrs)]),
        lambda: s.setInteger([rnd.choice(vrs)], [rnd.choice([0, 1, -1, 3, 99, 2**31 - 1])]),
        lambda: s.getInteger([rnd.choice(vrs)]),
        lambda: s.setBoolean([rnd.choice(vrs)], [rnd.choice([True, False])]),
        lambda: s.getBoolean([rnd.choice(vrs)]),
        lambda: s.getString([rnd.choice(vrs)]),
        get_state,
        set_state,
        serialize,
        s.terminate,
        s.reset,
        lambda: s.setDebugLogging(rnd.choice([True, False]), rnd.choice([[], ["logEvents"], ["nonsense"]])),
        lambda: s.getRealStatus(rnd.choice([0, 1, 2, 3, 7])),
        lambda: s.getBooleanStatus(rnd.choice([0, 3])),
    ]
    statuses = []
    for _ in range(n):
        try:
            rnd.choice(actions)()
            statuses.append(0)
        except FMICallException as e:
            statuses.append(e.status)
    return statuses


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("seed", range(5))
def test_random_call_sequences_never_crash_or_go_fatal(raw, name, seed):
    r = raw(name).instantiate()
    statuses = random_calls(r, random.Random(seed), 400)
    assert FATAL not in statuses
    assert all(st in (0, 1, 2, 3) for st in statuses)
    assert any(st == 3 for st in statuses), "the sequence did exercise error paths"


def test_errors_in_random_sequences_are_all_reported(raw):
    r = raw("FdiMitigation").instantiate()
    statuses = random_calls(r, random.Random(42), 400)
    logged_errors = [m for st, _, m in r.messages if st == 3]
    assert len(logged_errors) == statuses.count(3), "every fmi2Error comes with a logger message"
    assert all(m.startswith("fmi2") for m in logged_errors)
