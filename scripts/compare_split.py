#!/usr/bin/env python3
"""Run `mca compare --channels all` on every drive of a split and tabulate who wins each criterion.

    python3 scripts/compare_split.py --mca target/release/mca --split data/drives-v2/validation \
        [--config six.toml] [--washout-config W.toml] [--longitudinal] --out DIR

With `--longitudinal` it runs `mca compare` instead (the longitudinal-only MPC,
`CueingConfig::default()` or the `--config` file, against the default washout or the
`--washout-config` file) on the drives' longitudinal columns, and only the longitudinal channel
is judged. With `--washout-config` it also reports, per drive, the issue's second criterion
against that (tuned) washout: the sum of the two RMSEs normalised by the default washout's,
`E_f/E_f,default + E_ω/E_ω,default`, for the MPC and for the given washout (lower wins).

Per drive and channel it reads compare6.json and prints, for the MPC against the washout:
f̂ RMSE, f̂ CC, ω̂ RMSE, ω̂ CC and the time above the rotation threshold, and whether the MPC
meets the issue's bar on that channel (lower RMSEs, no lower CC, no more time above the
threshold, zero violations). A channel counts as excited by a drive when the washout's scaled
reference of the sensation is not zero (its RMSE against a platform at rest would be > 0:
here, when either 6-DoF compare RMSE of the sensation is above 1e-9). Writes DIR/summary.json.
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

CH = ["longitudinal", "lateral", "vertical", "yaw"]


def mca_json(cmd, config, washout, path):
    """Run one mca command (with the optional configurations) and read its JSON report."""
    if config:
        cmd += ["--config", config]
    if washout:
        cmd += ["--washout-config", washout]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode not in (0, 4):
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")
    return json.loads(path.read_text())


def run(mca, drive, out, config, washout):
    cmd = [mca, "compare", "--channels", "all", "--scenario", str(drive), "--out", str(out), "--force"]
    return mca_json(cmd, config, washout, out / "compare6.json")


def run_longitudinal(mca, drives, out, config, washout):
    """One `mca compare` over all drives: per drive stem, the (MPC, washout) rows judged."""
    cmd = [mca, "compare", "--channels", "longitudinal", "--no-preview", "--allow-expensive",
           "--out", str(out), "--force"]
    for d in drives:
        cmd += ["--scenario", str(d)]
    j = mca_json(cmd, config, washout, out / "compare.json")
    labels = [row["label"] for row in j["rows"]]
    # The MPC judged: the --config row (the last MPC row that is not a built-in) or the default.
    mpc = next((l for l in reversed(labels) if l not in ("MPC default", "MPC paper") and
                not l.startswith("washout") and "preview" not in l), "MPC default") if config else "MPC default"
    wash = next((l for l in reversed(labels) if l.startswith("washout") and l != "washout default"),
                "washout default") if washout else "washout default"
    res = {}
    for d in j["drives"]:
        rows = {x["row"]: x for x in d["results"]}
        res[Path(d["file"]).stem if d.get("file") else d["name"]] = (
            rows[mpc], rows[wash], rows["washout default"])
    return res


def normalised_sum(x, default):
    """E_f/E_f,default + E_ω/E_ω,default (None when the default's error is zero)."""
    if min(default["rmse_f_hat"], default["rmse_w_hat"]) <= 1e-9:
        return None
    return x["rmse_f_hat"] / default["rmse_f_hat"] + x["rmse_w_hat"] / default["rmse_w_hat"]


def judge(m, w):
    """Per criterion: True if the MPC wins or ties, None if undefined."""
    def lower(a, b):
        return a <= b + 1e-12
    def cc(a, b):
        if a is None or b is None:
            return None
        return a >= b - 1e-12
    has_f = max(m["rmse_f_hat"], w["rmse_f_hat"]) > 1e-9
    has_w = max(m["rmse_w_hat"], w["rmse_w_hat"]) > 1e-9
    crit = {}
    if has_f:
        crit["f_rmse"] = lower(m["rmse_f_hat"], w["rmse_f_hat"])
        crit["f_cc"] = cc(m.get("cc_f_hat"), w.get("cc_f_hat"))
    if has_w:
        crit["w_rmse"] = lower(m["rmse_w_hat"], w["rmse_w_hat"])
        crit["w_cc"] = cc(m.get("cc_w_hat"), w.get("cc_w_hat"))
        crit["above"] = m["time_above_w_threshold"] <= w["time_above_w_threshold"] + 1e-12
    crit["safe"] = m["workspace_violations"] == 0 and m["infeasible_steps"] == 0
    return crit


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mca", default="target/release/mca")
    ap.add_argument("--split", required=True, nargs="+", help="directories or CSV files")
    ap.add_argument("--config")
    ap.add_argument("--washout-config")
    ap.add_argument("--longitudinal", action="store_true",
                    help="run `mca compare` (the longitudinal-only MPC) instead of `mca compare --channels all`")
    ap.add_argument("--out", required=True, type=Path)
    a = ap.parse_args()
    drives = []
    for s in a.split:
        p = Path(s)
        drives += sorted(p.glob("*.csv")) if p.is_dir() else [p]
    a.out.mkdir(parents=True, exist_ok=True)
    chans = ["longitudinal"] if a.longitudinal else CH
    rows, tally = [], {c: [0, 0] for c in chans}
    won = {c: {} for c in chans}
    sums = {}
    if a.longitudinal:
        lon = run_longitudinal(a.mca, drives, a.out, a.config, a.washout_config)
    for d in drives:
        if a.longitudinal:
            m, w, dw = lon[d.stem]
            j = {"channels": {"longitudinal": {"mpc": m, "washout": w}}}
            if a.washout_config:
                sums[d.stem] = (normalised_sum(m, dw), normalised_sum(w, dw))
        else:
            j = run(a.mca, d, a.out / d.stem, a.config, a.washout_config)
        for c in chans:
            m, w = j["channels"][c]["mpc"], j["channels"][c]["washout"]
            crit = judge(m, w)
            defined = {k: v for k, v in crit.items() if v is not None}
            ok = all(defined.values())
            if len(defined) > 1:  # the channel is excited (more than the safety criterion)
                tally[c][0] += ok
                tally[c][1] += 1
            for k, v in defined.items():
                won[c].setdefault(k, [0, 0])
                won[c][k][0] += v
                won[c][k][1] += 1
            rows.append({"drive": d.stem, "channel": c, "meets_bar": ok, "criteria": crit,
                         "mpc": {k: m[k] for k in ("rmse_f_hat", "cc_f_hat", "rmse_w_hat", "cc_w_hat", "time_above_w_threshold", "usage_x", "usage_theta")},
                         "washout": {k: w[k] for k in ("rmse_f_hat", "cc_f_hat", "rmse_w_hat", "cc_w_hat", "time_above_w_threshold", "usage_x", "usage_theta")}})
    print(f"{'drive':44s} " + " ".join(f"{c[:4]:>22s}" for c in chans))
    for d in drives:
        line = f"{d.stem:44s} "
        for c in chans:
            r = next(r for r in rows if r["drive"] == d.stem and r["channel"] == c)
            mark = "".join({True: "+", False: "-", None: "."}[r["criteria"].get(k)] for k in ("f_rmse", "f_cc", "w_rmse", "w_cc", "above", "safe") if k in r["criteria"])
            line += f"{('OK ' if r['meets_bar'] else '   ') + mark:>22s}"
        print(line)
    print("criteria order: f RMSE, f CC, w RMSE, w CC, time above, safe (+ MPC wins or ties)")
    for c in chans:
        print(f"{c:13s} meets the bar on {tally[c][0]}/{tally[c][1]} excited drives; criteria won: "
              + ", ".join(f"{k} {v[0]}/{v[1]}" for k, v in won[c].items()))
    wins = sum(1 for sm, sw in sums.values() if sm is not None and sw is not None and sm < sw)
    if sums:
        print(f"sum of RMSEs normalised by the default washout: the MPC's lower than the given "
              f"washout's on {wins}/{len(sums)} drives")
    (a.out / "summary.json").write_text(json.dumps(
        {"rows": rows, "tally": tally, "won": won,
         "normalised_sums": {k: {"mpc": v[0], "washout": v[1]} for k, v in sums.items()}}, indent=1))
    # summary.md: per channel and drive, the MPC's RMSEs over the washout's, the correlations and
    # the time above the rotation threshold (MPC / washout), and whether the bar is met.
    md = ["| drive | channel | f̂ RMSE ratio | f̂ CC | ω̂ RMSE ratio | ω̂ CC | above (s) | bar |",
          "|---|---|---:|---:|---:|---:|---:|---|"]
    def ratio(m, w, k):
        return f"{m[k] / w[k]:.3f}" if w[k] > 1e-9 else "—"
    def cc(m, w, k):
        return "—" if m[k] is None or w[k] is None else f"{m[k]:.3f} / {w[k]:.3f}"
    for r in rows:
        crit = {k: v for k, v in r["criteria"].items() if v is not None}
        if len(crit) <= 1:
            continue
        m, w = r["mpc"], r["washout"]
        md.append(f"| {r['drive']} | {r['channel']} | {ratio(m, w, 'rmse_f_hat')} | {cc(m, w, 'cc_f_hat')} | "
                  f"{ratio(m, w, 'rmse_w_hat')} | {cc(m, w, 'cc_w_hat')} | "
                  f"{m['time_above_w_threshold']:.2f} / {w['time_above_w_threshold']:.2f} | "
                  f"{'met' if r['meets_bar'] else 'not met: ' + ', '.join(k for k, v in crit.items() if not v)} |")
    md.append("")
    for c in chans:
        md.append(f"* {c}: the bar met on {tally[c][0]} of {tally[c][1]} drives that excite the channel")
    if sums:
        md += ["", "Sum of the RMSEs normalised by the default washout's (`E_f/E_f,default + "
               "E_ω/E_ω,default`), the MPC against the given washout:", "",
               "| drive | MPC | washout | lower |", "|---|---:|---:|---|"]
        for k, (sm, sw) in sums.items():
            if sm is None or sw is None:
                continue
            md.append(f"| {k} | {sm:.3f} | {sw:.3f} | {'MPC' if sm < sw else 'washout'} |")
        md += ["", f"* the MPC's sum is lower on {wins} of {len(sums)} drives"]
    (a.out / "summary.md").write_text("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
