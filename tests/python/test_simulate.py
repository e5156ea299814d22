"""Each FMU alone under ``fmpy.simulate_fmu`` (co-simulation), with a structured input array.

These runs check the FMI plumbing and the initial values:

- plant: ``soc = soc_init``, ``v_veh = v_init``, ``temp_bat = temp_ambient`` at t = 0;
- HCU: ``style = style_fixed`` if ``style_mode == 1`` else 0.5, every other output 0 / false
  before the first step (the outputs are computed in ``fmi2DoStep``).

The HCU runs strategy 0 (issue #5); with the input array's released pedals it stays in
standstill / electric mode with the ICE off and every torque demand zero. The plant's physics
are tested in ``test_plant_physics.py``; the closed loop of both is tested in Rust
(``hev_controller/tests/closed_loop.rs``).
"""

import numpy as np
import pytest

from conftest import HCU_OUTPUTS, N_ROWS, PLANT_OUTPUTS, STOP, hcu_input, plant_input, run_hcu, run_plant


def assert_time_grid_and_outputs(result, outputs):
    """The result has a column for every name of ``outputs`` and a row at each of the N_ROWS
    output times 0, 0.1, ..., STOP."""
    assert set(outputs) <= set(result.dtype.names)
    assert len(result) == N_ROWS
    np.testing.assert_allclose(result["time"], np.linspace(0.0, STOP, N_ROWS), atol=1e-12)


def test_plant_run_has_the_time_grid_and_all_contract_outputs(plant):
    result = run_plant(plant)
    assert_time_grid_and_outputs(result, PLANT_OUTPUTS)
    assert result["clutch_locked"].dtype == np.bool_


def test_hcu_run_has_the_time_grid_and_all_contract_outputs(hcu):
    result = run_hcu(hcu)
    assert_time_grid_and_outputs(result, HCU_OUTPUTS)
    assert result["mode"].dtype.kind == "i"
    assert result["ice_on"].dtype == np.bool_


def test_plant_initial_outputs_are_the_parameters_initial_conditions(plant):
    result = run_plant(plant, start_values={"soc_init": 0.5, "v_init": 3.0, "temp_ambient": 10.0})
    first = result[0]
    assert first["soc"] == 0.5
    assert first["v_veh"] == 3.0
    assert first["temp_bat"] == 10.0


def test_plant_default_parameters_give_the_documented_initial_values(plant):
    first = run_plant(plant)[0]
    assert first["soc"] == 0.9  # soc_init default
    assert first["v_veh"] == 0.0  # v_init default
    assert first["temp_bat"] == 25.0  # temp_ambient default


def test_plant_without_torque_coasts_and_draws_only_auxiliary_power(plant):
    """No torque demand from the (absent) controller: the car rolls out from 3 m/s, the ICE
    stays off, and the battery supplies only the auxiliary consumers."""
    result = run_plant(plant, start_values={"soc_init": 0.5, "v_init": 3.0, "temp_ambient": 10.0, "driver_mode": 1})
    assert result[0]["v_veh"] == 3.0
    assert np.all(np.diff(result["v_veh"]) < 0), "decelerates throughout"
    assert np.all(np.diff(result["distance"]) > 0)
    assert np.all(result["w_ice"] == 0.0) and np.all(result["fuel_rate"] == 0.0)
    assert np.all(result["soc"] <= 0.5) and result["soc"][-1] > 0.5 - 1e-4
    assert np.all(result["p_bat"][1:] > 0), "auxiliary load"
    assert not result["clutch_locked"].any()


def test_hcu_fixed_style_is_output(hcu):
    result = run_hcu(hcu, start_values={"style_mode": 1, "style_fixed": 1.0})
    assert result[0]["style"] == 1.0
    assert np.all(result["style"] == 1.0)


def test_hcu_classifier_style_starts_at_normal(hcu):
    """style_mode 0 (classifier): 0.5 ("normal") before the classifier has data; style_fixed ignored."""
    result = run_hcu(hcu, start_values={"style_mode": 0, "style_fixed": 0.0})
    assert result[0]["style"] == 0.5


def test_hcu_strategy_0_with_released_pedals_rolls_electrically(hcu):
    """v_veh ramps 0 -> 10 m/s with both pedals released: standstill (mode 0) while below
    0.3 m/s, then electric (mode 1); the ICE stays off and every torque demand is zero; the
    battery window is Table 3.1 with the 2 % margin (SOC 0.8 .. 0.7, away from the tapers)."""
    result = run_hcu(hcu, start_values={"style_mode": 1, "style_fixed": 0.0})
    assert np.all(result["style"] == 0.0)
    for name in ("ice_on", "pcs_ice_on"):
        assert not result[name].any(), name
    for name in ("ice_pedal", "eg_torque_dem", "em_torque_dem", "clutch_cmd", "brake_torque_dem",
                 "ice_state", "w_ice_target", "em_torque_request", "pcs_soc_plan", "ice_starts"):
        assert np.all(result[name] == 0), name
    # Row k holds the outputs computed from the inputs at time[k - 1].
    assert result["mode"][0] == 0 and result["mode"][1] == 0
    assert np.all(result["mode"][2:] == 1)
    np.testing.assert_allclose(result["p_bat_max"][1:], 0.98 * 80e3)
    np.testing.assert_allclose(result["p_bat_min"][1:], -0.98 * 50e3)


@pytest.mark.parametrize("which", ["plant", "hcu"])
def test_inputs_reach_the_fmu(request, which):
    """The input signals are applied: reading the inputs back gives the interpolated signal.

    fmpy applies the input at t before the step from t to t + dt and records after it, so
    row k holds the signal at time[k - 1] (row 0: the value set during initialisation).
    """
    fmu = request.getfixturevalue(which)
    if which == "plant":
        result = run_plant(fmu, output=["v_cycle", "grade", "soc"])
        signal = plant_input()
        names = ("v_cycle", "grade")
    else:
        result = run_hcu(fmu, output=["v_veh", "soc", "style"])
        signal = hcu_input()
        names = ("v_veh", "soc")
    t = result["time"]
    for name in names:
        expected = np.interp(t, signal["time"], signal[name])
        np.testing.assert_allclose(result[name][0], expected[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(result[name][1:], expected[:-1], rtol=1e-12, atol=1e-12)
        assert result[name][-1] != result[name][0], f"{name} did not change"
