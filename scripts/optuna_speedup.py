#!/usr/bin/env python3
"""Candidates per minute of `python -m mca.distributed tune` with 1 and with 2 local worker
processes on one journal storage (issue 26: 2 workers ≥ 1.8× one), and whether both find the
same best (`--sampler sobol`).

    python scripts/optuna_speedup.py [--trials 40] [--scenario data/drives-v2/train] [--drives 3]

Needs the `mca` package (crates/py) with Optuna and SciPy. Prints, per worker count, the
command's wall time, the evaluation span in the storage (first trial start to last trial end)
and the candidates per minute of each. Run it on a quiet machine: the ratio measures the
machine's free cores as much as the engine.
"""

import argparse
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import optuna


def run(workers, tmp, a, drives):
    storage = f"journal:{tmp}/w{workers}.journal"
    out = tmp / f"out{workers}"
    cmd = [
        sys.executable,
        "-m",
        "mca.distributed",
        "tune",
        "--storage",
        storage,
        "--study",
        "speed",
        "--tune",
        a.tune,
        "--trials",
        str(a.trials),
        "--sampler",
        "sobol",
        "--seed",
        "1",
        "--workers",
        str(workers),
        "--out",
        str(out),
    ]
    for d in drives:
        cmd += ["--scenario", str(d)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    study = optuna.load_study(
        study_name="speed",
        storage=optuna.storages.JournalStorage(
            optuna.storages.journal.JournalFileBackend(storage[len("journal:") :])
        ),
    )
    done = [t for t in study.get_trials() if t.state == optuna.trial.TrialState.COMPLETE]
    span = (max(t.datetime_complete for t in done) - min(t.datetime_start for t in done)).total_seconds()
    best = json.loads((out / "best.json").read_text())["best"]
    return wall, span, len(done), best


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials", type=int, default=40)
    p.add_argument("--scenario", default="data/drives-v2/train")
    p.add_argument("--drives", type=int, default=3, help="the first N drives of --scenario")
    p.add_argument("--tune", default="weights")
    a = p.parse_args()
    src = pathlib.Path(a.scenario)
    drives = sorted(src.glob("*.csv"))[: a.drives] if src.is_dir() else [src]
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="mca-optuna-speed-"))
    try:
        rows = {w: run(w, tmp, a, drives) for w in (1, 2)}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"--tune {a.tune}, {a.trials} trials (sobol, seed 1), drives: {', '.join(d.name for d in drives)}")
    for w, (wall, span, n, best) in rows.items():
        print(
            f"  {w} worker(s): {n} trials, command {wall:.1f} s ({60 * n / wall:.1f} candidates/min), "
            f"evaluation span {span:.1f} s ({60 * n / span:.1f} candidates/min); best trial "
            f"{best['trial']}, J = {best['fitness']:.6f}"
        )
    (w1, s1, n1, b1), (w2, s2, n2, b2) = rows[1], rows[2]
    print(f"speed-up with 2 workers: command {w1 / w2:.2f}×, evaluation span {s1 / s2:.2f}×")
    print(f"same best: {b1['trial'] == b2['trial'] and b1['x'] == b2['x']}")


if __name__ == "__main__":
    main()
