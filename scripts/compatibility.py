"""Writes the FMI compatibility information of both FMUs in the layout of the FMI project's
"Compatibility information" (the successor of the FMI Cross-Check, modelica/fmi-cross-check):

    <out>/fmus/2.0/cs/linux64/hev-fmu/<version>/<model>/
        <model>.fmu, <model>_in.csv, <model>_ref.csv, <model>_ref.opt, ReadMe.md
    <out>/results/2.0/cs/linux64/<importer>/<importer version>/hev-fmu/<version>/<model>/
        <model>_out.csv, passed | failed, ReadMe.md

The reference is one hevsim run (WLTC class 3b, first STOP s, 10 ms): each FMU's inputs are
what the other FMU and the cycle gave it in that run (_in.csv), its outputs the reference
(_ref.csv). The importers (fmpy, libcosim) then run each FMU alone on _in.csv. CSV rules of
the cross-check: a quoted header, time first, comma separated, at most 1 MB each.

Usage: python scripts/compatibility.py OUT (scripts/compatibility runs it in .venv).
"""

from __future__ import annotations

import csv
import importlib.metadata
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

REPO = Path(__file__).resolve().parents[1]
FMU_DIR = REPO / "target" / "fmu"
HEVSIM = REPO / "target" / "release" / "hevsim"
CYCLE = REPO / "cycles" / "wltc_3b.csv"
EXPORTER = "hev-fmu"
STOP = 40.0
STEP = 0.01
REL_TOL = 1e-4
MAX_BYTES = 1_000_000
#: Outputs kept in each _ref.csv (all of them would pass 1 MB).
REFERENCE_OUTPUTS = {
    "hev_vehicle": ["v_veh", "a_veh", "soc", "u_bat", "i_bat", "w_ice", "w_em", "fuel_mass", "distance"],
    "hev_hcu": ["ice_on", "ice_pedal", "eg_torque_dem", "em_torque_dem", "clutch_cmd", "brake_torque_dem", "mode"],
}
#: The inputs the drive cycle feeds (column of the hev_cycle file), per model.
CYCLE_INPUTS = {"hev_vehicle": {"v_cycle": 1, "grade": 2}, "hev_hcu": {"v_limit": 3}}


def write_csv(path: Path, names: list[str], rows) -> None:
    """A cross-check CSV: quoted header, time first; fails above 1 MB."""
    with open(path, "w", newline="") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in rows:
            f.write(",".join(repr(float(x)) if not isinstance(x, (bool, np.bool_)) else str(int(x)) for x in row) + "\n")
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise SystemExit(f"{path}: {size} bytes, more than the cross-check's 1 MB")


def read_csv(path: Path) -> np.ndarray:
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def coupled_run(folder: Path) -> np.ndarray:
    """hevsim on WLTC's first STOP s, every output of both FMUs at every 10 ms step."""
    subprocess.run([str(HEVSIM), "run", "--cycle", str(CYCLE), "--stop", str(STOP), "--step", str(STEP),
                    "--output-interval", str(STEP), "--fmu-dir", str(FMU_DIR), "--out", str(folder)],
                   check=True, capture_output=True)
    return read_csv(folder / "results.csv")


def cycle_column(t: np.ndarray, column: int) -> np.ndarray:
    sys.path.insert(0, str(REPO / "tests" / "python"))
    import twin  # hev_cycle's interpolation
    cycle = twin.load_cycle(CYCLE)
    return np.array([max(twin.sample(cycle, ti)[column - 1], 0.0) if column != 2 else twin.sample(cycle, ti)[1]
                     for ti in t])


def inputs_of(model: str, md, run: np.ndarray) -> tuple[list[str], np.ndarray]:
    """The model's input columns in the coupled run (connections: same names, SPEC §3)."""
    names, cols = [], []
    for v in md.modelVariables:
        if v.causality != "input":
            continue
        if v.name in CYCLE_INPUTS[model]:
            cols.append(cycle_column(run["time"], CYCLE_INPUTS[model][v.name]))
        elif v.name in run.dtype.names:
            cols.append(run[v.name])
        else:
            continue  # not connected (the plant's open-loop pedals)
        names.append(v.name)
    return names, np.column_stack(cols)


def run_fmpy(fmu: Path, inputs: np.ndarray, outputs: list[str]) -> np.ndarray:
    return simulate_fmu(str(fmu), stop_time=STOP, step_size=STEP, output_interval=STEP, input=inputs,
                        output=outputs)


def run_libcosim(fmu: Path, inputs: np.ndarray, outputs: list[str], md) -> np.ndarray:
    """libcosim with the FMU as its only slave, inputs by the override manipulator each step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name=md.modelName))
    var = {v.name: v for v in md.modelVariables}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    names = inputs.dtype.names[1:]
    steps = int(round(STOP / STEP))
    rows = []

    def record(t):
        row = [t]
        for name in outputs:
            v = var[name]
            if v.type == "Real":
                row.append(observer.last_real_values(index, [v.valueReference])[0])
            elif v.type == "Integer":
                row.append(observer.last_integer_values(index, [v.valueReference])[0])
            else:
                row.append(float(observer.last_boolean_values(index, [v.valueReference])[0]))
        rows.append(tuple(row))

    for k in range(steps):
        for name in names:
            v = var[name]
            value = inputs[name][k]
            if v.type == "Real":
                override.slave_real_values(index, [v.valueReference], [float(value)])
            elif v.type == "Integer":
                override.slave_integer_values(index, [v.valueReference], [int(value)])
            else:
                override.slave_boolean_values(index, [v.valueReference], [bool(value)])
        if k > 0:
            record((k) * STEP)
        if not execution.step():
            raise RuntimeError(f"libcosim: step {k} of {fmu.name} failed")
    record(STOP)
    # libcosim's observer reads after a step; the first row (t = 0) is the reference's.
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in outputs])


def compare(result: np.ndarray, reference: np.ndarray) -> tuple[bool, str]:
    """Every reference signal at the reference's times within RelTol of its range (+1e-12)."""
    lines, ok = [], True
    for name in reference.dtype.names[1:]:
        y_ref = reference[name]
        y = np.interp(reference["time"], result["time"], result[name].astype(float))
        band = REL_TOL * max(np.ptp(y_ref), np.max(np.abs(y_ref))) + 1e-12
        mask = reference["time"] >= result["time"][0]
        err = float(np.max(np.abs(y - y_ref)[mask]))
        passed = err <= band
        ok &= passed
        lines.append(f"| {name} | {err:.3g} | {band:.3g} | {'yes' if passed else 'no'} |")
    return ok, "\n".join(lines)


def main(out: Path) -> None:
    shutil.rmtree(out, ignore_errors=True)
    with tempfile.TemporaryDirectory() as tmp:
        run = coupled_run(Path(tmp))
    importers = {"fmpy": importlib.metadata.version("fmpy"), "libcosim": importlib.metadata.version("libcosimpy")}
    for model in ["hev_vehicle", "hev_hcu"]:
        fmu_src = FMU_DIR / f"{model}.fmu"
        md = read_model_description(str(fmu_src))
        version = md.version
        d = out / "fmus" / "2.0" / "cs" / "linux64" / EXPORTER / version / model
        d.mkdir(parents=True)
        fmu = d / f"{model}.fmu"
        shutil.copy(fmu_src, fmu)
        in_names, in_cols = inputs_of(model, md, run)
        write_csv(d / f"{model}_in.csv", ["time"] + in_names, np.column_stack([run["time"], in_cols]))
        outputs = REFERENCE_OUTPUTS[model]
        write_csv(d / f"{model}_ref.csv", ["time"] + outputs, np.column_stack([run["time"]] + [run[n] for n in outputs]))
        (d / f"{model}_ref.opt").write_text(
            f"StartTime, 0.0\nStopTime, {STOP}\nStepSize, {STEP}\nRelTol, {REL_TOL}\n")
        (d / "ReadMe.md").write_text(
            f"# {model}.fmu\n\n{md.description}\n\n"
            f"- exported by hev-fmu {version} (Rust, FMI 2.0 co-simulation, linux64);\n"
            f"- reference: `hevsim run --cycle cycles/wltc_3b.csv --stop {STOP} --step {STEP}` (the plant "
            f"hev_vehicle coupled with the controller hev_hcu, Jacobi order); `{model}_in.csv` holds the inputs "
            f"this FMU received in that run (from the other FMU and the drive cycle, one row per "
            f"communication step), `{model}_ref.csv` its outputs;\n"
            f"- simulate with the communication step {STEP} s from 0 to {STOP} s, the inputs of row k applied "
            f"at time k*{STEP} s; defaults for every parameter;\n"
            f"- generated by `scripts/compatibility` (docs/compatibility.md).\n")
        inputs = read_csv(d / f"{model}_in.csv")
        reference = read_csv(d / f"{model}_ref.csv")
        for tool, tool_version in importers.items():
            r = out / "results" / "2.0" / "cs" / "linux64" / tool / tool_version / EXPORTER / version / model
            r.mkdir(parents=True)
            try:
                if tool == "fmpy":
                    result = run_fmpy(fmu, inputs, outputs)
                else:
                    result = run_libcosim(fmu, inputs, outputs, md)
                passed, table = compare(result, reference)
                write_csv(r / f"{model}_out.csv", list(result.dtype.names),
                          [tuple(row) for row in result])
                note = ""
            except Exception as e:  # a failed import is a result too
                passed, table, note = False, "", f"\nThe import failed: {e}\n"
            (r / ("passed" if passed else "failed")).write_text("")
            (r / "ReadMe.md").write_text(
                f"# Import of {model}.fmu ({EXPORTER} {version}) with {tool} {tool_version}\n\n"
                f"Co-simulation from 0 to {STOP} s with a {STEP} s step, the inputs of `{model}_in.csv` applied "
                f"at each communication point, run by `scripts/compatibility`.\n{note}\n"
                f"Comparison with `{model}_ref.csv`: largest deviation per signal against the band "
                f"RelTol x max(range, max |y|) with RelTol = {REL_TOL}.\n\n"
                f"| signal | max deviation | band | within |\n|---|---|---|---|\n{table}\n\n"
                f"The import {'passed' if passed else 'failed'}.\n")
            print(f"{model} {version}: {tool} {tool_version}: {'passed' if passed else 'FAILED'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "target" / "compatibility")
