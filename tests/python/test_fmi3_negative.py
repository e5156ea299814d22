"""Negative cases of the FMI 3.0 FMUs (issue #18): the cases of test_negative_cases.py that
apply to FMI 3.0, plus what 3.0 adds (nValues, the time variable, types without
variables, refused functions). Each wrong call returns fmi3Error (or fmi3Fatal) with a
logged message naming the FMI 3.0 function, and the instance stays usable after an
argument error. (A panic in a step, which the real models never raise, is covered with a
panicking test model in fmi-shell/src/fmi3/tests.rs.)
"""

import math
from ctypes import POINTER, byref, c_bool, c_char_p, c_double, c_size_t, c_void_p, cast

import pytest
from fmpy.fmi3 import fmi3FMUState

from conftest import HCU, PLANT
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


def test_wrong_instantiation_token(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(token="{00000000-0000-0000-0000-000000000000}")
    expect_error(ERROR, inst, "fmi3InstantiateCoSimulation", "instantiation token")


def test_null_instantiation_token(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(token=None)
    expect_error(ERROR, inst, "instantiationToken is NULL")


def test_empty_instance_name(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert not inst.instantiate(name="")
    expect_error(ERROR, inst, "instanceName is empty")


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


@pytest.mark.parametrize("start", [math.nan, math.inf])
def test_non_finite_start_time(new3, fmu3, start):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    expect_error(inst.enter_init(start=start), inst, "fmi3EnterInitializationMode", "startTime")
    assert inst.enter_init() == 0, "the refused call changed nothing"


# -- fmi3DoStep -------------------------------------------------------------------------------


def test_wrong_communication_point(running3):
    status, *_ = running3.do_step(0.5, 0.001)
    expect_error(status, running3, "currentCommunicationPoint")
    still_usable(running3)


@pytest.mark.parametrize("h", [0.0, -0.001, math.nan, math.inf])
def test_non_positive_or_non_finite_step(running3, h):
    status, *_ = running3.do_step(0.0, h)
    expect_error(status, running3, "communicationStepSize")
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


def test_setting_a_calculated_output(running3):
    v = var(running3, "real_output")
    expect_error(running3.set_typed("Float64", [v.valueReference], [0.5]), running3, "fmi3SetFloat64", "cannot be set")


def test_setting_a_fixed_parameter_after_initialisation(running3):
    p = var(running3, "real_param")
    expect_error(running3.set_typed("Float64", [p.valueReference], [0.5]), running3, "cannot be set in state 'stepMode'")
    still_usable(running3)


def test_value_outside_the_declared_range(new3, fmu3):  # noqa: F811
    inst = new3(fmu3)
    assert inst.instantiate()
    p = var(inst, "int_param")
    expect_error(inst.set_typed("Int32", [p.valueReference], [1000]), inst, "fmi3SetInt32", "above the maximum")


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


# -- logging, FMU states ---------------------------------------------------------------------


def test_set_debug_logging_with_an_unknown_category(running3):
    categories = (c_char_p * 1)(b"logNope")
    expect_error(running3.raw("fmi3SetDebugLogging", running3.c, True, 1, categories), running3, "logNope")
    still_usable(running3)


def test_fmu_state_of_another_instance_or_freed(new3, fmu3):  # noqa: F811
    a = new3(fmu3, "a").initialize()
    b = new3(fmu3, "b").initialize()
    state = a.get_state()
    expect_error(b.raw("fmi3SetFMUState", b.c, state), b, "fmi3SetFMUState")
    assert a.raw("fmi3FreeFMUState", a.c, byref(state)) == 0
    expect_error(a.raw("fmi3SetFMUState", a.c, fmi3FMUState()), a, "fmi3SetFMUState")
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

REFUSED = {
    "fmi3EnterEventMode": ((), "hasEventMode is false"),
    "fmi3EnterStepMode": ((), "enters Step Mode directly"),
    "fmi3EnterConfigurationMode": ((), "no structural parameters"),
    "fmi3EvaluateDiscreteStates": ((), "providesEvaluateDiscreteStates is false"),
    "fmi3EnterContinuousTimeMode": ((), "co-simulation only"),
    "fmi3SetTime": ((1.0,), "co-simulation only"),
    "fmi3GetNumberOfContinuousStates": (("size",), "co-simulation only"),
    "fmi3GetNumberOfVariableDependencies": ((0, "size"), "providesPerElementDependencies is false"),
    "fmi3GetClock": (("vr", 1, "bool"), "no clocks"),
    "fmi3GetIntervalDecimal": (("vr", 1, "double", "int"), "no clocks"),
    "fmi3ActivateModelPartition": ((0, 0.0), "no Scheduled Execution"),
    "fmi3GetOutputDerivatives": (("vr", 1, "int", "double", 1), "maxOutputDerivativeOrder is 0"),
    "fmi3GetDirectionalDerivative": (("vr", 1, "vr", 1, "double", 1, "double", 1), "providesDirectionalDerivatives"),
    "fmi3GetAdjointDerivative": (("vr", 1, "vr", 1, "double", 1, "double", 1), "providesAdjointDerivatives"),
}


@pytest.mark.parametrize("function", sorted(REFUSED))
def test_functions_not_provided_are_refused(running3, function):
    from ctypes import c_int

    args, words = REFUSED[function]
    made = {"size": lambda: byref(c_size_t()), "vr": lambda: vr_array([0]), "bool": lambda: (c_bool * 1)(),
            "double": lambda: (c_double * 1)(), "int": lambda: (c_int * 1)()}
    call = [made[a]() if isinstance(a, str) else a for a in args]
    expect_error(running3.raw(function, running3.c, *call), running3, function, "not supported", words)
    still_usable(running3)
