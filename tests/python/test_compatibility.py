"""scripts/compatibility writes the FMI compatibility information (docs/compatibility.md): the
tree fmus/2.0/cs/linux64/hev-fmu/<version>/<model>/ checked by fmpy's own validator of
cross-check vendor repositories, and passed import results of fmpy and libcosim under
results/."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from fmpy.cross_check.validate_vendor_repo import validate_test_fmu

REPO = Path(__file__).resolve().parents[2]
MODELS = ["hev_vehicle", "hev_hcu"]


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    out = tmp_path_factory.mktemp("compatibility")
    run = subprocess.run([sys.executable, str(REPO / "scripts" / "compatibility.py"), str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    return out


def test_each_fmu_folder_follows_the_cross_check_rules(tree):
    folders = sorted((tree / "fmus" / "2.0" / "cs" / "linux64" / "hev-fmu").glob("*/*"))
    assert [f.name for f in folders] == sorted(MODELS)
    for folder in folders:
        model = folder.name
        for suffix in [".fmu", "_in.csv", "_ref.csv", "_ref.opt"]:
            assert (folder / f"{model}{suffix}").is_file(), suffix
        assert (folder / "ReadMe.md").is_file()
        assert validate_test_fmu(str(folder)) == []
        for csv in folder.glob("*.csv"):
            header = csv.read_text().splitlines()[0].split(",")
            assert header[0] == '"time"' and all(h.startswith('"') and h.endswith('"') for h in header), csv
            assert csv.stat().st_size <= 1_000_000, csv


def test_fmpy_and_libcosim_import_both_fmus(tree):
    results = tree / "results" / "2.0" / "cs" / "linux64"
    tools = sorted(p.name for p in results.iterdir())
    assert tools == ["fmpy", "libcosim"]
    for model in MODELS:
        found = list(results.glob(f"*/*/hev-fmu/*/{model}"))
        assert len(found) == 2, found
        for r in found:
            assert (r / "passed").is_file(), (r / "ReadMe.md").read_text()
            assert (r / f"{model}_out.csv").stat().st_size <= 1_000_000
