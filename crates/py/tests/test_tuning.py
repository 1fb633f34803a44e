"""`mca.compare`, `mca.omct`, `mca.FidelityProblem` and `mca.HorizonProblem` against the `mca`
command: the same metrics, Bode points, scores and fitness (to 1e-12) as `mca compare`,
`mca omct` and `mca tune` write; bad input raises `McaError` naming what."""

import csv
import json

import pytest

import mca
from test_simulate import ROOT, mca_bin  # noqa: F401  (the same binary lookup)

import subprocess


def cli(tmp_path, *args, ok=(0,)):
    out = tmp_path / "out"
    r = subprocess.run([mca_bin(), *args, "--out", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode in ok, r.stderr
    return out


def close(a, b):
    return a == pytest.approx(b, rel=1e-12, abs=1e-12)


BUILTIN = mca.Recording.builtin("builtin")
CRITERIA = ("rmse_f_hat", "rmse_w_hat", "cc_f_hat", "cc_w_hat", "time_above_w_threshold",
            "usage_x", "usage_theta", "workspace_violations", "envelope_steps")


def test_compare_matches_mca_compare(tmp_path):
    out = cli(tmp_path, "compare", "--scenario", "builtin", "--no-preview")
    ref = json.loads((out / "compare.json").read_text())
    py = mca.compare(BUILTIN)
    assert [r["label"] for r in py["rows"]] == [r["label"] for r in ref["rows"]]
    mine = {r["row"]: r["metrics"] for r in py["drives"][0]["results"]}
    for cell in ref["drives"][0]["results"]:
        for k in CRITERIA:
            assert close(mine[cell["row"]][k], cell["metrics"][k]), (cell["row"], k)
    # The MPC-against-washout counts over all drives.
    theirs = {(p["mpc"], p["washout"]): p for p in ref["pairs"] if p["drives_group"] == "all"}
    for p in py["pairs"]:
        q = theirs[(p["mpc"], p["washout"])]
        for k in ("drives", "lower_rmse_f", "lower_rmse_w", "cc_f_not_lower", "cc_w_not_lower",
                  "time_above_not_more", "mpc_safe"):
            assert p[k] == q[k], (p["mpc"], k)
    wins = {w["row"]: w for w in ref["wins"]}
    for w in py["wins"]:
        assert w["lowest_rmse_f"] == wins[w["row"]]["all_rmse_f"]
        assert w["lowest_rmse_w"] == wins[w["row"]]["all_rmse_w"]


def test_omct_matches_mca_omct(tmp_path):
    out = cli(tmp_path, "omct", "--algorithm", "washout", "--channels", "longitudinal,lateral",
              "--frequencies", "0.5,2")
    with open(out / "omct.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    rep = mca.omct(algorithm="washout", channels=["longitudinal", "lateral"], frequencies=[0.5, 2.0])
    points = {(p["test"], p["frequency"]): p for p in rep["points"]}
    assert len(points) == len(rows) > 0
    for r in rows:
        p = points[(r["test"], float(r["frequency_rad_s"]))]
        assert close(p["gain"], float(r["gain"])), r["test"]
        assert close(p["re"], float(r["re"])) and close(p["im"], float(r["im"])), r["test"]


def test_fidelity_problem_matches_mca_tune(tmp_path):
    out = cli(tmp_path, "tune", "--tune", "predictor", "--algo", "ga", "--pop", "4", "--iters", "1",
              "--scenario", "builtin")
    best = json.loads((out / "best.json").read_text())["best"]
    p = mca.FidelityProblem([BUILTIN], targets=["predictor"])
    assert p.names == [q["name"] for q in json.loads((out / "best.json").read_text())["params"]]
    s = p.score(best["x"])
    assert s["accepted"]
    for k in ("fitness", "e_f", "e_w"):
        assert close(s[k], best["score"][k]), k
    assert p.candidate_toml(best["x"]) == (out / "best.toml").read_text()
    assert dict(p.values(best["x"])) == pytest.approx(best["values"], rel=1e-12)


def test_horizon_problem_matches_mca_tune(tmp_path):
    out = cli(tmp_path, "tune", "--algo", "ga", "--pop", "4", "--iters", "1", "--np-max", "300",
              "--nc-max", "30")
    b = json.loads((out / "best.json").read_text())["best"]
    np_, nc, fit = b["np"], b["nc"], b["fitness"]
    h = mca.HorizonProblem(BUILTIN, settings={"np_range": [5, 300], "nc_range": [2, 30]})
    assert close(h.fitness(np_, nc), fit)
    a = h.assess(np_, nc)
    assert close(a["Accepted"]["fitness"], fit)


def test_bad_input_names_what():
    with pytest.raises(mca.McaError, match="scale"):
        mca.FidelityProblem([BUILTIN], params=[("weights.f_hat", 0.1, 10.0, "cubic")])
    with pytest.raises(mca.McaError, match="no-such-field|unknown|field"):
        mca.FidelityProblem([BUILTIN], params=[("weights.no_such", 0.1, 10.0)])
    p = mca.FidelityProblem([BUILTIN], params=[("weights.f_hat", 0.1, 10.0, "log")])
    with pytest.raises(mca.McaError, match="1 values"):
        p.score([0.0, 1.0])
    with pytest.raises(mca.McaError, match="targets"):
        mca.FidelityProblem([BUILTIN], targets=["everything"])
    with pytest.raises(mca.McaError, match="channel"):
        mca.omct(channels=["sideways"])
    with pytest.raises(mca.McaError, match="settings"):
        mca.HorizonProblem(BUILTIN, settings={"np_rnage": [5, 10]})
    with pytest.raises(mca.McaError, match="Nc|nc"):
        mca.HorizonProblem(BUILTIN).assess(10, 20)
