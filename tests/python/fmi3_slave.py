"""FMI 3.0 helpers of the fmpy suite (docs/fmi3.md).

- :class:`FMU3AsFMU2`: fmpy's ``FMU3Slave`` with the ``FMU2Slave`` method names the twin
  (``twin.py``) calls, so one twin loop drives either standard;
- :func:`kind`: a variable's FMI 2.0 type name (Float64 -> Real, Int32 -> Integer);
- :class:`Instance3`: one FMI 3.0 instance driven through the raw ctypes functions (the
  status comes back instead of fmpy raising), its messages recorded by a single, never
  freed ``fmi3LogMessageCallback`` that routes each message by ``instanceEnvironment``.
"""

from __future__ import annotations

import ctypes
from ctypes import byref, c_bool, c_char_p, c_double, c_int32, c_size_t, c_uint, c_void_p

from fmpy.fmi3 import FMU3Slave, fmi3FMUState, fmi3IntermediateUpdateCallback, fmi3LogMessageCallback

from conftest import SlaveInstance, decoded, record_message

FMI2_KIND = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}


def kind(variable) -> str:
    """The FMI 2.0 type name of an fmpy variable of either standard."""
    return FMI2_KIND.get(variable.type, variable.type)


def slave_class(model_description):
    """The fmpy slave class for a description: FMU2Slave or :class:`FMU3AsFMU2`."""
    if model_description.fmiVersion.startswith("3"):
        return FMU3AsFMU2
    from fmpy.fmi2 import FMU2Slave

    return FMU2Slave


class FMU3AsFMU2(FMU3Slave):
    """FMU3Slave answering the FMU2Slave calls of the twin: the experiment of
    ``setupExperiment`` goes with ``enterInitializationMode`` (FMI 3.0 §3.2.1)."""

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self._experiment = (tolerance, startTime, stopTime)

    def enterInitializationMode(self):
        tolerance, start, stop = getattr(self, "_experiment", (None, 0.0, None))
        FMU3Slave.enterInitializationMode(self, tolerance=tolerance, startTime=start, stopTime=stop)

    def getReal(self, vr):
        return self.getFloat64(vr)

    def setReal(self, vr, values):
        self.setFloat64(vr, values)

    def getInteger(self, vr):
        return self.getInt32(vr)

    def setInteger(self, vr, values):
        self.setInt32(vr, values)


# --------------------------------------------------------------------------------------------
# Raw FMI 3.0 instances with a log capture
# --------------------------------------------------------------------------------------------

def _dispatch(env, status, category, message) -> None:
    if not record_message(env, None, status, category, message):
        print(f"[{status}] {decoded(message)}")


#: The single logMessage thunk of the process; never freed.
LOG_MESSAGE = fmi3LogMessageCallback(_dispatch)
NO_INTERMEDIATE_UPDATE = fmi3IntermediateUpdateCallback()

CTYPES = {"Float64": c_double, "Int32": c_int32, "Boolean": c_bool, "String": c_char_p}


def vr_array(vrs):
    return (c_uint * len(vrs))(*vrs)


class Instance3(SlaveInstance):
    """One instance of an FMI 3.0 FMU (a conftest ``FmuFiles``), called through ctypes."""

    FREE_INSTANCE = "fmi3FreeInstance"

    def __init__(self, fmu, name: str = "inst3") -> None:
        super().__init__(fmu, name, FMU3Slave)

    def instantiate(self, token="default", name="default", resources="default", logging_on=False,
                    event_mode_used=False, required=()) -> bool:
        """``fmi3InstantiateCoSimulation``; ``None`` passes NULL. True if an instance came back."""
        if token == "default":
            token = self.fmu.guid
        if name == "default":
            name = self.name
        if resources == "default":
            resources = str(self.unzipdir / "resources") + "/"
        enc = lambda s: s.encode("utf-8") if s is not None else None  # noqa: E731
        self.slave.component = self.raw(
            "fmi3InstantiateCoSimulation", enc(name), enc(token), enc(resources), False, logging_on,
            event_mode_used, False, vr_array(list(required)), len(required), c_void_p(self.log.env_id),
            LOG_MESSAGE, NO_INTERMEDIATE_UPDATE,
        )
        return self.slave.component is not None

    def enter_init(self, start=0.0, stop=None) -> int:
        return self.raw("fmi3EnterInitializationMode", self.c, False, 0.0, start, stop is not None, stop or 0.0)

    def initialize(self, start=0.0, stop=None, **values) -> "Instance3":
        if self.c is None:
            assert self.instantiate(), self.log.text()
        for name, value in values.items():
            assert self.set_status(name, value) == 0, self.log.text()
        assert self.enter_init(start, stop) == 0, self.log.text()
        assert self.raw("fmi3ExitInitializationMode", self.c) == 0, self.log.text()
        self.time = start
        return self

    def set_typed(self, type_: str, vrs, values, n_values=None) -> int:
        ctype = CTYPES[type_]
        if type_ == "String":
            values = [v.encode("utf-8") if v is not None else None for v in values]
        array = (ctype * max(len(values), 1))(*values)
        n = len(values) if n_values is None else n_values
        return self.raw(f"fmi3Set{type_}", self.c, vr_array(vrs), len(vrs), array, n)

    def get_typed(self, type_: str, vrs, n_values=None):
        """(status, values) of one getter call."""
        n = len(vrs) if n_values is None else n_values
        out = (CTYPES[type_] * max(n, 1))()
        status = self.raw(f"fmi3Get{type_}", self.c, vr_array(vrs), len(vrs), out, n)
        return status, list(out)[:n]

    def set_status(self, name: str, value) -> int:
        var = self.fmu.variables[name]
        return self.set_typed(var.type, [var.valueReference], [value])

    def get(self, name: str):
        var = self.fmu.variables[name]
        status, values = self.get_typed(var.type, [var.valueReference])
        assert status == 0, self.log.text()
        return values[0].decode("utf-8") if var.type == "String" else values[0]

    def do_step(self, t: float, h: float):
        """(status, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)."""
        event, terminate, early, last = c_bool(True), c_bool(True), c_bool(True), c_double(float("nan"))
        status = self.raw("fmi3DoStep", self.c, t, h, True, byref(event), byref(terminate), byref(early), byref(last))
        return status, event.value, terminate.value, early.value, last.value

    def step(self, h: float) -> None:
        status, *_ = self.do_step(self.time, h)
        assert status == 0, self.log.text()
        self.time += h

    def get_state(self):
        state = fmi3FMUState()
        assert self.raw("fmi3GetFMUState", self.c, byref(state)) == 0, self.log.text()
        return state

    def serialize(self, state) -> bytes:
        size = c_size_t()
        assert self.raw("fmi3SerializedFMUStateSize", self.c, state, byref(size)) == 0, self.log.text()
        buffer = (ctypes.c_uint8 * size.value)()
        assert self.raw("fmi3SerializeFMUState", self.c, state, buffer, size) == 0, self.log.text()
        return bytes(buffer)

    def deserialize_status(self, blob: bytes):
        state = fmi3FMUState()
        buffer = (ctypes.c_uint8 * len(blob)).from_buffer_copy(blob)
        status = self.raw("fmi3DeserializeFMUState", self.c, buffer, len(blob), byref(state))
        return status, state
