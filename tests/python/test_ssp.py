"""The SSP package target/fmu/hev_system.ssp (docs/ssp.md) against the SSP 1.0 schemas, and run
by three importers we did not write, each against ``hevsim run --ssp`` on the first 200 s of
WLTC class 3b at a 10 ms communication step, from the package's SOC 0.9 (the ICE stays off)
and from ``plant.soc_init = 0.4`` (the ICE starts five times and burns 0.11 kg):

- fmpy's ``fmpy.ssp.simulation.simulate_ssp``, the system inputs fed from the cycle;
- libcosim (``libcosimpy``), loading the package's SSD (with the system-connector connections
  taken out: libcosim cannot route them; the cycle is fed on the components instead);
- fmu-manipulation-toolbox's ``fmucontainer``, one FMI 2.0 and one FMI 3.0 FMU built from the
  package and simulated in fmpy.

Where an importer's algorithm differs from hevsim's, the test says how, and shows that the
difference is that and nothing else: with the difference taken out (fmpy) or put into the
fmpy twin of hevsim (libcosim) the results are the same to the last bit (docs/ssp.md,
"Importers").
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import twin

REPO = Path(__file__).resolve().parents[2]
SSP = REPO / "target" / "fmu" / "hev_system.ssp"
HEVSIM = REPO / "target" / "release" / "hevsim"
CYCLE = REPO / "cycles" / "wltc_3b.csv"
STOP = 200.0
STEP = 0.01
STEPS = 20000
SYSTEM_INPUTS = [("v_cycle", "plant"), ("grade", "plant"), ("v_limit", "hcu")]
#: The start of charge from which the ICE runs in the first 200 s of WLTC (the package's 0.9
#: keeps it off, so fuel would compare 0 with 0).
LOW_SOC = 0.4
NS_SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
NS_SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NS_SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS_OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
XS = "{http://www.w3.org/2001/XMLSchema}"


@pytest.fixture(scope="module")
def package():
    assert SSP.is_file(), "build the package first: scripts/build-fmus"
    return SSP


@pytest.fixture(scope="module")
def cycle():
    return twin.load_cycle(CYCLE)


def drive(cycle, t):
    """(v_cycle, grade, v_limit) at t as hevsim feeds them (hev_cycle's interpolation, speeds >= 0)."""
    v, grade, limit = twin.sample(cycle, t)
    return max(v, 0.0), grade, max(limit, 0.0)


_REFERENCES = {}


def reference(tmp_path_factory, soc_init=None):
    """hevsim run --ssp on the package: (soc, fuel_mass) at 200 s."""
    key = soc_init
    if key not in _REFERENCES:
        assert HEVSIM.is_file(), "build hevsim first: cargo build --release -p hevsim"
        out = tmp_path_factory.mktemp("hevsim-ssp")
        args = [str(HEVSIM), "run", "--ssp", str(SSP), "--cycle", str(CYCLE), "--stop", str(STOP),
                "--step", str(STEP), "--out", str(out)]
        if soc_init is not None:
            args += ["--set", f"plant.soc_init={soc_init}"]
        subprocess.run(args, check=True, capture_output=True)
        s = json.loads((out / "summary.json").read_text())
        _REFERENCES[key] = (s["soc_final"], s["fuel_kg"])
    return _REFERENCES[key]


def close(a, b, rel):
    """|a - b| <= rel * |b| (or both exactly 0)."""
    return abs(a - b) <= rel * abs(b)


# ------------------------------------------------------------------------------------------
# Schemas and content
# ------------------------------------------------------------------------------------------

def ssp_1_0_schema(path, namespace, seen=None):
    """Asserts that the XSD at ``path`` and every schema it imports from its own folder are
    the Modelica Association's SSP 1.0 schemas: the target namespace ``namespace``, and a
    header that calls it the normative schema of an SSP 1.0 format, ``Version: 1.0``, under
    the Modelica Association Project's copyright. Returns the names of the files checked."""
    seen = set() if seen is None else seen
    seen.add(path.name)
    root = etree.parse(str(path)).getroot()
    assert root.get("targetNamespace") == namespace, (path.name, root.get("targetNamespace"))
    header = " ".join(root.find(f"{XS}annotation/{XS}documentation").text.split())
    assert re.search(r"normative XML Schema 1\.0 schema for the MAP SSP \w+ 1\.0 ", header), (path.name, header)
    assert "Version: 1.0 " in header, (path.name, header)
    assert 'Copyright 2016 -- 2019 Modelica Association Project "SSP"' in header, (path.name, header)
    for imported in root.iterfind(f"{XS}import"):
        location = imported.get("schemaLocation")
        if location and location not in seen and (path.parent / location).is_file():
            ssp_1_0_schema(path.parent / location, imported.get("namespace"), seen)
    return seen


def test_ssd_and_ssv_files_validate_against_the_ssp_1_0_schemas(package):
    import fmpy.ssp
    # The Modelica Association's SSP 1.0 XSDs (BSD 2-clause), as the pinned fmpy wheel ships them.
    schemas = Path(fmpy.ssp.__file__).parent / "schema"
    checked = ssp_1_0_schema(schemas / "SystemStructureDescription.xsd", NS_SSD)
    checked |= ssp_1_0_schema(schemas / "SystemStructureParameterValues.xsd", NS_SSV)
    assert {"SystemStructureDescription.xsd", "SystemStructureParameterValues.xsd",
            "SystemStructureCommon.xsd"} <= checked, checked
    ssd = etree.XMLSchema(file=str(schemas / "SystemStructureDescription.xsd"))
    ssv = etree.XMLSchema(file=str(schemas / "SystemStructureParameterValues.xsd"))
    with zipfile.ZipFile(package) as z:
        names = z.namelist()
        sets = [n for n in names if n.endswith(".ssv")]
        assert sorted(sets) == sorted(f"resources/{n}.ssv" for n in
                                      ["vehicle", "initial", "eco", "normal", "sporty", "auto", "pcs"])
        for name, schema in [("SystemStructure.ssd", ssd)] + [(n, ssv) for n in sets]:
            doc = etree.fromstring(z.read(name))
            assert doc.get("version") == "1.0", name
            assert schema.validate(doc), f"{name}: {schema.error_log}"
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    ns = {"ssd": NS_SSD, "ssc": NS_SSC, "osp": NS_OSP}
    # FMU-to-FMU connections are exactly data/connections.txt's lines.
    got = sorted(f"{c.get('startElement')}.{c.get('startConnector')} -> {c.get('endElement')}.{c.get('endConnector')}"
                 for c in root.iterfind(".//ssd:Connection", ns) if c.get("startElement") and c.get("endElement"))
    lines = (REPO / "data" / "connections.txt").read_text().splitlines()
    want = sorted(" ".join(l.split("#")[0].split()) for l in lines if l.split("#")[0].strip())
    assert got == want
    system = root.find("ssd:System", ns)
    kinds = {c.get("name"): c.get("kind") for c in system.iterfind("ssd:Connectors/ssd:Connector", ns)}
    assert {k for k, v in kinds.items() if v == "input"} == {"v_cycle", "grade", "v_limit"}
    # Every unit a connector uses is defined.
    defined = {u.get("name") for u in root.iterfind("ssd:Units/ssc:Unit", ns)}
    used = {t.get("unit") for t in root.iterfind(".//ssd:Connector/ssc:Real", ns) if t.get("unit")}
    assert used and used <= defined, used - defined
    # The default experiment: SSP 1.0 gives it startTime and stopTime (WLTC's duration); the
    # 1 ms step is tool-specific, in libcosim's annotation (test_libcosim_... checks it reads it).
    experiment = root.find("ssd:DefaultExperiment", ns)
    assert float(experiment.get("startTime")) == 0.0
    assert float(experiment.get("stopTime")) == float(twin.load_cycle(CYCLE)[0][-1]) == 1800.0
    assert set(experiment.keys()) == {"startTime", "stopTime"}
    steps = experiment.findall("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']"
                               "/osp:Algorithm/osp:FixedStepAlgorithm", ns)
    assert [float(a.get("baseStepSize")) for a in steps] == [1e-3]


# ------------------------------------------------------------------------------------------
# fmpy.ssp
# ------------------------------------------------------------------------------------------

def run_fmpy(package, cycle, initial_exchange, soc_init=None):
    """simulate_ssp on the package with the initial parameter set (and ``plant.soc_init``):
    (soc, fuel_mass) at 200 s.

    fmpy's loop (fmpy/ssp/simulation.py) copies values along the connections after both
    FMUs stepped, so a system input set at t reaches the FMU at t + h: the inputs are given
    one step ahead. fmpy's time is a running sum of steps (``time += step_size``, 0.01 summed
    k times is not k·0.01), so the inputs are sampled at the grid point k·h that sum stands
    for, as hevsim samples them. Its connectors start at 0.0 and it exchanges no values
    before the first step; with ``initial_exchange`` the test gives every FMU input
    connector, after instantiation, its source's initial value (what hevsim does in
    initialisation mode).
    """
    import fmpy.ssp.simulation as sim
    from fmpy.ssp.ssd import Parameter, get_connections, read_ssd, read_ssv

    def ahead(i):
        return lambda t: drive(cycle, (round(t / STEP) + 1) * STEP)[i]

    inputs = {name: ahead(i) for i, (name, _) in enumerate(SYSTEM_INPUTS)}
    original = sim.instantiate_fmu
    components = []

    def instantiate(component, *args, **kwargs):
        original(component, *args, **kwargs)
        components.append(component)
        if not initial_exchange or len(components) < 2:
            return
        by_name = {(c.name, k.name): k for c in components for k in c.connectors}
        for c in components:
            for k in c.connectors:
                if k.kind == "output":
                    k.value = sim.get_value(c, k.name)
        for a, b in get_connections(read_ssd(str(package)).system):
            if (a.parent.name, a.name) in by_name and (b.parent.name, b.name) in by_name:
                by_name[(b.parent.name, b.name)].value = by_name[(a.parent.name, a.name)].value
        for i, (name, component) in enumerate(SYSTEM_INPUTS):
            by_name[(component, name)].value = drive(cycle, 0.0)[i]

    sim.instantiate_fmu = instantiate
    try:
        # fmpy does not apply the SSD's parameter bindings: the set is passed (SSV start values).
        parameters = read_ssv(str(package), resource="resources/initial.ssv")
        if soc_init is not None:
            parameters.parameters.append(Parameter(name="plant.soc_init", type="Real", value=soc_init))
        # fmpy steps while time < stop_time with time += step: 200.0 would take a 20001st step
        # (the sum of 20000 steps of 0.01 is 199.99999999996), half a step less does not.
        result = sim.simulate_ssp(str(package), stop_time=STOP - STEP / 2, step_size=STEP, parameter_set=parameters,
                                  input=inputs)
    finally:
        sim.instantiate_fmu = original
    assert len(result) == STEPS
    return float(result[-1]["soc"]), float(result[-1]["fuel_mass"])


def test_fmpy_ssp_runs_the_package(package, cycle, tmp_path_factory):
    soc_ref, fuel_ref = reference(tmp_path_factory)
    # As fmpy runs it: the controller's first step sees SOC 0 and speed limit 0 (connectors
    # start at 0.0), which starts the ICE once: SOC ends 2.4e-4 relative off, fuel 0.59 g above 0.
    soc, fuel = run_fmpy(package, cycle, initial_exchange=False)
    assert close(soc, soc_ref, 3e-4) and not close(soc, soc_ref, 1e-6), (soc, soc_ref)
    assert fuel_ref == 0.0 and 0.0 < fuel < 1e-3, fuel
    # With the initial exchange added, and only that, the difference is gone: the same run.
    assert run_fmpy(package, cycle, initial_exchange=True) == (soc_ref, fuel_ref)
    # From SOC 0.4, where the ICE runs: the same run too, fuel and SOC to the last bit.
    soc_ref, fuel_ref = reference(tmp_path_factory, soc_init=LOW_SOC)
    assert fuel_ref > 0.05
    assert run_fmpy(package, cycle, initial_exchange=True, soc_init=LOW_SOC) == (soc_ref, fuel_ref)


# ------------------------------------------------------------------------------------------
# libcosim
# ------------------------------------------------------------------------------------------

def libcosim_package(package, folder):
    """The package unpacked, its SSD without the connections to and from system connectors:
    libcosim's SSP parser (cosim/ssp/ssp_parser.cpp) requires startElement and endElement on
    every connection. The cycle is then fed on the components (override manipulator)."""
    with zipfile.ZipFile(package) as z:
        z.extractall(folder)
    ssd = folder / "SystemStructure.ssd"
    tree = etree.parse(str(ssd))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    for c in tree.iterfind(".//ssd:Connection", ns):
        if c.get("startElement") is None or c.get("endElement") is None:
            c.getparent().remove(c)
    tree.write(str(ssd), xml_declaration=True, encoding="UTF-8")
    return folder


def run_libcosim(folder, cycle, soc_init=None):
    """libcosim's fixed-step algorithm on the unpacked package at a 10 ms step, the cycle fed
    by an override manipulator before each step: (soc, fuel_mass) at 200 s."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(folder), step_size=int(round(STEP * 1e9)))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    vr = {(n, v.name.decode()): v.reference for n, i in index.items() for v in execution.slave_variables(i)}
    if soc_init is not None:
        assert execution.real_initial_value(index["plant"], vr[("plant", "soc_init")], soc_init)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    for k in range(STEPS):
        v, grade, limit = drive(cycle, k * STEP)
        override.slave_real_values(index["plant"], [vr[("plant", "v_cycle")], vr[("plant", "grade")]], [v, grade])
        override.slave_real_values(index["hcu"], [vr[("hcu", "v_limit")]], [limit])
        assert execution.step()
    assert execution.status().current_time == int(round(STOP * 1e9))
    soc, fuel = observer.last_real_values(index["plant"], [vr[("plant", "soc")], vr[("plant", "fuel_mass")]])
    return soc, fuel


def run_twin(soc_init, clock):
    """The fmpy twin of hevsim (tests/python/twin.py) on the same run: (soc, fuel_mass) at 200 s."""
    names, rows = twin.run(CYCLE, STOP, STEP, STOP, plant_settings={"soc_init": soc_init}, clock=clock)
    last = dict(zip(names, rows[-1]))
    assert last["time"] == STOP
    return last["soc"], last["fuel_mass"]


def test_libcosim_runs_the_package(package, cycle, tmp_path_factory):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    folder = libcosim_package(package, tmp_path_factory.mktemp("libcosim"))
    # Without a step size, libcosim takes the package's default experiment step (1 ms, from
    # the com.opensimulationplatform annotation).
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(folder))
    assert execution.step() and execution.status().current_time == 1_000_000  # ns
    del execution
    soc_ref, fuel_ref = reference(tmp_path_factory)
    soc, fuel = run_libcosim(folder, cycle)
    assert close(soc, soc_ref, 1e-6), (soc, soc_ref)
    assert fuel == fuel_ref == 0.0
    # From SOC 0.4 the ICE starts five times in 200 s; libcosim's fuel and SOC are 2.9e-5 and
    # 5.3e-6 off. The cause is libcosim's clock: time is integer nanoseconds, and each step
    # hands the FMUs t_k = k·10^7/10^9 and h_k = t_(k+1) - t_k, which is 0.01 only to an
    # ulp or two; the plant integrates with h_k. The twin with libcosim's clock
    # (twin.communication_points) is libcosim's run to the last bit, the twin with hevsim's
    # clock is hevsim's: the step arithmetic is the whole difference.
    soc_ref, fuel_ref = reference(tmp_path_factory, soc_init=LOW_SOC)
    soc, fuel = run_libcosim(folder, cycle, soc_init=LOW_SOC)
    assert fuel_ref > 0.05
    assert close(fuel, fuel_ref, 1e-4) and not close(fuel, fuel_ref, 1e-6), (fuel, fuel_ref)
    assert close(soc, soc_ref, 1e-5) and soc != soc_ref, (soc, soc_ref)
    assert run_twin(LOW_SOC, clock="libcosim") == (soc, fuel)
    assert run_twin(LOW_SOC, clock="hevsim") == (soc_ref, fuel_ref)


# ------------------------------------------------------------------------------------------
# fmu-manipulation-toolbox: fmucontainer
# ------------------------------------------------------------------------------------------

def simulate_container(container, cycle, start_values=None):
    """The container FMU in fmpy's simulate_fmu, the cycle as its inputs: (soc, fuel_mass) at 200 s."""
    from fmpy import simulate_fmu

    t = np.arange(STEPS + 1) * STEP
    signals = np.array([(ti, *drive(cycle, ti)) for ti in t],
                       dtype=[("time", float), ("v_cycle", float), ("grade", float), ("v_limit", float)])
    result = simulate_fmu(str(container), stop_time=STOP, step_size=STEP, input=signals,
                          output=["soc", "fuel_mass"], output_interval=STEP, start_values=start_values or {})
    assert result["time"][-1] == pytest.approx(STOP)
    return float(result["soc"][-1]), float(result["fuel_mass"][-1])


@pytest.mark.parametrize("fmi", ["2", "3"])
def test_fmucontainer_builds_one_fmu_from_the_package(package, cycle, tmp_path_factory, fmi):
    from fmpy import read_model_description
    from fmu_manipulation_toolbox.assembly import Assembly

    folder = tmp_path_factory.mktemp(f"container{fmi}")
    shutil.copy(package, folder / package.name)
    tool = Path(sys.executable).parent / "fmucontainer"
    run = subprocess.run([str(tool), "-container", f"{package.name}:{STEP}", "-fmu-directory", str(folder),
                          "-fmi", fmi, "-auto-parameter"], capture_output=True, text=True)
    container = folder / "hev_system.fmu"
    assert run.returncode == 0 and container.is_file(), run.stdout + run.stderr
    md = read_model_description(str(container))
    assert md.fmiVersion.startswith(fmi)
    ports = {v.name: v.causality for v in md.modelVariables if v.causality in ("input", "output")}
    assert {k for k, v in ports.items() if v == "input"} == {"v_cycle", "grade", "v_limit"}
    assert {"soc", "fuel_mass", "v_veh"} <= {k for k, v in ports.items() if v == "output"}
    # The SSP reader ignores -auto-parameter (Assembly.read_ssp builds its node with
    # auto_parameter=False): the CLI's container has no parameters.
    assert not [v.name for v in md.modelVariables if v.causality == "parameter"]
    soc_ref, fuel_ref = reference(tmp_path_factory)
    assert simulate_container(container, cycle) == (soc_ref, fuel_ref)
    # Through the toolbox's Python API, the same assembly read from the package with
    # auto_parameter set exposes the FMUs' parameters as <FMU>.<name>; from SOC 0.4, where
    # the ICE runs, the container is hevsim's run to the last bit.
    folder = tmp_path_factory.mktemp(f"container{fmi}-parameters")
    shutil.copy(package, folder / package.name)
    assembly = Assembly(package.name, default_step_size=STEP, fmu_directory=folder)
    assembly.root.auto_parameter = True
    assembly.make_fmu(fmi_version=int(fmi))
    container = folder / "hev_system.fmu"
    md = read_model_description(str(container))
    parameters = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert parameters["hev_vehicle.soc_init"] == "0.9", parameters
    soc_ref, fuel_ref = reference(tmp_path_factory, soc_init=LOW_SOC)
    assert fuel_ref > 0.05
    assert simulate_container(container, cycle, {"hev_vehicle.soc_init": LOW_SOC}) == (soc_ref, fuel_ref)
