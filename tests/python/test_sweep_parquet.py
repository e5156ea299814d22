"""`hevsim sweep` writes its table twice, as ``sweep.csv`` and ``sweep.parquet`` (issue #15):
read back with pyarrow, the Parquet file must hold the same rows and columns as the CSV, each
cell equal (integers as INT64, numbers as DOUBLE, text as UTF-8, empty cells as nulls).

The sweep is small on purpose: 2 x 2 cases over the first 5 s of WLTC class 3b, one of them
failing (a data-file value out of range), so that nulls and text are in the table too.
"""

import csv
import math
import subprocess

import pyarrow.parquet as pq
import pyarrow.types as pat

from conftest import FMU_DIR, REPO

HEVSIM = REPO / "target" / "release" / "hevsim"

DESIGN = """
cycle = "{cycle}"
stop = 5.0
[[grid]]
name = "data.battery.capacity"
values = [19.4, 900.0]
[[grid]]
name = "style"
values = ["eco", "sporty"]
[set]
"hcu.strategy" = 1
"""


def test_parquet_reads_back_equal_to_the_csv(tmp_path):
    assert HEVSIM.is_file(), "build hevsim first: cargo build --release -p hevsim"
    design = tmp_path / "design.toml"
    design.write_text(DESIGN.format(cycle=REPO / "cycles" / "wltc_3b.csv"))
    out = tmp_path / "out"
    subprocess.run(
        [str(HEVSIM), "sweep", str(design), "--out", str(out), "--fmu-dir", str(FMU_DIR)],
        check=True,
        capture_output=True,
        text=True,
    )
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    table = pq.read_table(out / "sweep.parquet")
    assert table.column_names == header
    assert table.num_rows == len(rows) == 4
    statuses = table.column("status").to_pylist()
    assert statuses == ["ok", "ok", "failed", "failed"]
    assert pat.is_int64(table.schema.field("case").type)
    assert pat.is_int64(table.schema.field("ice_starts").type)
    assert pat.is_float64(table.schema.field("fuel_kg").type)
    assert pat.is_string(table.schema.field("style").type)
    for j, name in enumerate(header):
        column = table.column(name)
        kind = column.type
        for i, value in enumerate(column.to_pylist()):
            text = rows[i][j]
            if text == "":
                assert value is None, (name, i, value)
            elif pat.is_int64(kind):
                assert value == int(text), (name, i)
            elif pat.is_float64(kind):
                expected = float(text)
                assert value == expected or (math.isnan(value) and math.isnan(expected)), (name, i)
            elif pat.is_boolean(kind):
                assert value == (text == "true"), (name, i)
            else:
                assert value == text, (name, i)
    # The failed cases carry their reason; their figures are nulls.
    errors = table.column("error").to_pylist()
    assert "battery.capacity: 900 A.h is outside the plausible range" in errors[2]
    assert table.column("fuel_kg").to_pylist()[2] is None
