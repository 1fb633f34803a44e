"""Tuning across worker processes and machines on Optuna (docs/python.md, "Distributed tuning").

The problems are the library's: the fidelity objective of ``mca tune --tune …``
(:class:`mca.FidelityProblem`) and the paper's horizon fitness of ``mca tune``
(:class:`mca.HorizonProblem`). Optuna only proposes candidates and keeps the trials in a shared
storage — a journal file (``journal:PATH``, one machine or a shared file system) or a database
(``sqlite:///PATH``, ``postgresql://user:pass@host/db``); every worker process, on any machine,
that opens the same storage and study name joins the same study. Nothing else has to run.

Command line (``python -m mca.distributed --help``)::

    python -m mca.distributed tune --tune weights --scenario data/drives-v2/train \\
        --storage journal:results/w.journal --study weights --trials 200 --workers 2 \\
        --sampler tpe --seed 1 --out results/optuna-weights
    python -m mca.distributed report --storage journal:results/w.journal --study weights \\
        --out results/optuna-weights        # the result files from the storage, at any time

It writes the files ``mca tune`` writes — ``best.toml``, ``best.json``, ``runs.csv``,
``convergence.csv`` — and ``trials.csv`` (one row per trial).

**The budget.** ``--trials N`` is the study's budget: the trials numbered ``0 … N−1`` (a
retried trial counts as the trial it retries). A worker handed a number past the budget marks it
pruned without evaluating it and stops, so the workers stop together however many there are.
Running the same command again resumes the study: the trials already in the storage are kept.

**Reproducibility.** With ``--sampler sobol`` trial ``k`` evaluates the ``k``-th point of a
scrambled Sobol sequence of the seed, whichever worker runs it, so the best configuration is the
same with 1 or K workers. Optuna's adaptive samplers (``tpe``, ``nsga2``, ``random``) propose each
point from the trials finished so far, which depends on the workers' timing: their results are
reproducible with one worker only (Optuna's documentation says the same of its seeds).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import multiprocessing
import os
import pathlib
import socket
import sys
import threading
import time
import warnings

from . import _mca

RESULT_FILES = ("best.toml", "best.json", "runs.csv", "convergence.csv", "trials.csv")
SAMPLERS = ("tpe", "sobol", "random", "nsga2")
TARGETS = (
    "weights",
    "predictor",
    "tilt",
    "pitch-target",
    "excess",
    "transient",
    "horizons",
    "prior",
    "washout",
    "paper-horizons",
)


def _optuna():
    try:
        import optuna
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise _mca.McaError(
            "distributed tuning needs Optuna: pip install 'optuna>=4' scipy "
            "(or pip install './crates/py[tune]')"
        ) from e
    return optuna


# --- the problem ----------------------------------------------------------------------------


def _drives(specs, dt, max_samples, max_gap):
    out = []
    for spec in specs:
        if spec == "builtin":
            out.append(_mca.Recording.builtin("builtin", dt))
        elif spec == "builtin-lap":
            out.append(_mca.Recording.builtin("builtin-lap", dt))
        else:
            p = pathlib.Path(spec)
            files = sorted(p.glob("*.csv")) if p.is_dir() else [p]
            if not files:
                raise _mca.McaError(f"--scenario {spec}: no CSV recording")
            out.extend(
                _mca.Recording.from_csv(f, dt=dt, max_samples=max_samples, max_gap=max_gap)
                for f in files
            )
    names = [d.name for d in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise _mca.McaError(f"two drives are named {dup[0]!r}; rename one")
    return out


class Problem:
    """The problem a worker evaluates, built from the study's settings (`spec`): its search
    variables as Optuna distributions and the evaluation of one point."""

    def __init__(self, spec):
        self.spec = spec
        config = None
        if spec.get("config"):
            config = _mca.Config.from_toml(pathlib.Path(spec["config"]).read_text())
        drives = _drives(spec["scenario"], spec["dt"], spec["max_samples"], spec["max_gap"])
        self.drive_names = [d.name for d in drives]
        self.horizons = spec["tune"] == ["paper-horizons"]
        if self.horizons:
            if len(drives) != 1:
                raise _mca.McaError("--tune paper-horizons tunes on one drive (--scenario FILE)")
            self.inner = _mca.HorizonProblem(drives[0], config)
            (np_lo, np_hi), (nc_lo, nc_hi) = self.inner.bounds
            self.names = ["np", "nc"]
            self.bounds = [(np_lo, np_hi), (nc_lo, nc_hi)]
            self.scales = ["integer", "integer"]
        else:
            washout = None
            if "washout" in spec["tune"]:
                washout = (
                    pathlib.Path(spec["washout_config"]).read_text()
                    if spec.get("washout_config")
                    else ""
                )
            self.inner = _mca.FidelityProblem(
                drives,
                config=None if washout is not None else config,
                washout=washout,
                targets=spec["tune"],
                channel=spec.get("channel"),
                lambda_above=spec["lambda_above"],
                objective=spec["objective"],
            )
            self.names = self.inner.names
            self.bounds = self.inner.bounds
            self.scales = self.inner.scales

    def suggest(self, trial):
        """The point of `trial` in the search space (Optuna's define-by-run suggestions)."""
        x = []
        for name, (lo, hi), scale in zip(self.names, self.bounds, self.scales):
            if self.horizons and name == "nc":
                # Nc ≤ Np: the range of Nc depends on the Np drawn.
                x.append(trial.suggest_int(name, int(lo), int(min(hi, x[0]))))
            elif scale == "integer":
                x.append(trial.suggest_int(name, int(lo), int(hi)))
            else:
                x.append(trial.suggest_float(name, lo, hi))
        return x

    def evaluate(self, x):
        """`(fitness, e_f, e_w, rejected)` of a point (`inf` fitness when rejected)."""
        if self.horizons:
            a = self.inner.assess(int(x[0]), int(x[1]))
            if "Accepted" in a:
                b = a["Accepted"]
                return b["fitness"], math.nan, math.nan, None
            return math.inf, math.nan, math.nan, json.dumps(a["Rejected"]["rejection"])
        s = self.inner.score(list(x))
        return s["fitness"], s["e_f"], s["e_w"], s["rejected"]

    def values(self, x):
        if self.horizons:
            return dict(zip(self.names, x))
        return dict(self.inner.values(list(x)))

    def toml(self, x):
        if self.horizons:
            return self.inner.candidate_toml(int(x[0]), int(x[1]))
        return self.inner.candidate_toml(list(x))


# --- Optuna ---------------------------------------------------------------------------------


def origin(trial):
    """The trial number of the budget a trial stands for: its own, or the one it took over
    (a trial of the budget whose run failed or was lost, see `_claim`)."""
    o = trial.user_attrs.get("origin")
    return trial.number if o is None else int(o)


def _claim(trial, budget):
    """The budget's trial number `trial` evaluates, or `None` when the budget is done or taken.

    A trial numbered inside the budget stands for itself. One numbered past it takes over the
    lowest number of the budget that no trial holds (none complete, running or waiting with it):
    the trial of a worker that failed, was interrupted or died (its number is failed by Optuna,
    by the RDB storage's heartbeat, or by `--resume`). Two workers may take over one number at
    once; the point is the same (`sobol`) and the first completed counts."""
    if trial.number < budget:
        return trial.number
    optuna = _optuna()
    live = (
        optuna.trial.TrialState.COMPLETE,
        optuna.trial.TrialState.RUNNING,
        optuna.trial.TrialState.WAITING,
    )
    taken = {
        origin(t)
        for t in trial.study.get_trials(deepcopy=False)
        if t.number != trial.number and t.state in live
    }
    owed = [m for m in range(budget) if m not in taken]
    if not owed:
        return None
    trial.set_user_attr("origin", owed[0])
    return owed[0]


def _sobol_sampler(names, seed):
    optuna = _optuna()
    from scipy.stats import qmc

    class SobolSampler(optuna.samplers.BaseSampler):
        """Trial `k` (or the trial it retries) gets the `k`-th point of the scrambled Sobol
        sequence of `seed` in the unit cube of the variables, scaled to each distribution: a
        function of the trial number only, so any number of workers evaluates the same points."""

        def __init__(self):
            self._cache = {}

        def infer_relative_search_space(self, study, trial):
            return {}

        def sample_relative(self, study, trial, search_space):
            return {}

        def _point(self, k):
            if k not in self._cache:
                s = qmc.Sobol(d=len(names), scramble=True, seed=seed)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    if k:
                        s.fast_forward(k)
                    self._cache[k] = s.random(1)[0]
            return self._cache[k]

        def sample_independent(self, study, trial, param_name, param_distribution):
            u = float(self._point(origin(trial))[names.index(param_name)])
            d = param_distribution
            if isinstance(d, optuna.distributions.IntDistribution):
                return min(d.high, d.low + int(u * (d.high - d.low + 1)))
            return d.low + u * (d.high - d.low)

    return SobolSampler()


def _sampler(spec, names, worker):
    optuna = _optuna()
    name, seed = spec["sampler"], spec["seed"]
    if name == "sobol":
        return _sobol_sampler(names, seed)
    # Each worker of an adaptive sampler gets its own stream: with one seed the workers would
    # propose the same start-up points.
    s = None if seed is None else seed + 7919 * worker
    if name == "tpe":
        return optuna.samplers.TPESampler(seed=s, constant_liar=True)
    if name == "random":
        return optuna.samplers.RandomSampler(seed=s)
    if name == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=s, population_size=spec["population"])
    raise _mca.McaError(f"--sampler {name}: the samplers are {', '.join(SAMPLERS)}")


def open_storage(url):
    """A journal file (`journal:PATH`) or an RDB URL (`sqlite:///…`, `postgresql://…`,
    `mysql://…`); the RDB storage with heartbeats, so the trial of a dead worker is failed and
    its number taken over by a live worker (`_claim`)."""
    optuna = _optuna()
    if url.startswith("journal:"):
        path = url[len("journal:") :]
        pathlib.Path(path).parent.mkdir(parents=True, exist_ok=True)
        return optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(path))
    return optuna.storages.RDBStorage(url, heartbeat_interval=30, grace_period=120)


SPEC_KEYS = (
    "tune",
    "scenario",
    "config",
    "washout_config",
    "channel",
    "dt",
    "max_samples",
    "max_gap",
    "lambda_above",
    "objective",
    "sampler",
    "seed",
    "population",
    "trials",
)


def _spec_digest(spec):
    """The study's settings with the contents of the files named (what must match to join)."""
    d = {k: spec.get(k) for k in SPEC_KEYS}
    for k in ("config", "washout_config"):
        if d[k]:
            d[k + "_text"] = pathlib.Path(d[k]).read_text()
    return d


def open_study(spec, worker=0, create=True):
    """Create the study (first worker) or join it; refuse a study of other settings."""
    optuna = _optuna()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = open_storage(spec["storage"])
    problem_names = spec["names"]
    directions = ["minimize", "minimize"] if spec["sampler"] == "nsga2" else ["minimize"]
    digest = _spec_digest(spec)
    if create:
        study = optuna.create_study(
            storage=storage,
            study_name=spec["study"],
            sampler=_sampler(spec, problem_names, worker),
            directions=directions,
            load_if_exists=True,
        )
    else:
        study = optuna.load_study(
            study_name=spec["study"],
            storage=storage,
            sampler=_sampler(spec, problem_names, worker),
        )
    held = study.user_attrs.get("mca")
    if held is None:
        study.set_user_attr("mca", digest)
    elif held != digest:
        diff = sorted(k for k in set(held) | set(digest) if held.get(k) != digest.get(k))
        raise _mca.McaError(
            f"study {spec['study']!r} in {redact(spec['storage'])} was made with other settings "
            f"({', '.join(diff)} differ): use another --study name, or the same settings"
        )
    return study


def redact(url):
    """A storage URL without its password."""
    if "://" in url and "@" in url:
        scheme, rest = url.split("://", 1)
        cred, host = rest.rsplit("@", 1)
        user = cred.split(":", 1)[0]
        return f"{scheme}://{user}:***@{host}"
    return url


def _in_budget(trials, budget):
    """The completed trials of the budget, one per trial number (the first completed)."""
    optuna = _optuna()
    seen = {}
    for t in trials:
        if t.state != optuna.trial.TrialState.COMPLETE:
            continue
        o = origin(t)
        if o < budget and o not in seen:
            seen[o] = t
    return [seen[k] for k in sorted(seen)]


def recover_stale(study):
    """Journal storage (no heartbeats): fail the trials a killed run left running, so that the
    workers take their numbers over (`_claim`). Only when no other worker is running."""
    optuna = _optuna()
    n = 0
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study._storage.set_trial_state_values(t._trial_id, state=optuna.trial.TrialState.FAIL)
        n += 1
    return n


def work(spec, worker=0, ready=None):
    """One worker: evaluate trials of the study until its budget is done. Returns the number of
    trials this worker evaluated. `ready` (a barrier of the local workers, or None): wait there
    once the drives are read and the study is open, so that local workers start evaluating
    together instead of the first one started taking a small budget alone."""
    optuna = _optuna()
    problem = Problem(spec)
    study = open_study(spec, worker)
    if ready is not None:
        try:
            ready.wait(timeout=120)
        except threading.BrokenBarrierError:
            pass  # another worker failed or is slow: go on alone (its error is reported)
    budget = spec["trials"]
    nsga = spec["sampler"] == "nsga2"
    me = f"{socket.gethostname()}:{os.getpid()}"
    done = [0]

    def objective(trial):
        if _claim(trial, budget) is None:
            trial.set_user_attr("beyond_budget", True)
            trial.study.stop()
            raise optuna.TrialPruned()
        x = problem.suggest(trial)
        t0 = time.perf_counter()
        fitness, e_f, e_w, rejected = problem.evaluate(x)
        trial.set_user_attr("worker", me)
        trial.set_user_attr("seconds", time.perf_counter() - t0)
        trial.set_user_attr("x", list(x))
        trial.set_user_attr("e_f", None if math.isnan(e_f) else e_f)
        trial.set_user_attr("e_w", None if math.isnan(e_w) else e_w)
        trial.set_user_attr("rejected", rejected)
        done[0] += 1
        if nsga:
            return (e_f, e_w)
        return fitness

    def stop_when_done(study, _trial):
        if len(_in_budget(study.get_trials(deepcopy=False), budget)) >= budget:
            study.stop()

    if len(_in_budget(study.get_trials(deepcopy=False), budget)) < budget:
        study.optimize(objective, callbacks=[stop_when_done], gc_after_trial=False)
    return done[0]


def _worker_main(spec, worker, queue, ready):
    try:
        queue.put((worker, work(spec, worker, ready), None))
    except BaseException as e:  # reported by the parent
        queue.put((worker, 0, f"{type(e).__name__}: {e}"))


def run_workers(spec, workers):
    """Run `workers` local worker processes on the study (1: in this process). Returns the
    trials evaluated per worker."""
    if workers == 1:
        return [work(spec, 0)]
    ctx = multiprocessing.get_context("spawn")
    queue = ctx.Queue()
    # Create the study before the workers race to.
    open_study(spec, 0)
    ready = ctx.Barrier(workers)
    procs = [
        ctx.Process(target=_worker_main, args=(spec, w, queue, ready)) for w in range(workers)
    ]
    for p in procs:
        p.start()
    out = {}
    errors = []
    try:
        for _ in procs:
            w, n, e = queue.get()
            out[w] = n
            if e:
                errors.append(f"worker {w}: {e}")
    finally:
        for p in procs:
            p.join(timeout=5)
            if p.is_alive():
                p.terminate()
    if errors:
        raise _mca.McaError("; ".join(errors))
    return [out[w] for w in range(workers)]


# --- the result files -----------------------------------------------------------------------


def _fmt(v):
    return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else repr(v)


def results(spec, problem=None):
    """The result files' contents (name → text) from the study in the storage."""
    optuna = _optuna()
    study = open_study(spec, create=False)
    problem = problem or Problem(spec)
    budget = spec["trials"]
    nsga = spec["sampler"] == "nsga2"
    trials = study.get_trials(deepcopy=False)
    done = _in_budget(trials, budget)
    complete = len(done) >= budget

    def fit(t):
        if nsga:
            v = t.values
            return v[0] + v[1] if all(math.isfinite(a) for a in v) else math.inf
        return t.value

    accepted = [t for t in done if t.user_attrs.get("rejected") is None and math.isfinite(fit(t))]
    front = []
    if nsga:
        pts = [(t.values[0], t.values[1], t) for t in accepted]
        front = [
            p
            for p in pts
            if not any(q[0] <= p[0] and q[1] <= p[1] and (q[0], q[1]) != (p[0], p[1]) for q in pts)
        ]
        front.sort(key=lambda p: (p[0], p[1], origin(p[2])))
    best = min(accepted, key=lambda t: (fit(t), origin(t)), default=None)
    files = {}
    label = f"optuna-{spec['sampler']}"

    # trials.csv
    b = io.StringIO()
    w = csv.writer(b, lineterminator="\n")
    w.writerow(
        ["number", "trial", "state", "worker", "seconds", "fitness", "e_f", "e_w", "rejected"]
        + problem.names
    )
    for t in sorted(trials, key=lambda t: t.number):
        x = t.user_attrs.get("x") or []
        vals = problem.values(x) if x else {}
        w.writerow(
            [
                origin(t),
                t.number,
                t.state.name.lower() + (" (beyond budget)" if t.user_attrs.get("beyond_budget") else ""),
                t.user_attrs.get("worker", ""),
                _fmt(t.user_attrs.get("seconds")),
                _fmt(fit(t)) if t.state == optuna.trial.TrialState.COMPLETE else "",
                _fmt(t.user_attrs.get("e_f")),
                _fmt(t.user_attrs.get("e_w")),
                t.user_attrs.get("rejected") or "",
            ]
            + [_fmt(vals.get(n)) for n in problem.names]
        )
    files["trials.csv"] = b.getvalue()

    # runs.csv: the study is one run.
    b = io.StringIO()
    w = csv.writer(b, lineterminator="\n")
    w.writerow(
        "algo,run,seed,fitness,e_f,e_w,front_size,evaluations,cache_hits,rejections,iterations,"
        "seconds,status,reason".split(",")
        + problem.names
    )
    seconds = sum(t.user_attrs.get("seconds", 0.0) for t in done)
    rejections = len(done) - len(accepted)
    if best is not None:
        bx = best.user_attrs["x"]
        vals = problem.values(bx)
        w.writerow(
            [
                label,
                0,
                _fmt(spec["seed"]),
                _fmt(fit(best)),
                _fmt(best.user_attrs.get("e_f")),
                _fmt(best.user_attrs.get("e_w")),
                len(front) if nsga else "",
                len(done),
                0,
                rejections,
                len(done),
                f"{seconds:.3f}",
                "ok" if complete else "incomplete",
                "" if complete else f"{len(done)} of {budget} trials done",
            ]
            + [_fmt(vals[n]) for n in problem.names]
        )
    files["runs.csv"] = b.getvalue()

    # convergence.csv: best so far and mean of the accepted values, in trial-number order.
    b = io.StringIO()
    b.write("algo,run,iteration,best,mean\n")
    best_so_far, total, count = math.inf, 0.0, 0
    for t in done:
        f = fit(t)
        if math.isfinite(f):
            best_so_far = min(best_so_far, f)
            total += f
            count += 1
        b.write(
            f"{label},0,{origin(t)},{_fmt(best_so_far)},{_fmt(total / count if count else None)}\n"
        )
    files["convergence.csv"] = b.getvalue()

    summary = {
        "complete": complete,
        "command": "python -m mca.distributed tune",
        "engine": f"optuna {optuna.__version__}",
        "storage": redact(spec["storage"]),
        "study": spec["study"],
        "sampler": spec["sampler"],
        "seed": spec["seed"],
        "tune": spec["tune"],
        "trials_requested": budget,
        "trials_completed": len(done),
        "trials_in_storage": len(trials),
        "rejections": rejections,
        "params": [
            {"name": n, "lo": lo, "hi": hi, "scale": s}
            for n, (lo, hi), s in zip(problem.names, problem.bounds, problem.scales)
        ],
        "drives": problem.drive_names,
        "workers": sorted({t.user_attrs["worker"] for t in done if "worker" in t.user_attrs}),
        "evaluation_seconds": seconds,
        "best": None,
    }
    if not problem.horizons:
        summary["baseline"] = [
            {"drive": d, "washout_rmse_f_hat": f, "washout_rmse_w_hat": ww}
            for d, (f, ww) in zip(problem.drive_names, problem.inner.baseline)
        ]
    if best is not None:
        bx = best.user_attrs["x"]
        summary["best"] = {
            "trial": origin(best),
            "x": bx,
            "values": problem.values(bx),
            "fitness": fit(best),
            "e_f": best.user_attrs.get("e_f"),
            "e_w": best.user_attrs.get("e_w"),
            "toml": "best.toml",
        }
        files["best.toml"] = problem.toml(bx)
    if nsga:
        summary["pareto"] = [
            {"trial": origin(t), "e_f": a, "e_w": c, "values": problem.values(t.user_attrs["x"])}
            for a, c, t in front
        ]
    files["best.json"] = json.dumps(summary, indent=2, allow_nan=False, default=str) + "\n"
    return files, complete


def write_results(out, files, force):
    """Write the result files atomically; refuse to overwrite files this command did not
    write (unless `force`)."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    marker = out / ".mca-distributed"
    present = [n for n in RESULT_FILES if (out / n).exists()]
    if present and not marker.exists() and not force:
        raise _mca.McaError(
            f"{out} holds {', '.join(present)}, not written by python -m mca.distributed: "
            "choose another --out or pass --force"
        )
    marker.write_text("result files of python -m mca.distributed; rewritten by it\n")
    for name, text in files.items():
        tmp = out / f".{name}.tmp-{os.getpid()}"
        tmp.write_text(text)
        os.replace(tmp, out / name)


# --- command line ---------------------------------------------------------------------------


def _parser():
    p = argparse.ArgumentParser(prog="python -m mca.distributed", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)

    def common(q):
        q.add_argument("--storage", required=True, help="journal:PATH or an RDB URL (sqlite:///F, postgresql://…)")
        q.add_argument("--study", required=True, help="the study's name in the storage")
        q.add_argument("--tune", default="weights", help=f"targets, comma-separated: {', '.join(TARGETS)}")
        q.add_argument("--scenario", action="append", help="builtin, a CSV file or a directory of them (repeatable)")
        q.add_argument("--config", help="the base MPC configuration (TOML)")
        q.add_argument("--washout-config", help="the base washout (TOML; --tune washout)")
        q.add_argument("--channel", choices=["longitudinal", "lateral", "vertical", "yaw"])
        q.add_argument("--dt", type=float, default=0.01)
        q.add_argument("--max-samples", type=int, default=1_000_000)
        q.add_argument("--max-gap", type=float, default=1.0)
        q.add_argument("--lambda-above", type=float, default=10.0)
        q.add_argument("--objective", choices=["sum", "worst", "worst-mean"], default="sum")
        q.add_argument("--sampler", choices=SAMPLERS, default="tpe")
        q.add_argument("--seed", type=int, default=1)
        q.add_argument("--population", type=int, default=20, help="NSGA-II population")
        q.add_argument("--trials", type=int, required=True, help="the study's budget of trials")
        q.add_argument("--out", help="write the result files here")
        q.add_argument("--force", action="store_true", help="overwrite result files in --out")

    t = sub.add_parser("tune", help="run workers on the study (create it or join it)")
    common(t)
    t.add_argument("--workers", type=int, default=1, help="local worker processes (default 1)")
    t.add_argument(
        "--resume",
        action="store_true",
        help="journal storage: run again the trials a killed run left running (no other worker may run)",
    )
    r = sub.add_parser("report", help="write the result files from the storage")
    common(r)
    return p


def spec_of(args):
    tune = [s.strip() for s in args.tune.split(",") if s.strip()]
    for s in tune:
        if s not in TARGETS:
            raise _mca.McaError(f"--tune {s}: the targets are {', '.join(TARGETS)}")
    if args.trials < 1:
        raise _mca.McaError("--trials must be ≥ 1")
    spec = {
        "storage": args.storage,
        "study": args.study,
        "tune": tune,
        "scenario": args.scenario or ["builtin"],
        "config": args.config,
        "washout_config": args.washout_config,
        "channel": args.channel,
        "dt": args.dt,
        "max_samples": args.max_samples,
        "max_gap": args.max_gap,
        "lambda_above": args.lambda_above,
        "objective": args.objective,
        "sampler": args.sampler,
        "seed": args.seed,
        "population": args.population,
        "trials": args.trials,
    }
    return spec


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        spec = spec_of(args)
        problem = Problem(spec)
        spec["names"] = list(problem.names)
        if args.command == "tune":
            if args.workers < 1:
                raise _mca.McaError("--workers must be ≥ 1")
            if args.resume:
                if not spec["storage"].startswith("journal:"):
                    raise _mca.McaError(
                        "--resume is for a journal storage; an RDB storage retries the trials of "
                        "dead workers by itself (heartbeats)"
                    )
                n = recover_stale(open_study(spec))
                print(f"resume: {n} trial(s) left running by a stopped run failed; their numbers are run again")
            start = time.perf_counter()
            per = run_workers(spec, args.workers)
            wall = time.perf_counter() - start
            print(
                f"{sum(per)} trial(s) evaluated by {args.workers} worker(s) "
                f"({', '.join(map(str, per))}) in {wall:.1f} s"
            )
        files, complete = results(spec, problem)
        best = json.loads(files["best.json"])
        b = best["best"]
        print(
            f"study {spec['study']}: {best['trials_completed']} of {spec['trials']} trials done"
            + (f"; best: trial {b['trial']}, J = {b['fitness']:.6g}" if b else "; no accepted trial")
        )
        if args.out:
            write_results(args.out, files, args.force)
            print(f"→ {args.out}/best.json" + (", best.toml" if b else ""))
        return 0 if complete else 2
    except _mca.McaError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            "interrupted: the trials done are in the storage; the same command continues the "
            "study",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":
    sys.exit(main())
