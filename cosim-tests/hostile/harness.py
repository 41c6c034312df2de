"""A raw ctypes driver for FMI 2.0 Co-Simulation FMUs, and the machinery that runs hostile
cases in child processes.

Why ctypes and not fmpy: the hostile cases pass things fmpy would never pass (freed handles,
another FMU's handle, a zero-filled buffer as a handle, byte strings that are not UTF-8, a
NULL GUID), and they need the raw fmi2Status of every call together with the logger
messages that call produced.

Why child processes: a SIGSEGV/SIGABRT or an endless loop inside the shared library must be
a test failure that names the case, not a dead or hung pytest. The parent
(`run_category`) starts `python -m hostile.harness <category> <start> <count>`; the child
prints one JSON line {"start": i} before case i and one result line after it. The parent
watches the lines: a child that dies names the case it had started (the parent then re-runs
that case alone to confirm, and goes on with the next case in a fresh child); a case that
prints nothing for HANG_S seconds is a hang, the child is killed and the run goes on after
it. Each case also times itself: over CASE_LIMIT_S (2 s) is a contract violation.
"""

import ctypes
import json
import math
import os
import queue
import subprocess
import sys
import threading
import time
import traceback
import xml.etree.ElementTree as ET
from ctypes import (CFUNCTYPE, POINTER, byref, c_char_p, c_double, c_int, c_size_t, c_uint,
                    c_void_p)

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]
CO_SIMULATION = 1
TERMINATED = 3  # fmi2StatusKind fmi2Terminated
LAST_SUCCESSFUL_TIME = 2

CASE_LIMIT_S = 2.0  # the contract: every hostile case finishes within 2 s
HANG_S = float(os.environ.get("HOSTILE_HANG_S", "4"))  # silence after which a child is killed
# Hangs (each costs HANG_S of wall time) and crashes after which a worker gives up on the
# rest of its range, so that a badly broken build cannot blow the suite's time budget. The
# cases not run are counted as "skipped" and fail the test like the crashes themselves.
MAX_HANGS = int(os.environ.get("HOSTILE_MAX_HANGS", "4"))
MAX_CRASHES = int(os.environ.get("HOSTILE_MAX_CRASHES", "40"))

NAMES = ["AttackSource", "FdiMitigation", "RobotFormation"]

# --------------------------------------------------------------------------- the logger

LoggerT = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p)  # variadic in C
AllocT = CFUNCTYPE(c_void_p, c_size_t, c_size_t)
FreeT = CFUNCTYPE(None, c_void_p)
StepFinishedT = CFUNCTYPE(None, c_void_p, c_int)


class CallbackFunctions(ctypes.Structure):
    _fields_ = [("logger", LoggerT), ("allocateMemory", AllocT), ("freeMemory", FreeT),
                ("stepFinished", StepFinishedT), ("componentEnvironment", c_void_p)]


class Message:
    """One logger call: status, category, the raw message bytes and the instance name."""

    __slots__ = ("status", "category", "raw", "instance")

    def __init__(self, status, category, raw, instance):
        self.status, self.category, self.raw, self.instance = status, category, raw, instance

    @property
    def text(self):
        return (self.raw or b"").decode("utf-8", "backslashreplace")

    def __repr__(self):
        return f"<{STATUS_NAMES[self.status] if 0 <= self.status < 6 else self.status} {self.category}: {self.text}>"


LOG = []  # every message of this process, in order; calls slice it


def _logger(env, instance, status, category, message):
    LOG.append(Message(status, (category or b"").decode("utf-8", "replace"), message, instance))


_libc = ctypes.CDLL(None)
_libc.calloc.restype = c_void_p
_libc.calloc.argtypes = [c_size_t, c_size_t]
_libc.free.argtypes = [c_void_p]
_CALLBACK_REFS = (LoggerT(_logger), AllocT(lambda n, s: _libc.calloc(n, s)), FreeT(lambda p: _libc.free(p)),
                  StepFinishedT(0))
CALLBACKS = CallbackFunctions(*_CALLBACK_REFS, None)

# --------------------------------------------------------------------------- model description


class Variable:
    def __init__(self, e):
        self.name = e.get("name")
        self.vr = int(e.get("valueReference"))
        self.causality = e.get("causality", "local")
        self.variability = e.get("variability", "continuous")
        t = next(iter(e))
        self.type = t.tag  # Real, Integer, Enumeration, Boolean, String
        self.start = t.get("start")
        self.min = t.get("min")
        self.max = t.get("max")


class ModelDescription:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.guid = root.get("guid")
        self.model_name = root.get("modelName")
        self.variables = [Variable(e) for e in root.iter("ScalarVariable")]
        self.by_name = {v.name: v for v in self.variables}
        self.enums = {}
        for st in root.iter("SimpleType"):
            en = st.find("Enumeration")
            if en is not None:
                self.enums[st.get("name")] = {i.get("name"): int(i.get("value")) for i in en.iter("Item")}

    def vr(self, name):
        return self.by_name[name].vr

    def reals(self, causality):
        return [v.vr for v in self.variables if v.type == "Real" and v.causality == causality]


# --------------------------------------------------------------------------- the library

_PROTOTYPES = {
    "fmi2GetTypesPlatform": (c_char_p, []),
    "fmi2GetVersion": (c_char_p, []),
    "fmi2SetDebugLogging": (c_int, [c_void_p, c_int, c_size_t, POINTER(c_char_p)]),
    "fmi2Instantiate": (c_void_p, [c_char_p, c_int, c_char_p, c_char_p, c_void_p, c_int, c_int]),
    "fmi2FreeInstance": (None, [c_void_p]),
    "fmi2SetupExperiment": (c_int, [c_void_p, c_int, c_double, c_double, c_int, c_double]),
    "fmi2EnterInitializationMode": (c_int, [c_void_p]),
    "fmi2ExitInitializationMode": (c_int, [c_void_p]),
    "fmi2Terminate": (c_int, [c_void_p]),
    "fmi2Reset": (c_int, [c_void_p]),
    "fmi2GetReal": (c_int, [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double)]),
    "fmi2GetInteger": (c_int, [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int)]),
    "fmi2GetBoolean": (c_int, [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int)]),
    "fmi2SetReal": (c_int, [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double)]),
    "fmi2SetInteger": (c_int, [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int)]),
    "fmi2SetBoolean": (c_int, [c_void_p, POINTER(c_uint), c_size_t, POINTER(c_int)]),
    "fmi2GetFMUstate": (c_int, [c_void_p, POINTER(c_void_p)]),
    "fmi2SetFMUstate": (c_int, [c_void_p, c_void_p]),
    "fmi2FreeFMUstate": (c_int, [c_void_p, POINTER(c_void_p)]),
    "fmi2SerializedFMUstateSize": (c_int, [c_void_p, c_void_p, POINTER(c_size_t)]),
    "fmi2SerializeFMUstate": (c_int, [c_void_p, c_void_p, c_void_p, c_size_t]),
    "fmi2DeSerializeFMUstate": (c_int, [c_void_p, c_void_p, c_size_t, POINTER(c_void_p)]),
    "fmi2DoStep": (c_int, [c_void_p, c_double, c_double, c_int]),
    "fmi2CancelStep": (c_int, [c_void_p]),
    "fmi2GetRealStatus": (c_int, [c_void_p, c_int, POINTER(c_double)]),
    "fmi2GetBooleanStatus": (c_int, [c_void_p, c_int, POINTER(c_int)]),
}

_LIBS = {}


def fmu_root():
    """The folder holding the extracted FMUs (<root>/<Name>/binaries/linux64/<Name>.so)."""
    return os.environ["HOSTILE_ROOT"]


class Library:
    """One FMU's shared library, loaded with ctypes.CDLL, with the FMI 2.0 prototypes."""

    def __init__(self, name, root=None):
        self.name = name
        self.dir = os.path.join(root or fmu_root(), name)
        self.md = ModelDescription(os.path.join(self.dir, "modelDescription.xml"))
        self.lib = ctypes.CDLL(os.path.join(self.dir, "binaries", "linux64", name + ".so"), mode=os.RTLD_NOW)
        for fn, (res, args) in _PROTOTYPES.items():
            f = getattr(self.lib, fn)
            f.restype, f.argtypes = res, args
            setattr(self, fn, f)

    @property
    def resource_uri(self):
        return ("file://" + os.path.join(self.dir, "resources")).encode()


def library(name):
    """The process-wide Library of `name` (each .so is loaded once)."""
    if name not in _LIBS:
        _LIBS[name] = Library(name)
    return _LIBS[name]


def _vrs(vrs):
    return (c_uint * len(vrs))(*vrs)


class Instance:
    """An fmi2Component of one Library. Every method returns the raw fmi2Status (never
    raises); `last` holds the logger messages of the latest call."""

    def __init__(self, lib, name=b"hostile", guid=None, location=True, logging_on=True, fmu_type=CO_SIMULATION):
        self.lib = lib if isinstance(lib, Library) else library(lib)
        self.md = self.lib.md
        if location is True:
            location = self.lib.resource_uri
        if guid is None:
            guid = self.md.guid.encode()
        n0 = len(LOG)
        self.c = self.lib.fmi2Instantiate(name, fmu_type, guid, location, byref(CALLBACKS), 0, int(logging_on))
        self.last = LOG[n0:]
        self.time = 0.0
        self.freed = False

    def __bool__(self):
        return bool(self.c)

    def call(self, fn, *args):
        n0 = len(LOG)
        status = getattr(self.lib, fn)(self.c, *args)
        self.last = LOG[n0:]
        return status

    def errors(self):
        """Messages of the latest call with status >= fmi2Error."""
        return [m for m in self.last if m.status >= ERROR]

    # -- the call sequence
    def setup(self, start=0.0, stop=None):
        self.time = start
        return self.call("fmi2SetupExperiment", 0, 0.0, start, stop is not None, stop or 0.0)

    def set_parameters(self, parameters):
        """Sets each (name -> value) by its declared type; returns the worst status."""
        worst = OK
        for name, value in parameters.items():
            v = self.md.by_name[name]
            if v.type == "Real":
                st = self.set_real([v.vr], [value])
            elif v.type == "Boolean":
                st = self.call("fmi2SetBoolean", _vrs([v.vr]), 1, (c_int * 1)(int(bool(value))))
            else:
                st = self.call("fmi2SetInteger", _vrs([v.vr]), 1, (c_int * 1)(int(value)))
            worst = max(worst, st)
        return worst

    def initialize(self, parameters=None, start=0.0):
        """setup, parameters, enter and exit initialisation; the worst status."""
        statuses = [self.setup(start)]
        if parameters:
            statuses.append(self.set_parameters(parameters))
        statuses.append(self.call("fmi2EnterInitializationMode"))
        statuses.append(self.call("fmi2ExitInitializationMode"))
        return max(statuses)

    def do_step(self, h, t=None):
        st = self.call("fmi2DoStep", self.time if t is None else t, h, 1)
        if st in (OK, WARNING):
            self.time = (self.time if t is None else t) + h
        return st

    def set_real(self, vrs, values):
        return self.call("fmi2SetReal", _vrs(vrs), len(vrs), (c_double * len(vrs))(*values))

    def get_real(self, vrs):
        out = (c_double * len(vrs))()
        st = self.call("fmi2GetReal", _vrs(vrs), len(vrs), out)
        return st, list(out)

    def get_integer(self, vrs):
        out = (c_int * len(vrs))()
        st = self.call("fmi2GetInteger", _vrs(vrs), len(vrs), out)
        return st, list(out)

    def outputs(self):
        """Every Real output (fmi2GetReal of all output value references at once)."""
        return self.get_real(self.md.reals("output"))

    # -- FMU states
    def get_state(self):
        s = c_void_p()
        st = self.call("fmi2GetFMUstate", byref(s))
        return st, s

    def set_state(self, s):
        return self.call("fmi2SetFMUstate", s)

    def free_state(self, s):
        return self.call("fmi2FreeFMUstate", byref(s))

    def serialize(self, s):
        n = c_size_t()
        st = self.call("fmi2SerializedFMUstateSize", s, byref(n))
        if st != OK:
            return st, None
        buf = ctypes.create_string_buffer(n.value)
        st = self.call("fmi2SerializeFMUstate", s, buf, n.value)
        return st, buf.raw[: n.value]

    def deserialize(self, blob):
        s = c_void_p()
        buf = ctypes.create_string_buffer(bytes(blob), max(len(blob), 1))
        st = self.call("fmi2DeSerializeFMUstate", buf, len(blob), byref(s))
        return st, s

    def free(self):
        if self.c and not self.freed:
            self.freed = True
            self.lib.fmi2FreeInstance(self.c)


def finite(values):
    return all(math.isfinite(x) for x in values)


# --------------------------------------------------------------------------- the child


def child_main(category, start, count):
    """Runs cases [start, start+count) of `category`, one JSON line before and after each.
    The category "prepare" computes the genuine FMU states the state cases are made from."""
    from hostile import cases

    if category == "prepare":
        for name in NAMES:
            cases.good_state(name)
        return
    all_cases = cases.generate(category)
    out = sys.stdout
    for i in range(start, min(start + count, len(all_cases))):
        case = all_cases[i]
        out.write(json.dumps({"start": i}) + "\n")
        out.flush()
        t0 = time.perf_counter()
        try:
            res = cases.run(category, case)
        except Exception:
            res = {"violations": ["the check itself raised: " + traceback.format_exc(limit=3)]}
        res["t"] = time.perf_counter() - t0
        limit = case.get("limit_s", CASE_LIMIT_S)
        if res["t"] > limit:
            res.setdefault("violations", []).append(f"slow case: took {res['t']:.2f} s > {limit} s")
        res["i"] = i
        out.write(json.dumps(res) + "\n")
        out.flush()


# --------------------------------------------------------------------------- the parent


def prepare(root):
    """Computes the genuine FMU states in a child (a crash there must not kill pytest)."""
    proc = _child("prepare", 0, 0, root)
    out, err = proc.communicate(timeout=120)
    if proc.returncode != 0:
        raise RuntimeError(f"preparing the genuine FMU states failed (rc {proc.returncode}): {err[-3000:]}")


def _child(category, start, count, root):
    env = dict(os.environ, HOSTILE_ROOT=root, RUST_BACKTRACE="0", PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
               + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen([sys.executable, "-m", "hostile.harness", category, str(start), str(count)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True, bufsize=1)


def _run_range(category, start, stop, root, hang_s, results, events, all_cases):
    """Runs cases [start, stop) in as many consecutive children as crashes/hangs need.

    A case that has started and prints nothing for max(hang_s, its limit + 2) seconds is a
    hang; a child that exits while a case is started is a crash of that case."""
    i = start
    hangs = crashes = 0
    while i < stop:
        if hangs >= MAX_HANGS or crashes >= MAX_CRASHES:
            return
        proc = _child(category, i, stop - i, root)
        lines = queue.Queue()

        def pump(f=proc.stdout, q=lines):
            for line in f:
                q.put(line)
            q.put(None)

        threading.Thread(target=pump, daemon=True).start()
        current, hung = None, False
        while True:
            wait = hang_s if current is None else max(hang_s, all_cases[current].get("limit_s", CASE_LIMIT_S) + 2)
            try:
                line = lines.get(timeout=wait)
            except queue.Empty:
                proc.kill()
                hung = True
                break
            if line is None:
                break
            try:
                msg = json.loads(line)
            except ValueError:
                continue  # the .so or Python wrote something else to stdout
            if "start" in msg:
                current = msg["start"]
            else:
                results[msg["i"]] = msg
                current = None
        proc.wait()
        err = proc.stderr.read() if proc.stderr else ""
        err = err if len(err) < 700 else err[:500] + " [...] " + err[-150:]
        if hung:
            hangs += 1
            events.append({"kind": "hang", "i": current, "after_s": wait})
            if current is None:
                return
        elif current is None:
            if proc.returncode != 0:  # died between cases (e.g. at import): give up on this range
                events.append({"kind": "crash", "i": None, "rc": proc.returncode, "stderr": err})
            return
        else:
            crashes += 1
            events.append({"kind": "crash", "i": current, "rc": proc.returncode, "stderr": err})
        i = current + 1


def run_category(category, root, workers=2, hang_s=HANG_S, confirm=1):
    """Runs every case of `category` in child processes; returns the summary dict.

    The cases are split into `workers` contiguous ranges run at the same time. Crashes and
    hangs name the case index; the first `confirm` of them are re-run alone to confirm."""
    from hostile import cases

    all_cases = cases.generate(category)
    n = len(all_cases)
    results, events = {}, []
    bounds = [n * k // workers for k in range(workers + 1)]
    t0 = time.perf_counter()
    threads = [threading.Thread(target=_run_range, args=(category, bounds[k], bounds[k + 1], root, hang_s, results, events, all_cases))
               for k in range(workers) if bounds[k + 1] > bounds[k]]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    crashes = [e for e in events if e["kind"] == "crash"]
    hangs = [e for e in events if e["kind"] == "hang"]
    for e in crashes[:confirm] + hangs[:confirm]:
        if e["i"] is None:
            continue
        r2, ev2 = {}, []
        _run_range(category, e["i"], e["i"] + 1, root, hang_s, r2, ev2, all_cases)
        e["confirmed_alone"] = bool(ev2)
    for e in crashes + hangs:
        if e["i"] is not None:
            e["case"] = cases.describe(all_cases[e["i"]])
    violations = []
    for i in sorted(results):
        for v in results[i].get("violations", []):
            violations.append({"i": i, "case": cases.describe(all_cases[i]), "what": v})
    times = [r["t"] for r in results.values()]
    return {
        "category": category,
        "cases": n,
        "ran": len(results),
        "skipped": n - len(results) - len([e for e in events if e["i"] is not None]),
        "accepted": sum(1 for r in results.values() if r.get("accepted")),
        "refused": sum(1 for r in results.values() if r.get("refused")),
        "crashes": len(crashes),
        "hangs": len(hangs),
        "nonfinite": sum(r.get("nonfinite", 0) for r in results.values()),
        "slow": sum(1 for i, r in results.items() if r["t"] > all_cases[i].get("limit_s", CASE_LIMIT_S)),
        "max_case_s": max(times) if times else 0.0,
        "violations": len(violations),
        "wall_s": time.perf_counter() - t0,
        "crash_cases": sorted(e["i"] for e in crashes if e["i"] is not None),
        "hang_cases": sorted(e["i"] for e in hangs if e["i"] is not None),
        "crash_examples": crashes[:5],
        "hang_examples": hangs[:5],
        "violation_examples": _examples(violations),
        "notes": sorted({nt for r in results.values() for nt in r.get("notes", [])})[:20],
    }


def _examples(violations, per_kind=3, total=25):
    """A few violations of each kind (the FMU named first in the case, and the text of the
    violation before its first ':')."""
    seen, out = {}, []
    for v in violations:
        key = (v["case"].split()[0], v["what"].split(":")[0][:60])
        if seen.get(key, 0) < per_kind and len(out) < total:
            seen[key] = seen.get(key, 0) + 1
            out.append(v)
    return out


if __name__ == "__main__":
    # Run through the importable module, so that cases.py and this share one LOG.
    from hostile import harness

    harness.child_main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
