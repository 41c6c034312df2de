"""Shared fixtures: the packaged FMUs in dist/ (written by `cargo xtask package`) and a
raw FMU2Slave whose logger messages are captured."""

import os
import shutil
import sys

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

sys.path.insert(0, os.path.dirname(__file__))

DIST = os.environ.get("FDI_DIST", os.path.join(os.path.dirname(__file__), "..", "dist"))
NAMES = ["RobotFormation", "AttackSource", "FdiMitigation"]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(autouse=True)
def start_in_the_repository():
    """fmpy changes into an FMU's binaries folder to load its library and changes back only
    if the load succeeds: a test whose load fails would leave the working directory inside
    an extracted FMU that is removed afterwards, and every later test would fail in
    os.getcwd() (seen once, in a CI run beside a build). Each test starts in the repository."""
    os.chdir(ROOT)
    yield


@pytest.fixture(scope="session")
def dist():
    for name in NAMES:
        path = os.path.join(DIST, name + ".fmu")
        assert os.path.isfile(path), f"{path} is missing: run `cargo xtask package` first"
    return DIST


class Raw:
    """An FMU2Slave that records every logger message as (status, category, message)."""

    def __init__(self, dist, name, guid=None, instance_name="raw"):
        from fmpy import calloc, free
        from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        path = os.path.join(dist, name + ".fmu")
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []

        def logger(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(guid=guid or self.md.guid, unzipDirectory=self.dir, modelIdentifier=name, instanceName=instance_name)

    def instantiate(self, logging_on=False):
        self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        return self

    def initialize(self, parameters=None, start=0.0, stop=None):
        s = self.slave
        s.setupExperiment(startTime=start, stopTime=stop)
        for name, value in (parameters or {}).items():
            if isinstance(value, bool):
                s.setBoolean([self.vr[name]], [value])
            elif isinstance(value, int):
                s.setInteger([self.vr[name]], [value])
            else:
                s.setReal([self.vr[name]], [value])
        s.enterInitializationMode()
        s.exitInitializationMode()
        return self

    def text(self):
        return "\n".join(m for _, _, m in self.messages)

    def close(self):
        try:
            self.slave.freeInstance()
        except Exception:
            pass
        shutil.rmtree(self.dir, ignore_errors=True)


@pytest.fixture
def raw(dist):
    made = []

    def make(name, **kwargs):
        r = Raw(dist, name, **kwargs)
        made.append(r)
        return r

    yield make
    for r in made:
        r.close()
