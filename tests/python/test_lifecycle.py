"""Instance life cycle: version queries, start time, status queries, fmi2Reset back to the
just-instantiated state, and independence of several instances in one process (SPEC §2)."""

from ctypes import byref, c_double, c_int

import pytest

from conftest import (
    REPO,
    DISCARD,
    DO_STEP_STATUS,
    FAILED,
    HCU,
    OK,
    PENDING_STATUS,
    PLANT,
    TERMINATED,
    WARNING,
    expect_error,
)

# Per FMU: (parameter, value, the output that shows it) for two distinguishable settings.
SHOWN_BY = {
    PLANT: [({"soc_init": 0.4}, "soc", 0.4), ({"soc_init": 0.8}, "soc", 0.8)],
    HCU: [({"style_mode": 1, "style_fixed": 0.2}, "style", 0.2), ({"style_mode": 1, "style_fixed": 0.9}, "style", 0.9)],
}


def test_version_and_types_platform(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert inst.slave.getVersion() == "2.0"
    assert inst.slave.getTypesPlatform() == "default"


@pytest.mark.parametrize("strategy", [0, 1])
def test_strategies_without_a_cycle_initialise_without_warning(new_instance, hcu, strategy):
    """Strategies 0 (issue #5) and 1 (issue #6) need no cycle: initialisation logs no warning."""
    inst = new_instance(hcu)
    assert inst.instantiate(logging_on=True)
    inst.initialize(strategy=strategy)
    warnings = [r for r in inst.log.records if r.status == WARNING]
    assert warnings == [], inst.log.text()


def test_strategy_2_without_a_cycle_fails_initialisation_with_the_reason(new_instance, hcu):
    """Strategy 2 (issue #7, PCS) plans over pcs_cycle_file: without it, or with a file that
    does not exist, fmi2ExitInitializationMode fails and the message says why."""
    for path, fragment in [("", "needs the drive cycle"), ("/nonexistent/cycle.csv", "/nonexistent/cycle.csv")]:
        inst = new_instance(hcu)
        assert inst.instantiate(logging_on=True)
        inst.set(strategy=2, pcs_cycle_file=path)
        expect_error(inst.exit_init_status(stop=None), inst.log, "pcs_cycle_file", fragment)


def test_strategy_2_with_an_oversized_grid_fails_initialisation_cleanly(new_instance, hcu):
    """65536 SOC points over the long trip would need 1.9 GB of cost-to-go: a logged error at
    fmi2ExitInitializationMode, not an allocation abort of the host."""
    inst = new_instance(hcu)
    assert inst.instantiate(logging_on=True)
    inst.set(strategy=2, pcs_cycle_file=str(REPO / "cycles" / "wltc_3b_twice.csv"), pcs_soc_grid=65536)
    expect_error(inst.exit_init_status(stop=None), inst.log, "PCS", "1 GiB")


def test_strategy_2_plans_at_initialisation(new_instance, hcu):
    """Strategy 2 over the long trip from SOC 0.9 (256 SOC points): no warning, the plan starts
    at the actual SOC; over one WLTC the target 0.3 is out of reach (all-electric ends near
    0.4), and at 64 points the plan ends a grid cell high: warnings that say why. The schedule
    keeps the ICE off at the start."""
    cases = [
        ("wltc_3b_twice.csv", 256, None),
        ("wltc_3b.csv", 256, "too little energy"),
        # At 64 points the plan keeps about a grid cell above SOC_min (docs/pcs.md).
        ("wltc_3b_twice.csv", 64, "raise pcs_soc_grid"),
    ]
    for cycle, grid, warning in cases:
        inst = new_instance(hcu)
        assert inst.instantiate(logging_on=True)
        path = str(REPO / "cycles" / cycle)
        inst.initialize(
            strategy=2, style_mode=1, style_fixed=0.0, pcs_cycle_file=path, pcs_soc_grid=grid, soc=0.9, u_bat=350.0
        )
        warnings = [r for r in inst.log.records if r.status == WARNING]
        assert len(warnings) == (0 if warning is None else 1), inst.log.text()
        if warning is not None:
            assert "above the target" in warnings[0].message and warning in warnings[0].message
        assert inst.get("pcs_soc_plan") == pytest.approx(0.9)
        inst.step(1.0)
        assert inst.get("pcs_ice_on") is False or inst.get("pcs_ice_on") == 0
        # The planned SOC falls while the vehicle drives electrically (WLTC starts at rest).
        assert inst.get("pcs_soc_plan") <= 0.9


def test_strategy_0_keeps_the_driver_pedal(new_instance, hcu):
    """Strategy 0: no pedal adaptation, pedal 0.5 below the corner speed is half of 307 N.m."""
    inst = new_instance(hcu)
    assert inst.instantiate(logging_on=True)
    inst.initialize(strategy=0, pedal_acc=0.5, v_veh=10.0, w_em=264.0, soc=0.6, u_bat=350.0)
    inst.step(0.01)
    assert inst.get("em_torque_request") == pytest.approx(153.5)
    assert inst.get("em_torque_dem") == pytest.approx(153.5)


def test_logging_off_delivers_no_debug_messages(new_instance, any_fmu):
    inst = new_instance(any_fmu)
    assert inst.instantiate(logging_on=False)
    inst.initialize()
    inst.step(0.1)
    assert [r for r in inst.log.records if r.status == OK] == []


def test_every_logged_category_is_declared(new_instance, any_fmu):
    declared = {"logEvents", "logStatusWarning", "logStatusError", "logAll"}
    inst = new_instance(any_fmu)
    assert inst.instantiate(logging_on=True)
    inst.initialize(stop=0.2)
    inst.step(0.1)
    inst.do_step(inst.time, 1.0)  # an error, to see its category too
    assert inst.raw("fmi2Terminate", inst.c) == OK
    assert {r.category for r in inst.log.records} <= declared
    assert {"logEvents", "logStatusError", "logAll"} <= {r.category for r in inst.log.records}


def test_nonzero_start_time(new_instance, any_fmu):
    inst = new_instance(any_fmu).initialize(start=5.0, stop=6.0)
    assert inst.last_successful_time() == 5.0
    expect_error(inst.do_step(0.0, 0.1), inst.log, "currentCommunicationPoint")
    inst.step(0.5)
    assert inst.last_successful_time() == 5.5


def test_status_queries(running):
    inst = running
    for _ in range(4):
        inst.step(0.05)
    assert inst.last_successful_time() == inst.time
    flag = c_int(7)
    assert inst.raw("fmi2GetBooleanStatus", inst.c, TERMINATED, byref(flag)) == OK
    assert flag.value == 0
    status = c_int(7)
    assert inst.raw("fmi2GetStatus", inst.c, DO_STEP_STATUS, byref(status)) == OK
    assert status.value == OK
    # Kinds this synchronous FMU has no value for: fmi2Discard, not an error.
    assert inst.raw("fmi2GetStatus", inst.c, PENDING_STATUS, byref(status)) == DISCARD
    real = c_double()
    assert inst.raw("fmi2GetRealStatus", inst.c, DO_STEP_STATUS, byref(real)) == DISCARD


def test_reset_returns_to_the_instantiated_state(new_instance, any_fmu):
    (first, output, first_value), (second, _, second_value) = SHOWN_BY[any_fmu.model_id]
    inst = new_instance(any_fmu).initialize(stop=1.0, **first)
    for _ in range(5):
        inst.step(0.1)
    assert inst.get(output) == pytest.approx(first_value, abs=1e-4)
    assert inst.raw("fmi2Reset", inst.c) == OK

    # Instantiated again: getters and stepping are illegal until initialisation.
    status, _ = inst.get_status("Real", any_fmu.vr(output))
    expect_error(status, inst.log, "illegal call sequence", "instantiated")
    assert inst.do_step(0.5, 0.1) in FAILED
    # Parameters are back at their start values.
    inst.setup(0.0, None)
    inst.enter_init()
    for name in first:
        start = any_fmu.variables[name].start
        assert inst.get(name) == type(inst.get(name))(float(start)), name
    assert inst.raw("fmi2Reset", inst.c) == OK

    # Different parameters, re-initialised: the outputs show them, time starts again at 0,
    # and the old stop time is gone.
    inst.initialize(**second)
    assert inst.get(output) == pytest.approx(second_value, abs=1e-4)
    assert inst.last_successful_time() == 0.0
    for _ in range(15):
        inst.step(0.1)
    assert inst.get(output) == pytest.approx(second_value, abs=1e-4)


@pytest.mark.parametrize("phase", ["instantiated", "initializationMode", "stepComplete", "terminated"])
def test_reset_from_each_phase(new_instance, any_fmu, phase):
    inst = new_instance(any_fmu)
    assert inst.instantiate()
    if phase != "instantiated":
        inst.setup()
        inst.enter_init()
    if phase in ("stepComplete", "terminated"):
        inst.exit_init()
        inst.step(0.1)
    if phase == "terminated":
        assert inst.raw("fmi2Terminate", inst.c) == OK
    assert inst.raw("fmi2Reset", inst.c) == OK, inst.log.text()
    inst.initialize()
    inst.step(0.1)


def test_reset_keeps_states_taken_before(new_instance, any_fmu):
    """FMU states belong to the importer: they survive fmi2Reset and can be set afterwards."""
    (params, output, value), _ = SHOWN_BY[any_fmu.model_id]
    inst = new_instance(any_fmu).initialize(**params)
    inst.step(0.1)
    state = inst.get_state()
    assert inst.raw("fmi2Reset", inst.c) == OK
    inst.set_state(state)
    assert inst.last_successful_time() == 0.1
    assert inst.get(output) == pytest.approx(value, abs=1e-4)
    inst.time = 0.1
    inst.step(0.1)


def test_two_instances_of_one_fmu_are_independent(new_instance, any_fmu):
    (pa, output, va), (pb, _, vb) = SHOWN_BY[any_fmu.model_id]
    a = new_instance(any_fmu, name="a").initialize(**pa)
    b = new_instance(any_fmu, name="b").initialize(**pb)
    for _ in range(3):
        a.step(0.1)
        b.step(0.02)
    a.step(0.1)
    assert (a.get(output), b.get(output)) == (pytest.approx(va, abs=1e-4), pytest.approx(vb, abs=1e-4))
    assert a.last_successful_time() == pytest.approx(0.4)
    assert b.last_successful_time() == pytest.approx(0.06)
    # An error in one instance is logged to that instance only, and changes nothing in the other.
    a.log.clear()
    b.log.clear()
    expect_error(a.do_step(99.0, 0.1), a.log, "currentCommunicationPoint")
    assert b.log.errors() == []
    b.step(0.02)
    # Freeing one leaves the other working.
    a.free_instance()
    b.step(0.02)
    assert b.get(output) == pytest.approx(vb, abs=1e-4)


def test_many_instances_of_both_fmus_in_one_process(new_instance, plant, hcu):
    instances = []
    for i in range(6):
        instances.append((new_instance(plant, name=f"p{i}").initialize(soc_init=0.35 + 0.1 * i), "soc", 0.35 + 0.1 * i))
        instances.append(
            (new_instance(hcu, name=f"h{i}").initialize(style_mode=1, style_fixed=0.1 * i), "style", 0.1 * i)
        )
    for step in range(5):
        for inst, _, _ in instances:
            inst.step(0.01 * (1 + step))
    for inst, output, value in instances:
        assert inst.get(output) == pytest.approx(value, abs=1e-4)
        assert inst.last_successful_time() == pytest.approx(0.15)
        assert all(r.instance == inst.name for r in inst.log.records)


def test_get_string_returns_the_value_set(new_instance, any_fmu, tmp_path):
    data = tmp_path / "vehicle data ü.toml"
    data.write_bytes((any_fmu.unzipdir / "resources" / "hev_default.toml").read_bytes())
    inst = new_instance(any_fmu).initialize(param_file=str(data))
    assert inst.get("param_file") == str(data)
    inst.step(0.1)


def test_restore_into_an_instance_that_is_only_instantiated(new_instance, any_fmu):
    (params, output, value), _ = SHOWN_BY[any_fmu.model_id]
    src = new_instance(any_fmu, name="src").initialize(**params)
    src.step(0.25)
    blob = src.serialize(src.get_state())

    dst = new_instance(any_fmu, name="dst")
    assert dst.instantiate()
    status, state = dst.deserialize_status(blob)
    assert status == OK, dst.log.text()
    dst.set_state(state)
    assert dst.last_successful_time() == 0.25
    assert dst.get(output) == pytest.approx(value, abs=1e-4)
    dst.time = 0.25
    dst.step(0.25)


def test_restore_that_needs_a_vanished_data_file_fails_and_changes_nothing(new_instance, any_fmu, tmp_path):
    data = tmp_path / "vehicle.toml"
    data.write_bytes((any_fmu.unzipdir / "resources" / "hev_default.toml").read_bytes())
    (params, output, value), _ = SHOWN_BY[any_fmu.model_id]
    src = new_instance(any_fmu, name="src").initialize(param_file=str(data), **params)
    src.step(0.1)
    blob = src.serialize(src.get_state())
    data.unlink()

    dst = new_instance(any_fmu, name="dst").initialize()
    dst.step(0.3)
    before = dst.serialize(dst.get_state())
    status, state = dst.deserialize_status(blob)
    assert status == OK, dst.log.text()
    dst.log.clear()
    expect_error(dst.set_state_status(state), dst.log, "fmi2SetFMUstate", str(data))
    assert dst.serialize(dst.get_state()) == before
    dst.step(0.1)


def test_free_instance_with_live_states(new_instance, any_fmu):
    """fmi2FreeInstance also frees the states the instance handed out (no crash, no reuse)."""
    inst = new_instance(any_fmu).initialize()
    states = [inst.get_state() for _ in range(5)]
    assert len({s.value for s in states}) == 5
    inst.free_instance()  # must not crash, and the test process goes on
    inst2 = new_instance(any_fmu).initialize()
    inst2.step(0.1)
