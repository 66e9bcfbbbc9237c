"""The installed kinoplan-bench console command runs and exports its measurements."""

import json
import os
import shutil
import subprocess
import sys

import pytest


def _bench():
    path = shutil.which("kinoplan-bench", path=os.path.dirname(sys.executable))
    if path is None:
        pytest.fail("kinoplan-bench is not installed next to the Python interpreter")
    return path


def test_integrate_exports_json_and_csv(tmp_path):
    json_path, csv_path = tmp_path / "r.json", tmp_path / "r.csv"
    result = subprocess.run(
        [_bench(), "integrate", "--repeats", "3", "--scale", "0.05", "--json", str(json_path),
         "--csv", str(csv_path), "--quiet"],
        capture_output=True, text=True, check=True,
    )
    assert "unicycle" in result.stdout
    data = json.loads(json_path.read_text())
    problems = {row["problem"]: row for row in data["results"]}
    compared = {
        "unicycle (13.18)",
        "pendulum (13.65)",
        "simple car (13.15)",
        "car, 3 trailers (13.19)",
        "rigid body 3-D (13.105)",
    }
    assert compared == {name for name, row in problems.items() if row["baseline"]}
    assert len(problems) > len(compared)  # and the rest of the catalog, ours only
    for name, row in problems.items():
        assert row["kinoplan"] > 0 and row["repeats"] == 3
        if name in compared:
            assert row["baseline_value"] > 0
            # Same RK4, same step, same steps: the two libraries compute the same trajectory.
            assert row["agreement"] < 1e-8
        else:  # a model only kinoplan has
            assert row["baseline_value"] is None and row["ratio"] is None
    assert csv_path.read_text().splitlines()[0].startswith("suite,problem,metric")


def test_bad_arguments_are_usage_errors():
    result = subprocess.run([_bench(), "integrate", "--repeats", "x"], capture_output=True, text=True)
    assert result.returncode == 2
    assert "--repeats needs a positive number" in result.stderr
    result = subprocess.run([_bench(), "nosuch"], capture_output=True, text=True)
    assert result.returncode == 2 and "unknown suite" in result.stderr
