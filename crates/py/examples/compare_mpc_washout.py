# %% [markdown]
# # The MPC against the classical washout on a drive
#
# A notebook-style script (cells marked `# %%`: it opens as a notebook in Jupyter with jupytext,
# in VS Code or in Spyder, and runs as a plain script — `crates/py/tests/test_examples.py` runs it).
# It runs the default MPC and the default washout on one drive through the same closed loop
# (`mca simulate`'s), prints who wins on each criterion and plots what the rider feels.
#
#     python crates/py/examples/compare_mpc_washout.py [DRIVE.csv] [--out DIR]

# %%
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only; remove this line in a notebook to see the figure inline
import matplotlib.pyplot as plt

import mca

parser = argparse.ArgumentParser(description="the MPC against the washout on one drive")
parser.add_argument("drive", nargs="?", help="a CSV recording (default: the built-in 35 s drive)")
parser.add_argument("--out", default=".", help="directory for compare_mpc_washout.png")
args, _ = parser.parse_known_args()

# %% [markdown]
# ## The drive and the two runs

# %%
rec = mca.Recording.from_csv(args.drive) if args.drive else mca.Recording.builtin("builtin")
result = mca.compare(rec, configs={"MPC default": mca.Config.preset("default")})
runs = {
    "MPC default": mca.simulate(rec),
    "washout default": mca.simulate(rec, algorithm="washout"),
}
print(f"drive {rec.name}: {len(rec)} samples at {rec.dt} s")

# %% [markdown]
# ## Who wins
# Lower RMSE and higher correlation (CC) of the sensed specific force f̂ and pitch rate ω̂
# against the scaled vehicle's are better.

# %%
criteria = [
    ("rmse_f_hat", "f̂ RMSE (m/s²)", min),
    ("cc_f_hat", "f̂ CC", max),
    ("rmse_w_hat", "ω̂ RMSE (rad/s)", min),
    ("cc_w_hat", "ω̂ CC", max),
]
metrics = {r["row"]: r["metrics"] for r in result["drives"][0]["results"]}
print(f"{'criterion':<16}" + "".join(f"{name:>18}" for name in metrics) + "   better")
for key, label, best in criteria:
    values = {name: m[key] for name, m in metrics.items()}
    winner = best(values, key=lambda n: values[n] if values[n] is not None else float("nan"))
    print(f"{label:<16}" + "".join(f"{v:>18.4f}" for v in values.values()) + f"   {winner}")
pair = result["pairs"][0]
print(
    f"{pair['mpc']} against {pair['washout']}: lower f̂ RMSE {pair['lower_rmse_f']}/{pair['drives']}, "
    f"lower ω̂ RMSE {pair['lower_rmse_w']}/{pair['drives']}, safe by itself {pair['mpc_safe']}/{pair['drives']}"
)

# %% [markdown]
# ## What the rider feels, and what the platform does

# %%
fig, ax = plt.subplots(3, 1, figsize=(10, 8), sharex=True, constrained_layout=True)
t = runs["MPC default"]["trajectory"]["t"]
ref = runs["MPC default"]["trajectory"]
ax[0].plot(t, ref["f_hat_ref"], color="black", lw=1.2, label="scaled vehicle")
ax[1].plot(t, ref["w_hat_ref"], color="black", lw=1.2, label="scaled vehicle")
styles = {"MPC default": ("tab:blue", "-"), "washout default": ("tab:orange", "--")}
for name, run in runs.items():
    tr = run["trajectory"]
    color, ls = styles[name]
    ax[0].plot(t, tr["f_hat"], color=color, ls=ls, lw=1, label=name)
    ax[1].plot(t, tr["w_hat"], color=color, ls=ls, lw=1, label=name)
    ax[2].plot(t, tr["x"], color=color, ls=ls, lw=1, label=name)
peak = max(abs(v) for run in runs.values() for v in run["trajectory"]["x"])
# The surge limit of the platform, read from the configuration (translation_max, drawn as ±x_max).
x_max = next(
    float(line.split("=")[1])
    for line in mca.Config.preset("default").to_toml().splitlines()
    if line.replace(" ", "").startswith("translation_max=")
)
for sign in (1, -1):
    ax[2].axhline(sign * x_max, color="gray", lw=0.8, ls=":", label="±x_max" if sign > 0 else None)
ax[0].set_ylabel("sensed f̂ (m/s²)")
ax[1].set_ylabel("sensed ω̂ (rad/s)")
ax[2].set_ylabel("surge x (m)")
ax[2].set_xlabel("t (s)")
for a in ax:
    a.grid(alpha=0.3)
    # Legends outside the axes: they never cover the curves.
    a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
fig.suptitle(f"{rec.name}: the default MPC and the default washout")
out = pathlib.Path(args.out) / "compare_mpc_washout.png"
fig.savefig(out, dpi=110)
print(f"→ {out} (peak |x| {peak:.3f} m of x_max = {x_max} m)")
