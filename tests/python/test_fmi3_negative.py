"""Negative cases of the FMI 3.0 FMUs (issue #18): the cases of test_negative_cases.py that
apply to FMI 3.0, plus what 3.0 adds (nValues, the time variable, types without
variables, refused functions). Each wrong call returns fmi3Error (or fmi3Fatal) with a
logged message naming the FMI 3.0 function, and the instance stays usable after an
argument error; a model failure at initialisation (parameters, data files) leaves an
instance that refuses to step and recovers with fmi3Reset; a NULL instance handle is an
error, never a crash. (A panic in a step, which the real models never raise, is covered
with a panicking test model in fmi_shell/src/fmi3/tests.rs.)

Not applicable to 3.0 (2.0 only): fmuType, the callback struct, fmi2CancelStep,
fmi2Get*Status, fmi2SetRealInputDerivatives.
"""

import ctypes
import math
import textwrap
from ctypes import POINTER, byref, c_bool, c_char_p, c_double, c_int32, c_size_t, c_void_p, cast

import pytest
from fmpy.fmi3 import fmi3FMUState

from conftest import FAILED, HCU, OUT_OF_RANGE, PLANT, bad_data_file, printed_value, run_surviving
from conftest import expect_error as expect_logged_error
from fmi3_slave import LOG_MESSAGE, vr_array
from test_fmi3 import fmu3, fmus3, new3  # noqa: F401  (fixtures)

ERROR = 3
ROLES = {
    PLANT: {"real_input": "v_cycle", "real_param": "soc_init", "int_param": "driver_mode", "real_output": "soc",
            "bool_input": "ice_on"},
    HCU: {"real_input": "v_veh", "real_param": "style_fixed", "int_param": "strategy", "real_output": "ice_pedal",
          "bool_input": None},
}


def expect_error(status, inst, *fragments):
    """An error status and a logged error with every fragment, in FMI 3.0 words."""
    record = expect_logged_error(status, inst.log, *fragments)
    assert "fmi2" not in record.message, record.message
    return record


@pytest.fixture
def running3(new3, fmu3):  # noqa: F811
    return new3(fmu3).initialize(stop=100.0)


def still_usable(inst):
    status, *_ = inst.do_step(inst.time, 0.001)
    assert status == 0, inst.log.text()
    inst.time += 0.001


def var(inst, role):
    return inst.fmu.variables[ROLES[inst.fmu.model_id][role]]


# -- instantiation ---------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["zeros", "other FMU", "upper case"])
def test_wrong_instantiation_token(new3, fmus3, fmu3, which):  # noqa: F811
    other = fmus3[HCU if fmu3.model_id == PLANT else PLANT]
    token = {"zeros": "{00000000-0000-0000-0000-000000000000}", "other FMU": other.guid,
             "upper case": fmu3.guid.upper()}[which]
    assert token != fmu3.guid
    inst = new3(fmu3)
    assert not inst.instantiate(token=token)
    expect_error(ERROR, inst, "fmi3InstantiateCoSimulation", "instantiation token", token)
    assert inst.instantiate(), "the right token works with the same library"


def test_null_instantiation_token(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(token=None)
    expect_error(ERROR, inst, "instantiationToken is NULL")


@pytest.mark.parametrize("name, words", [("", "instanceName is empty"), (None, "instanceName is NULL")],
                         ids=["empty", "null"])
def test_empty_or_null_instance_name(new3, fmu3, name, words):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(name=name)
    expect_error(ERROR, inst, "fmi3InstantiateCoSimulation", words)


def test_event_mode_requested(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(event_mode_used=True)
    expect_error(ERROR, inst, "eventModeUsed", "hasEventMode")


def test_intermediate_variables_requested(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(required=[0])
    expect_error(ERROR, inst, "requiredIntermediateVariables")


@pytest.mark.parametrize("function", ["fmi3InstantiateModelExchange", "fmi3InstantiateScheduledExecution"])
def test_other_interface_types_are_refused(new3, fmu3, function):  # noqa: F811
    inst = new3(fmu3)
    token = fmu3.guid.encode()
    if function == "fmi3InstantiateModelExchange":
        c = inst.raw(function, b"me", token, None, False, False, c_void_p(inst.log.env_id), LOG_MESSAGE)
    else:
        from fmpy.fmi3 import fmi3ClockUpdateCallback, fmi3LockPreemptionCallback, fmi3UnlockPreemptionCallback

        c = inst.raw(function, b"se", token, None, False, False, c_void_p(inst.log.env_id), LOG_MESSAGE,
                     fmi3ClockUpdateCallback(), fmi3LockPreemptionCallback(), fmi3UnlockPreemptionCallback())
    assert c is None
    expect_error(ERROR, inst, function, "co-simulation FMU only")


def test_missing_resource_path_fails_at_initialisation(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate(resources=None)
    assert inst.enter_init() == 0
    expect_error(inst.raw("fmi3ExitInitializationMode", inst.c), inst, "no resourcePath")


# -- call sequence ---------------------------------------------------------------------------


def test_do_step_before_initialisation(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    status, *_ = inst.do_step(0.0, 0.001)
    expect_error(status, inst, "fmi3DoStep", "illegal call sequence", "'instantiated'")
    assert inst.enter_init() == 0
    status, *_ = inst.do_step(0.0, 0.001)
    expect_error(status, inst, "fmi3DoStep", "illegal call sequence", "'initializationMode'")


def test_getter_before_initialisation(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    v = var(inst, "real_output")
    status, _ = inst.get_typed("Float64", [v.valueReference])
    expect_error(status, inst, "fmi3GetFloat64", "illegal call sequence")


def test_initialisation_out_of_order(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    expect_error(inst.raw("fmi3ExitInitializationMode", inst.c), inst, "fmi3ExitInitializationMode")
    assert inst.enter_init() == 0
    expect_error(inst.enter_init(), inst, "fmi3EnterInitializationMode", "illegal call sequence")
    assert inst.raw("fmi3ExitInitializationMode", inst.c) == 0
    expect_error(inst.enter_init(), inst, "'stepMode'")


def test_calls_after_terminate(running3):
    assert running3.raw("fmi3Terminate", running3.c) == 0
    status, *_ = running3.do_step(0.0, 0.001)
    expect_error(status, running3, "fmi3DoStep", "'terminated'")
    v = var(running3, "real_input")
    expect_error(running3.set_typed("Float64", [v.valueReference], [1.0]), running3, "fmi3SetFloat64")
    expect_error(running3.raw("fmi3Terminate", running3.c), running3, "fmi3Terminate")
    expect_error(running3.enter_init(), running3, "fmi3EnterInitializationMode", "'terminated'")
    assert running3.raw("fmi3Reset", running3.c) == 0
    running3.initialize()
    still_usable(running3)


@pytest.mark.parametrize("start", [math.nan, math.inf])
def test_non_finite_start_time(new3, fmu3, start):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    expect_error(inst.enter_init(start=start), inst, "fmi3EnterInitializationMode", "startTime")
    assert inst.enter_init() == 0, "the refused call changed nothing"


# -- fmi3DoStep -------------------------------------------------------------------------------


@pytest.mark.parametrize("offset", [0.5, -0.01, 1e-6, math.nan, math.inf])
def test_wrong_communication_point(running3, offset):
    still_usable(running3)
    status, _, _, _, last = running3.do_step(running3.time + offset, 0.001)
    expect_error(status, running3, "fmi3DoStep", "currentCommunicationPoint")
    assert last == running3.time, "lastSuccessfulTime: the FMU did not move"
    still_usable(running3)


@pytest.mark.parametrize("h", [0.0, -0.0, -0.001, math.nan, math.inf, -math.inf])
def test_non_positive_or_non_finite_step(running3, h):
    status, _, _, _, last = running3.do_step(0.0, h)
    expect_error(status, running3, "fmi3DoStep", "communicationStepSize")
    assert last == 0.0
    still_usable(running3)


def test_step_past_the_stop_time(running3):
    status, *_ = running3.do_step(0.0, 101.0)
    expect_error(status, running3, "stop time")
    still_usable(running3)


def test_null_do_step_outputs(running3):
    null = POINTER(c_bool)()
    status = running3.raw("fmi3DoStep", running3.c, 0.0, 0.001, True, null, null, null, POINTER(c_double)())
    expect_error(status, running3, "fmi3DoStep", "is NULL")
    still_usable(running3)


# -- getters and setters ---------------------------------------------------------------------


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_input(running3, value):
    v = var(running3, "real_input")
    before = running3.get(v.name)
    expect_error(running3.set_typed("Float64", [v.valueReference], [value]), running3, "not a finite value")
    assert running3.get(v.name) == before
    still_usable(running3)


@pytest.mark.parametrize("type_", ["Float64", "Int32", "Boolean", "String"])
def test_unknown_value_reference(running3, type_):
    status, _ = running3.get_typed(type_, [99999])
    expect_error(status, running3, f"fmi3Get{type_}", "unknown value reference 99999")
    still_usable(running3)


def test_type_mismatch(running3):
    v = var(running3, "real_output")
    status, _ = running3.get_typed("Int32", [v.valueReference])
    expect_error(status, running3, "fmi3GetInt32", "is a Float64 variable, not Int32")
    p = var(running3, "int_param")
    status, _ = running3.get_typed("Float64", [p.valueReference])
    expect_error(status, running3, "is an Int32 variable, not Float64")


@pytest.mark.parametrize(
    "function, role, actual",
    [
        ("fmi3SetFloat64", "int_param", "Int32"),
        ("fmi3SetInt32", "real_input", "Float64"),
        ("fmi3SetBoolean", "real_input", "Float64"),
        ("fmi3SetString", "real_input", "Float64"),
        ("fmi3GetBoolean", "real_output", "Float64"),
        ("fmi3GetInt32", "param_file", "String"),
        ("fmi3GetString", "int_param", "Int32"),
    ],
)
def test_value_reference_of_the_wrong_type(new3, fmu3, function, role, actual):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    assert inst.enter_init() == 0, "initialisation mode: getters and setters of every variable are legal"
    name = "param_file" if role == "param_file" else ROLES[fmu3.model_id][role]
    vr = inst.fmu.variables[name].valueReference
    type_ = function[len("fmi3Get"):]
    values = {"Float64": [1.0], "Int32": [1], "Boolean": [True], "String": ["x"]}[type_]
    status = inst.set_typed(type_, [vr], values) if function.startswith("fmi3Set") else inst.get_typed(type_, [vr])[0]
    article = "an" if actual[0] in "AEIOU" else "a"
    expect_error(status, inst, function, f"is {article} {actual} variable")


@pytest.mark.parametrize(
    "model_id, name, value, words",
    OUT_OF_RANGE,
)
def test_value_outside_the_declared_range_changes_nothing(new3, fmus3, model_id, name, value, words):  # noqa: F811
    inst = new3(fmus3[model_id])
    assert inst.instantiate()
    var = inst.fmu.variables[name]
    expect_error(inst.set_status(name, value), inst, f"fmi3Set{var.type}", name, words)
    inst.initialize(stop=1.0)
    # Nothing was stored: the start value is in force.
    assert inst.get(name) == type(inst.get(name))(float(var.start))
    still_usable(inst)


def test_multi_value_set_with_one_bad_value_changes_nothing(running3):
    fmu = running3.fmu
    good, bad = [v for v in fmu.md.modelVariables if v.causality == "input" and v.type == "Float64"][:2]
    assert running3.set_typed("Float64", [good.valueReference, bad.valueReference], [0.25, 0.25]) == 0
    status = running3.set_typed("Float64", [good.valueReference, bad.valueReference], [0.5, math.nan])
    expect_error(status, running3, "fmi3SetFloat64", bad.name)
    assert (running3.get(good.name), running3.get(bad.name)) == (0.25, 0.25)
    still_usable(running3)


NULL_ARRAYS = {
    # case: (function, value type, which array is NULL, argument named in the message)
    "get vr": ("fmi3GetFloat64", c_double, "vr", "valueReferences"),
    "get values": ("fmi3GetFloat64", c_double, "values", "values"),
    "get time values": ("fmi3GetFloat64", c_double, "time values", "values"),
    "set vr": ("fmi3SetFloat64", c_double, "vr", "valueReferences"),
    "set values": ("fmi3SetFloat64", c_double, "values", "values"),
    "Int32 values": ("fmi3GetInt32", c_int32, "values", "values"),
    "Boolean values": ("fmi3GetBoolean", c_bool, "values", "values"),
    "String values": ("fmi3SetString", c_char_p, "values", "values"),
    "absent type vr": ("fmi3GetFloat32", ctypes.c_float, "vr", "valueReferences"),
}


@pytest.mark.parametrize("case", sorted(NULL_ARRAYS))
def test_null_arrays_with_a_nonzero_count(running3, case):
    function, ctype, null, argument = NULL_ARRAYS[case]
    vr = running3.fmu.variables["time" if null == "time values" else ROLES[running3.fmu.model_id]["real_output"]]
    vrs = None if null == "vr" else vr_array([vr.valueReference])
    values = None if null.endswith("values") else (ctype * 1)()
    status = running3.raw(function, running3.c, vrs, 1, values, 1)
    expect_error(status, running3, function, f"argument '{argument}' is NULL")
    still_usable(running3)


def test_n_values_must_equal_the_number_of_value_references(running3):
    v = var(running3, "real_output")
    status, _ = running3.get_typed("Float64", [v.valueReference], n_values=2)
    expect_error(status, running3, "fmi3GetFloat64", "nValues = 2 but nValueReferences = 1")
    i = var(running3, "real_input")
    expect_error(running3.set_typed("Float64", [i.valueReference], [1.0, 2.0]), running3, "nValues = 2")
    still_usable(running3)


def test_the_time_variable_cannot_be_set_or_read_as_another_type(running3):
    time_vr = running3.fmu.variables["time"].valueReference
    expect_error(running3.set_typed("Float64", [time_vr], [1.0]), running3, "'time'", "cannot be set")
    status, _ = running3.get_typed("Int32", [time_vr])
    expect_error(status, running3, "'time'", "not Int32")
    assert running3.get_typed("Float64", [time_vr]) == (0, [0.0])


@pytest.mark.parametrize("type_", ["Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32", "Int64", "UInt64"])
def test_types_without_variables(running3, type_):
    from fmpy import fmi3

    v = var(running3, "real_output")
    ctype = getattr(fmi3, f"fmi3{type_}")
    out = (ctype * 1)()
    status = running3.raw(f"fmi3Get{type_}", running3.c, vr_array([v.valueReference]), 1, out, 1)
    expect_error(status, running3, f"fmi3Get{type_}", "is a Float64 variable", f"no {type_} variables")
    status = running3.raw(f"fmi3Set{type_}", running3.c, vr_array([v.valueReference]), 1, out, 1)
    expect_error(status, running3, f"fmi3Set{type_}")
    assert running3.raw(f"fmi3Get{type_}", running3.c, vr_array([]), 0, out, 0) == 0, "an empty call is fine"


def test_binary_has_no_variables(running3):
    v = var(running3, "real_output")
    sizes = (c_size_t * 1)()
    values = (c_void_p * 1)()
    status = running3.raw("fmi3GetBinary", running3.c, vr_array([v.valueReference]), 1, sizes,
                          cast(values, POINTER(POINTER(__import__("ctypes").c_uint8))), 1)
    expect_error(status, running3, "fmi3GetBinary", "no Binary variables")
    status = running3.raw("fmi3SetBinary", running3.c, vr_array([v.valueReference]), 1, sizes,
                          cast(values, POINTER(POINTER(ctypes.c_uint8))), 1)
    expect_error(status, running3, "fmi3SetBinary", "is a Float64 variable", "no Binary variables")
    assert running3.raw("fmi3SetBinary", running3.c, vr_array([]), 0, sizes,
                        cast(values, POINTER(POINTER(ctypes.c_uint8))), 0) == 0, "an empty call is fine"
    still_usable(running3)


def test_setting_a_calculated_output(running3):
    v = var(running3, "real_output")
    expect_error(running3.set_typed("Float64", [v.valueReference], [0.5]), running3, "fmi3SetFloat64", "cannot be set")


def test_setting_a_fixed_parameter_after_initialisation(running3):
    p = var(running3, "real_param")
    expect_error(running3.set_typed("Float64", [p.valueReference], [0.5]), running3, "cannot be set in state 'stepMode'")
    still_usable(running3)


def test_boolean_input_round_trip_and_null_string(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    name = inst.fmu.variables["param_file"].valueReference
    status = inst.raw("fmi3SetString", inst.c, vr_array([name]), 1, (c_char_p * 1)(None), 1)
    expect_error(status, inst, "fmi3SetString", "is NULL")
    role = ROLES[fmu3.model_id]["bool_input"]
    if role:
        b = inst.fmu.variables[role]
        assert inst.set_typed("Boolean", [b.valueReference], [True]) == 0
        assert inst.enter_init() == 0
        assert inst.get_typed("Boolean", [b.valueReference]) == (0, [True])


# -- parameters and data files (model failures at initialisation) ----------------------------


def fails_initialisation(inst, *fragments, **params):
    """Sets params, then fmi3ExitInitializationMode must fail naming the fragments; the
    instance then refuses to step and recovers with fmi3Reset. Returns the message."""
    assert inst.instantiate()
    for name, value in params.items():
        assert inst.set_status(name, value) == 0, inst.log.text()
    assert inst.enter_init(stop=1.0) == 0
    record = expect_error(inst.raw("fmi3ExitInitializationMode", inst.c), inst, "fmi3ExitInitializationMode",
                          *fragments)
    status, *_ = inst.do_step(0.0, 0.001)
    assert status in FAILED
    assert inst.raw("fmi3Reset", inst.c) == 0
    inst.initialize(stop=1.0)
    still_usable(inst)
    return record


def test_missing_param_file(new3, fmu3, tmp_path):  # noqa: F811
    missing = tmp_path / "no such dir" / "vehicle.toml"
    fails_initialisation(new3(fmu3), "param_file", str(missing), param_file=str(missing))


def test_param_file_with_a_wrong_unit(new3, fmu3, tmp_path):  # noqa: F811
    path = bad_data_file(fmu3, tmp_path, 'unit = "A.h"', 'unit = "mAh"')
    record = fails_initialisation(new3(fmu3), "battery.capacity", "mAh", param_file=str(path))
    assert str(path) in record.message


def test_param_file_that_is_not_toml(new3, fmu3, tmp_path):  # noqa: F811
    path = tmp_path / "garbage.toml"
    path.write_text("[battery\ncapacity = = 3\n", encoding="utf-8")
    fails_initialisation(new3(fmu3), str(path), param_file=str(path))


def test_format_directives_in_a_message_are_logged_literally(new3, fmu3, tmp_path):  # noqa: F811
    weird = tmp_path / "100%s%n%d%x%%.toml"
    record = fails_initialisation(new3(fmu3), str(weird), param_file=str(weird))
    assert "%s%n%d%x%%" in record.message


@pytest.mark.parametrize("model_id, name, value", [(PLANT, "soc_init", 0.2), (HCU, "pcs_soc_final", 0.99)])
def test_soc_outside_the_usable_battery_range(new3, fmus3, model_id, name, value):  # noqa: F811
    """Within the declared [0, 1] but outside the battery's usable [0.3, 0.95]."""
    record = fails_initialisation(new3(fmus3[model_id]), name, str(value), **{name: value})
    assert "0.3" in record.message and "0.95" in record.message


# -- logging, FMU states ---------------------------------------------------------------------


def test_set_debug_logging_with_an_unknown_category(running3):
    categories = (c_char_p * 1)(b"logNope")
    expect_error(running3.raw("fmi3SetDebugLogging", running3.c, True, 1, categories), running3, "logNope")
    still_usable(running3)


def test_fmu_state_of_another_instance_or_freed(new3, fmu3):  # noqa: F811
    a = new3(fmu3, "a").initialize()
    b = new3(fmu3, "b").initialize()
    state = a.get_state()
    for function, args in (
        ("fmi3SetFMUState", (b.c, state)),
        ("fmi3GetFMUState", (b.c, byref(state))),
        ("fmi3FreeFMUState", (b.c, byref(state))),
        ("fmi3SerializedFMUStateSize", (b.c, state, byref(c_size_t()))),
    ):
        b.log.clear()
        expect_error(b.raw(function, *args), b, function, "not a state of this instance")
    still_usable(b)
    stale = fmi3FMUState(state.value)
    assert a.raw("fmi3FreeFMUState", a.c, byref(state)) == 0
    assert state.value is None, "fmi3FreeFMUState sets the pointer to NULL"
    for pointer in (stale, fmi3FMUState()):
        a.log.clear()
        expect_error(a.raw("fmi3SetFMUState", a.c, pointer), a, "fmi3SetFMUState")
    expect_error(a.raw("fmi3FreeFMUState", a.c, byref(stale)), a, "fmi3FreeFMUState")
    still_usable(a)


@pytest.mark.parametrize("damage", ["truncated", "flipped"])
def test_damaged_serialised_state(running3, damage):
    blob = running3.serialize(running3.get_state())
    bad = blob[: len(blob) // 2] if damage == "truncated" else blob[:40] + bytes([blob[40] ^ 0xFF]) + blob[41:]
    status, _ = running3.deserialize_status(bad)
    expect_error(status, running3, "fmi3DeserializeFMUState")
    still_usable(running3)


def test_state_of_the_other_fmu_is_rejected(new3, fmus3):  # noqa: F811
    plant = new3(fmus3[PLANT], "p").initialize()
    hcu = new3(fmus3[HCU], "h").initialize()
    status, _ = hcu.deserialize_status(plant.serialize(plant.get_state()))
    expect_error(status, hcu, "fmi3DeserializeFMUState", "another FMU")


# -- functions this FMU does not provide -----------------------------------------------------

NO_CLOCKS = "no clocks"
MODEL_EXCHANGE = "co-simulation only"
#: Every refused function of an instance (docs/fmi3.md) and the reason its message gives.
REFUSED = {
    "fmi3EnterEventMode": "hasEventMode is false",
    "fmi3UpdateDiscreteStates": "hasEventMode is false",
    "fmi3EnterStepMode": "enters Step Mode directly",
    "fmi3EnterConfigurationMode": "no structural parameters",
    "fmi3ExitConfigurationMode": "no structural parameters",
    "fmi3EvaluateDiscreteStates": "providesEvaluateDiscreteStates is false",
    "fmi3GetNumberOfVariableDependencies": "providesPerElementDependencies is false",
    "fmi3GetVariableDependencies": "providesPerElementDependencies is false",
    "fmi3GetDirectionalDerivative": "providesDirectionalDerivatives is false",
    "fmi3GetAdjointDerivative": "providesAdjointDerivatives is false",
    "fmi3GetOutputDerivatives": "maxOutputDerivativeOrder is 0",
    "fmi3ActivateModelPartition": "no Scheduled Execution",
    **{f: NO_CLOCKS for f in ("fmi3GetClock", "fmi3SetClock", "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction",
                              "fmi3GetShiftDecimal", "fmi3GetShiftFraction", "fmi3SetIntervalDecimal",
                              "fmi3SetIntervalFraction", "fmi3SetShiftDecimal", "fmi3SetShiftFraction")},
    **{f: MODEL_EXCHANGE for f in ("fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime",
                                   "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives",
                                   "fmi3GetEventIndicators", "fmi3GetContinuousStates",
                                   "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators",
                                   "fmi3GetNumberOfContinuousStates")},
}
#: Refused at instantiation (no instance; test_other_interface_types_are_refused).
REFUSED_INSTANTIATION = {"fmi3InstantiateModelExchange", "fmi3InstantiateScheduledExecution"}
#: Types without variables: an empty call succeeds, a value reference is a type error.
ABSENT_TYPES = {f"fmi3{op}{t}" for op in ("Get", "Set")
                for t in ("Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32", "Int64", "UInt64", "Binary")}
IMPLEMENTED = {
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateCoSimulation", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset",
    *(f"fmi3{op}{t}" for op in ("Get", "Set") for t in ("Float64", "Int32", "Boolean", "String")),
    "fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState", "fmi3DeserializeFMUState", "fmi3DoStep",
}


def default_arguments(function):
    """Arguments of the right C types for an fmpy function after the instance: a
    one-element array for each pointer, 1 for a count, 0 / 0.0 / false for the rest."""
    args = []
    for t in function.argtypes[1:]:
        if issubclass(t, ctypes._Pointer):
            args.append((t._type_ * 1)())
        elif t is c_size_t:
            args.append(1)
        elif t in (c_double, ctypes.c_float):
            args.append(1.0)
        elif t is c_void_p:
            args.append(None)
        else:
            args.append(t())
    return args


def test_the_lists_cover_every_fmi3_function(running3):
    functions = set(running3.slave._functions)
    assert len(functions) == 75, "fmpy resolves every function of fmi3Functions.h"
    assert IMPLEMENTED | set(REFUSED) | REFUSED_INSTANTIATION | ABSENT_TYPES == functions
    assert (len(IMPLEMENTED), len(REFUSED), len(REFUSED_INSTANTIATION), len(ABSENT_TYPES)) == (23, 32, 2, 18)


@pytest.mark.parametrize("function", sorted(REFUSED))
def test_functions_not_provided_are_refused(running3, function):
    f = running3.slave._functions[function]
    expect_error(f(running3.c, *default_arguments(f)), running3, function, "not supported", REFUSED[function])
    still_usable(running3)


def test_a_null_instance_is_an_error_not_a_crash(fmu3):
    """Every function that takes an instance, called with NULL, returns fmi3Error (none can
    log); fmi3FreeInstance(NULL) does nothing. An instance without a logMessage callback
    drops its messages. In a subprocess: a crash is a failure, not the end of pytest."""
    code = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, "tests/python")
        from fmpy.fmi3 import FMU3Slave, fmi3IntermediateUpdateCallback, fmi3LogMessageCallback
        from test_fmi3_negative import REFUSED_INSTANTIATION, default_arguments
        from fmi3_slave import vr_array
        slave = FMU3Slave(guid={fmu3.guid!r}, unzipDirectory={str(fmu3.unzipdir)!r},
                          modelIdentifier={fmu3.model_id!r}, instanceName="n")
        skip = REFUSED_INSTANTIATION | {{"fmi3GetVersion", "fmi3InstantiateCoSimulation", "fmi3FreeInstance"}}
        statuses = {{}}
        for name, f in sorted(slave._functions.items()):
            if name not in skip:
                statuses[name] = f(None, *default_arguments(f))
        slave._functions["fmi3FreeInstance"](None)
        print("null instance ->", statuses)
        f = slave._functions
        c = f["fmi3InstantiateCoSimulation"](b"n", {fmu3.guid!r}.encode(), None, False, True, False, False,
                                              vr_array([]), 0, None, fmi3LogMessageCallback(),
                                              fmi3IntermediateUpdateCallback())
        print("no logMessage ->", c is not None, f["fmi3DoStep"](c, 0.0, 0.001, True, *default_arguments(f["fmi3DoStep"])[3:]))
        f["fmi3FreeInstance"](c)
        print("SURVIVED")
        """
    )
    out = run_surviving(code)
    statuses = printed_value(out, "null instance")
    assert len(statuses) == 75 - 5
    assert {name for name, status in statuses.items() if status != ERROR} == set(), statuses
    assert "no logMessage -> True 3" in out, "instantiated without a callback; a step before initialisation is refused"
