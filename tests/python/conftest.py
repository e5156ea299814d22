"""Fixtures and helpers of the fmpy conformance suite of the two HEV FMUs.

The FMUs are the build products of ``scripts/build-fmus``: ``<repo>/target/fmu/hev_vehicle.fmu``
(plant) and ``<repo>/target/fmu/hev_hcu.fmu`` (controller). A missing FMU fails the tests that
need it (it is never skipped).

Most tests drive an FMU through :class:`fmpy.fmi2.FMU2Slave`, wrapped in :class:`Instance`, with
a logger callback that records every message the FMU logs (:class:`LogCapture`), so a test can
assert both the returned ``fmi2Status`` and the logged message. Calls whose failure is the point
of a test go through :meth:`Instance.raw`, the ctypes function itself: fmpy's wrappers raise
``FMICallException`` on an error status, the raw function returns the status code.

Logging, and why there is exactly one Python logger function
------------------------------------------------------------
``fmi2CallbackLogger`` is variadic; ctypes cannot receive variadic arguments, so fmpy's native
``addLoggerProxy`` puts a C proxy into the callback struct that formats the message and calls
*one process-global* function pointer (the logger of the struct last passed to it). Every FMU
instance in the process logs through that pointer - including the instances fmpy's
``simulate_fmu`` creates with its default callbacks. A per-test Python callback would therefore
leave that global pointing at a freed ctypes thunk once the test ends (a crash at the next
message). This module keeps a single, never-freed dispatcher (:data:`_LOGGER`) and routes each
message by its ``componentEnvironment``, which every :class:`Instance` sets to the id of its own
:class:`LogCapture`. Messages without a known environment (fmpy's own instances) are printed the
way fmpy prints them.
"""

from __future__ import annotations

import ast
import ctypes
import itertools
import shutil
import subprocess
import sys
from ctypes import byref, c_char_p, c_double, c_int, c_size_t, c_uint
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import printLogMessage
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2FMUstate,
    free,
)
from fmpy.logging import addLoggerProxy

# --------------------------------------------------------------------------------------------
# Paths and identities
# --------------------------------------------------------------------------------------------

REPO = Path(__file__).resolve().parents[2]
FMU_DIR = REPO / "target" / "fmu"
PLANT = "hev_vehicle"
HCU = "hev_hcu"
FMU_IDS = (PLANT, HCU)

# fmi2Status codes (FMI 2.0 §2.1.3).
OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
FAILED = (ERROR, FATAL)
# fmi2Type and fmi2StatusKind values.
MODEL_EXCHANGE, CO_SIMULATION = 0, 1
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED = 0, 1, 2, 3

#: Name of the default vehicle data file both FMUs read from their resources/ folder.
DEFAULT_DATA_FILE = "hev_default.toml"

# SPEC §3 interface contract (more variables may exist).
PLANT_PARAMETERS = {
    "param_file": "String",
    "driver_mode": "Integer",
    "soc_init": "Real",
    "v_init": "Real",
    "temp_ambient": "Real",
    "h_internal": "Real",
}
#: The HCU's commands to the plant: outputs of the HCU and inputs of the plant (SPEC §3).
COMMANDS = {
    "ice_on": "Boolean",
    "ice_pedal": "Real",
    "eg_torque_dem": "Real",
    "em_torque_dem": "Real",
    "clutch_cmd": "Real",
    "brake_torque_dem": "Real",
}
PLANT_INPUTS = {
    "v_cycle": "Real",
    "grade": "Real",
    "pedal_acc_in": "Real",
    "pedal_brake_in": "Real",
    **COMMANDS,
}
PLANT_OUTPUTS = {
    **{
        name: "Real"
        for name in (
            "pedal_acc pedal_brake v_veh a_veh distance w_ice w_eg w_em t_ice t_eg t_em soc u_bat "
            "i_bat p_bat temp_bat fuel_rate fuel_mass a_seat_x a_seat_z pitch slip_front slip_rear"
        ).split()
    },
    "clutch_locked": "Boolean",
}
HCU_PARAMETERS = {
    "param_file": "String",
    "strategy": "Integer",
    "style_mode": "Integer",
    "style_fixed": "Real",
    "pcs_cycle_file": "String",
    "pcs_soc_grid": "Integer",
    "pcs_soc_final": "Real",
    "pcs_dt": "Real",
}
HCU_INPUTS = {
    name: "Real"
    for name in "pedal_acc pedal_brake v_veh a_veh w_ice w_eg w_em soc u_bat i_bat p_bat temp_bat v_limit".split()
}
HCU_OUTPUTS = {
    **COMMANDS,
    "mode": "Integer",
    "ice_state": "Integer",
    "style": "Real",
    "w_ice_target": "Real",
    "pcs_ice_on": "Boolean",
    "pcs_soc_plan": "Real",
}
CONTRACT = {
    PLANT: {"parameter": PLANT_PARAMETERS, "input": PLANT_INPUTS, "output": PLANT_OUTPUTS},
    HCU: {"parameter": HCU_PARAMETERS, "input": HCU_INPUTS, "output": HCU_OUTPUTS},
}


def fmu_path(model_id: str, directory: Path = FMU_DIR) -> Path:
    """The built FMU archive in ``directory`` (default: the FMI 2.0 FMUs); fails the calling
    test (never skips) when it is missing."""
    path = directory / f"{model_id}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run scripts/build-fmus to build the FMUs", pytrace=False)
    return path


def fmutool_executable() -> Path:
    """The ``fmutool`` console script of the environment running the tests."""
    exe = Path(sys.executable).parent / "fmutool"
    if not exe.is_file():
        pytest.fail(f"{exe} not found: install tests/requirements.txt into this Python environment", pytrace=False)
    return exe


# --------------------------------------------------------------------------------------------
# Logging
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LogRecord:
    """One message an FMU passed to the logger callback."""

    instance: str
    status: int
    category: str
    message: str


class LogCapture:
    """The messages logged by the FMU instances that carry this capture's environment id."""

    _ids = itertools.count(1)

    def __init__(self) -> None:
        self.env_id: int = next(self._ids)
        self.records: list[LogRecord] = []

    def clear(self) -> None:
        self.records.clear()

    def errors(self) -> list[LogRecord]:
        """Records with status fmi2Error or fmi2Fatal."""
        return [r for r in self.records if r.status in FAILED]

    def messages(self) -> list[str]:
        return [r.message for r in self.records]

    def text(self) -> str:
        return "\n".join(f"[{r.status} {r.category}] {r.message}" for r in self.records)


#: Every capture a logger callback may route to, by env_id (both standards).
_CAPTURES: dict[int, LogCapture] = {}


def decoded(text: bytes | None) -> str:
    """A C string from a logger callback as text ("" for NULL)."""
    return text.decode("utf-8", errors="replace") if text is not None else ""


def record_message(env, instance_name, status, category, message) -> bool:
    """Appends a logged message to the :class:`LogCapture` whose ``env_id`` is ``env``; False
    (nothing recorded) when there is no such capture."""
    capture = _CAPTURES.get(env) if env is not None else None
    if capture is None:
        return False
    capture.records.append(LogRecord(decoded(instance_name), status, decoded(category), decoded(message)))
    return True


def _dispatch(env, instance_name, status, category, message) -> None:
    if not record_message(env, instance_name, status, category, message):
        printLogMessage(env, instance_name, status, category, message)


#: The single logger thunk of the process; never freed (see the module docstring).
_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def make_callbacks(capture: LogCapture) -> fmi2CallbackFunctions:
    """An ``fmi2CallbackFunctions`` whose logger records into ``capture``.

    The caller must keep the returned struct alive as long as an instance uses it.
    """
    _CAPTURES[capture.env_id] = capture
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER
    callbacks.allocateMemory = _ALLOCATE
    callbacks.freeMemory = _FREE
    callbacks.componentEnvironment = capture.env_id
    addLoggerProxy(byref(callbacks))
    return callbacks


def expect_error(status: int, log: LogCapture, *fragments: str) -> LogRecord:
    """Asserts an error status and an error message containing every fragment; returns it."""
    assert status in FAILED, f"expected fmi2Error/fmi2Fatal, got status {status}; log:\n{log.text()}"
    for record in log.errors():
        if all(f in record.message for f in fragments):
            return record
    raise AssertionError(f"no logged error message contains {fragments!r}; log:\n{log.text()}")


# --------------------------------------------------------------------------------------------
# FMUs and instances
# --------------------------------------------------------------------------------------------


@dataclass
class FmuFiles:
    """A built FMU: archive, parsed modelDescription and a session-wide unzipped copy."""

    model_id: str
    path: Path
    unzipdir: Path
    md: object  # fmpy.model_description.ModelDescription
    variables: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.variables = {v.name: v for v in self.md.modelVariables}

    @property
    def guid(self) -> str:
        return self.md.guid

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def names(self, causality: str, type_: str | None = None) -> list[str]:
        return [
            v.name
            for v in self.md.modelVariables
            if v.causality == causality and (type_ is None or v.type == type_)
        ]

    def resources_uri(self) -> str:
        return (self.unzipdir / "resources").as_uri()


def _vr_array(vrs):
    return (c_uint * len(vrs))(*vrs)


class SlaveInstance:
    """What an FMU instance of either standard has: an fmpy slave of ``slave_class``
    (``FMU2Slave`` or ``FMU3Slave``) whose shared library is loaded from ``unzipdir`` (default:
    the FMU's session copy), its own :class:`LogCapture` (the logger callbacks route its
    messages to it by ``env_id``), the communication point the test has stepped to (``time``),
    raw calls, :meth:`free_instance` and :meth:`close`. A subclass names its standard's
    ``FREE_INSTANCE`` function."""

    #: The FMI function that frees an instance (fmi2FreeInstance or fmi3FreeInstance).
    FREE_INSTANCE = ""

    def __init__(self, fmu: FmuFiles, name: str, slave_class, unzipdir: Path | None = None) -> None:
        self.fmu = fmu
        self.name = name
        self.unzipdir = Path(unzipdir or fmu.unzipdir)
        self.log = LogCapture()
        _CAPTURES[self.log.env_id] = self.log
        self.slave = slave_class(
            guid=fmu.guid,
            unzipDirectory=str(self.unzipdir),
            modelIdentifier=fmu.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.time = 0.0
        self._closed = False

    def raw(self, function: str, *args) -> int:
        """Calls the FMI function itself (no status check by fmpy); returns its status."""
        return self.slave._functions[function](*args)

    @property
    def c(self):
        return self.slave.component

    def free_instance(self) -> None:
        """Frees the FMU instance, if there is one; the library stays loaded."""
        if self.c is not None:
            self.raw(self.FREE_INSTANCE, self.c)
            self.slave.component = None

    def close(self) -> None:
        """Frees the instance (if any) and unloads the library; a second call does nothing."""
        if self._closed:
            return
        self._closed = True
        self.free_instance()
        self.slave.freeLibrary()


class Instance(SlaveInstance):
    """One FMU instance through ``fmpy.fmi2.FMU2Slave``, with its own :class:`LogCapture`.

    The shared library is loaded from ``unzipdir`` (default: the FMU's session copy); the
    callbacks struct lives as long as this object.
    """

    FREE_INSTANCE = "fmi2FreeInstance"

    def __init__(self, fmu: FmuFiles, name: str = "inst", unzipdir: Path | None = None) -> None:
        super().__init__(fmu, name, FMU2Slave, unzipdir)
        self.callbacks = make_callbacks(self.log)

    def instantiate(
        self,
        resource_uri: str | None = "default",
        guid: str | None = "default",
        fmu_type: int = CO_SIMULATION,
        name: str | None = "default",
        logging_on: bool = False,
        callbacks="default",
    ) -> bool:
        """``fmi2Instantiate`` with every argument controllable; True if an instance came back.

        ``None`` for ``resource_uri``, ``guid``, ``name`` or ``callbacks`` passes NULL.
        """
        if resource_uri == "default":
            resource_uri = (self.unzipdir / "resources").as_uri()
        if guid == "default":
            guid = self.fmu.guid
        if name == "default":
            name = self.name
        cb = byref(self.callbacks) if callbacks == "default" else callbacks
        self.slave.callbacks = self.callbacks
        self.slave.component = self.slave.fmi2Instantiate(
            name.encode("utf-8") if name is not None else None,
            fmu_type,
            guid.encode("utf-8") if guid is not None else None,
            resource_uri.encode("utf-8") if resource_uri is not None else None,
            cb,
            0,
            1 if logging_on else 0,
        )
        return self.slave.component is not None

    # -- the usual sequence, asserting success ------------------------------------------------

    def setup(self, start: float = 0.0, stop: float | None = None) -> None:
        status = self.raw(
            "fmi2SetupExperiment", self.c, 0, 0.0, start, 1 if stop is not None else 0, stop or 0.0
        )
        assert status == OK, self.log.text()
        self.time = start

    def enter_init(self) -> None:
        assert self.raw("fmi2EnterInitializationMode", self.c) == OK, self.log.text()

    def exit_init(self) -> None:
        assert self.raw("fmi2ExitInitializationMode", self.c) == OK, self.log.text()

    def exit_init_status(self, start: float = 0.0, stop: float | None = 1.0) -> int:
        """Sets up the experiment and enters initialisation mode (both must succeed), clears
        the log, and returns the raw status of fmi2ExitInitializationMode: for tests of an
        initialisation the FMU must refuse."""
        self.setup(start, stop)
        self.enter_init()
        self.log.clear()
        return self.raw("fmi2ExitInitializationMode", self.c)

    def initialize(self, start: float = 0.0, stop: float | None = None, **values) -> "Instance":
        """Instantiate (if not yet), set parameters/inputs, setup, enter and exit init."""
        if self.c is None:
            assert self.instantiate(), f"fmi2Instantiate returned NULL; log:\n{self.log.text()}"
        self.set(**values)
        self.setup(start, stop)
        self.enter_init()
        self.exit_init()
        return self

    # -- values -------------------------------------------------------------------------------

    def set_status(self, name: str, value) -> int:
        """Sets one variable with the setter of its declared type; returns the raw status."""
        var = self.fmu.variables[name]
        return self.set_typed(var.type, var.valueReference, value)

    def set_typed(self, type_: str, vr: int, value) -> int:
        vrs = _vr_array([vr])
        if type_ == "Real":
            return self.raw("fmi2SetReal", self.c, vrs, 1, (c_double * 1)(value))
        if type_ == "Integer":
            return self.raw("fmi2SetInteger", self.c, vrs, 1, (c_int * 1)(value))
        if type_ == "Boolean":
            return self.raw("fmi2SetBoolean", self.c, vrs, 1, (c_int * 1)(1 if value else 0))
        if type_ == "String":
            s = value.encode("utf-8") if value is not None else None
            return self.raw("fmi2SetString", self.c, vrs, 1, (c_char_p * 1)(s))
        raise ValueError(type_)

    def set(self, **values) -> None:
        for name, value in values.items():
            status = self.set_status(name, value)
            assert status == OK, f"setting {name} = {value!r}: status {status}; log:\n{self.log.text()}"

    def get_status(self, type_: str, vr: int):
        """(status, value) of one getter call of the given type."""
        vrs = _vr_array([vr])
        ctype = {"Real": c_double, "Integer": c_int, "Boolean": c_int, "String": c_char_p}[type_]
        out = (ctype * 1)()
        status = self.raw(f"fmi2Get{type_}", self.c, vrs, 1, out)
        return status, out[0]

    def get(self, name: str):
        var = self.fmu.variables[name]
        status, value = self.get_status(var.type, var.valueReference)
        assert status == OK, f"getting {name}: status {status}; log:\n{self.log.text()}"
        if var.type == "Boolean":
            return bool(value)
        if var.type == "String":
            return value.decode("utf-8")
        return value

    def get_many(self, names) -> dict:
        return {n: self.get(n) for n in names}

    def get_reals(self, names) -> list[float]:
        """All named Real values in one fmi2GetReal call."""
        vrs = [self.fmu.vr(n) for n in names]
        out = (c_double * len(vrs))()
        status = self.raw("fmi2GetReal", self.c, _vr_array(vrs), len(vrs), out)
        assert status == OK, self.log.text()
        return list(out)

    # -- stepping -----------------------------------------------------------------------------

    def do_step(self, t: float, h: float) -> int:
        return self.raw("fmi2DoStep", self.c, t, h, 1)

    def step(self, h: float) -> None:
        """One successful step from the instance's current communication point."""
        status = self.do_step(self.time, h)
        assert status == OK, f"fmi2DoStep({self.time}, {h}): status {status}; log:\n{self.log.text()}"
        self.time += h

    def last_successful_time(self) -> float:
        value = c_double(float("nan"))
        status = self.raw("fmi2GetRealStatus", self.c, LAST_SUCCESSFUL_TIME, byref(value))
        assert status == OK, self.log.text()
        return value.value

    # -- FMU states ---------------------------------------------------------------------------

    def get_state(self, state=None):
        state = fmi2FMUstate() if state is None else state
        status = self.raw("fmi2GetFMUstate", self.c, byref(state))
        assert status == OK, self.log.text()
        return state

    def set_state_status(self, state) -> int:
        return self.raw("fmi2SetFMUstate", self.c, state)

    def set_state(self, state) -> None:
        assert self.set_state_status(state) == OK, self.log.text()

    def free_state(self, state) -> None:
        assert self.raw("fmi2FreeFMUstate", self.c, byref(state)) == OK, self.log.text()

    def serialize(self, state) -> bytes:
        size = c_size_t()
        assert self.raw("fmi2SerializedFMUstateSize", self.c, state, byref(size)) == OK, self.log.text()
        buffer = ctypes.create_string_buffer(size.value)
        assert self.raw("fmi2SerializeFMUstate", self.c, state, buffer, size) == OK, self.log.text()
        return buffer.raw

    def deserialize_status(self, blob: bytes):
        """(status, state) of fmi2DeSerializeFMUstate into a new state."""
        state = fmi2FMUstate()
        buffer = ctypes.create_string_buffer(blob, len(blob))
        status = self.raw("fmi2DeSerializeFMUstate", self.c, buffer, len(blob), byref(state))
        return status, state


# --------------------------------------------------------------------------------------------
# Fixtures
# --------------------------------------------------------------------------------------------


def unzipped_fmus(tmp_path_factory, directory: Path, suffix: str) -> dict[str, FmuFiles]:
    """Both FMUs of ``directory``, each parsed and unzipped into a temporary folder
    ``<model_id>_<suffix>``."""
    out = {}
    for model_id in FMU_IDS:
        path = fmu_path(model_id, directory)
        unzipdir = tmp_path_factory.mktemp(f"{model_id}_{suffix}")
        extract(str(path), str(unzipdir))
        out[model_id] = FmuFiles(model_id, path, unzipdir, read_model_description(str(path)))
    return out


def closing_factory(cls):
    """The body of a factory fixture: yields ``make(*args, **kwargs)``, which returns a new
    ``cls(*args, **kwargs)``, and closes every instance it made, last first, at teardown."""
    made = []

    def make(*args, **kwargs):
        inst = cls(*args, **kwargs)
        made.append(inst)
        return inst

    yield make
    for inst in reversed(made):
        inst.close()


@pytest.fixture(scope="session")
def fmus(tmp_path_factory) -> dict[str, FmuFiles]:
    """Both FMUs, each parsed and unzipped once for the session."""
    return unzipped_fmus(tmp_path_factory, FMU_DIR, "unzipped")


@pytest.fixture(scope="session")
def plant(fmus) -> FmuFiles:
    return fmus[PLANT]


@pytest.fixture(scope="session")
def hcu(fmus) -> FmuFiles:
    return fmus[HCU]


@pytest.fixture(params=FMU_IDS)
def any_fmu(request, fmus) -> FmuFiles:
    """Each of the two FMUs in turn (for behaviour of the shared FMI shell)."""
    return fmus[request.param]


@pytest.fixture
def new_instance():
    """Factory ``new_instance(fmu, name=..., unzipdir=...)`` of :class:`Instance`; every
    instance is freed afterwards."""
    yield from closing_factory(Instance)


@pytest.fixture
def running(new_instance, any_fmu) -> Instance:
    """An instance of each FMU, initialised with defaults (stepComplete at t = 0)."""
    return new_instance(any_fmu).initialize()


def copy_unzipped(fmu: FmuFiles, destination: Path) -> Path:
    """A copy of the FMU's unzipped folder at ``destination``."""
    shutil.copytree(fmu.unzipdir, destination)
    return destination


def run_python(code: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """Runs ``code`` in a fresh interpreter of this environment (for crash isolation)."""
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, cwd=str(REPO)
    )


def run_surviving(code: str) -> str:
    """The stdout and stderr of ``code`` run by :func:`run_python`; it must exit with 0 and
    print ``SURVIVED`` (which the scripts print after the calls that could crash them)."""
    proc = run_python(code)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "SURVIVED" in out
    return out


def printed_value(out: str, label: str):
    """The Python literal that ``out`` printed after ``<label> -> `` on the same line."""
    return ast.literal_eval(out.split(f"{label} -> ", 1)[1].splitlines()[0])


# --------------------------------------------------------------------------------------------
# Input signals and observations shared by several modules
# --------------------------------------------------------------------------------------------


def input_values(fmu, k: int) -> dict:
    """A deterministic, in-range value of every Real/Boolean input for step k."""
    values = {}
    for i, name in enumerate(fmu.names("input")):
        var = fmu.variables[name]
        if var.type == "Boolean":
            values[name] = (k + i) % 2 == 1
            continue
        lo = float(var.min) if var.min is not None else 0.0
        hi = float(var.max) if var.max is not None else lo + 10.0
        frac = ((k * 7 + i * 3) % 10) / 10.0
        values[name] = lo + (hi - lo) * frac
    return values


#: (model_id, variable, value, words of the refusal): a value outside the variable's declared
#: [min, max], which the setter of either standard refuses.
OUT_OF_RANGE = [
    (PLANT, "soc_init", 1.5, "above the maximum"),
    (PLANT, "soc_init", -0.1, "below the minimum"),
    (PLANT, "h_internal", 0.0, "below the minimum"),
    (PLANT, "driver_mode", 2, "above the maximum"),
    (PLANT, "grade", 0.7, "above the maximum"),
    (HCU, "style_fixed", 1.5, "above the maximum"),
    (HCU, "strategy", 3, "above the maximum"),
    (HCU, "pcs_soc_grid", 1, "below the minimum"),
    (HCU, "pedal_acc", -0.5, "below the minimum"),
]


def bad_data_file(fmu, tmp_path: Path, old: str, new: str) -> Path:
    """A copy of the FMU's default data file in ``tmp_path`` with the text ``old``, which must
    occur exactly once, replaced by ``new``."""
    text = (fmu.unzipdir / "resources" / DEFAULT_DATA_FILE).read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{old!r} must occur once in {DEFAULT_DATA_FILE}"
    path = tmp_path / "bad vehicle.toml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return path


def observe(inst) -> tuple:
    """Everything observable: all outputs and inputs, and the FMU's own time."""
    names = inst.fmu.names("output") + inst.fmu.names("input")
    return (inst.last_successful_time(),) + tuple(inst.get(n) for n in names)


# simulate_fmu runs of one FMU alone: 2 s at a 0.1 s output interval.
STOP = 2.0
DT = 0.1
N_ROWS = 21  # t = 0, 0.1, ..., 2.0


def plant_input():
    """v_cycle ramps 0 -> 4 m/s, grade 0 -> 0.02 rad over 2 s."""
    return np.array(
        [(0.0, 0.0, 0.0), (STOP, 4.0, 0.02)],
        dtype=[("time", np.float64), ("v_cycle", np.float64), ("grade", np.float64)],
    )


def hcu_input():
    """v_veh ramps 0 -> 10 m/s, soc falls 0.8 -> 0.7."""
    return np.array(
        [(0.0, 0.0, 0.8), (STOP, 10.0, 0.7)],
        dtype=[("time", np.float64), ("v_veh", np.float64), ("soc", np.float64)],
    )


def simulate(fmu, **kwargs):
    return simulate_fmu(
        str(fmu.path), fmi_type="CoSimulation", stop_time=STOP, output_interval=DT, **kwargs
    )


def run_plant(plant, start_values=None, output=None):
    return simulate(plant, input=plant_input(), start_values=start_values or {}, output=output)


def run_hcu(hcu, start_values=None, output=None):
    return simulate(hcu, input=hcu_input(), start_values=start_values or {}, output=output)
