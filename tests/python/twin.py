"""The fmpy twin of the Rust master `hevsim`: the same Jacobi loop over the same two FMUs,
the same connection list (data/connections.txt), the same drive-cycle interpolation and the
same call order, written with fmpy's FMU2Slave (or FMU3Slave for FMI 3.0 FMUs, through
fmi3_slave.FMU3AsFMU2). Both masters are deterministic, so their
results agree to rounding (in practice bit for bit).
"""

import csv
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description

from fmi3_slave import kind, slave_class

REPO = Path(__file__).resolve().parents[2]


def load_cycle(path):
    """(time, speed, grade, speed_limit) arrays of a cycle CSV (the hev_cycle format)."""
    rows = []
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    reader = csv.reader(lines)
    header = next(reader)
    assert header[:4] == ["time_s", "speed_mps", "grade_rad", "speed_limit_mps"], header
    for row in reader:
        if row:
            rows.append([float(x) for x in row[:4]])
    return np.array(rows).T


def sample(cycle, t):
    """Linear interpolation exactly as hev_cycle::Cycle::sample: w = (t - t_i)/(t_i+1 - t_i),
    value = (1 - w)·a + w·b; held outside."""
    time = cycle[0]
    if t < time[0]:
        return [float(c[0]) for c in cycle[1:]]
    if t >= time[-1]:
        return [float(c[-1]) for c in cycle[1:]]
    i = int(np.searchsorted(time, t, side="right")) - 1
    w = (t - time[i]) / (time[i + 1] - time[i])
    return [float((1.0 - w) * c[i] + w * c[i + 1]) for c in cycle[1:]]


def connections(md_plant, md_hcu):
    """[(from, vr_from, to, vr_to, type)] from data/connections.txt."""
    by_name = {"plant": {v.name: v for v in md_plant.modelVariables}, "hcu": {v.name: v for v in md_hcu.modelVariables}}
    out = []
    for raw in (REPO / "data" / "connections.txt").read_text().splitlines():
        line = raw.split("#")[0].strip()
        if not line:
            continue
        src, dst = (s.strip() for s in line.split("->"))
        (fa, na), (fb, nb) = src.split("."), dst.split(".")
        a, b = by_name[fa][na], by_name[fb][nb]
        out.append((fa, a.valueReference, fb, b.valueReference, kind(a)))
    return out


class Side:
    def __init__(self, path, name, settings):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.slave = slave_class(self.md)(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate()
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.settings = settings

    def vr(self, name):
        return self.vars[name].valueReference

    def apply_settings(self):
        for name, value in self.settings.items():
            v = self.vars[name]
            if kind(v) == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif kind(v) == "Integer":
                self.slave.setInteger([v.valueReference], [int(value)])
            elif kind(v) == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            else:
                self.slave.setString([v.valueReference], [str(value)])

    def outputs(self):
        return [v for v in self.md.modelVariables if v.causality == "output"]


def transfer(links, src_name, src, dst):
    """One direction of the exchange, grouped by type as the Rust master does."""
    for kind, get, set_ in (("Real", "getReal", "setReal"), ("Integer", "getInteger", "setInteger"), ("Boolean", "getBoolean", "setBoolean")):
        group = [(a, b) for fa, a, fb, b, t in links if fa == src_name and t == kind]
        if not group:
            continue
        values = getattr(src.slave, get)([a for a, _ in group])
        getattr(dst.slave, set_)([b for _, b in group], values)


def communication_points(step, clock):
    """The k-th communication point and step size, (t_k, h_k), as a master hands them to
    fmi2DoStep: with ``clock="hevsim"`` (hevsim's) t_k = k·h and h_k = h; with
    ``clock="libcosim"`` as libcosim does it: times are integer nanoseconds n_k = k·round(h·1e9),
    converted to seconds as n_k / 1e9, and the step is the difference of two converted times,
    t_{k+1} - t_k (libcosim's ``to_double_duration(deltaT, currentT)``), which for most k is h
    off by an ulp or two."""
    if clock == "hevsim":
        return lambda k: (k * step, step)
    if clock == "libcosim":
        n = round(step * 1e9)
        return lambda k: (k * n / 1e9, (k + 1) * n / 1e9 - k * n / 1e9)
    raise ValueError(f"clock {clock!r}: hevsim or libcosim")


def run(cycle_path, stop, step, output_interval, plant_settings=None, hcu_settings=None, fmu_dir=None,
        clock="hevsim"):
    """Co-simulates like `hevsim run --cycle ... --stop ... --step ... --output-interval ...`
    and returns (column names, rows) like hevsim's results.csv. ``clock`` chooses how the
    communication points and step sizes handed to the FMUs are computed
    (:func:`communication_points`); the stimulus is always sampled at k·step."""
    fmu_dir = Path(fmu_dir or REPO / "target" / "fmu")
    plant = Side(str(fmu_dir / "hev_vehicle.fmu"), "plant", plant_settings or {})
    hcu = Side(str(fmu_dir / "hev_hcu.fmu"), "hcu", {"strategy": 0, "style_mode": 0, **(hcu_settings or {})})
    links = connections(plant.md, hcu.md)
    points = communication_points(step, clock)
    cycle = load_cycle(cycle_path)
    stop = min(stop, float(cycle[0][-1]))
    # Settings in the order hevsim applies them: controller strategy/style first, then --set.
    hcu.apply_settings()
    plant.apply_settings()
    for side in (plant, hcu):
        side.slave.setupExperiment(startTime=0.0, stopTime=stop)
    for side in (plant, hcu):
        side.slave.enterInitializationMode()

    def feed(t):
        v, grade, limit = sample(cycle, t)
        plant.slave.setReal([plant.vr("v_cycle"), plant.vr("grade")], [max(v, 0.0), grade])
        hcu.slave.setReal([hcu.vr("v_limit")], [max(limit, 0.0)])

    feed(0.0)
    for _ in range(2):
        transfer(links, "plant", plant, hcu)
        transfer(links, "hcu", hcu, plant)
    plant.slave.exitInitializationMode()
    hcu.slave.exitInitializationMode()

    outs = [(plant, v) for v in plant.outputs()] + [(hcu, v) for v in hcu.outputs()]
    # hevsim's last columns: the cycle's target speed and speed limit at the row's time.
    names = ["time"] + [v.name for _, v in outs] + ["v_cycle", "v_limit"]
    rows = []
    n = round(stop / step)
    every = max(round(output_interval / step), 1)
    for k in range(n + 1):
        t = k * step
        if k % every == 0:
            row = [t]
            for side, v in outs:
                if kind(v) == "Real":
                    row.append(side.slave.getReal([v.valueReference])[0])
                elif kind(v) == "Integer":
                    row.append(side.slave.getInteger([v.valueReference])[0])
                else:
                    row.append(int(side.slave.getBoolean([v.valueReference])[0]))
            v, _, limit = sample(cycle, t)
            rows.append(row + [max(v, 0.0), max(limit, 0.0)])
        if k == n:
            break
        feed(t)
        # Jacobi: both FMUs see the values of the same communication point (outputs change
        # only in fmi2DoStep, so reading one side after writing the other is the same).
        transfer(links, "plant", plant, hcu)
        transfer(links, "hcu", hcu, plant)
        t_k, h_k = points(k)
        plant.slave.doStep(currentCommunicationPoint=t_k, communicationStepSize=h_k)
        hcu.slave.doStep(currentCommunicationPoint=t_k, communicationStepSize=h_k)
    for side in (plant, hcu):
        side.slave.terminate()
        side.slave.freeInstance()
    return names, rows


def read_results(path):
    """hevsim's results.csv as (names, rows of floats)."""
    with open(path) as f:
        reader = csv.reader(f)
        names = next(reader)
        rows = [[float(x) for x in row] for row in reader]
    return names, rows


def max_relative_difference(a, b):
    """max |a - b| / max(|a|, |b|, 1e-300) over all entries (0 when identical)."""
    worst = 0.0
    for ra, rb in zip(a, b):
        for x, y in zip(ra, rb):
            if x != y:
                worst = max(worst, abs(x - y) / max(abs(x), abs(y), 1e-300))
    return worst


if __name__ == "__main__":
    import sys

    names, rows = run(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]))
    w = csv.writer(sys.stdout)
    w.writerow(names)
    w.writerows(rows)
