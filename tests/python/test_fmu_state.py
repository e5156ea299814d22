"""FMU states (SPEC §2, §11): get/set rollback and serialisation continue bit-identically, and
a damaged or foreign serialised state is refused with an error and a logged message.

The comparisons cover every output (Real, Integer, Boolean), the inputs, the time the FMU
reports (fmi2GetRealStatus LastSuccessfulTime) and the serialised state at the end of each
run, which holds the model's whole internal state (e.g. the plant's internal step counter).
"""

import ctypes
import math
import struct
import zlib

import pytest

from conftest import ERROR, FAILED, HCU, OK, PLANT, expect_error, input_values, observe

H_CYCLE = (0.01, 0.02, 0.005)  # communication steps used in turn (variable step size)

# Parameters that differ from the defaults, so a restore into a default instance shows.
PARAMS = {
    PLANT: {"soc_init": 0.6, "v_init": 2.5, "temp_ambient": 5.0, "h_internal": 0.002},
    HCU: {"style_mode": 1, "style_fixed": 0.75, "strategy": 1},
}


def drive(inst, first_step: int, n: int) -> list:
    """n steps with changing inputs and step sizes; the observation after each."""
    trace = []
    for k in range(first_step, first_step + n):
        inst.set(**input_values(inst.fmu, k))
        inst.step(H_CYCLE[k % len(H_CYCLE)])
        trace.append(observe(inst))
    return trace


def continued(inst, t: float) -> tuple:
    """From communication point ``t``, 10 driven steps (from step 5): their observations and
    the serialised state at their end."""
    inst.time = t
    return drive(inst, 5, 10), inst.serialize(inst.get_state())


def started(new_instance, fmu, name="orig"):
    inst = new_instance(fmu, name=name).initialize(**PARAMS[fmu.model_id])
    drive(inst, 0, 5)
    return inst


def test_get_and_set_state_gives_a_bit_identical_rerun(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    t_snapshot = inst.time
    snapshot = inst.get_state()
    first = continued(inst, t_snapshot)

    inst.set_state(snapshot)
    assert inst.last_successful_time() == t_snapshot
    assert continued(inst, t_snapshot) == first


def test_set_state_rewinds_time_and_inputs(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    t_snapshot = inst.time
    snapshot = inst.get_state()
    before = observe(inst)
    drive(inst, 5, 3)
    t_later = inst.time
    assert t_later > t_snapshot

    inst.set_state(snapshot)
    assert observe(inst) == before
    inst.log.clear()
    # The FMU is back at t_snapshot: a step from the later time is now the wrong point.
    expect_error(inst.do_step(t_later, 0.01), inst.log, "currentCommunicationPoint")
    assert inst.do_step(t_snapshot, 0.01) == OK


def test_one_state_can_be_restored_many_times(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    t_snapshot = inst.time
    snapshot = inst.get_state()
    runs = []
    for _ in range(3):
        inst.set_state(snapshot)
        inst.time = t_snapshot
        runs.append(drive(inst, 5, 4))
    assert runs[0] == runs[1] == runs[2]


def test_serialised_state_continues_identically_in_a_fresh_instance(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    t_snapshot = inst.time
    blob = inst.serialize(inst.get_state())
    first = continued(inst, t_snapshot)

    # A fresh instance with default parameters, initialised, then given the state.
    fresh = new_instance(any_fmu, name="fresh").initialize()
    status, state = fresh.deserialize_status(blob)
    assert status == OK, fresh.log.text()
    fresh.set_state(state)
    assert fresh.last_successful_time() == t_snapshot
    for name, value in PARAMS[any_fmu.model_id].items():
        assert fresh.get(name) == value, name
    assert continued(fresh, t_snapshot) == first


def test_serialisation_round_trip_preserves_the_bytes(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    blob = inst.serialize(inst.get_state())
    status, state = inst.deserialize_status(blob)
    assert status == OK, inst.log.text()
    assert inst.serialize(state) == blob


def test_deserialise_into_an_existing_state_overwrites_it(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    t_early = inst.time
    blob_early = inst.serialize(inst.get_state())
    drive(inst, 5, 3)
    reused = inst.get_state()
    buffer_ok = inst.raw(
        "fmi2DeSerializeFMUstate",
        inst.c,
        ctypes.create_string_buffer(blob_early, len(blob_early)),
        len(blob_early),
        ctypes.byref(reused),
    )
    assert buffer_ok == OK, inst.log.text()
    inst.set_state(reused)
    assert inst.last_successful_time() == t_early


def _flip_middle(blob: bytes) -> bytes:
    i = len(blob) // 2
    return blob[:i] + bytes([blob[i] ^ 0x01]) + blob[i + 1 :]


CORRUPTIONS = {
    "flipped_middle_byte": _flip_middle,
    "truncated_by_10": lambda b: b[:-10],
    "truncated_to_half": lambda b: b[: len(b) // 2],
    "trailing_byte": lambda b: b + b"\x00",
    "foreign_bytes_same_length": lambda b: bytes((i * 37 + 11) % 256 for i in range(len(b))),
    "short_garbage": lambda b: b"not an FMU state",
    "empty": lambda b: b"",
    "bad_magic": lambda b: b"X" + b[1:],
}


@pytest.mark.parametrize("kind", sorted(CORRUPTIONS))
def test_corrupted_serialised_state_is_rejected(new_instance, any_fmu, kind):
    inst = started(new_instance, any_fmu)
    blob = inst.serialize(inst.get_state())
    bad = CORRUPTIONS[kind](blob)
    assert bad != blob
    inst.log.clear()

    status, state = inst.deserialize_status(bad)
    expect_error(status, inst.log, "fmi2DeSerializeFMUstate", "serialized FMU state")
    assert state.value is None, "a refused state must not be handed out"
    # The instance is still usable: the intact blob loads, and stepping goes on.
    status, state = inst.deserialize_status(blob)
    assert status == OK, inst.log.text()
    inst.set_state(state)
    inst.step(0.01)


def test_state_of_the_other_fmu_is_rejected(new_instance, plant, hcu):
    plant_inst = started(new_instance, plant, name="plant")
    hcu_inst = started(new_instance, hcu, name="hcu")
    plant_blob = plant_inst.serialize(plant_inst.get_state())
    hcu_blob = hcu_inst.serialize(hcu_inst.get_state())

    for inst, foreign, own in ((hcu_inst, plant_blob, hcu_blob), (plant_inst, hcu_blob, plant_blob)):
        inst.log.clear()
        status, state = inst.deserialize_status(foreign)
        record = expect_error(status, inst.log, "fmi2DeSerializeFMUstate", "another FMU")
        assert "GUID" in record.message
        assert state.value is None
        status, _ = inst.deserialize_status(own)
        assert status == OK
        inst.step(0.01)


def test_serialise_with_a_wrong_buffer_size_is_an_error(new_instance, any_fmu):
    inst = started(new_instance, any_fmu)
    state = inst.get_state()
    size = ctypes.c_size_t()
    assert inst.raw("fmi2SerializedFMUstateSize", inst.c, state, ctypes.byref(size)) == OK
    small = ctypes.create_string_buffer(size.value - 1)
    inst.log.clear()
    status = inst.raw("fmi2SerializeFMUstate", inst.c, state, small, size.value - 1)
    expect_error(status, inst.log, "fmi2SerializeFMUstate", "bytes")
    assert status == ERROR
    # The right size still works afterwards.
    assert len(inst.serialize(state)) == size.value


class InvalidStateAccepted(AssertionError):
    """The FMU loaded and stepped an FMU state it should have refused."""


def reforged(blob: bytes, old: float, new: float) -> bytes:
    """``blob`` with every f64 equal to ``old`` replaced by ``new`` and its CRC-32 recomputed
    (layout of fmi_shell/src/state.rs: ... payload, CRC-32 of everything before it), i.e. a
    blob that passes every integrity check but holds a value the FMU would never produce.
    The model may keep a copy of a value in its own state (the plant's driver remembers the
    last cycle speed), so every copy is replaced."""
    needle = struct.pack("<d", old)
    assert blob.count(needle) >= 1, f"{old} must occur in the serialised state"
    body = blob[:-4].replace(needle, struct.pack("<d", new))
    return body + struct.pack("<I", zlib.crc32(body))


def stepped_with_a_known_input(new_instance, fmu) -> tuple:
    """An initialised instance whose first Real input is 0.123456789, after one step of
    0.125 s, and that input's name: the run whose serialised state the tests below reforge."""
    inst = new_instance(fmu).initialize()
    name = inst.fmu.names("input", "Real")[0]
    inst.set(**{name: 0.123456789})
    inst.step(0.125)
    return inst, name


def test_reforged_state_with_valid_values_is_accepted(new_instance, any_fmu):
    """Control for the tests below: re-checksumming alone does not make a blob invalid, and
    the values they replace (an input, the time) occur in the blob."""
    inst, name = stepped_with_a_known_input(new_instance, any_fmu)
    blob = inst.serialize(inst.get_state())
    status, state = inst.deserialize_status(reforged(reforged(blob, 0.123456789, 0.25), 0.125, 0.375))
    assert status == OK, inst.log.text()
    inst.set_state(state)
    assert inst.get(name) == 0.25
    assert inst.last_successful_time() == 0.375
    assert inst.do_step(0.375, 0.125) == OK


def refused_restore(inst, old: float, new: float, t: float, h: float, what: str) -> int:
    """Reforges the instance's current state (``old`` -> ``new``), then, with a cleared log,
    deserialises it, sets it and steps from ``t`` by ``h``, each only if the one before
    passed; returns the status of the first that failed, and raises
    :class:`InvalidStateAccepted` (saying ``what`` happened) if none did."""
    blob = reforged(inst.serialize(inst.get_state()), old, new)
    inst.log.clear()
    status, state = inst.deserialize_status(blob)
    if status == OK:
        status = inst.set_state_status(state)
    if status == OK:
        status = inst.do_step(t, h)
    if status not in FAILED:
        raise InvalidStateAccepted(f"{what}: status {status}")
    return status


def test_restored_non_finite_input_is_refused(new_instance, any_fmu):
    inst, name = stepped_with_a_known_input(new_instance, any_fmu)
    status = refused_restore(inst, 0.123456789, math.nan, 0.125, 0.125, f"{name} = NaN restored and stepped")
    expect_error(status, inst.log, "finite")


def test_restored_non_finite_time_is_refused(new_instance, any_fmu):
    inst, _ = stepped_with_a_known_input(new_instance, any_fmu)
    refused_restore(inst, 0.125, math.nan, 123.0, 0.1, "time = NaN restored, then a step from t = 123 accepted")
    assert inst.log.errors(), "the refusal must be logged"
