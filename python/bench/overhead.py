"""Measures (prints, asserts nothing) what hevsim.run costs over the hevsim program, and
what threads give: docs/python.md "Measured".

    .venv/bin/python python/bench/overhead.py [--reps 3] [--step 0.001]

For each of `reps` repetitions, the WLTC class 3b Low phase (589 s): the program
(`hevsim run`, a process: start, FMU unpacking, run, results.csv and summary.json
written) against `hevsim.run` in this process (FMUs unpacked once, on the first call;
results parsed into a DataFrame). Overhead = total wall time - the co-simulation's own
wall time (the summary's wall_time_s). Then four runs one after the other against four
Python threads at once. The minimum over the repetitions is printed (least disturbed by
other load)."""

import argparse
import json
import subprocess
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import hevsim

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--step", type=float, default=0.001)
    ap.add_argument("--cycle", default=str(ROOT / "cycles" / "wltc_3b_low.csv"))
    a = ap.parse_args()
    exe, fmus = ROOT / "target" / "release" / "hevsim", ROOT / "target" / "fmu"
    t0 = time.perf_counter()
    first = hevsim.run(cycle=a.cycle, step=a.step, fmu_dir=fmus)
    print(f"first hevsim.run (FMUs unpacked and loaded): {time.perf_counter() - t0:.3f} s "
          f"(co-simulation {first.summary['wall_time_s']:.3f} s, {first.summary['steps']} steps)")
    cli, py = [], []
    for _ in range(a.reps):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            subprocess.run([str(exe), "run", "--cycle", a.cycle, "--step", str(a.step), "--out", out,
                            "--fmu-dir", str(fmus)], check=True, capture_output=True)
            total = time.perf_counter() - t0
            cli.append((total, json.loads((Path(out) / "summary.json").read_text())["wall_time_s"]))
        t0 = time.perf_counter()
        r = hevsim.run(cycle=a.cycle, step=a.step, fmu_dir=fmus)
        py.append((time.perf_counter() - t0, r.summary["wall_time_s"]))
    for name, xs in (("hevsim run (program)", cli), ("hevsim.run (Python)", py)):
        total, inner = min(xs, key=lambda x: x[0])
        print(f"{name:<22} total {total:.3f} s, co-simulation {inner:.3f} s, overhead {total - inner:.3f} s "
              f"(min of {a.reps}; all totals {', '.join(f'{x[0]:.3f}' for x in xs)})")
    t0 = time.perf_counter()
    for _ in range(4):
        hevsim.run(cycle=a.cycle, step=a.step, fmu_dir=fmus)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    with ThreadPoolExecutor(4) as pool:
        list(pool.map(lambda _: hevsim.run(cycle=a.cycle, step=a.step, fmu_dir=fmus), range(4)))
    threaded = time.perf_counter() - t0
    print(f"4 runs: one after the other {serial:.3f} s, 4 threads {threaded:.3f} s (speed-up {serial / threaded:.2f}x)")


if __name__ == "__main__":
    main()
