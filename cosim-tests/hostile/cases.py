"""The hostile cases: deterministic generators (`generate(category)` gives a list of plain
JSON-able dicts, the same on every run) and the checks (`run(category, case)` gives a result
dict with `accepted`, `refused`, `nonfinite` and `violations`).

A violation is a broken contract item, phrased "<item>: <what happened>" so the parent can
group them. The contract (what the FMUs promise under hostile use):

* never fmi2Fatal, never a crash or a hang, every case within 2 s;
* every fmi2Error (and fmi2Fatal, and every NULL from fmi2Instantiate) comes with a logger
  message of status >= fmi2Error from that call (checked on every call, see `_call_checks`);
* a refused FMU state leaves the instance exactly as it was; an accepted one leaves every
  Real output finite; truncated states and other FMUs' states are refused;
* every Real output of FdiMitigation and RobotFormation is finite whatever the inputs;
* hostile parameters and steps are answered in bounded time;
* handles that are not live instances of this FMU give fmi2Error, never a crash;
* messages show '%' once and non-UTF-8 text lossily; log categories are independent;
  fmi2Terminated is fmi2False;
* model files are read only from inside resources/, never block, are checked.
"""

import ctypes
import json
import math
import os
import random
import re
import resource
import shutil
import struct
import tempfile
import time

from hostile import harness as H
from hostile.harness import ERROR, FATAL, OK, WARNING, DISCARD, Instance, finite, library

H_STEP = 0.05
WARM_STEPS = 40
COMPARE_STEPS = 20

# --------------------------------------------------------------------------- helpers


def _bits(values):
    return struct.pack(f"<{len(values)}d", *values)


class Checker:
    """Collects the violations of one case and checks every FMI call it is shown."""

    def __init__(self):
        self.violations = []
        self.nonfinite = 0
        self.notes = []

    def fail(self, what):
        self.violations.append(what)

    def status(self, inst, fn, st, allow_silent=False):
        """The checks every call gets: no Fatal; an Error/Fatal has an error message."""
        if st == FATAL:
            self.fail(f"fatal: {fn} returned fmi2Fatal: {_msgs(inst)}")
        if st >= ERROR and not allow_silent and not inst.errors():
            self.fail(f"error without message: {fn} returned {H.STATUS_NAMES[st]} with no logger message of status >= fmi2Error")
        return st

    def outputs_finite(self, inst, where):
        st, values = inst.outputs()
        self.status(inst, "fmi2GetReal", st)
        if st in (OK, WARNING) and not finite(values):
            self.nonfinite += 1
            names = [v.name for v in inst.md.variables if v.vr in inst.md.reals("output")]
            bad = {n: x for n, x in zip(names, values) if not math.isfinite(x)}
            self.fail(f"non-finite output: {where}: {bad}")
            return False
        return True

    def result(self, **extra):
        r = {"violations": self.violations, "nonfinite": self.nonfinite, "notes": self.notes}
        r.update(extra)
        return r


def _msgs(inst, n=3):
    return "; ".join(m.text[:200] for m in inst.last[:n])


def describe(case):
    return case.get("desc", json.dumps(case)[:120])


# --------------------------------------------------------------------------- inputs that move

def _drive_inputs(inst, k):
    """The moving input of sample k (before the step from k*h): a slow sine on every Real
    input; FdiMitigation gets a +3 step in y_measured at samples 25..31 (raises the alarm)."""
    name = inst.md.model_name
    vrs = inst.md.reals("input")
    if name == "FdiMitigation":
        y = math.sin(0.1 * k) + 0.02 * k + (3.0 if 25 <= k < 32 else 0.0)
        return inst.set_real([inst.md.vr("y_measured"), inst.md.vr("aux_rate")], [y, 0.1 * math.cos(0.1 * k) + 0.02])
    starts = [float(v.start or 0.0) for v in inst.md.variables if v.type == "Real" and v.causality == "input"]
    return inst.set_real(vrs, [s + 0.3 * math.sin(0.05 * k + j) for j, s in enumerate(starts)])


PARAMS = {
    "AttackSource": {"kind": 7, "replay_delay": 0.5, "t_start": 0.5},  # replay: the state holds history
    "FdiMitigation": {"warmup": 10},
    "RobotFormation": {},
}


def _warm_instance(name, steps=WARM_STEPS, **kw):
    """A fresh instance after instantiate, setup, init and `steps` steps of the moving input."""
    inst = Instance(name, **kw)
    assert inst, f"{name}: fmi2Instantiate failed: {inst.last}"
    st = inst.initialize(PARAMS[name])
    assert st <= WARNING, f"{name}: initialisation failed: {inst.last}"
    for k in range(steps):
        _drive_inputs(inst, k)
        st = inst.do_step(H_STEP, t=k * H_STEP)
        assert st <= WARNING, f"{name}: warm-up step {k} failed: {inst.last}"
    inst.time = steps * H_STEP
    return inst


def _continue(inst, checker, k0, n, record=True, where=""):
    """n more samples from sample k0 (the time is k0*h): set inputs, doStep, read outputs.
    Returns the list of output tuples (bytes), or None when a step was refused."""
    out = []
    for k in range(k0, k0 + n):
        checker.status(inst, "fmi2SetReal", _drive_inputs(inst, k))
        st = checker.status(inst, "fmi2DoStep", inst.call("fmi2DoStep", k * H_STEP, H_STEP, 1))
        if st >= ERROR:
            return None if not record else out + [None]
        s, values = inst.outputs()
        checker.status(inst, "fmi2GetReal", s)
        if not finite(values):
            checker.nonfinite += 1
            checker.fail(f"non-finite output: {where} step {k}: {values}")
        out.append(_bits(values))
    return out


def _state_instance(name):
    """The warm instance of the state cases. FdiMitigation gets no resource location
    (least_squares needs none): loading the learned models costs 6 ms an instance, 8x the
    rest of a case, and the state holds no model, so the fuzzed bytes are the same kind."""
    return _warm_instance(name, location=None if name == "FdiMitigation" else True)


_TWIN = {}


def twin_outputs(name):
    """The outputs over COMPARE_STEPS steps after the warm-up of an instance that got no
    hostile call: the reference every refused case is compared with, bit for bit."""
    if name not in _TWIN:
        inst = _state_instance(name)
        c = Checker()
        _TWIN[name] = _continue(inst, c, WARM_STEPS, COMPARE_STEPS)
        assert not c.violations, c.violations
        inst.free()
    return _TWIN[name]


# --------------------------------------------------------------------------- 1. FMU states

STATE_FILE = "{}.state"


def good_state(name):
    """The serialized state after the warm-up (cached under HOSTILE_ROOT)."""
    path = os.path.join(H.fmu_root(), STATE_FILE.format(name))
    if not os.path.exists(path):
        inst = _state_instance(name)
        st, s = inst.get_state()
        assert st == OK, inst.last
        st, blob = inst.serialize(s)
        assert st == OK, inst.last
        inst.free_state(s)
        inst.free()
        tmp = path + f".{os.getpid()}"
        with open(tmp, "wb") as f:
            f.write(blob)
        os.replace(tmp, path)
    with open(path, "rb") as f:
        return f.read()


def _length_fields(blob):
    """Offsets of little-endian integers that look like lengths or counts: an 8-byte value
    in 1..1_000_000 at any offset, and 4-byte values in 1..100_000 (deduplicated)."""
    u64, u32 = [], []
    for o in range(len(blob) - 7):
        v = int.from_bytes(blob[o:o + 8], "little")
        if 1 <= v <= 1_000_000:
            u64.append(o)
    for o in range(len(blob) - 3):
        v = int.from_bytes(blob[o:o + 4], "little")
        if 1 <= v <= 100_000 and o not in u64:
            u32.append(o)
    return u64, u32


def _state_cases(name):
    blob = good_state(name)
    n = len(blob)
    rnd = random.Random(1000 + H.NAMES.index(name))
    cases = []

    def add(kind, desc, **kw):
        cases.append(dict(fmu=name, kind=kind, desc=f"{name} {desc}", **kw))

    add("good", "the genuine state (control)", edits=[])
    # Every truncation 0..n-1 (the states are a few kB, so no sampling is needed).
    for length in range(n):
        add("truncate", f"truncated to {length} of {n} bytes", length=length)
    # xor 0xFF at every position, xor 0x01 at every third position.
    for pos in range(n):
        add("edit", f"byte {pos} xor 0xFF", edits=[[pos, 1, "xor", 0xFF]])
    for pos in range(0, n, 3):
        add("edit", f"byte {pos} xor 0x01", edits=[[pos, 1, "xor", 0x01]])
    # Length-looking integers set to huge values.
    u64, u32 = _length_fields(blob)
    for o in u64:
        for v in (2**62, 2**32, 0xFFFFFFFF, 2**64 - 1):
            add("edit", f"u64 at {o} ({int.from_bytes(blob[o:o+8], 'little')}) set to {v:#x}", edits=[[o, 8, "set", v]])
    for o in u32:
        add("edit", f"u32 at {o} ({int.from_bytes(blob[o:o+4], 'little')}) set to 0xFFFFFFFF", edits=[[o, 4, "set", 0xFFFFFFFF]])
    # Huge varints (the body's lengths and counters are LEB128 varints): one byte replaced
    # by a 10-byte varint near 2**63 or by 0xFFFFFFFF's 5-byte form, at every 5th position.
    header = _header_length(blob)
    for pos in range(header, n, 5):
        add("edit", f"byte {pos} replaced by the varint 2**63-1", edits=[[pos, 1, "splice", bytes([0xFF] * 8 + [0x7F])]])
        add("edit", f"byte {pos} replaced by the varint 0xFFFFFFFF", edits=[[pos, 1, "splice", bytes([0xFF] * 4 + [0x0F])]])
    # Random buffers, and the genuine header followed by random bytes.
    for length in (1, 7, 8, 16, 63, 64, 100, n - 1, n, n + 1, 2 * n, 4096, 65536):
        add("random", f"random buffer of {length} bytes", length=length, seed=rnd.randrange(2**32), keep=0)
        if length > header:
            add("random", f"genuine header + random bytes, {length} in all", length=length, seed=rnd.randrange(2**32), keep=header)
    for _ in range(40):  # genuine prefix of random length, the rest random, full length
        keep = rnd.randrange(header, n)
        add("random", f"genuine first {keep} bytes + random tail to {n}", length=n, seed=rnd.randrange(2**32), keep=keep)
    for length in (n + 1, n + 8, 2 * n):
        add("extend", f"genuine state + {length - n} trailing zero bytes", length=length)
    for other in H.NAMES:
        if other != name:
            add("other", f"the state of {other}", other=other)
    add("empty", "an empty buffer (valid pointer, size 0)", null=False)
    add("empty", "a NULL pointer with size 0", null=True, size=0)
    add("empty", "a NULL pointer with size 1000", null=True, size=1000)
    add("restore", "refusals, then the genuine state restores the twin's outputs")
    return cases


def _header_length(blob):
    """Magic (8 bytes) + u16 GUID length + the GUID + u32 state version: the prefix every
    state of this FMU shares (the postcard-encoded body follows)."""
    glen = int.from_bytes(blob[8:10], "little")
    return min(10 + glen + 4, len(blob) - 1)


def _make_blob(case, blob):
    kind = case["kind"]
    if kind == "truncate":
        return blob[: case["length"]]
    if kind in ("edit", "good"):
        b = bytearray(blob)
        for pos, width, op, v in case["edits"]:
            if op == "xor":
                b[pos] ^= v
            elif op == "splice":
                b[pos:pos + width] = v
            else:
                b[pos:pos + width] = (v & ((1 << (8 * width)) - 1)).to_bytes(width, "little")
        return bytes(b)
    if kind == "random":
        r = random.Random(case["seed"])
        tail = bytes(r.getrandbits(8) for _ in range(case["length"] - case["keep"]))
        return blob[: case["keep"]] + tail
    if kind == "extend":
        return blob + bytes(case["length"] - len(blob))
    if kind == "other":
        return good_state(case["other"])
    return b""


def run_state(case):
    """Feeds one hostile state to a warm instance: fmi2DeSerializeFMUstate, and fmi2SetFMUstate
    when that said OK; then compares the next 20 steps with the twin (refused) or checks them
    finite (accepted)."""
    name = case["fmu"]
    c = Checker()
    blob = good_state(name)
    twin = twin_outputs(name)
    inst = _state_instance(name)
    if case["kind"] == "restore":
        return _run_restore(inst, blob, twin, c)
    if case["kind"] == "empty" and case["null"]:
        s = ctypes.c_void_p()
        st1 = c.status(inst, "fmi2DeSerializeFMUstate", inst.call("fmi2DeSerializeFMUstate", None, case["size"], ctypes.byref(s)))
    else:
        st1, s = inst.deserialize(_make_blob(case, blob))
        c.status(inst, "fmi2DeSerializeFMUstate", st1)
    st2 = None
    if st1 == OK:
        st2 = c.status(inst, "fmi2SetFMUstate", inst.set_state(s))
    if s.value:
        inst.free_state(s)
    refused = st1 >= ERROR or (st2 is not None and st2 >= ERROR)
    accepted = st1 == OK and st2 == OK
    must_refuse = case["kind"] in ("truncate", "other", "empty") or (
        case["kind"] == "random" and case["keep"] == 0)
    if must_refuse and not refused:
        c.fail(f"not refused: {case['kind']} state answered {H.STATUS_NAMES[st1]}/{H.STATUS_NAMES[st2] if st2 is not None else '-'}")
    if case["kind"] == "good" and not accepted:
        c.fail(f"genuine state refused: {_msgs(inst)}")
    if refused or not accepted:
        # The instance must be exactly as before: it steps on from 40*h like the twin.
        out = _continue(inst, c, WARM_STEPS, COMPARE_STEPS, where="after a refused state")
        if out != twin:
            first = next((k for k, (a, b) in enumerate(zip(out, twin)) if a != b), len(out))
            what = "a step was refused" if None in out else "outputs differ"
            c.fail(f"refused state changed the instance: {what} at step {first} of {COMPARE_STEPS} "
                   f"(refusal: {_msgs(inst) if None in out else ''})")
    else:
        # Accepted: step on from the restored time; outputs finite, steps OK or Error.
        st, t = inst.get_real([0])
        t0 = t[0] if st == OK and math.isfinite(t[0]) else WARM_STEPS * H_STEP
        c.outputs_finite(inst, "right after an accepted state")
        for k in range(COMPARE_STEPS):
            _drive_inputs(inst, WARM_STEPS + k)
            st = c.status(inst, "fmi2DoStep", inst.call("fmi2DoStep", t0 + k * H_STEP, H_STEP, 1))
            if st >= ERROR:
                break
            c.outputs_finite(inst, f"step {k} after an accepted state")
    inst.free()
    return c.result(accepted=accepted, refused=refused)


def _run_restore(inst, blob, twin, c):
    """Some refusals, 10 more steps, then the genuine state: the twin's outputs again."""
    for bad in (blob[:10], blob[: len(blob) // 2], b"\0" * len(blob), blob[:-1]):
        st, s = inst.deserialize(bad)
        c.status(inst, "fmi2DeSerializeFMUstate", st)
        if st == OK:
            inst.set_state(s)
            inst.free_state(s)
    st_step = inst.call("fmi2DoStep", WARM_STEPS * H_STEP, H_STEP, 1)
    st, s = inst.deserialize(blob)
    c.status(inst, "fmi2DeSerializeFMUstate", st)
    if st != OK:
        c.fail(f"genuine state refused after refusals: {_msgs(inst)}")
        return c.result(refused=True)
    st = c.status(inst, "fmi2SetFMUstate", inst.set_state(s))
    inst.free_state(s)
    if st != OK:
        c.fail(f"genuine state refused after refusals: fmi2SetFMUstate: {_msgs(inst)}")
        return c.result(refused=True)
    out = _continue(inst, c, WARM_STEPS, COMPARE_STEPS)
    if out != twin:
        c.fail("restore after refusals: outputs differ from the twin")
    if st_step >= ERROR:
        c.notes.append("restore: a plain step after refused states was refused (the refusals broke the instance)")
    return c.result(accepted=True)


# --------------------------------------------------------------------------- 2. parameters

def _param_cases():
    cases = []
    for name in H.NAMES:
        for sp in (1e-12, 1e-9, 1e-7):
            if name == "AttackSource":
                for kind in range(8):
                    cases.append(dict(kind="period", fmu=name, sp=sp, params={"kind": kind, "replay_delay": 3600.0, "t_start": 0.0},
                                      desc=f"AttackSource sample_period {sp} kind {kind} replay_delay 3600"))
            elif name == "FdiMitigation":
                for fc in (0, 1):
                    cases.append(dict(kind="period", fmu=name, sp=sp, params={"forecaster": fc},
                                      desc=f"FdiMitigation sample_period {sp} forecaster {fc}"))
            else:
                cases.append(dict(kind="period", fmu=name, sp=sp, params={}, desc=f"RobotFormation sample_period {sp}"))
        for h in (1e6, 1e300, 1e9):
            variants = {"AttackSource": [{"kind": 7, "replay_delay": 3600.0, "t_start": 0.0}, {"kind": 6}, {"kind": 3}],
                        "FdiMitigation": [{"forecaster": 0}, {"forecaster": 1}],
                        "RobotFormation": [{}]}[name]
            for p in variants:
                cases.append(dict(kind="bigstep", fmu=name, h=h, params=p, desc=f"{name} {p} step h = {h}"))
    # Round robin over the FMUs, so that each worker's range sees all three.
    by_fmu = [[c for c in cases if c["fmu"] == n] for n in H.NAMES]
    return [c for group in _zip_longest(*by_fmu) for c in group if c is not None]


def _zip_longest(*lists):
    n = max(len(x) for x in lists)
    return [[x[i] if i < len(x) else None for x in lists] for i in range(n)]


def _timed(c, inst, fn, *args, what=""):
    t0 = time.perf_counter()
    st = inst.call(fn, *args)
    dt = time.perf_counter() - t0
    c.status(inst, fn, st)
    if dt > H.CASE_LIMIT_S:
        c.fail(f"slow call: {fn}{what} took {dt:.2f} s")
    return st


def run_params(case):
    """Tiny sample periods (then three steps of 0.05) and huge steps: bounded time, no
    Fatal, refusals with a message."""
    c = Checker()
    inst = Instance(case["fmu"])
    params = dict(case["params"])
    refused = False
    if case["kind"] == "period":
        inst.setup(0.0)
        st = inst.set_parameters(params)
        c.status(inst, "fmi2Set*", st)
        vr = inst.md.vr("sample_period")
        st = _timed(c, inst, "fmi2SetReal", H._vrs([vr]), 1, (ctypes.c_double * 1)(case["sp"]))
        refused |= st >= ERROR
        if st < ERROR:
            _timed(c, inst, "fmi2EnterInitializationMode")
            st = _timed(c, inst, "fmi2ExitInitializationMode")
            refused |= st >= ERROR
            if st < ERROR:
                for k in range(3):
                    _drive_inputs(inst, k)
                    st = _timed(c, inst, "fmi2DoStep", k * H_STEP, H_STEP, 1, what=f" (h = 0.05 with sample_period {case['sp']})")
                    if st >= ERROR:
                        refused = True
                        break
                    c.outputs_finite(inst, f"step {k}")
    else:
        st = inst.initialize(params)
        assert st <= WARNING, inst.last
        for k in range(5):
            _drive_inputs(inst, k)
            inst.do_step(H_STEP, t=k * H_STEP)
        st = _timed(c, inst, "fmi2DoStep", 5 * H_STEP, case["h"], 1, what=f" (h = {case['h']})")
        refused = st >= ERROR
        if st < ERROR:
            c.outputs_finite(inst, "after the huge step")
    inst.free()
    return c.result(accepted=not refused, refused=refused)


# --------------------------------------------------------------------------- 3. inputs

SPECIALS = [1e308, -1e308, 1.7e308, float("nan"), float("inf"), -float("inf"), 1e-308, 5e-324]


def _hostile_sequence(seed, n, pattern):
    """n values: a moving normal signal with specials mixed in (pattern 'mix'), alternating
    huge/normal ('alternate'), bursts of one special ('burst'), or specials only ('all')."""
    r = random.Random(seed)
    out = []
    for k in range(n):
        normal = math.sin(0.1 * k) + 0.01 * k
        if pattern == "mix":
            out.append(r.choice(SPECIALS) if r.random() < 0.2 else normal)
        elif pattern == "alternate":
            out.append((1e308 if (k // 2) % 2 else -1.7e308) if k % 2 else normal)
        elif pattern == "burst":
            out.append(SPECIALS[(k // 25) % len(SPECIALS)] if (k // 25) % 2 else normal)
        else:
            out.append(SPECIALS[k % len(SPECIALS)])
    return out


def _input_cases():
    cases = []
    seed = 0
    for mode in (0, 1):
        for fc in range(9):
            for aux in (False, True):
                for pattern in ("mix", "alternate", "burst"):
                    n = 400 if fc == 0 else 150
                    seed += 1
                    cases.append(dict(fmu="FdiMitigation", params={"mode": mode, "forecaster": fc, "use_aux_rate": aux, "warmup": 5},
                                      pattern=pattern, n=n, seed=seed,
                                      desc=f"FdiMitigation mode {mode} forecaster {fc} use_aux_rate {aux} pattern {pattern} ({n} samples)"))
    for pattern in ("mix", "alternate", "burst", "all"):
        for share in (0.1, 1.0):
            seed += 1
            cases.append(dict(fmu="RobotFormation", params={}, pattern=pattern, n=300, seed=seed, share=share,
                              desc=f"RobotFormation links {pattern}, share {share} of the links hostile (300 samples)"))
    for kind in range(8):
        for pattern in ("mix", "alternate", "burst"):
            seed += 1
            cases.append(dict(fmu="AttackSource", params={"kind": kind, "t_start": 1.0, "replay_delay": 0.5}, pattern=pattern, n=300, seed=seed,
                              desc=f"AttackSource kind {kind} y {pattern} (300 samples)"))
    return cases


def run_inputs(case):
    """A hostile input sequence: after setting the inputs of each sample, and after its step,
    every Real output is finite (AttackSource: when |y| <= 1e300 and finite)."""
    c = Checker()
    name = case["fmu"]
    inst = Instance(name)
    st = inst.initialize(case["params"])
    if st >= ERROR:
        c.status(inst, "initialisation", st)
        p = case["params"]
        # Documented in the XML: "the learned ones read the signal only".
        if not (name == "FdiMitigation" and p.get("use_aux_rate") and p.get("forecaster", 0) >= 1):
            c.fail(f"initialisation refused: {_msgs(inst)}")
        inst.free()
        return c.result(refused=True)
    seq = _hostile_sequence(case["seed"], case["n"], case["pattern"])
    r = random.Random(case["seed"] + 7)
    in_vrs = inst.md.reals("input")
    starts = [float(v.start or 0.0) for v in inst.md.variables if v.type == "Real" and v.causality == "input"]
    out_vrs = inst.md.reals("output")
    lenient = 0
    refused = False
    for k, v in enumerate(seq):
        if name == "FdiMitigation":
            aux = seq[(k * 7 + 3) % len(seq)] if r.random() < 0.5 else 0.1
            values = [v, aux]
            vrs = [inst.md.vr("y_measured"), inst.md.vr("aux_rate")]
        elif name == "RobotFormation":
            vrs = in_vrs
            values = [(seq[(k + j) % len(seq)] if r.random() < case["share"] else s + 0.2 * math.sin(0.05 * k + j))
                      for j, s in enumerate(starts)]
        else:
            vrs, values = [inst.md.vr("y")], [v]
        st = c.status(inst, "fmi2SetReal", inst.set_real(vrs, values))
        if st >= ERROR:
            # A refusal with a message is an answer (FMI 2.0: after fmi2Error the instance
            # need not go on), so the case ends here; the outputs so far were checked.
            c.notes.append(f"{name}: fmi2SetReal refused a hostile input: {_msgs(inst, 1)[:120]}")
            inst.free()
            return c.result(refused=True)
        strict = name != "AttackSource" or (math.isfinite(v) and abs(v) <= 1e300)
        for phase in ("after fmi2SetReal", "after fmi2DoStep"):
            if phase == "after fmi2DoStep":
                st = c.status(inst, "fmi2DoStep", inst.call("fmi2DoStep", k * H_STEP, H_STEP, 1))
                if st >= ERROR:
                    c.fail(f"step refused: sample {k} inputs {values[:4]}: {_msgs(inst)}")
                    inst.free()
                    return c.result(refused=True)
            s, outs = inst.get_real(out_vrs)
            c.status(inst, "fmi2GetReal", s)
            if not finite(outs):
                if strict:
                    c.nonfinite += 1
                    if c.nonfinite <= 3:
                        c.fail(f"non-finite output: sample {k} {phase}, inputs {values[:4]} -> outputs {outs}")
                else:
                    lenient += 1
    if lenient:
        c.notes.append(f"AttackSource: non-finite outputs for a non-finite or huge y (reported, allowed): {case['desc']}")
    inst.free()
    return c.result(accepted=not refused, refused=refused, lenient_nonfinite=lenient)


# --------------------------------------------------------------------------- 4. handles

def _handle_cases():
    cases = []
    for name in H.NAMES:
        cases.append(dict(kind="double_free", fmu=name, desc=f"{name}: fmi2FreeInstance twice on the same handle"))
        cases.append(dict(kind="freed", fmu=name, desc=f"{name}: calls with a freed handle"))
        cases.append(dict(kind="zeros", fmu=name, desc=f"{name}: a handle pointing at 4096 zero bytes"))
        cases.append(dict(kind="outstanding", fmu=name, desc=f"{name}: FMU states not freed before fmi2FreeInstance"))
        cases.append(dict(kind="double_terminate", fmu=name, desc=f"{name}: fmi2Terminate twice, then free"))
        for other in H.NAMES:
            if other != name:
                cases.append(dict(kind="foreign", fmu=name, other=other, desc=f"{name}'s functions with a {other} handle"))
                cases.append(dict(kind="foreign_state", fmu=name, other=other,
                                  desc=f"{name}'s fmi2SetFMUstate/fmi2FreeFMUstate with a {other} FMU state"))
    for name, n in (("AttackSource", 500), ("RobotFormation", 500), ("FdiMitigation", 150)):
        cases.append(dict(kind="rss", fmu=name, n=n, limit_s=30,
                          desc=f"{name}: RSS over {n} instantiate/getFMUstate/free cycles (states left outstanding)"))
    return cases


class _Foreign:
    """An Instance-like view of an arbitrary handle through one library's functions."""

    def __init__(self, lib, handle):
        self.lib, self.c, self.md, self.last = lib, handle, lib.md, []

    call = Instance.call
    errors = Instance.errors


def _poke(c, view, label, expect_error=True):
    """The calls a foreign/freed/bogus handle gets; each must answer fmi2Error."""
    out = (ctypes.c_double * 2)()
    vrs = H._vrs([0, view.md.reals("output")[0]])
    s = ctypes.c_void_p()
    calls = [("fmi2DoStep", (0.0, H_STEP, 1)), ("fmi2GetReal", (vrs, 2, out)), ("fmi2SetReal", (vrs, 1, out)),
             ("fmi2GetFMUstate", (ctypes.byref(s),)), ("fmi2Terminate", ()), ("fmi2Reset", ()),
             ("fmi2EnterInitializationMode", ()), ("fmi2GetBooleanStatus", (H.TERMINATED, ctypes.byref(ctypes.c_int())))]
    for fn, args in calls:
        st = view.call(fn, *args)
        # Nothing can be logged through a handle that is no instance: no message required.
        c.status(view, fn, st, allow_silent=True)
        if expect_error and st != ERROR:
            c.fail(f"bogus handle accepted: {label}: {fn} returned {H.STATUS_NAMES[st] if 0 <= st < 6 else st}")


def run_handles(case):
    c = Checker()
    name = case["fmu"]
    lib = library(name)
    kind = case["kind"]
    if kind == "double_free":
        inst = _warm_instance(name, steps=3)
        lib.fmi2FreeInstance(inst.c)
        lib.fmi2FreeInstance(inst.c)
        # The library still works for a new instance.
        again = _warm_instance(name, steps=3)
        again.free()
    elif kind == "double_terminate":
        inst = _warm_instance(name, steps=3)
        st1 = c.status(inst, "fmi2Terminate", inst.call("fmi2Terminate"))
        st2 = c.status(inst, "fmi2Terminate", inst.call("fmi2Terminate"))
        if st1 != OK:
            c.fail(f"fmi2Terminate refused: {_msgs(inst)}")
        c.notes.append(f"second fmi2Terminate answers {H.STATUS_NAMES[st2]}")
        lib.fmi2FreeInstance(inst.c)
        lib.fmi2FreeInstance(inst.c)
    elif kind == "freed":
        inst = _warm_instance(name, steps=3)
        handle = inst.c
        inst.free()
        # Fresh allocations that may land in the freed memory make the case nastier.
        junk = [ctypes.create_string_buffer(256) for _ in range(64)]
        _poke(c, _Foreign(lib, handle), "freed handle")
        lib.fmi2FreeInstance(handle)
        del junk
    elif kind == "zeros":
        buf = ctypes.create_string_buffer(4096)
        _poke(c, _Foreign(lib, ctypes.addressof(buf)), "zero-filled buffer")
        lib.fmi2FreeInstance(ctypes.addressof(buf))
        if any(buf.raw):
            c.fail("bogus handle accepted: fmi2FreeInstance wrote into the zero-filled buffer")
    elif kind == "foreign":
        other = _warm_instance(case["other"], steps=3)
        _poke(c, _Foreign(lib, other.c), f"{case['other']} handle")
        lib.fmi2FreeInstance(other.c)  # must do nothing
        # The other instance is untouched and still steps with its own library.
        st = c.status(other, "fmi2DoStep", other.call("fmi2DoStep", other.time, H_STEP, 1))
        if st != OK:
            c.fail(f"bogus handle accepted: {name}'s fmi2FreeInstance or calls broke the {case['other']} instance: {_msgs(other)}")
        other.free()
    elif kind == "foreign_state":
        mine = _warm_instance(name, steps=3)
        other = _warm_instance(case["other"], steps=3)
        st, s = other.get_state()
        st = c.status(mine, "fmi2SetFMUstate", mine.set_state(s))
        if st != ERROR:
            c.fail(f"bogus handle accepted: fmi2SetFMUstate with a {case['other']} state answered {H.STATUS_NAMES[st]}")
        other.free_state(s)
        zero = ctypes.create_string_buffer(64)
        st = c.status(mine, "fmi2SetFMUstate", mine.set_state(ctypes.c_void_p(ctypes.addressof(zero))))
        if st != ERROR:
            c.fail(f"bogus handle accepted: fmi2SetFMUstate with a zero-filled state answered {H.STATUS_NAMES[st]}")
        p = ctypes.c_void_p(ctypes.addressof(zero))
        st = c.status(mine, "fmi2FreeFMUstate", mine.call("fmi2FreeFMUstate", ctypes.byref(p)))
        if st != ERROR:
            c.fail(f"bogus handle accepted: fmi2FreeFMUstate with a zero-filled state answered {H.STATUS_NAMES[st]}")
        mine.free()
        other.free()
    elif kind == "outstanding":
        inst = _warm_instance(name, steps=3)
        for _ in range(3):
            inst.get_state()
        st, s = inst.get_state()
        st, blob = inst.serialize(s)
        inst.deserialize(blob)
        inst.free()
    elif kind == "rss":
        def rss():
            with open("/proc/self/statm") as f:
                return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")

        def cycle():
            inst = Instance(name)
            inst.initialize()
            inst.get_state()
            inst.free()

        for _ in range(case["n"] // 5):
            cycle()
        r0 = rss()
        for _ in range(case["n"]):
            cycle()
        grow = rss() - r0
        c.notes.append(f"{name}: RSS grew by {grow / 1e6:.2f} MB over {case['n']} cycles")
        if grow > 64e6:
            c.fail(f"leak: RSS grew by {grow / 1e6:.1f} MB over {case['n']} cycles")
    return c.result(accepted=True)


# --------------------------------------------------------------------------- 5. messages

def _message_cases():
    cases = []
    for name in H.NAMES:
        md = H.ModelDescription(os.path.join(H.fmu_root(), name, "modelDescription.xml"))
        g = md.guid.encode()
        for label, kw in [
            ("wrong GUID", dict(guid=b"{00000000-0000-0000-0000-000000000000}")),
            ("non-UTF-8 instance name", dict(name=b"\xff\xfe")),
            ("non-UTF-8 GUID", dict(guid=b"\xff\xfe" + g)),
            ("NULL GUID", dict(guid=None, null_guid=True)),
            ("fmuType 0 (Model Exchange)", dict(fmu_type=0)),
            ("empty instance name", dict(name=b"")),
            ("NULL instance name", dict(name=None)),
        ]:
            kw = {k: (v.hex() if isinstance(v, bytes) else v) for k, v in kw.items()}
            cases.append(dict(kind="instantiate", fmu=name, label=label, kw=kw, desc=f"{name}: fmi2Instantiate with {label}"))
        cases.append(dict(kind="percent", fmu=name, desc=f"{name}: '%' in the instance name and in quoted text"))
        cases.append(dict(kind="categories", fmu=name, desc=f"{name}: fmi2SetDebugLogging categories are independent"))
        cases.append(dict(kind="terminated", fmu=name, desc=f"{name}: fmi2GetBooleanStatus(fmi2Terminated) before/after fmi2Terminate"))
        cases.append(dict(kind="errors", fmu=name, desc=f"{name}: every fmi2Error of a list of misuses has a message"))
    return cases


def _shows_bytes(text):
    """Whether a message renders the bytes ff fe somehow: lossily (U+FFFD), escaped or hex."""
    t = text.lower().replace(" ", "")
    return "\ufffd" in text or "\\xff" in t or "fffe" in t or "0xff" in t


def _raw_instantiate(lib, name=b"hostile", guid=None, fmu_type=1, null_guid=False, location=None):
    n0 = len(H.LOG)
    if guid is None and not null_guid:
        guid = lib.md.guid.encode()
    c = lib.fmi2Instantiate(name, fmu_type, guid, location or lib.resource_uri, ctypes.byref(H.CALLBACKS), 0, 1)
    return c, H.LOG[n0:]


def run_messages(case):
    c = Checker()
    name = case["fmu"]
    lib = library(name)
    kind = case["kind"]
    if kind == "instantiate":
        kw = {k: (bytes.fromhex(v) if isinstance(v, str) else v) for k, v in case["kw"].items()}
        handle, msgs = _raw_instantiate(lib, **kw)
        if not handle:
            if not any(m.status >= ERROR for m in msgs):
                c.fail(f"NULL without message: fmi2Instantiate ({case['label']}) returned NULL with no error message")
            if "non-UTF-8" in case["label"]:
                if any("NULL" in m.text for m in msgs):
                    c.fail(f"message says NULL for non-UTF-8 input: {[m.text for m in msgs]}")
                elif not any(_shows_bytes(m.text) for m in msgs):
                    c.fail(f"message hides the non-UTF-8 bytes: {[m.text for m in msgs]}")
        if "GUID" in case["label"] and handle:
            c.fail(f"bad GUID accepted: fmi2Instantiate ({case['label']}) returned an instance")
        if case["label"].startswith("fmuType") and handle:
            c.fail("fmuType 0 accepted")
        if handle:
            lib.fmi2FreeInstance(handle)
        return c.result(accepted=bool(handle), refused=not handle)
    if kind == "percent":
        inst = Instance(name, name=b"robot%1")
        st = c.status(inst, "fmi2DoStep", inst.call("fmi2DoStep", 0.0, H_STEP, 1))  # before init: an error
        texts = [m for m in inst.last]
        if st != ERROR:
            c.fail(f"misuse not refused: fmi2DoStep before initialisation answered {H.STATUS_NAMES[st]}")
        for m in texts:
            if m.instance != b"robot%1":
                c.fail(f"percent doubled: the instance name arrived as {m.instance!r}, expected b'robot%1'")
            if "%%" in m.text:
                c.fail(f"percent doubled: {m.text!r}")
        cats = (ctypes.c_char_p * 1)(b"log%Nonsense")
        st = c.status(inst, "fmi2SetDebugLogging", inst.call("fmi2SetDebugLogging", 1, 1, cats))
        quoted = [m.text for m in inst.last]
        # Every '%' travels as U+FF05 (the FMU's documented choice: the message is a printf
        # format to some importers and plain text to others, so no '%' may be in it at all).
        if not any("log\uff05Nonsense" in t for t in quoted):
            c.fail(f"percent: the unknown category 'log%Nonsense' is not quoted with one U+FF05: {quoted}")
        if any("%" in t for t in quoted):
            c.fail(f"percent: a raw '%' reached the importer: {quoted}")
        if any("%%" in t for t in quoted):
            c.fail(f"percent doubled: {quoted}")
        inst.free()
        return c.result(accepted=True)
    if kind == "categories":
        return _run_categories(name, c)
    if kind == "terminated":
        inst = _warm_instance(name, steps=2)
        flag = ctypes.c_int(-1)
        for when in ("before", "after"):
            if when == "after":
                c.status(inst, "fmi2Terminate", inst.call("fmi2Terminate"))
            flag.value = -1
            st = c.status(inst, "fmi2GetBooleanStatus", inst.call("fmi2GetBooleanStatus", H.TERMINATED, ctypes.byref(flag)))
            if st != OK or flag.value != 0:
                c.fail(f"fmi2Terminated not fmi2False: {when} fmi2Terminate: status {H.STATUS_NAMES[st]}, value {flag.value}")
        inst.free()
        return c.result(accepted=True)
    if kind == "errors":
        return _run_error_list(name, c)
    raise ValueError(kind)


def _run_categories(name, c):
    """With loggingOn at instantiation: fmi2SetDebugLogging(false, [logEvents]) must keep
    warning-category messages (fmi2GetRealStatus of an unavailable kind answers fmi2Discard
    with a logStatusWarning message: the only warning reachable after instantiation) and
    error messages; (false, [logStatusWarning]) keeps errors; (false, []) keeps errors
    (logStatusError is 'always sent' and was not named)."""
    inst = _warm_instance(name, steps=2)
    out = ctypes.c_double()

    def provoke_warning():
        st = inst.call("fmi2GetRealStatus", 0, ctypes.byref(out))  # fmi2DoStepStatus: Discard
        c.status(inst, "fmi2GetRealStatus", st)
        return st, [m for m in inst.last if m.category == "logStatusWarning" or m.status in (WARNING, DISCARD)]

    def provoke_error():
        st = inst.call("fmi2GetReal", H._vrs([4242]), 1, (ctypes.c_double * 1)())
        return st, [m for m in inst.last if m.status >= ERROR]

    st, warn = provoke_warning()
    baseline_warning = bool(warn) and st in (WARNING, DISCARD)
    if not baseline_warning:
        c.notes.append(f"{name}: no warning reachable after instantiation (fmi2GetRealStatus answered {H.STATUS_NAMES[st]}); warning sub-check skipped")

    def set_logging(on, cats):
        arr = (ctypes.c_char_p * max(len(cats), 1))(*[x.encode() for x in cats])
        st = inst.call("fmi2SetDebugLogging", int(on), len(cats), arr)
        c.status(inst, "fmi2SetDebugLogging", st)

    set_logging(False, ["logEvents"])
    if baseline_warning:
        _, warn = provoke_warning()
        if not warn:
            c.fail("categories not independent: fmi2SetDebugLogging(false, [logEvents]) silenced the logStatusWarning message")
    st, err = provoke_error()
    if st == ERROR and not err:
        c.fail("categories not independent: fmi2SetDebugLogging(false, [logEvents]) silenced an error message")
    set_logging(True, [])
    set_logging(False, ["logStatusWarning"])
    st, err = provoke_error()
    if st == ERROR and not err:
        c.fail("categories not independent: fmi2SetDebugLogging(false, [logStatusWarning]) silenced an error message")
    set_logging(False, [])
    st, err = provoke_error()
    if st == ERROR and not err:
        c.fail("categories not independent: fmi2SetDebugLogging(false, []) silenced an error message (logStatusError was not named)")
    set_logging(True, [])
    set_logging(False, ["logStatusError"])
    inst.call("fmi2GetReal", H._vrs([4242]), 1, (ctypes.c_double * 1)())  # may be silent now
    inst.free()
    return c.result(accepted=True)


def _run_error_list(name, c):
    """A list of misuses; each Error must come with a message (Checker.status does that)."""
    inst = Instance(name)
    md = inst.md
    d1 = (ctypes.c_double * 1)
    i1 = (ctypes.c_int * 1)
    out = [v for v in md.variables if v.causality == "output"][0]
    par = [v for v in md.variables if v.causality == "parameter" and v.type == "Real"][0]
    misuse = [
        ("fmi2DoStep", (0.0, H_STEP, 1)),
        ("fmi2ExitInitializationMode", ()),
        ("fmi2GetReal", (H._vrs([999999]), 1, d1())),
        ("fmi2SetReal", (H._vrs([out.vr]), 1, d1(1.0))),
        ("fmi2SetReal", (H._vrs([par.vr]), 1, d1(float("nan")))),
        ("fmi2SetInteger", (H._vrs([par.vr]), 1, i1(3))),
        ("fmi2SetReal", (None, 3, None)),
        ("fmi2GetReal", (H._vrs([0]), 1, None)),
        ("fmi2SetupExperiment", (0, 0.0, float("nan"), 0, 0.0)),
        ("fmi2GetFMUstate", (None,)),
    ]
    for fn, args in misuse:
        st = c.status(inst, fn, inst.call(fn, *args))
        if st == OK:
            c.notes.append(f"{name}: misuse {fn}{args!r:.40} answered OK")
        # Error puts the instance into the error state: start again.
        if st >= ERROR:
            inst.free()
            inst = Instance(name)
    inst.initialize()
    for fn, args in [("fmi2DoStep", (1.0, H_STEP, 1)), ("fmi2DoStep", (0.0, -1.0, 1)),
                     ("fmi2DoStep", (float("nan"), H_STEP, 1)), ("fmi2SetReal", (H._vrs([par.vr]), 1, d1(1.0)))]:
        inst.free()
        inst = Instance(name)
        inst.initialize()
        c.status(inst, fn, inst.call(fn, *args))
    inst.free()
    return c.result(accepted=True)


# --------------------------------------------------------------------------- 6. model files

def _model_cases():
    cases = []
    abs_copy = "@ABS_COPY@"  # an absolute path to a genuine copy outside resources/
    for fc in (1, 2):  # learned_stack, gru alone
        for target in ("gru", "classifier"):
            if fc == 2 and target == "classifier":
                continue  # gru alone still runs Stage I, but one target suffices here
            for path in ("/etc/passwd", abs_copy, "../x.onnx", "../../x.onnx", "onnx/../../x.onnx", "@ABS_FIFO@"):
                shown = {"@ABS_COPY@": "<absolute path of a genuine copy outside resources/>",
                         "@ABS_FIFO@": "<absolute path of a FIFO outside resources/>"}.get(path, path)
                cases.append(dict(kind="path", target=target, path=path, forecaster=fc,
                                  desc=f"forecaster {fc}: {target} path in selection.json = {shown}"))
        for target in ("gru", "classifier"):
            cases.append(dict(kind="fifo", target=target, forecaster=fc, desc=f"forecaster {fc}: {target} model file is a FIFO"))
            cases.append(dict(kind="devzero", target=target, forecaster=fc, desc=f"forecaster {fc}: {target} model file is a symlink to /dev/zero"))
    for target in ("gru", "classifier", "xception_lstm"):
        for damage in ("garbage", "truncated", "empty"):
            cases.append(dict(kind="damaged", target=target, damage=damage, forecaster=0,
                              desc=f"forecaster 0 (least_squares): {target} model file {damage}"))
        cases.append(dict(kind="damaged", target=target, damage="garbage", forecaster=1, must_refuse=True,
                          desc=f"forecaster 1 (learned_stack): {target} model file garbage (the sha256 check refuses it)"))
    cases.append(dict(kind="control", forecaster=1, desc="forecaster 1: an unmodified copy of resources (control)"))
    return cases


def _entry(sel, target):
    if target == "classifier":
        return next(cl for cl in sel["classifiers"] if cl["name"] == sel["classifier"])["onnx"]
    return next(f for f in sel["forecasters"] if f["name"] == target)["onnx"]


def run_models(case):
    """Edits a temp copy of the extracted resources/, instantiates FdiMitigation with it and
    initialises with the case's forecaster, then steps a little if that was accepted."""
    c = Checker()
    src = os.path.join(library("FdiMitigation").dir, "resources")
    tmp = tempfile.mkdtemp(prefix="hostile-models-")
    try:
        res = os.path.join(tmp, "resources")
        shutil.copytree(src, res)
        models = os.path.join(res, "models")
        sel_path = os.path.join(models, "selection.json")
        with open(sel_path) as f:
            sel = json.load(f)
        kind = case["kind"]
        expect_refusal = kind in ("path", "fifo", "devzero") or case.get("must_refuse")
        named = None
        if kind == "path":
            entry = _entry(sel, case["target"])
            genuine = os.path.join(models, entry["file"])
            path = case["path"]
            if path == "@ABS_COPY@":
                path = os.path.join(tmp, "outside.onnx")
                shutil.copy(genuine, path)
            elif path == "@ABS_FIFO@":
                path = os.path.join(tmp, "outside.fifo")
                os.mkfifo(path)  # opening it for reading blocks: the case would hang
            else:
                # Genuine copies where the relative path lands, so only the check can refuse.
                landing = os.path.normpath(os.path.join(models, path))
                if landing.startswith(tmp):
                    shutil.copy(genuine, landing)
            entry["file"] = path
            named = path
            with open(sel_path, "w") as f:
                json.dump(sel, f)
        elif kind in ("fifo", "devzero", "damaged"):
            entry = _entry(sel, case["target"])
            fpath = os.path.join(models, entry["file"])
            named = entry["file"]
            os.remove(fpath)
            if kind == "fifo":
                os.mkfifo(fpath)
            elif kind == "devzero":
                os.symlink("/dev/zero", fpath)
            else:
                with open(os.path.join(src, "models", entry["file"]), "rb") as f:
                    data = f.read()
                data = {"garbage": bytes(random.Random(5).getrandbits(8) for _ in range(4096)),
                        "truncated": data[: len(data) // 3], "empty": b""}[case["damage"]]
                with open(fpath, "wb") as f:
                    f.write(data)
        location = ("file://" + res).encode()
        t0 = time.perf_counter()
        inst = Instance("FdiMitigation", location=location)
        c.status(inst, "fmi2Instantiate", ERROR if not inst else OK)
        if not inst:
            msgs = inst.last
            refused, where = True, "fmi2Instantiate"
        else:
            st = c.status(inst, "fmi2SetupExperiment", inst.setup(0.0))
            st = max(st, inst.set_parameters({"forecaster": case["forecaster"]}))
            c.status(inst, "fmi2SetInteger", st)
            st = c.status(inst, "fmi2EnterInitializationMode", inst.call("fmi2EnterInitializationMode"))
            st = c.status(inst, "fmi2ExitInitializationMode", inst.call("fmi2ExitInitializationMode"))
            msgs = inst.last
            refused, where = st >= ERROR, "fmi2ExitInitializationMode"
            if not refused:
                for k in range(30):
                    _drive_inputs(inst, k)
                    st = c.status(inst, "fmi2DoStep", inst.call("fmi2DoStep", k * H_STEP, H_STEP, 1))
                    if st >= ERROR:
                        c.fail(f"step refused: {case['desc']}: step {k}: {_msgs(inst)}")
                        break
                    c.outputs_finite(inst, f"step {k}")
            inst.free()
        dt = time.perf_counter() - t0
        texts = [m.text for m in msgs if m.status >= ERROR]
        if expect_refusal and not refused:
            c.fail(f"model file not refused: {case['desc']} was accepted ({dt:.2f} s)")
        if expect_refusal and refused and named and not any(named in t or os.path.basename(named) in t for t in texts):
            c.fail(f"refusal does not name the file: {where}: {texts}")
        if kind == "path" and any(re.search(r"but was [0-9a-f]{6}", t) for t in texts):
            c.fail(f"read a file outside resources/: the refusal quotes the sha256 of {named}: {texts[0][:200]}")
        if not expect_refusal and refused:
            c.fail(f"unused model file broke initialisation: {case['desc']}: {where}: {texts}")
        c.notes.extend(f"models: {case['desc']}: {t[:160]}" for t in texts[:1])
        return c.result(accepted=not refused, refused=refused)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# --------------------------------------------------------------------------- 7. communication point

def _commpoint_cases():
    cases = []
    for name, steps_small in (("AttackSource", 200_000), ("RobotFormation", 20_000), ("FdiMitigation", 4000)):
        for h in (0.001, 0.05):
            n = steps_small if h == 0.001 else steps_small // 10
            for style in ("accumulate", "multiply"):
                cases.append(dict(fmu=name, h=h, n=n, style=style, limit_s=60,
                                  desc=f"{name}: {n} steps of h = {h}, t {'+= h' if style == 'accumulate' else '= k*h'}"))
    return cases


def run_commpoint(case):
    """A master that accumulates t += h (or computes t = k*h) for many steps is accepted
    at every step; then a communication point off by one whole step is refused."""
    c = Checker()
    inst = Instance(case["fmu"])
    params = {"kind": 0} if case["fmu"] == "AttackSource" else {}
    st = inst.initialize(params)
    assert st <= WARNING, inst.last
    h = case["h"]
    do_step = inst.lib.fmi2DoStep
    handle = inst.c
    t = 0.0
    bad_at = None
    for k in range(case["n"]):
        cur = t if case["style"] == "accumulate" else k * h
        st = do_step(handle, cur, h, 1)
        if st != OK:
            bad_at = (k, cur, st)
            break
        t += h
    if bad_at:
        k, cur, st = bad_at
        inst.last = H.LOG[-3:]
        c.status(inst, "fmi2DoStep", st, allow_silent=True)
        c.fail(f"drifting master refused: step {k} at t = {cur!r} answered {H.STATUS_NAMES[st]}: {_msgs(inst)}")
        inst.free()
        return c.result(refused=True)
    c.outputs_finite(inst, "after the long run")
    cur = t if case["style"] == "accumulate" else case["n"] * h
    for off in (h, -h):
        probe = _snapshot(inst)
        st = c.status(inst, "fmi2DoStep", inst.call("fmi2DoStep", cur + off, h, 1))
        if st != ERROR:
            c.fail(f"off-by-one-step not refused: doStep({cur + off!r}, {h}) after {case['n']} steps answered {H.STATUS_NAMES[st]}")
        if probe is not None:
            st = inst.set_state(probe)  # back to the good state for the other offset
            inst.free_state(probe)
            if st != OK:
                inst.free()
                inst = None
                break
    if inst is not None:
        inst.free()
    return c.result(accepted=True)


def _snapshot(inst):
    """An FMU state of the instance now, to come back to after a refused step."""
    st, s = inst.get_state()
    return s if st == OK else None


# --------------------------------------------------------------------------- dispatch

GENERATORS = {
    "params": _param_cases,
    "inputs": _input_cases,
    "handles": _handle_cases,
    "messages": _message_cases,
    "models": _model_cases,
    "commpoint": _commpoint_cases,
}
RUNNERS = {
    "params": run_params,
    "inputs": run_inputs,
    "handles": run_handles,
    "messages": run_messages,
    "models": run_models,
    "commpoint": run_commpoint,
}
_CACHE = {}


def generate(category):
    """The deterministic case list of a category ("state:<FMU>" for the state fuzzing)."""
    if category not in _CACHE:
        if category.startswith("state:"):
            _CACHE[category] = _state_cases(category.split(":", 1)[1])
        else:
            _CACHE[category] = GENERATORS[category]()
    return _CACHE[category]


def run(category, case):
    """Runs one case in this (child) process; memory is capped so that an unbounded
    allocation becomes a reported crash instead of a dead machine."""
    _cap_memory()
    if category.startswith("state:"):
        return run_state(case)
    return RUNNERS[category](case)


_CAPPED = []


def _cap_memory(limit=6 << 30):
    if not _CAPPED:
        _CAPPED.append(True)
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard == resource.RLIM_INFINITY or hard > limit:
            resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
