"""The Python bindings against the `mca` command: the same run gives the same trajectory and
metrics (to 1e-12) as `mca simulate` / `mca simulate --channels all` on the built-in drives, the error
messages are the library's, and the hexapod kinematics round-trip.

The `mca` binary is `$MCA_BIN`, else target/release/mca, else target/debug/mca (the test fails
if none exists: build it first, as .ci/run does)."""

import csv
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mca

ROOT = Path(__file__).resolve().parents[3]


def mca_bin():
    for p in [os.environ.get("MCA_BIN"), ROOT / "target/release/mca", ROOT / "target/debug/mca"]:
        if p and Path(p).is_file():
            return str(p)
    raise AssertionError("no mca binary: set MCA_BIN or run `cargo build --release -p mca-cli`")


def run_cli(tmp_path, *args):
    out = tmp_path / "out"
    r = subprocess.run([mca_bin(), *args, "--out", str(out)], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode in (0, 4), r.stderr
    return out


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {h: np.array([float(r[j]) for r in rows[1:]]) for j, h in enumerate(rows[0])}


def assert_close(a, b, what):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} against {b.shape}"
    bad = ~np.isclose(a, b, rtol=1e-12, atol=1e-12)
    assert not bad.any(), f"{what}: {a[bad][:3]} against {b[bad][:3]}"


TIMING = ("step_us",)


def assert_trajectory(py, csv_cols, what):
    for k, v in csv_cols.items():
        if k in TIMING:
            continue
        assert_close(py[k], v, f"{what}.{k}")


def channel_metrics(out, channel="longitudinal"):
    """The metrics of `channel` in the `metrics.json` of `mca simulate --out out`."""
    return json.loads((out / "metrics.json").read_text())["channels"][channel]["metrics"]


def assert_metrics(py, cli, what):
    assert set(py) == set(cli), what
    for k, v in cli.items():
        if k in TIMING:  # the step-time summary (median, p99, max µs)
            continue
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            assert math.isclose(py[k], v, rel_tol=1e-12, abs_tol=1e-12), f"{what}.{k}: {py[k]} != {v}"
        else:
            assert py[k] == v, f"{what}.{k}"


@pytest.mark.parametrize("algorithm", ["mpc", "washout"])
def test_longitudinal_run_equals_mca_simulate(tmp_path, algorithm):
    out = run_cli(tmp_path, "simulate", "--algorithm", algorithm)
    run = mca.simulate(mca.Recording.builtin("builtin"), algorithm=algorithm)
    assert_trajectory(run["trajectory"], read_csv(out / "trajectory.csv"), algorithm)
    assert_metrics(run["metrics"], channel_metrics(out), algorithm)


def test_paper_config_from_toml_equals_mca_simulate_config(tmp_path):
    paper = ROOT / "configs/paper.toml"
    out = run_cli(tmp_path, "simulate", "--config", str(paper))
    run = mca.simulate(mca.Recording.builtin(), mca.Config.from_toml(paper.read_text()))
    assert_trajectory(run["trajectory"], read_csv(out / "trajectory.csv"), "paper")
    # The paper's preset is the same controller.
    again = mca.simulate(mca.Recording.builtin(), mca.Config.preset("paper"))
    assert_close(again["trajectory"]["f_hat"], run["trajectory"]["f_hat"], "preset")


def test_six_dof_run_on_the_lap_equals_mca_simulate6(tmp_path):
    out = run_cli(tmp_path, "simulate", "--scenario", "builtin-lap")
    run = mca.simulate(mca.Recording.builtin("builtin-lap"), mca.Config.preset("six-dof"))
    cli = json.loads((out / "metrics.json").read_text())
    for c in ["longitudinal", "lateral", "vertical", "yaw"]:
        ch = run["channels"][c]
        assert_trajectory(ch["trajectory"], read_csv(out / f"trajectory-{c}.csv"), c)
        assert_metrics(ch["metrics"], cli["channels"][c]["metrics"], c)
    pose = read_csv(out / "pose.csv")
    for i, k in enumerate(["x", "y", "z", "roll", "pitch", "yaw"]):
        assert_close(run["pose"][:, i], pose[k], f"pose.{k}")
    for i in range(6):
        assert_close(run["legs"][:, i], pose[f"leg{i + 1}"], f"leg{i + 1}")
    assert run["violations"] == 0


def test_a_recording_from_arrays_equals_its_csv(tmp_path):
    t = np.arange(0.0, 5.0, 0.01)
    a_x = 0.5 * np.sin(t)
    w_pitch = 0.01 * np.cos(3 * t)
    p = tmp_path / "d.csv"
    with open(p, "w") as f:
        f.write("t,a_x,w_pitch\n")
        for row in zip(t, a_x, w_pitch):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    a = mca.simulate(mca.Recording.from_arrays(0.01, a_x=a_x, w_pitch=w_pitch))
    b = mca.simulate(mca.Recording.from_csv(p))
    assert_close(a["trajectory"]["f_hat"], b["trajectory"]["f_hat"], "f_hat")
    assert len(mca.Recording.from_csv(p)) == len(t)


def test_errors_are_the_librarys():
    with pytest.raises(mca.McaError, match="np"):
        mca.Config.from_toml("np = 0\n").validate()
    with pytest.raises(mca.McaError, match="np_typo"):
        mca.Config.from_toml("np_typo = 1\n")
    with pytest.raises(mca.McaError, match="no built-in drive"):
        mca.Recording.builtin("nope")
    with pytest.raises(mca.McaError, match="unknown column"):
        mca.Recording.from_arrays(0.01, a_q=np.zeros(3))
    with pytest.raises(mca.McaError, match="algorithm"):
        mca.simulate(mca.Recording.builtin(), algorithm="magic")
    with pytest.raises(mca.McaError):
        mca.Recording.from_csv("/nonexistent/drive.csv")


def test_hexapod_kinematics_round_trip_and_stroke():
    h = mca.Hexapod.midsize()
    lo, hi = h.stroke
    neutral = h.inverse_kinematics(np.zeros(6))
    # The symmetric hexapod's six legs are equal at neutral and inside the stroke.
    assert np.ptp(neutral) < 1e-12 and lo < neutral[0] < hi
    pose = np.array([0.05, -0.03, 0.02, 0.01, -0.02, 0.015])
    legs = h.inverse_kinematics(pose)
    assert_close(h.forward_kinematics(legs), pose, "fk(ik(pose))")
    # Body axes: a sway to the right (y > 0) mirrors a sway to the left.
    r = h.inverse_kinematics(np.array([0, 0.05, 0, 0, 0, 0]))
    l = h.inverse_kinematics(np.array([0, -0.05, 0, 0, 0, 0]))
    assert sorted(np.round(r, 12)) == sorted(np.round(l, 12)) and not np.allclose(r, l)
    with pytest.raises(mca.McaError):
        h.inverse_kinematics(np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0]))
    with pytest.raises(mca.McaError, match="6 values"):
        h.inverse_kinematics(np.zeros(5))


def test_a_dataframe_reads_as_its_csv(tmp_path):
    import pandas as pd  # a test dependency (pyproject's `test` extra)

    t = np.arange(0.0, 3.0, 0.02)  # 50 Hz rows, resampled to 100 Hz as a CSV is
    df = pd.DataFrame({"t": t, "a_x": 0.3 * np.sin(2 * t), "w_yaw": 0.02 * np.cos(t)})
    p = tmp_path / "d.csv"
    df.to_csv(p, index=False, float_format="%.17g")
    a, b = mca.from_dataframe(df), mca.Recording.from_csv(p)
    assert len(a) == len(b) == 299  # 0 … 2.98 s at 0.01 s
    for k, v in b.columns().items():
        assert_close(a.columns()[k], v, k)


def test_a_recorded_drive_equals_mca_simulate(tmp_path):
    drive = ROOT / "data/drives/validation/tsdc_real_grade.csv"
    out = run_cli(tmp_path, "simulate", "--scenario", str(drive))
    run = mca.simulate(mca.Recording.from_csv(drive))
    assert_trajectory(run["trajectory"], read_csv(out / "trajectory.csv"), "drive")
    assert_metrics(run["metrics"], channel_metrics(out), "drive")


def test_a_config_from_a_file_or_a_dict_is_the_one_from_its_toml(tmp_path):
    text = "np = 300\nnc = 3\n[weights]\nf_hat = 2.5\n"
    path = tmp_path / "c.toml"
    path.write_text(text)
    want = mca.Config.from_toml(text).to_toml()
    assert mca.Config.from_file(path).to_toml() == want
    assert mca.Config.from_dict({"np": 300, "nc": 3, "weights": {"f_hat": 2.5}}).to_toml() == want
    assert "np = 300" in want and "f_hat = 2.5" in want
    six = mca.Config.from_dict({"lateral": {"np": 200}})
    assert six.is_six_dof and "np = 200" in six.to_toml()
    with pytest.raises(mca.McaError, match="no_such"):
        mca.Config.from_dict({"no_such": 1})
    with pytest.raises(mca.McaError):
        mca.Config.from_file(tmp_path / "missing.toml")


def test_a_legs_or_platform_file_is_a_six_dof_configuration():
    # The same rule as the command line: 6-DoF top-level keys make a 6-DoF configuration.
    for text in ['limits = "legs"\n', 'platform = "simona"\n', "[lateral]\nnp = 100\n"]:
        assert repr(mca.Config.from_toml(text)) == "Config(six-dof)", text
    assert repr(mca.Config.from_toml("[limits]\nx_max = 0.1\n")) != "Config(six-dof)"
