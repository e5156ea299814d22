"""hevsim.sweep against `hevsim sweep`, and hevsim.dask.sweep on a LocalCluster against both."""

import time
from pathlib import Path

import pandas as pd
import pytest

import hevsim
from conftest import ROOT, SEGMENT, WALL_FIELDS, run_cli

# Six cases of a WLTC segment (10 ms steps, 60 s): two initial SOCs x (strategy 0, strategy 1
# eco, and a battery capacity outside its range, which fails in the case, not the design).
DESIGN = f"""
name = "pytest_sweep"
cycle = "{SEGMENT['cycle']}"
step = {SEGMENT['step']}
stop = {SEGMENT['stop']}

[[grid]]
name = "plant.soc_init"
values = [0.35, 0.8]

[[case]]
"hcu.strategy" = 0

[[case]]
"hcu.strategy" = 1
style = "eco"

[[case]]
"hcu.strategy" = 0
"data.battery.capacity" = 0.1
"""


@pytest.fixture(scope="module")
def design(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("design") / "pytest_sweep.toml"
    path.write_text(DESIGN)
    return path


@pytest.fixture(scope="module")
def local(design) -> tuple[pd.DataFrame, float]:
    started = time.perf_counter()
    table = hevsim.sweep(design, jobs=2)
    return table, time.perf_counter() - started


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    """A sweep table without its wall-clock columns."""
    return table.drop(columns=[c for c in WALL_FIELDS if c in table.columns])


def check_table(table: pd.DataFrame) -> None:
    assert list(table["case"]) == list(range(6))
    assert list(table["status"]) == ["ok", "ok", "failed", "ok", "ok", "failed"]
    failed = table[table["status"] == "failed"]
    assert failed["error"].str.contains("battery.capacity: 0.1 A.h is outside").all()
    assert failed["fuel_l_per_100km"].isna().all()
    ok = table[table["status"] == "ok"]
    assert (ok["steps"] == 6000).all() and (ok["duration_s"] == 60.0).all()
    # The factors reached the cases: the SOC starts where the case says.
    assert list(ok["soc_initial"]) == [0.35, 0.35, 0.8, 0.8]


def test_sweep_equals_the_cli(design, local, tmp_path, hevsim_bin, cli_fmu_dir):
    table, _ = local
    check_table(table)
    out = tmp_path / "cli"
    run_cli(hevsim_bin, cli_fmu_dir, "sweep", str(design), "--out", str(out), "--jobs", "2")
    cli = pd.read_parquet(out / "sweep.parquet")
    pd.testing.assert_frame_equal(comparable(table), comparable(cli), check_exact=True)


def test_sweep_with_the_default_number_of_jobs(design, local):
    # jobs=None: one thread per core (os.cpu_count()), the same table as with 2 jobs.
    table = hevsim.sweep(design, jobs=None)
    check_table(table)
    pd.testing.assert_frame_equal(comparable(table), comparable(local[0]), check_exact=True)


def test_bad_design_raises(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(DESIGN.replace('"plant.soc_init"', '"plant.nope"'))
    with pytest.raises(hevsim.SimulationError, match="no parameter or data entry 'plant.nope'"):
        hevsim.sweep(bad, jobs=1)


def test_dask_sweep_equals_the_local_sweep(design, local):
    import distributed

    import hevsim.dask

    table, local_wall = local
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        client.wait_for_workers(2)
        started = time.perf_counter()
        remote = hevsim.dask.sweep(design, client)
        dask_wall = time.perf_counter() - started
        # A bad design fails here, before any task.
        bad = design.with_name("bad.toml")
        bad.write_text(DESIGN.replace('"plant.soc_init"', '"plant.nope"'))
        with pytest.raises(hevsim.SimulationError, match="plant.nope"):
            hevsim.dask.sweep(bad, client)
    check_table(remote)
    pd.testing.assert_frame_equal(comparable(remote), comparable(table), check_exact=True)
    print(f"\n  sweep of 6 cases: local (2 threads) {local_wall:.2f} s, dask LocalCluster (2 processes) {dask_wall:.2f} s")
