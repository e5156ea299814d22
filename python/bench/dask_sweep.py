"""Measures (prints, asserts nothing) a design's sweep on a Dask LocalCluster against the
local sweep (threads in this process) on the same cores: docs/python.md "Measured".

    .venv/bin/python python/bench/dask_sweep.py [--workers 2] [DESIGN]

Default design: 8 cases of the WLTC class 3b Low phase at 10 ms (initial SOC x strategy).
The cluster's start-up is timed apart from the sweep; the tables are compared case by
case (wall-clock columns aside)."""

import argparse
import tempfile
import time
from pathlib import Path

import hevsim
import hevsim.dask

ROOT = Path(__file__).resolve().parents[2]
DESIGN = f"""
name = "bench_dask"
cycle = "{ROOT / 'cycles' / 'wltc_3b_low.csv'}"
step = 0.01

[[grid]]
name = "plant.soc_init"
values = [0.35, 0.5, 0.65, 0.8]

[[grid]]
name = "hcu.strategy"
values = [0, 1]
"""
WALL = ["wall_time_s", "wall_time_plant_s", "wall_time_hcu_s", "wall_time_exchange_s"]


def main() -> None:
    from distributed import Client, LocalCluster

    ap = argparse.ArgumentParser()
    ap.add_argument("design", nargs="?")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        design = Path(a.design) if a.design else Path(tmp) / "bench_dask.toml"
        if not a.design:
            design.write_text(DESIGN)
        t0 = time.perf_counter()
        local = hevsim.sweep(design, jobs=a.workers)
        local_wall = time.perf_counter() - t0
        t0 = time.perf_counter()
        with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.wait_for_workers(a.workers)
            startup = time.perf_counter() - t0
            t0 = time.perf_counter()
            remote = hevsim.dask.sweep(design, client)
            dask_wall = time.perf_counter() - t0
    same = local.drop(columns=WALL).equals(remote.drop(columns=WALL))
    print(f"{len(local)} cases, {a.workers} workers: local sweep {local_wall:.2f} s; dask sweep {dask_wall:.2f} s "
          f"(+ {startup:.2f} s cluster start); tables equal case by case: {same}")


if __name__ == "__main__":
    main()
