"""A thin name-based wrapper around fmpy's FMU2Slave."""

import shutil

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Fmu:
    """One instantiated and initialised Co-Simulation FMU, addressed by variable names."""

    def __init__(self, path, instance_name, parameters=None, start_time=0.0, stop_time=None, logger=None):
        self.model_description = read_model_description(path)
        self.unzip_dir = extract(path)
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.slave = FMU2Slave(
            guid=self.model_description.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.model_description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        kwargs = {}
        if logger is not None:
            from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
            from fmpy import calloc, free

            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(logger)
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._callbacks = callbacks
            kwargs["callbacks"] = callbacks
        self.slave.instantiate(**kwargs)
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.set(parameters or {})
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self._closed = False

    def vr(self, name):
        return self.variables[name].valueReference

    def set(self, values):
        """Sets variables by name; bools, ints and floats go through the matching fmi2Set*."""
        for name, value in values.items():
            v = self.variables[name]
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.slave.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            else:
                raise TypeError(f"{name}: unsupported type {v.type}")

    def get(self, name):
        v = self.variables[name]
        if v.type == "Real":
            return self.slave.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.slave.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return bool(self.slave.getBoolean([v.valueReference])[0])
        raise TypeError(f"{name}: unsupported type {v.type}")

    def get_reals(self, vrs):
        return self.slave.getReal(vrs)

    def set_reals(self, vrs, values):
        self.slave.setReal(vrs, values)

    def step(self, t, h):
        self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        if not self._closed:
            self.slave.terminate()
            self.slave.freeInstance()
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
            self._closed = True
