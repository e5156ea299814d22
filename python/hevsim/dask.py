"""Sweeps on a Dask ``distributed`` cluster: :func:`sweep` submits one task per case of a
design and gathers the rows as they finish into the table :func:`hevsim.sweep` returns.

Each worker needs ``hevsim`` installed (the same wheel) and must reach the design's cycle
files at the paths the design resolves them to (a shared file system, or the same checkout
on every machine); a worker opens its FMUs once per process (docs/python.md).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import uuid
from pathlib import Path
from typing import Any, Optional, Union

import pandas as pd

from . import SimulationError, _native, find_fmus

__all__ = ["sweep", "case_row"]


def case_row(text: str, folder: str, name: str, index: int, fmu_dir: Optional[str]) -> list[str]:
    """Runs case ``index`` of a design (its text, the folder its paths are relative to, its
    name) on this worker and returns its table row (a failed case: status ``failed`` and
    the reason). ``fmu_dir=None``: the FMUs of the worker's own hevsim installation."""
    return _native.design_case(text, folder, name, index, str(find_fmus(fmu_dir)))


def sweep(
    design: Union[str, "os.PathLike[str]"],
    client: Any,
    fmu_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
    retries: int = 0,
) -> pd.DataFrame:
    """Runs every case of ``design`` on the Dask cluster of ``client`` (a
    ``distributed.Client``), one task per case, and returns the table of
    :func:`hevsim.sweep` (same columns, types and values case by case). Rows are gathered
    as tasks finish; a case that fails in the co-simulation is a ``failed`` row with the
    master's reason, and so is a task that fails on the cluster (a lost worker after
    ``retries``), with the cluster's error. ``fmu_dir``: a folder the workers can read;
    default each worker's installed FMUs. The design is checked here first (names against
    the FMUs and the data file): a bad design raises SimulationError before any task."""
    from distributed import as_completed

    path = Path(design)
    try:
        text = path.read_text()
    except OSError as e:
        raise SimulationError(f"cannot read design {path}: {e}") from e
    folder, name = str(path.resolve().parent), path.stem
    worker_fmus = None if fmu_dir is None else str(Path(fmu_dir).resolve())
    header, cases = _native.design_header(text, folder, name, str(find_fmus(fmu_dir)))
    summary_cells = len(header) - 3 - len(cases[0]) if cases else 0
    run_id = uuid.uuid4().hex[:8]
    futures = {
        client.submit(
            case_row, text, folder, name, i, worker_fmus, key=f"hevsim-{name}-{run_id}-{i:05d}", pure=False, retries=retries
        ): i
        for i in range(len(cases))
    }
    rows = []
    for future in as_completed(futures):
        i = futures[future]
        try:
            rows.append(future.result())
        except Exception as e:  # the task itself failed on the cluster (not the case)
            reason = " ".join(f"{type(e).__name__}: {e}".split())
            rows.append([str(i), "failed", reason, *cases[i], *[""] * summary_cells])
    target = Path(tempfile.mkdtemp(prefix="hevsim-dask-"))
    try:
        _native.write_table(header, rows, str(target / "sweep.parquet"))
        return pd.read_parquet(target / "sweep.parquet")
    finally:
        shutil.rmtree(target, ignore_errors=True)
