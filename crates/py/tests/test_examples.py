"""The notebook-style example runs as a script: it writes its figure, and the numbers it prints
are those of `mca.simulate` on the same drive."""

import os
import pathlib
import subprocess
import sys

import pytest

import mca

from conftest import need


need("matplotlib")

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "compare_mpc_washout.py"


def test_compare_example_runs_and_prints_the_library_numbers(tmp_path):
    r = subprocess.run(
        [sys.executable, str(EXAMPLE), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
    )
    png = tmp_path / "compare_mpc_washout.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 20_000, "a figure with curves, not an empty canvas"
    rec = mca.Recording.builtin("builtin")
    mpc = mca.simulate(rec)["metrics"]
    washout = mca.simulate(rec, algorithm="washout")["metrics"]
    line = next(l for l in r.stdout.splitlines() if l.startswith("f̂ RMSE"))
    values = [float(v) for v in line.split()[3:5]]
    assert values == pytest.approx([mpc["rmse_f_hat"], washout["rmse_f_hat"]], abs=5e-5)
    better = "MPC default" if mpc["rmse_f_hat"] < washout["rmse_f_hat"] else "washout default"
    assert line.rstrip().endswith(better)
