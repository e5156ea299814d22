"""Negative cases: every wrong call, argument, parameter or file is refused with fmi2Error
(or fmi2Fatal) and a logged message, and the process survives (SPEC §2, §11).

The calls go through the raw ctypes functions (:meth:`Instance.raw`), which return the status
instead of raising. After an argument error the instance must still be usable (shown by a
valid call afterwards); a model failure at initialisation leaves an instance that refuses to
step and recovers with fmi2Reset.

Cases (one test function each, most run on both FMUs):

- fmpy's own wrappers: an error status raises FMICallException(status=fmi2Error)
- fmi2Instantiate: wrong GUID, NULL GUID, empty instance name, fmuType ModelExchange,
  NULL callbacks / NULL logger / NULL component (in a subprocess)
- call sequence: doStep before initialisation, getters before initialisation, setup or
  enter/exit initialisation out of order, calls after fmi2Terminate
- fmi2DoStep: wrong communication point, h <= 0 or non-finite, step past the stop time
- setters/getters: non-finite input, unknown value reference, type mismatch, calculated
  output, fixed parameter after initialisation, value outside [min, max], NULL arrays,
  NULL string, a multi-value call with one bad value changes nothing
- parameters and data files: missing param_file, malformed param_file (wrong unit, not TOML),
  soc_init / pcs_soc_final outside the battery's usable SOC range
- fmi2SetDebugLogging with an unknown category; printf directives in a logged message
- FMU states: a state of another instance (set, get into, free, size), a freed state, NULL
  (damaged serialised states: test_fmu_state.py; bad resource locations:
  test_resource_location.py)
- unsupported functions: fmi2CancelStep, fmi2GetDirectionalDerivative,
  fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives; status query of unknown kind
"""

import ctypes
import textwrap
from ctypes import byref, c_char_p, c_double, c_int, c_uint

import pytest
from fmpy.fmi1 import FMICallException

from conftest import (
    ERROR,
    FAILED,
    HCU,
    LAST_SUCCESSFUL_TIME,
    MODEL_EXCHANGE,
    OK,
    OUT_OF_RANGE,
    PLANT,
    bad_data_file,
    expect_error,
    printed_value,
    run_surviving,
)

# A Real input, an Integer and a Real fixed parameter, a Real output and a Boolean of each FMU.
ROLES = {
    PLANT: {
        "real_input": "v_cycle",
        "real_param": "soc_init",
        "int_param": "driver_mode",
        "real_output": "soc",
        "bool_var": "ice_on",
        "int_output": None,
    },
    HCU: {
        "real_input": "v_veh",
        "real_param": "style_fixed",
        "int_param": "strategy",
        "real_output": "style",
        "bool_var": "pcs_ice_on",
        "int_output": "mode",
    },
}


def role(fmu, key):
    return ROLES[fmu.model_id][key]


def still_steps(inst, h=0.01):
    """Shows an initialised instance is still usable: a valid step succeeds."""
    inst.step(h)


# ---------------------------------------------------------------------------------------------
# fmi2Instantiate
# ---------------------------------------------------------------------------------------------


def test_wrong_guid_returns_null_and_logs(new_instance, any_fmu, fmus):
    inst = new_instance(any_fmu)
    other = fmus[HCU if any_fmu.model_id == PLANT else PLANT]
    for guid in ("{00000000-0000-0000-0000-000000000000}", other.guid, any_fmu.guid.upper()):
        inst.log.clear()
        assert not inst.instantiate(guid=guid)
        record = expect_error(ERROR, inst.log, "GUID", guid)
        assert record.instance == inst.name
    # The right GUID works with the same library and callbacks.
    inst.initialize()
    still_steps(inst)


def test_fmpy_wrappers_raise_on_error_status(new_instance, any_fmu):
    """Through fmpy's own instantiate(callbacks=..., loggingOn=...) and wrappers: an error
    status becomes FMICallException carrying fmi2Error, and the message reaches our logger."""
    inst = new_instance(any_fmu)
    slave = inst.slave
    slave.instantiate(callbacks=inst.callbacks, loggingOn=True)
    slave.setupExperiment(startTime=0.0, stopTime=1.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    assert any(m.startswith("instantiated ") for m in inst.log.messages())
    slave.doStep(0.0, 0.1)
    with pytest.raises(FMICallException) as raised:
        slave.doStep(0.0, 0.1)  # the FMU is at t = 0.1 now
    assert raised.value.status == ERROR
    expect_error(raised.value.status, inst.log, "fmi2DoStep", "currentCommunicationPoint")
    with pytest.raises(FMICallException) as raised:
        slave.setReal([any_fmu.vr(role(any_fmu, "real_output"))], [1.0])
    assert raised.value.status == ERROR
    slave.doStep(0.1, 0.1)
    assert slave.getRealStatus(LAST_SUCCESSFUL_TIME) == pytest.approx(0.2)


def test_null_guid_returns_null_and_logs(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert not inst.instantiate(guid=None)
    expect_error(ERROR, inst.log, "fmuGUID")


@pytest.mark.parametrize("name", ["", None], ids=["empty", "null"])
def test_empty_instance_name_returns_null_and_logs(new_instance, any_fmu, name):
    inst = new_instance(any_fmu)
    assert not inst.instantiate(name=name)
    expect_error(ERROR, inst.log, "instanceName")


@pytest.mark.parametrize("fmu_type", [MODEL_EXCHANGE, 2, -1])
def test_unsupported_fmu_type_returns_null_and_logs(new_instance, any_fmu, fmu_type):
    inst = new_instance(any_fmu)
    assert not inst.instantiate(fmu_type=fmu_type)
    expect_error(ERROR, inst.log, "fmuType", str(fmu_type))


def test_null_callbacks_null_logger_and_null_component_do_not_crash(any_fmu):
    """Without callbacks the FMU cannot log: it must return NULL / fmi2Error quietly.

    Run in a subprocess so that a crash is reported as a failure instead of killing pytest.
    """
    code = textwrap.dedent(
        f"""
        import ctypes
        from ctypes import byref, c_double, c_int, c_size_t, c_uint, c_void_p
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions
        slave = FMU2Slave(guid={any_fmu.guid!r}, unzipDirectory={str(any_fmu.unzipdir)!r},
                          modelIdentifier={any_fmu.model_id!r}, instanceName="n")
        uri = {any_fmu.resources_uri()!r}.encode()
        guid = {any_fmu.guid!r}.encode()
        c = slave.fmi2Instantiate(b"n", 1, guid, uri, None, 0, 0)
        print("null callbacks ->", c)
        no_logger = fmi2CallbackFunctions()
        c = slave.fmi2Instantiate(b"n", 1, guid, uri, byref(no_logger), 0, 0)
        print("null logger ->", c)
        f = slave._functions
        vr = (c_uint * 1)(0)
        real = (c_double * 1)()
        integer = (c_int * 1)()
        state = c_void_p()
        size = c_size_t()
        statuses = [
            f["fmi2SetupExperiment"](None, 0, 0.0, 0.0, 0, 0.0),
            f["fmi2EnterInitializationMode"](None),
            f["fmi2ExitInitializationMode"](None),
            f["fmi2DoStep"](None, 0.0, 0.1, 1),
            f["fmi2GetReal"](None, vr, 1, real),
            f["fmi2SetReal"](None, vr, 1, real),
            f["fmi2GetInteger"](None, vr, 1, integer),
            f["fmi2GetFMUstate"](None, byref(state)),
            f["fmi2SetFMUstate"](None, None),
            f["fmi2SerializedFMUstateSize"](None, None, byref(size)),
            f["fmi2Terminate"](None),
            f["fmi2Reset"](None),
            f["fmi2CancelStep"](None),
            f["fmi2SetDebugLogging"](None, 1, 0, None),
        ]
        print("null component ->", statuses)
        f["fmi2FreeInstance"](None)
        print("SURVIVED")
        """
    )
    out = run_surviving(code)
    assert "null callbacks -> None" in out
    assert "null logger -> None" in out
    statuses = printed_value(out, "null component")
    assert statuses and all(s == ERROR for s in statuses), statuses


# ---------------------------------------------------------------------------------------------
# Call sequence
# ---------------------------------------------------------------------------------------------


def test_do_step_before_initialisation(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert inst.instantiate()
    expect_error(inst.do_step(0.0, 0.1), inst.log, "fmi2DoStep", "illegal call sequence", "instantiated")
    inst.setup(0.0, 1.0)
    inst.enter_init()
    inst.log.clear()
    expect_error(inst.do_step(0.0, 0.1), inst.log, "fmi2DoStep", "illegal call sequence", "initializationMode")
    inst.exit_init()
    still_steps(inst)


def test_getter_before_initialisation(new_instance, any_fmu):
    """FMI 2.0 allows getters only from initialisation mode on."""
    inst = new_instance(any_fmu)
    assert inst.instantiate()
    var = any_fmu.variables[role(any_fmu, "real_output")]
    status, _ = inst.get_status("Real", var.valueReference)
    expect_error(status, inst.log, "fmi2GetReal", "illegal call sequence")
    inst.initialize()
    assert inst.get_status("Real", var.valueReference)[0] == OK


def test_setup_and_initialisation_out_of_order(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert inst.instantiate()
    cases = [
        ("fmi2ExitInitializationMode", (inst.c,), "illegal call sequence"),
        ("fmi2Terminate", (inst.c,), "illegal call sequence"),
        ("fmi2SetupExperiment", (inst.c, 0, 0.0, 1.0, 1, 0.5), "stopTime"),
        ("fmi2SetupExperiment", (inst.c, 0, 0.0, float("nan"), 0, 0.0), "startTime"),
    ]
    for function, args, fragment in cases:
        inst.log.clear()
        expect_error(inst.raw(function, *args), inst.log, function, fragment)
    inst.setup(0.0, 2.0)
    inst.enter_init()
    for function in ("fmi2EnterInitializationMode", "fmi2SetupExperiment"):
        inst.log.clear()
        args = (inst.c,) if function == "fmi2EnterInitializationMode" else (inst.c, 0, 0.0, 0.0, 0, 0.0)
        expect_error(inst.raw(function, *args), inst.log, function, "illegal call sequence")
    inst.exit_init()
    inst.log.clear()
    expect_error(inst.raw("fmi2ExitInitializationMode", inst.c), inst.log, "illegal call sequence")
    still_steps(inst)


def test_calls_after_terminate(running):
    inst = running
    still_steps(inst)
    assert inst.raw("fmi2Terminate", inst.c) == OK
    fmu = inst.fmu
    input_vr = fmu.vr(role(fmu, "real_input"))
    cases = [
        ("fmi2DoStep", lambda: inst.do_step(inst.time, 0.01)),
        ("fmi2SetReal", lambda: inst.set_typed("Real", input_vr, 1.0)),
        ("fmi2Terminate", lambda: inst.raw("fmi2Terminate", inst.c)),
        ("fmi2EnterInitializationMode", lambda: inst.raw("fmi2EnterInitializationMode", inst.c)),
    ]
    for function, call in cases:
        inst.log.clear()
        expect_error(call(), inst.log, function, "illegal call sequence", "terminated")
    # Getters remain legal after fmi2Terminate, and fmi2Reset brings the instance back.
    assert inst.get_status("Real", fmu.vr(role(fmu, "real_output")))[0] == OK
    assert inst.raw("fmi2Reset", inst.c) == OK
    inst.initialize()
    still_steps(inst)


# ---------------------------------------------------------------------------------------------
# fmi2DoStep arguments
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("offset", [0.5, -0.01, 1e-6, float("nan"), float("inf")])
def test_wrong_communication_point(running, offset):
    inst = running
    still_steps(inst)
    inst.log.clear()
    expect_error(inst.do_step(inst.time + offset, 0.01), inst.log, "fmi2DoStep", "currentCommunicationPoint")
    assert inst.last_successful_time() == pytest.approx(inst.time, abs=0)
    still_steps(inst)


def test_communication_point_within_an_ulp_is_accepted(running):
    """SPEC §2: masters pass times that differ from the FMU's sum of steps by an ulp."""
    import math

    inst = running
    for _ in range(3):
        still_steps(inst, 0.1)
    assert inst.do_step(math.nextafter(inst.time, 0.0), 0.1) == OK, inst.log.text()


@pytest.mark.parametrize("h", [0.0, -0.1, -0.0, float("nan"), float("inf"), float("-inf")])
def test_non_positive_or_non_finite_step_size(running, h):
    inst = running
    expect_error(inst.do_step(inst.time, h), inst.log, "fmi2DoStep", "communicationStepSize")
    assert inst.last_successful_time() == 0.0
    still_steps(inst)


def test_step_past_the_stop_time(new_instance, any_fmu):
    inst = new_instance(any_fmu).initialize(start=0.0, stop=0.3)
    still_steps(inst, 0.1)
    expect_error(inst.do_step(inst.time, 0.25), inst.log, "fmi2DoStep", "stop time")
    # An argument error: the instance goes on, up to exactly the stop time.
    still_steps(inst, 0.1)
    still_steps(inst, 0.1)
    assert inst.last_successful_time() == pytest.approx(0.3, abs=1e-12)
    inst.log.clear()
    expect_error(inst.do_step(inst.time, 1e-3), inst.log, "stop time")


# ---------------------------------------------------------------------------------------------
# Setters and getters
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_non_finite_input_is_refused_and_the_value_kept(running, value):
    inst = running
    name = role(inst.fmu, "real_input")
    inst.set(**{name: 1.5})
    inst.log.clear()
    expect_error(inst.set_status(name, value), inst.log, "fmi2SetReal", name, "finite")
    assert inst.get(name) == 1.5
    still_steps(inst)


@pytest.mark.parametrize(
    "function", ["fmi2SetReal", "fmi2GetReal", "fmi2SetInteger", "fmi2GetBoolean", "fmi2GetString"]
)
def test_unknown_value_reference(running, function):
    inst = running
    unknown = len(inst.fmu.md.modelVariables) + 1000
    type_ = function[7:]
    if function.startswith("fmi2Set"):
        status = inst.set_typed(type_, unknown, 0)
    else:
        status, _ = inst.get_status(type_, unknown)
    expect_error(status, inst.log, function, "unknown value reference", str(unknown))
    still_steps(inst)


def test_value_reference_of_the_wrong_type(running):
    inst = running
    fmu = inst.fmu
    real_vr = fmu.vr(role(fmu, "real_input"))
    int_vr = fmu.vr(role(fmu, "int_param"))
    bool_vr = fmu.vr(role(fmu, "bool_var"))
    string_vr = fmu.vr("param_file")
    cases = [
        ("fmi2SetReal", lambda: inst.set_typed("Real", int_vr, 1.0), "Integer"),
        ("fmi2SetInteger", lambda: inst.set_typed("Integer", real_vr, 1), "Real"),
        ("fmi2SetBoolean", lambda: inst.set_typed("Boolean", real_vr, True), "Real"),
        ("fmi2SetString", lambda: inst.set_typed("String", real_vr, "x"), "Real"),
        ("fmi2GetReal", lambda: inst.get_status("Real", bool_vr)[0], "Boolean"),
        ("fmi2GetInteger", lambda: inst.get_status("Integer", string_vr)[0], "String"),
    ]
    for function, call, actual in cases:
        inst.log.clear()
        expect_error(call(), inst.log, function, f"is a {actual} variable")
    still_steps(inst)


def test_setting_a_calculated_output(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert inst.instantiate()
    name = role(any_fmu, "real_output")
    expect_error(inst.set_status(name, 0.5), inst.log, "fmi2SetReal", name, "cannot be set")
    inst.setup()
    inst.enter_init()
    inst.log.clear()
    expect_error(inst.set_status(name, 0.5), inst.log, name, "cannot be set")
    inst.exit_init()
    for out in filter(None, [name, role(any_fmu, "int_output")]):
        inst.log.clear()
        expect_error(inst.set_status(out, 0), inst.log, out, "cannot be set", "stepComplete")
    still_steps(inst)


def test_setting_a_fixed_parameter_after_initialisation(running):
    inst = running
    fmu = inst.fmu
    for name, value in ((role(fmu, "real_param"), 0.5), (role(fmu, "int_param"), 1), ("param_file", "x.toml")):
        before = inst.get(name)
        inst.log.clear()
        expect_error(inst.set_status(name, value), inst.log, name, "cannot be set", "stepComplete")
        assert inst.get(name) == before
    still_steps(inst)


@pytest.mark.parametrize(
    "model_id, name, value, words",
    OUT_OF_RANGE,
)
def test_value_outside_the_declared_range_is_refused_by_the_setter(new_instance, fmus, model_id, name, value, words):
    inst = new_instance(fmus[model_id])
    assert inst.instantiate()
    before = inst.fmu.variables[name].start
    expect_error(inst.set_status(name, value), inst.log, name, words)
    inst.initialize()
    # Nothing was stored: the start value is in force.
    assert inst.get(name) == type(inst.get(name))(float(before))
    still_steps(inst)


def test_multi_value_set_with_one_bad_value_changes_nothing(running):
    """SPEC §11: a refused call leaves no half-updated instance."""
    inst = running
    fmu = inst.fmu
    good, bad = fmu.names("input", "Real")[:2]
    inst.set(**{good: 0.25, bad: 0.25})
    vrs = (c_uint * 2)(fmu.vr(good), fmu.vr(bad))
    values = (c_double * 2)(0.5, float("nan"))
    status = inst.raw("fmi2SetReal", inst.c, vrs, 2, values)
    expect_error(status, inst.log, "fmi2SetReal", bad)
    assert (inst.get(good), inst.get(bad)) == (0.25, 0.25)
    still_steps(inst)


def test_null_arrays_with_nonzero_count(running):
    inst = running
    vr = (c_uint * 1)(inst.fmu.vr(role(inst.fmu, "real_output")))
    out = (c_double * 1)()
    cases = [
        ("fmi2GetReal", (inst.c, None, 1, out), "'vr' is NULL"),
        ("fmi2GetReal", (inst.c, vr, 1, None), "'value' is NULL"),
        ("fmi2SetReal", (inst.c, None, 1, out), "'vr' is NULL"),
        ("fmi2GetRealStatus", (inst.c, LAST_SUCCESSFUL_TIME, None), "'value' is NULL"),
    ]
    for function, args, fragment in cases:
        inst.log.clear()
        expect_error(inst.raw(function, *args), inst.log, function, fragment)
    still_steps(inst)


def test_null_string_value(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert inst.instantiate()
    expect_error(inst.set_status("param_file", None), inst.log, "fmi2SetString", "NULL")
    inst.initialize()
    assert inst.get("param_file") == ""
    still_steps(inst)


# ---------------------------------------------------------------------------------------------
# Parameters and data files (model failures at initialisation)
# ---------------------------------------------------------------------------------------------


def fails_initialisation(inst, *fragments, **params):
    """Sets params, then fmi2ExitInitializationMode must fail naming the fragments; the
    instance then refuses to step and recovers with fmi2Reset."""
    assert inst.instantiate()
    inst.set(**params)
    status = inst.exit_init_status()
    record = expect_error(status, inst.log, "fmi2ExitInitializationMode", *fragments)
    assert inst.do_step(0.0, 0.1) in FAILED
    assert inst.raw("fmi2Reset", inst.c) == OK
    inst.initialize()
    still_steps(inst)
    return record


def test_missing_param_file(new_instance, any_fmu, tmp_path):
    missing = tmp_path / "no such dir" / "vehicle.toml"
    fails_initialisation(new_instance(any_fmu), "param_file", str(missing), param_file=str(missing))


def test_format_directives_in_a_message_are_logged_literally(new_instance, any_fmu, tmp_path):
    """The FMU passes its message as the argument of a "%s" format: a path full of printf
    directives must come back verbatim (and must not crash the host's vsnprintf)."""
    weird = tmp_path / "100%s%n%d%x%%.toml"
    record = fails_initialisation(new_instance(any_fmu), str(weird), param_file=str(weird))
    assert "%s%n%d%x%%" in record.message


def test_param_file_with_a_wrong_unit(new_instance, any_fmu, tmp_path):
    path = bad_data_file(any_fmu, tmp_path, 'unit = "A.h"', 'unit = "mAh"')
    record = fails_initialisation(new_instance(any_fmu), "battery.capacity", "mAh", param_file=str(path))
    assert str(path) in record.message


def test_param_file_that_is_not_toml(new_instance, any_fmu, tmp_path):
    path = tmp_path / "garbage.toml"
    path.write_text("[battery\ncapacity = = 3\n", encoding="utf-8")
    fails_initialisation(new_instance(any_fmu), str(path), param_file=str(path))


def test_soc_init_outside_the_usable_battery_range(new_instance, plant):
    """soc_init 0.2 is within the declared [0, 1] but outside the battery's [0.3, 0.95]."""
    record = fails_initialisation(new_instance(plant), "soc_init", "0.2", soc_init=0.2)
    assert "0.3" in record.message and "0.95" in record.message


def test_pcs_soc_final_outside_the_usable_battery_range(new_instance, hcu):
    fails_initialisation(new_instance(hcu), "pcs_soc_final", "0.99", pcs_soc_final=0.99)


@pytest.mark.parametrize("model_id, name", [(PLANT, "soc_init"), (HCU, "pcs_soc_final")])
@pytest.mark.parametrize("value", [0.3, 0.95])
def test_usable_battery_range_bounds_are_accepted(new_instance, fmus, model_id, name, value):
    """Control for the two tests above: SOC_min and SOC_max themselves are valid."""
    inst = new_instance(fmus[model_id]).initialize(**{name: value})
    assert inst.get(name) == value
    still_steps(inst)


# ---------------------------------------------------------------------------------------------
# Logging categories, FMU states, unsupported functions
# ---------------------------------------------------------------------------------------------


def test_set_debug_logging_with_an_unknown_category(running):
    inst = running
    categories = (c_char_p * 2)(b"logEvents", b"logNoSuchCategory")
    status = inst.raw("fmi2SetDebugLogging", inst.c, 1, 2, categories)
    expect_error(status, inst.log, "fmi2SetDebugLogging", "logNoSuchCategory")
    # Nothing was switched on by the refused call: a step logs no event.
    inst.log.clear()
    still_steps(inst)
    assert inst.log.records == []
    # Known categories are accepted.
    known = (c_char_p * 1)(b"logAll")
    assert inst.raw("fmi2SetDebugLogging", inst.c, 1, 1, known) == OK
    still_steps(inst)
    assert "fmi2DoStep" in inst.log.messages()


def test_set_fmu_state_of_another_instance(new_instance, any_fmu):
    a = new_instance(any_fmu, name="a").initialize()
    b = new_instance(any_fmu, name="b").initialize()
    state_of_b = b.get_state()
    expect_error(a.set_state_status(state_of_b), a.log, "fmi2SetFMUstate", "not a state of this instance")
    # Nor may a take its state into b's state object, free it or serialise it.
    for function, args in (
        ("fmi2GetFMUstate", (a.c, byref(state_of_b))),
        ("fmi2FreeFMUstate", (a.c, byref(state_of_b))),
        ("fmi2SerializedFMUstateSize", (a.c, state_of_b, byref(ctypes.c_size_t()))),
    ):
        a.log.clear()
        expect_error(a.raw(function, *args), a.log, function, "not a state of this instance")
    still_steps(a)
    b.set_state(state_of_b)
    still_steps(b)


def test_set_fmu_state_freed_or_null(running):
    inst = running
    state = inst.get_state()
    stale = ctypes.c_void_p(state.value)
    inst.free_state(state)
    assert state.value is None
    for pointer in (stale, None):
        inst.log.clear()
        expect_error(inst.set_state_status(pointer), inst.log, "fmi2SetFMUstate")
    inst.log.clear()
    expect_error(inst.raw("fmi2FreeFMUstate", inst.c, byref(stale)), inst.log, "fmi2FreeFMUstate")
    still_steps(inst)


def test_cancel_step(running):
    inst = running
    expect_error(inst.raw("fmi2CancelStep", inst.c), inst.log, "fmi2CancelStep")
    still_steps(inst)


def test_directional_derivative(running):
    inst = running
    fmu = inst.fmu
    unknown = (c_uint * 1)(fmu.vr(role(fmu, "real_output")))
    known = (c_uint * 1)(fmu.vr(role(fmu, "real_input")))
    dv_known = (c_double * 1)(1.0)
    dv_unknown = (c_double * 1)()
    status = inst.raw("fmi2GetDirectionalDerivative", inst.c, unknown, 1, known, 1, dv_known, dv_unknown)
    expect_error(status, inst.log, "fmi2GetDirectionalDerivative", "not supported")
    still_steps(inst)


def test_input_and_output_derivatives(running):
    inst = running
    fmu = inst.fmu
    order = (c_int * 1)(1)
    value = (c_double * 1)(0.0)
    input_vr = (c_uint * 1)(fmu.vr(role(fmu, "real_input")))
    output_vr = (c_uint * 1)(fmu.vr(role(fmu, "real_output")))
    status = inst.raw("fmi2SetRealInputDerivatives", inst.c, input_vr, 1, order, value)
    expect_error(status, inst.log, "fmi2SetRealInputDerivatives", "not supported")
    inst.log.clear()
    status = inst.raw("fmi2GetRealOutputDerivatives", inst.c, output_vr, 1, order, value)
    expect_error(status, inst.log, "fmi2GetRealOutputDerivatives", "not supported")
    still_steps(inst)


def test_status_query_of_an_unknown_kind(running):
    inst = running
    value = c_double()
    expect_error(inst.raw("fmi2GetRealStatus", inst.c, 99, byref(value)), inst.log, "fmi2GetRealStatus", "99")
    still_steps(inst)
