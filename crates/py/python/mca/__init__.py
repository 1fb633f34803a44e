"""Model-predictive motion cueing from Python: the bindings of the `mca` Rust workspace.

Every run goes through the same library code as the `mca` command, so a run here gives the
same trajectory and metrics as `mca simulate` (a longitudinal configuration) or
`mca simulate --channels all` (a 6-DoF one) on the same recording and configuration::

    import mca
    rec = mca.Recording.builtin("builtin")             # or Recording.from_csv("drive.csv")
    run = mca.simulate(rec)                            # the default MPC (CueingConfig::default())
    washout = mca.simulate(rec, algorithm="washout")   # the classical washout, same closed loop
    print(run["metrics"]["rmse_f_hat"], washout["metrics"]["rmse_f_hat"])
    six = mca.simulate(mca.Recording.builtin("builtin-lap"), mca.Config.preset("six-dof"))
    print(six["channels"]["lateral"]["metrics"]["cc_w_hat"], six["legs"].shape)

Errors of the library (a bad field, a bad recording) are raised as `mca.McaError` with the
library's message. See crates/py/README.md.
"""

from ._mca import (
    Config,
    FidelityProblem,
    Hexapod,
    HorizonProblem,
    McaError,
    Recording,
    compare,
    omct,
    simulate,
)

__all__ = [
    "Config",
    "FidelityProblem",
    "Hexapod",
    "HorizonProblem",
    "McaError",
    "Recording",
    "compare",
    "from_dataframe",
    "load_drives",
    "omct",
    "simulate",
]


def load_drives(path, dt=0.01, max_samples=1_000_000, max_gap=1.0):
    """The recordings of a CSV file or of every `*.csv` file of a directory (sorted by name),
    as `mca tune --scenario DIR` reads a drive library (e.g. `data/drives-v2/train`)."""
    import pathlib

    p = pathlib.Path(path)
    files = sorted(p.glob("*.csv")) if p.is_dir() else [p]
    if not files:
        raise McaError(f"{path}: no CSV recording")
    return [Recording.from_csv(f, dt=dt, max_samples=max_samples, max_gap=max_gap) for f in files]


def from_dataframe(df, dt=0.01, name="dataframe", max_samples=1_000_000, max_gap=1.0):
    """A `Recording` from a pandas DataFrame with a `t` column (s) and any of the nine motion
    columns (`a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, theta, psi`), resampled to `dt` as a
    CSV recording is (the same reader: the rows need not be uniformly spaced)."""
    if "t" not in df.columns:
        raise McaError("the DataFrame needs a `t` column (s)")
    return Recording.from_csv_text(
        df.to_csv(index=False, float_format="%.17g"),
        dt=dt,
        name=name,
        max_samples=max_samples,
        max_gap=max_gap,
    )
