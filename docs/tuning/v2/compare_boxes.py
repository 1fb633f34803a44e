"""Per drive and channel: the 6-DoF MPC of one run of scripts/compare_split.py against another's (their
compare6.json), and the legs' stroke use (leg range over the 0.40 m midsize stroke). usage: compare_boxes.py NEW_DIR OLD_DIR"""
import json, math, sys
from pathlib import Path
new, old = Path(sys.argv[1]), Path(sys.argv[2])
CH = ["longitudinal", "lateral", "vertical", "yaw"]
STROKE = 0.40
rows, logs = [], {c: {"f": [], "w": []} for c in CH}
print("| drive | channel | f̂ RMSE new / old (ratio) | f̂ CC new / old | ω̂ RMSE new / old (ratio) | ω̂ CC new / old |")
print("|---|---|---|---|---|---|")
legs = []
for d in sorted(p for p in new.iterdir() if p.is_dir()):
    jn = json.loads((d / "compare6.json").read_text())
    jo = json.loads((old / d.name / "compare6.json").read_text())
    for c in CH:
        n, o = jn["channels"][c]["mpc"], jo["channels"][c]["mpc"]
        w = jo["channels"][c]["washout"]
        cells = []
        for k, key in (("f", "rmse_f_hat"), ("w", "rmse_w_hat")):
            if w[key] <= 1e-9 and jn["channels"][c]["washout"][key] <= 1e-9:
                cells.append(None); continue
            r = n[key] / o[key] if o[key] > 0 else float("nan")
            logs[c][k].append(math.log(r))
            cells.append(f"{n[key]:.4f} / {o[key]:.4f} ({r:.3f})")
        fcc = f"{n['cc_f_hat']:.3f} / {o['cc_f_hat']:.3f}" if cells[0] else "—"
        wcc = f"{n['cc_w_hat']:.3f} / {o['cc_w_hat']:.3f}" if cells[1] else "—"
        print(f"| {d.name} | {c} | {cells[0] or '—'} | {fcc} | {cells[1] or '—'} | {wcc} |")
    ln, lo_ = jn["pose"]["mpc"]["leg_range_m"], jo["pose"]["mpc"]["leg_range_m"]
    wn = jn["pose"]["washout"]["leg_range_m"]
    viol = (jn["pose"]["mpc"]["leg_violations"], jn["pose"]["mpc"]["cartesian_violations"])
    legs.append((d.name, ln, lo_, wn, viol))
print()
print("| channel | geometric mean ratio new/old f̂ RMSE (drives lower) | ω̂ RMSE (drives lower) |")
print("|---|---|---|")
for c in CH:
    def g(v):
        if not v: return "—"
        return f"×{math.exp(sum(v)/len(v)):.3f} ({sum(x < -1e-12 for x in v)} of {len(v)})"
    print(f"| {c} | {g(logs[c]['f'])} | {g(logs[c]['w'])} |")
print()
print("| drive | MPC legs new (stroke use) | MPC legs old (stroke use) | washout legs new box | MPC leg / Cartesian violations new |")
print("|---|---|---|---|---|")
for name, ln, lo_, wn, viol in legs:
    u = lambda r: f"{r[0]:.3f}–{r[1]:.3f} m ({(r[1]-r[0])/STROKE*100:.0f} %)"
    print(f"| {name} | {u(ln)} | {u(lo_)} | {u(wn)} | {viol[0]} / {viol[1]} |")
