"""The FMI 3.0 FMUs (target/fmu/fmi3/, issue #18): they validate in fmpy with no message,
hold the same binary and the same variables as the FMI 2.0 FMUs, run in fmpy's FMU3Slave
(lifecycle, the time variable, FMU states, logging), and the fmpy twin on the FMI 3.0 pair
agrees with ``hevsim run --fmi 3``, which agrees bit for bit with the FMI 2.0 pair.
"""

import json
import subprocess
import zipfile
from ctypes import byref, c_char_p

import pytest
from fmpy.validation import validate_fmu

import twin
from conftest import FMU_DIR, FMU_IDS, REPO, closing_factory, fmu_path, unzipped_fmus
from fmi3_slave import FMI2_KIND, Instance3

FMI3_DIR = FMU_DIR / "fmi3"
CYCLE = REPO / "cycles" / "wltc_3b.csv"
STOP, STEP, INTERVAL = 40.0, 0.01, 0.1
HEVSIM = REPO / "target" / "release" / "hevsim"


def fmi3_path(model_id):
    """The built FMI 3.0 FMU archive; fails the calling test when it is missing."""
    return fmu_path(model_id, FMI3_DIR)


@pytest.fixture(scope="session")
def fmus3(tmp_path_factory):
    """Both FMI 3.0 FMUs, each parsed and unzipped once for the session."""
    return unzipped_fmus(tmp_path_factory, FMI3_DIR, "fmi3")


@pytest.fixture(params=FMU_IDS)
def fmu3(request, fmus3):
    return fmus3[request.param]


@pytest.fixture
def new3():
    """Factory ``new3(fmu, name=...)`` of :class:`Instance3`; every instance is freed afterwards."""
    yield from closing_factory(Instance3)


@pytest.mark.parametrize("model_id", FMU_IDS)
def test_fmi3_fmu_validates_with_no_message(model_id):
    assert validate_fmu(str(fmi3_path(model_id))) == []


@pytest.mark.parametrize("model_id", FMU_IDS)
def test_archive_holds_the_fmi2_binary_under_the_fmi3_platform_tuple(model_id):
    with zipfile.ZipFile(fmi3_path(model_id)) as z3, zipfile.ZipFile(FMU_DIR / f"{model_id}.fmu") as z2:
        names = z3.namelist()
        assert f"binaries/x86_64-linux/{model_id}.so" in names
        assert not any(n.startswith("binaries/linux64/") for n in names)
        assert z3.read(f"binaries/x86_64-linux/{model_id}.so") == z2.read(f"binaries/linux64/{model_id}.so")
        assert sorted(n for n in names if n.startswith("resources/")) == sorted(
            n for n in z2.namelist() if n.startswith("resources/")
        )


def test_description_has_the_fmi2_variables_and_identity(fmu3, fmus):
    md2 = fmus[fmu3.model_id].md
    md3 = fmu3.md
    assert md3.fmiVersion == "3.0"
    assert md3.guid == md2.guid, "instantiationToken = the FMI 2.0 GUID"
    v2 = [(v.name, v.valueReference, v.type, v.causality, v.variability, v.start) for v in md2.modelVariables]
    v3 = [
        (v.name, v.valueReference, FMI2_KIND[v.type], v.causality, v.variability, v.start)
        for v in md3.modelVariables
        if v.name != "time"
    ]
    assert v3 == v2
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.valueReference, time.type) == ("time", len(md2.modelVariables), "Float64")


def test_lifecycle_time_variable_and_step_outputs(fmu3, new3):
    inst = new3(fmu3).initialize(start=0.5, stop=10.0)
    time_vr = len(fmu3.md.modelVariables) - 1
    status, (t,) = inst.get_typed("Float64", [time_vr])
    assert (status, t) == (0, 0.5)
    status, event, terminate, early, last = inst.do_step(0.5, 0.25)
    assert (status, event, terminate, early, last) == (0, False, False, False, 0.75)
    assert inst.get_typed("Float64", [time_vr]) == (0, [0.75])
    assert inst.raw("fmi3Terminate", inst.c) == 0
    assert inst.get_typed("Float64", [time_vr]) == (0, [0.75]), "getters stay legal after terminate"
    assert inst.raw("fmi3Reset", inst.c) == 0
    assert inst.enter_init() == 0, "reset returns to the instantiated state"


def test_version_and_logging_categories(fmu3, new3):
    inst = new3(fmu3)
    assert inst.slave.fmi3GetVersion() == b"3.0"
    assert inst.instantiate()
    categories = (c_char_p * 1)(b"logEvents")
    assert inst.raw("fmi3SetDebugLogging", inst.c, True, 1, categories) == 0
    assert inst.enter_init() == 0
    declared = {c.name for c in fmu3.md.logCategories}
    descriptions = {c.name: c.description for c in fmu3.md.logCategories}
    assert descriptions["logStatusWarning"] == "Messages logged with status fmi3Warning"
    assert "fmi3Error or fmi3Fatal" in descriptions["logStatusError"]
    with zipfile.ZipFile(fmi3_path(fmu3.model_id)) as z:
        assert b"fmi2" not in z.read("modelDescription.xml"), "the 3.0 description speaks FMI 3.0"
    assert inst.log.records, "logEvents on: the mode change is logged"
    assert {r.category for r in inst.log.records} <= declared
    assert all("fmi2" not in r.message for r in inst.log.records), inst.log.text()


def test_fmu_state_continues_bit_identically_and_crosses_standards(fmu3, new3, new_instance, fmus):
    inst = new3(fmu3).initialize(stop=10.0)
    for _ in range(20):
        inst.step(0.01)
    state = inst.get_state()
    blob = inst.serialize(state)
    names = [v.name for v in fmu3.md.modelVariables if v.causality == "output" and v.type == "Float64"]
    for _ in range(20):
        inst.step(0.01)
    after = [inst.get(n) for n in names]
    assert inst.raw("fmi3SetFMUState", inst.c, state) == 0
    inst.time = 0.2
    for _ in range(20):
        inst.step(0.01)
    assert [inst.get(n) for n in names] == after
    # The FMI 2.0 instance of the same FMU accepts the state (same identity and format).
    inst2 = new_instance(fmus[fmu3.model_id])
    assert inst2.instantiate()
    status, state2 = inst2.deserialize_status(blob)
    assert status == 0, inst2.log.text()
    inst2.set_state(state2)
    inst2.time = 0.2
    for _ in range(20):
        inst2.step(0.01)
    assert [inst2.get(n) for n in names] == after
    assert inst.raw("fmi3FreeFMUState", inst.c, byref(state)) == 0


def run_hevsim(out, fmi):
    assert HEVSIM.is_file(), "build hevsim first: cargo build --release -p hevsim"
    args = [str(HEVSIM), "run", "--cycle", str(CYCLE), "--stop", str(STOP), "--step", str(STEP)]
    args += ["--output-interval", str(INTERVAL), "--out", str(out), "--fmu-dir", str(FMU_DIR), "--fmi", str(fmi)]
    subprocess.run(args, check=True, capture_output=True, text=True)
    return out / "results.csv"


def test_fmpy_twin_on_the_fmi3_pair_agrees_with_hevsim_fmi3_and_with_fmi2(tmp_path, fmus3):
    csv3 = run_hevsim(tmp_path / "fmi3", 3)
    csv2 = run_hevsim(tmp_path / "fmi2", 2)
    assert csv3.read_bytes() == csv2.read_bytes(), "FMI 3.0 and FMI 2.0 results are bit-identical"
    names_r, rows_r = twin.read_results(csv3)
    names_p, rows_p = twin.run(CYCLE, STOP, STEP, INTERVAL, fmu_dir=FMI3_DIR)
    assert names_r == names_p
    assert len(rows_p) == round(STOP / INTERVAL) + 1
    assert twin.max_relative_difference(rows_r, rows_p) <= 1e-9


# The WLTC segment of the strategy 1 and 2 comparisons (as hevsim/tests/fmi3.rs): 120 s of
# the Low phase from SOC 0.35 at the default 1 ms step; strategy 1 eco starts the ICE twice,
# the PCS planning up to SOC 0.5 runs it about 77 s (up to 0.45 it charges only after
# 120 s, since the start transients of fuel and power are apart, 0.84 / 1.07 s). Strategy 2 hands the cycle file to
# the controller as the String parameter pcs_cycle_file (fmi3SetString).
SEGMENT = ["--cycle", str(REPO / "cycles" / "wltc_3b_low.csv"), "--stop", "120", "--style", "eco",
           "--set", "soc_init=0.35"]
WALL_TIMES = ("wall_time_s", "wall_time_plant_s", "wall_time_hcu_s", "wall_time_exchange_s")


@pytest.mark.parametrize("strategy, extra", [(1, []), (2, ["--set", "hcu.pcs_soc_final=0.5"])], ids=["eco", "pcs"])
def test_hevsim_fmi3_equals_fmi2_where_the_ice_runs(tmp_path, strategy, extra):
    outs = {}
    for fmi in (2, 3):
        out = tmp_path / f"fmi{fmi}"
        args = [str(HEVSIM), "run", *SEGMENT, "--strategy", str(strategy), *extra, "--out", str(out),
                "--fmu-dir", str(FMU_DIR), "--fmi", str(fmi)]
        subprocess.run(args, check=True, capture_output=True, text=True)
        outs[fmi] = out
    assert (outs[3] / "results.csv").read_bytes() == (outs[2] / "results.csv").read_bytes()
    s2, s3 = (json.loads((outs[f] / "summary.json").read_text()) for f in (2, 3))
    for s in (s2, s3):
        for field in WALL_TIMES:
            s.pop(field)
    assert s3 == s2
    assert s2["steps"] == 120_000 and s2["strategy"] == strategy
    assert s2["ice_starts"] >= 1 and s2["ice_on_time_s"] > 5.0, "the ICE ran"
    assert (s2["pcs_plan"] is not None) == (strategy == 2)
