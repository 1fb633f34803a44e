"""Distributed tuning on Optuna (mca.distributed): 2 local worker processes sharing one journal
storage evaluate the budget's trials once each, and find the best configuration of the serial
run; the best is the minimum of an independent evaluation of the same points; an interrupted
study resumes; a study of other settings is refused; result files of others are not overwritten.
"""

import csv
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

import mca

from conftest import need


optuna = need("optuna")
need("scipy")

from mca import distributed  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[3]
BUDGET = 10


def args(tmp, study="w", trials=BUDGET, sampler="sobol", extra=()):
    return [
        "tune",
        "--storage",
        f"journal:{tmp}/storage.journal",
        "--study",
        study,
        "--tune",
        "predictor",
        "--scenario",
        "builtin",
        "--trials",
        str(trials),
        "--sampler",
        sampler,
        "--seed",
        "3",
        *extra,
    ]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run_cli(argv, **kw):
    return subprocess.run(
        [sys.executable, "-m", "mca.distributed", *argv],
        capture_output=True,
        text=True,
        cwd=REPO,
        **kw,
    )


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    out = tmp / "out"
    assert distributed.main(args(tmp, extra=["--workers", "1", "--out", str(out)])) == 0
    return out


def test_two_workers_find_the_serial_best(serial, tmp_path):
    out = tmp_path / "out"
    assert distributed.main(args(tmp_path, extra=["--workers", "2", "--out", str(out)])) == 0
    one = json.loads((serial / "best.json").read_text())
    two = json.loads((out / "best.json").read_text())
    assert one["complete"] and two["complete"]
    assert one["trials_completed"] == two["trials_completed"] == BUDGET
    # Both worker processes took part.
    assert len(two["workers"]) == 2, two["workers"]
    assert two["best"]["trial"] == one["best"]["trial"]
    assert two["best"]["x"] == one["best"]["x"]
    assert two["best"]["fitness"] == one["best"]["fitness"]
    assert (out / "best.toml").read_text() == (serial / "best.toml").read_text()
    # Each trial number of the budget completed exactly once, with the same point as serially.
    rows = [r for r in read_csv(out / "trials.csv") if r["state"] == "complete"]
    assert sorted(int(r["number"]) for r in rows) == list(range(BUDGET))
    ser = {r["number"]: r for r in read_csv(serial / "trials.csv") if r["state"] == "complete"}
    for r in rows:
        assert r["decay_tau"] == ser[r["number"]]["decay_tau"]
        assert r["fitness"] == ser[r["number"]]["fitness"]


def test_the_best_is_the_minimum_of_an_independent_evaluation(serial):
    """Score every trial's point again through the library directly (no Optuna): the study's
    best is their minimum, and every stored fitness is the library's."""
    problem = mca.FidelityProblem([mca.Recording.builtin("builtin")], targets=["predictor"])
    best = json.loads((serial / "best.json").read_text())["best"]
    rows = [r for r in read_csv(serial / "trials.csv") if r["state"] == "complete"]
    values = {}
    for r in rows:
        # The stored values are configuration values; the search space is log10 of them.
        x = [math.log10(float(r[n])) for n in problem.names]
        s = problem.score(x)
        assert s["fitness"] == pytest.approx(float(r["fitness"]), rel=1e-12)
        values[int(r["number"])] = s["fitness"]
    k = min(values, key=lambda n: (values[n], n))
    assert best["trial"] == k
    assert best["fitness"] == pytest.approx(values[k], rel=1e-12)
    # best.toml is a configuration mca can run, with the best point's values.
    cfg = mca.Config.from_toml((serial / "best.toml").read_text())
    cfg.validate()
    toml = cfg.to_toml()
    for name, v in best["values"].items():
        assert f"{name} = {v!r}" in toml or f"{name} = {v}" in toml


def test_result_files_are_those_of_mca_tune(serial):
    runs = read_csv(serial / "runs.csv")
    assert len(runs) == 1 and runs[0]["status"] == "ok"
    assert runs[0]["evaluations"] == str(BUDGET)
    conv = read_csv(serial / "convergence.csv")
    assert [int(r["iteration"]) for r in conv] == list(range(BUDGET))
    bests = [float(r["best"]) for r in conv]
    assert all(a >= b for a, b in zip(bests, bests[1:])), "best so far never rises"
    assert bests[-1] == float(runs[0]["fitness"])


def test_an_interrupted_study_resumes(serial, tmp_path):
    """Interrupt a run (SIGINT, Ctrl-C) after a few trials; the same command with --resume
    finishes the budget with the serial run's points and best."""
    p = subprocess.Popen(
        [sys.executable, "-m", "mca.distributed", *args(tmp_path, extra=["--workers", "1"])],
        cwd=REPO,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    storage = distributed.open_storage(f"journal:{tmp_path}/storage.journal")
    deadline = time.time() + 120
    done = 0
    while time.time() < deadline and p.poll() is None:
        try:
            study = optuna.load_study(study_name="w", storage=storage)
            done = len(study.get_trials(states=(optuna.trial.TrialState.COMPLETE,)))
        except KeyError:
            done = 0
        if done >= 3:
            break
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    p.wait()
    assert 3 <= done < BUDGET, f"killed after {done} trials (the test needs it in the middle)"
    out = tmp_path / "out"
    assert distributed.main(args(tmp_path, extra=["--resume", "--out", str(out)])) == 0
    best = json.loads((out / "best.json").read_text())
    one = json.loads((serial / "best.json").read_text())
    assert best["complete"] and best["trials_completed"] == BUDGET
    assert best["best"]["x"] == one["best"]["x"]
    rows = [r for r in read_csv(out / "trials.csv") if r["state"] == "complete"]
    assert sorted({int(r["number"]) for r in rows}) == list(range(BUDGET))


def test_a_study_of_other_settings_is_refused(tmp_path):
    assert distributed.main(args(tmp_path, trials=2, extra=["--workers", "1"])) == 0
    r = run_cli(args(tmp_path, trials=3, extra=["--workers", "1"]))
    assert r.returncode == 1
    assert "other settings" in r.stderr and "trials" in r.stderr


def test_foreign_result_files_are_not_overwritten(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "best.toml").write_text("# mine\n")
    r = run_cli(args(tmp_path, trials=2, extra=["--workers", "1", "--out", str(out)]))
    assert r.returncode == 1 and "--force" in r.stderr
    assert (out / "best.toml").read_text() == "# mine\n"


def test_horizon_tuning_runs_on_optuna(tmp_path):
    """The paper's horizon fitness, Nc ≤ Np kept by the define-by-run range."""
    out = tmp_path / "out"
    argv = [
        "tune",
        "--storage",
        f"journal:{tmp_path}/h.journal",
        "--study",
        "h",
        "--tune",
        "paper-horizons",
        "--scenario",
        "builtin",
        "--trials",
        "4",
        "--sampler",
        "tpe",
        "--out",
        str(out),
    ]
    assert distributed.main(argv) == 0
    rows = [r for r in read_csv(out / "trials.csv") if r["state"] == "complete"]
    assert len(rows) == 4
    h = mca.HorizonProblem(mca.Recording.builtin("builtin"))
    for r in rows:
        np_, nc = int(r["np"]), int(r["nc"])
        assert nc <= np_
        assert float(r["fitness"]) == pytest.approx(h.fitness(np_, nc), rel=1e-12)
