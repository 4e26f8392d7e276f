"""Results on disk: the CSV with its unit header and the Parquet file read back to the bit, by
the one Results.read; a CSV cut short by a failed run (header only) reads as no rows."""
from __future__ import annotations

import numpy as np

from systems.results import ResultWriter, Results


def sample():
    rng = np.random.default_rng(4)
    t = np.arange(200) * 1e-4
    data = {"mesh.x": rng.normal(0, 1e-4, t.size), "gear.a": rng.normal(0, 50, t.size) * 10.0 ** rng.integers(-300, 300, t.size),
            "mesh.impacts": np.floor(t * 1e3)}
    data["gear.a"][3] = -0.0
    return Results(t, data, {"mesh.x": "m", "gear.a": "rad/s2", "mesh.impacts": "1"})


def test_csv_and_parquet_read_back_to_the_bit_with_units(tmp_path):
    res = sample()
    for path in (res.write(tmp_path / "r.csv"), res.write_parquet(tmp_path / "r.parquet")):
        back = Results.read(path)
        assert back.names == res.names and back.units == res.units, path
        assert back.time.tobytes() == res.time.tobytes()
        for n in res.names:
            assert back[n].tobytes() == res[n].tobytes(), (path, n)  # -0.0 and 1e-300 included
    header = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert header == "time [s],mesh.x [m],gear.a [rad/s2],mesh.impacts [1]"


def test_a_csv_with_its_header_only_reads_as_no_rows(tmp_path):
    ResultWriter(tmp_path / "r.csv", ["mesh.x"], ["m"]).close()
    back = Results.read(tmp_path / "r.csv")
    assert back.time.size == 0 and back["mesh.x"].size == 0 and back.units == {"mesh.x": "m"}
