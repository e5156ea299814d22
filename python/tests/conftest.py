"""Fixtures of the hevsim package tests: the hevsim program and the FMUs it is compared
with (the ones scripts/build-wheel packed into the installed wheel, target/fmu)."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# A WLTC segment: the first 60 s of the Low phase at 10 ms steps. Started at SOC 0.35
# (the tests' plant.soc_init), strategy 1 starts the ICE in it (1 start, 23 s on), so the
# comparisons cover the engine's states, not only electric driving.
SEGMENT = {"cycle": ROOT / "cycles" / "wltc_3b_low.csv", "stop": 60.0, "step": 0.01}
WALL_FIELDS = ("wall_time_s", "wall_time_plant_s", "wall_time_hcu_s", "wall_time_exchange_s")


@pytest.fixture(scope="session")
def hevsim_bin() -> Path:
    exe = Path(os.environ.get("HEVSIM_BIN", ROOT / "target" / "release" / "hevsim"))
    if not exe.is_file():
        pytest.fail(f"{exe} missing: cargo build --release -p hevsim")
    return exe


@pytest.fixture(scope="session")
def cli_fmu_dir() -> Path:
    return ROOT / "target" / "fmu"


def run_cli(exe: Path, fmu_dir: Path, *args: str) -> subprocess.CompletedProcess:
    """Runs the hevsim program; fails the test with its error output if it fails."""
    p = subprocess.run([str(exe), *args, "--fmu-dir", str(fmu_dir)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


def without_wall_times(summary: dict) -> dict:
    """A summary without its wall-clock fields (the only ones that differ between runs)."""
    return {k: v for k, v in summary.items() if k not in WALL_FIELDS}
