"""One version-neutral way to drive an FMU through fmpy's FMU2Slave / FMU3Slave.

The tests are written once against `Slave` and parametrised over the FMI 2 and FMI 3 files. Every
message the FMU logs is captured in `Slave.log`; `Slave.calls` records every FMI call with its
status (fmpy's call logger), so a test can see a Warning, which fmpy does not raise.
"""

from __future__ import annotations

import dataclasses
import pathlib
import shutil
from ctypes import byref

import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy

STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]  # as fmpy's call logger spells them

__all__ = ["Fmu", "LogRecord", "Slave", "FMICallException"]


@dataclasses.dataclass(frozen=True)
class LogRecord:
    status: str
    category: str
    message: str


@dataclasses.dataclass
class Fmu:
    """An extracted FMU: its file, unzip folder and model description."""

    path: pathlib.Path | None
    unzip_dir: pathlib.Path
    md: object  # fmpy.model_description.ModelDescription

    @classmethod
    def extract(cls, path: pathlib.Path, into: pathlib.Path) -> "Fmu":
        if into.exists():
            shutil.rmtree(into)
        fmpy.extract(str(path), str(into))
        return cls(path=path, unzip_dir=into, md=fmpy.read_model_description(str(path)))

    @classmethod
    def unzipped(cls, unzip_dir) -> "Fmu":
        """An FMU already extracted (e.g. by the parent of a child process)."""
        unzip_dir = pathlib.Path(unzip_dir)
        return cls(path=None, unzip_dir=unzip_dir, md=fmpy.read_model_description(str(unzip_dir / "modelDescription.xml")))

    @property
    def fmi3(self) -> bool:
        return self.md.fmiVersion.startswith("3")

    @property
    def variables(self) -> dict:
        return {v.name: v for v in self.md.modelVariables}

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def names(self, causality: str) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == causality]

    @property
    def default_experiment(self):
        return self.md.defaultExperiment


class Slave:
    """One co-simulation instance with captured logging."""

    def __init__(self, fmu: Fmu, instance_name: str = "instance", logging_on: bool = False, log=None):
        self.fmu = fmu
        self.log: list[LogRecord] = [] if log is None else log  # pass a list to see why instantiate failed
        self.calls: list[str] = []
        cls = FMU3Slave if fmu.fmi3 else FMU2Slave
        token = fmu.md.instantiationToken if fmu.fmi3 else fmu.md.guid
        self.raw = cls(
            guid=token,
            unzipDirectory=str(fmu.unzip_dir),
            modelIdentifier=fmu.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
            fmiCallLogger=self.calls.append,
        )
        self.time = 0.0
        self.freed = False
        if fmu.fmi3:
            self.raw.instantiate(loggingOn=logging_on, logMessage=self._log3)
        else:
            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log2)
            self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
            self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
            addLoggerProxy(byref(self._callbacks))  # formats the variadic message in C
            self.raw.instantiate(callbacks=self._callbacks, loggingOn=logging_on)

    # -- logging -----------------------------------------------------------------------------

    def _log2(self, _env, _instance, status, category, message):
        self._record(status, category, message)

    def _log3(self, _env, status, category, message):
        self._record(status, category, message)

    def _record(self, status, category, message):
        self.log.append(
            LogRecord(
                status=STATUS[status] if 0 <= status < len(STATUS) else str(status),
                category=(category or b"").decode("utf-8", "replace"),
                message=(message or b"").decode("utf-8", "replace"),
            )
        )

    def messages(self, status: str | None = None) -> list[str]:
        return [r.message for r in self.log if status is None or r.status == status]

    def last_call_status(self) -> str:
        """The status of the last FMI call, as fmpy's call logger recorded it ('OK', 'WARNING', …)."""
        return self.calls[-1].rsplit("-> ", 1)[-1]

    def attempt(self, fn, *args) -> str:
        """Runs an fmpy call and returns the status of the last FMI call it made, without raising."""
        try:
            fn(*args)
        except FMICallException as e:
            return STATUS[e.status]
        return self.last_call_status()

    # -- life cycle --------------------------------------------------------------------------

    def enter_initialization(self, start: float = 0.0, stop: float | None = None):
        self.time = start
        if self.fmu.fmi3:
            self.raw.enterInitializationMode(startTime=start, stopTime=stop)
        else:
            self.raw.setupExperiment(startTime=start, stopTime=stop)
            self.raw.enterInitializationMode()

    def exit_initialization(self):
        self.raw.exitInitializationMode()

    def initialize(self, start: float = 0.0, stop: float | None = None, **values):
        """Instantiated → step mode, with `values` (parameters, inputs) set in initialization."""
        self.enter_initialization(start, stop)
        self.set(**values)
        self.exit_initialization()

    def step(self, h: float):
        """One doStep from the current time; returns the FMI 3 flags (None for FMI 2)."""
        flags = None
        if self.fmu.fmi3:
            flags = self.raw.doStep(self.time, h)
        else:
            self.raw.doStep(self.time, h)
        self.time += h
        return flags

    def terminate(self):
        self.raw.terminate()

    def reset(self):
        self.raw.reset()

    def free(self):
        if not self.freed:
            self.freed = True
            self.raw.freeInstance()

    # -- values ------------------------------------------------------------------------------

    def _type(self, name: str) -> str:
        return self.fmu.variables[name].type

    def get(self, *names: str) -> list:
        return [self._get_one(n) for n in names]

    def get1(self, name: str):
        return self._get_one(name)

    def _get_one(self, name: str):
        vr = [self.fmu.vr(name)]
        kind = self._type(name)
        r = self.raw
        if kind in ("Real", "Float64"):
            return (r.getFloat64 if self.fmu.fmi3 else r.getReal)(vr)[0]
        if kind in ("Integer", "Int32", "Enumeration"):
            return (r.getInt32 if self.fmu.fmi3 else r.getInteger)(vr)[0]
        if kind == "Boolean":
            return bool(r.getBoolean(vr)[0])
        raise TypeError(f"{name}: type {kind} not handled")

    def set(self, **values):
        for name, value in values.items():
            vr = [self.fmu.vr(name)]
            kind = self._type(name)
            r = self.raw
            if kind in ("Real", "Float64"):
                (r.setFloat64 if self.fmu.fmi3 else r.setReal)(vr, [float(value)])
            elif kind in ("Integer", "Int32", "Enumeration"):
                (r.setInt32 if self.fmu.fmi3 else r.setInteger)(vr, [int(value)])
            elif kind == "Boolean":
                r.setBoolean(vr, [bool(value)])
            else:
                raise TypeError(f"{name}: type {kind} not handled")

    def get_real_by_vr(self, vrs: list[int]) -> list[float]:
        return (self.raw.getFloat64 if self.fmu.fmi3 else self.raw.getReal)(vrs)

    def set_real_by_vr(self, vrs: list[int], values: list[float]):
        (self.raw.setFloat64 if self.fmu.fmi3 else self.raw.setReal)(vrs, values)

    # -- FMU state and derivatives ------------------------------------------------------------

    def get_state(self):
        return self.raw.getFMUState() if self.fmu.fmi3 else self.raw.getFMUstate()

    def set_state(self, state):
        (self.raw.setFMUState if self.fmu.fmi3 else self.raw.setFMUstate)(state)

    def free_state(self, state):
        (self.raw.freeFMUState if self.fmu.fmi3 else self.raw.freeFMUstate)(state)

    def serialize(self, state) -> bytes:
        return (self.raw.serializeFMUState if self.fmu.fmi3 else self.raw.serializeFMUstate)(state)

    def deserialize(self, data: bytes):
        return (self.raw.deserializeFMUState if self.fmu.fmi3 else self.raw.deSerializeFMUstate)(data)

    def set_input_derivatives(self, names: list[str], orders: list[int], values: list[float]):
        """fmi2SetRealInputDerivatives (FMI 2 only: FMI 3 has no input derivatives)."""
        self.raw.setRealInputDerivatives([self.fmu.vr(n) for n in names], orders, values)

    def derivative(self, unknowns: list[str], knowns: list[str], seed: list[float]) -> list[float]:
        u = [self.fmu.vr(n) for n in unknowns]
        k = [self.fmu.vr(n) for n in knowns]
        return list(self.raw.getDirectionalDerivative(u, k, seed))
