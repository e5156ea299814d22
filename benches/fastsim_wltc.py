"""FASTSim 3.1's HEV over WLTC class 3b at its native 1 s step, timed side by side with
`hevsim bench` (the comparison of issue #13). FASTSim is not a project dependency: it lives
in the benchmark-only virtual environment `.venv-bench` that `scripts/bench-fastsim` makes.

FASTSim's bundled HEV is the 2021 Hyundai Sonata Hybrid Blue
(`2021_Hyundai_Sonata_Hybrid_Blue_thrml.yaml`; its 2016 Prius "fails to meet the speed trace"
in WLTC's extra-high phase); the cycle is this project's `cycles/wltc_3b.csv` (same
speeds, 1 s samples). Timed: the simulation alone (`SimDrive.run`), best of 5, after a
warm-up; the vehicle and cycle are built once outside the timing.
"""

import csv
import sys
import time
from pathlib import Path

import fastsim as fsim


def wltc(path: Path) -> dict:
    with path.open() as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, data = rows[0], rows[1:]
    t, v, g = header.index("time_s"), header.index("speed_mps"), header.index("grade_rad")
    return {
        "time_seconds": [float(r[t]) for r in data],
        "speed_meters_per_second": [float(r[v]) for r in data],
        "grade": [float(r[g]) for r in data],
    }


def main() -> int:
    root = Path(__file__).resolve().parent.parent
    cycle = fsim.Cycle.from_dict(wltc(root / "cycles" / "wltc_3b.csv"))
    vehicle = fsim.Vehicle.from_resource("2021_Hyundai_Sonata_Hybrid_Blue_thrml.yaml")
    best = float("inf")
    sd = None
    for _ in range(6):
        sd = fsim.SimDrive(vehicle, cycle)
        started = time.perf_counter()
        sd.run()
        best = min(best, time.perf_counter() - started)
    duration = cycle.to_dict()["time_seconds"][-1]
    print(f"FASTSim {fsim.__version__} HEV (2021 Hyundai Sonata Hybrid Blue), WLTC 3b at 1 s: {best * 1e3:.1f} ms "
          f"({duration / best:.0f}x real time)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
