#!/usr/bin/env python3
"""Check that a refactoring left the `mca` command's outputs unchanged.

Runs one fixed set of commands (longitudinal and 6-DoF simulate and compare, the OMCT, a small
fidelity tuning, optionally the paper's quick study) with two `mca` binaries and compares every
output file they write:

* CSV: same header, same number of rows, every numeric cell equal to a tolerance (default
  `--tol 1e-9`, relative to max(1, |value|)); text cells equal; timing columns skipped;
* JSON: same structure, numbers to the tolerance; keys that hold wall times, timings, paths or
  versions (`TIMING_KEYS`) are skipped;
* TOML: parsed, compared as JSON (and so is TOML text inside a JSON string, e.g. the
  configuration a tuning's `best.json` carries);
* Markdown: compared line by line after removing the lines that report wall times and the
  table columns whose header names a timing;
* NumPy `.npy` (`mca export-qp`): same shape, every value equal to the tolerance (with numpy;
  `step_us.npy`, the wall-clock times, skipped);
* SVG and other files: skipped (they are drawn from the CSV and JSON above).

The exit status of each command must match too. Usage (a typical before/after check):

    git worktree add /tmp/mca-before <REV>
    cargo build --release -p mca-cli --manifest-path /tmp/mca-before/Cargo.toml \
        --target-dir /tmp/mca-before/target
    cargo build --release -p mca-cli
    python3 scripts/same_outputs.py --before /tmp/mca-before/target/release/mca \
        --after target/release/mca --work /tmp/same-outputs [--study] [--only NAME ...]

`--renamed-keys` reads the --before binary's outputs with the older configuration keys
(`x_max`, `weights.w_pitch`, `pitch_target_tau`, …, `OLD_KEYS`) renamed to today's, for a
--before binary from before the channel-neutral names; the values are compared as strictly.

Exit status 0 if every output matches, 1 otherwise (the differences are printed).
"""

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (name, arguments after `mca`, with {out} for the output directory). Paths relative to ROOT.
CASES = [
    ("simulate-default", ["simulate", "--out", "{out}"]),
    ("simulate-paper", ["simulate", "--config", "configs/paper.toml", "--out", "{out}"]),
    ("simulate-washout", ["simulate", "--algorithm", "washout", "--out", "{out}"]),
    ("simulate-v1-drive", ["simulate", "--scenario",
                           "data/drives/train/udds_emergency_stop.csv", "--out", "{out}"]),
    ("compare-builtin", ["compare", "--scenario", "builtin", "--out", "{out}"]),
    ("simulate6-default", ["simulate", "--channels", "all", "--out", "{out}"]),
    ("simulate6-washout", ["simulate", "--channels", "all", "--algorithm", "washout", "--out",
                           "{out}"]),
    ("simulate6-v2-drive", ["simulate", "--scenario",
                            "data/drives-v2/validation/wltc_medium_roundabout_rough.csv",
                            "--out", "{out}"]),
    ("simulate6-legs", ["simulate", "--config", "{legs}", "--out", "{out}"]),
    ("compare6-builtin", ["compare", "--channels", "all", "--out", "{out}"]),
    ("compare6-v2-drive", ["compare", "--channels", "all", "--scenario",
                           "data/drives-v2/validation/cmap4108468_rural_corners.csv",
                           "--out", "{out}"]),
    ("omct", ["omct", "--algorithm", "both", "--frequencies", "0.5,3.98", "--out", "{out}"]),
    ("tune-weights", ["tune", "--tune", "weights", "--algo", "ga", "--pop", "4", "--iters", "2",
                      "--seed", "1", "--scenario", "data/drives/train", "--samples", "1500",
                      "--out", "{out}"]),
    ("tune-horizons", ["tune", "--algo", "ga", "--runs", "1", "--pop", "4", "--iters", "2",
                       "--seed", "1", "--samples", "600", "--np-max", "200", "--nc-max", "6",
                       "--out", "{out}"]),
    ("tune-washout-nsga2", ["tune", "--tune", "washout", "--algo", "nsga2", "--pop", "4",
                            "--iters", "2", "--seed", "1", "--scenario", "data/drives/train",
                            "--samples", "800", "--out", "{out}"]),
    ("export-qp", ["export-qp", "--np", "60", "--nc", "3", "--steps", "200", "--out", "{out}"]),
    ("export-qp-reduced", ["export-qp", "--np", "60", "--nc", "3", "--steps", "200", "--reduced",
                           "--out", "{out}"]),
]
# `--allow-expensive`: on a loaded machine the quick study's estimate can pass the 60 s budget,
# and a budget stop would make the two binaries' counts differ for no reason of their own.
STUDY = ("study-quick", ["study", "--quick", "--allow-expensive", "--out", "{out}"])

# The 6-DoF commands before one `simulate`/`compare`/`bench` ran every channel set (issue 23.2):
# `--old-cli` runs the --before binary with these names.
OLD_NAMES = {"simulate": "simulate6", "compare": "compare6", "bench": "bench-six-dof"}


def old_cli(args):
    """The arguments for a binary of the older CLI: `X --channels all` → `X6`; a drive that
    chooses the four channels by its columns gets the 6-DoF command too."""
    if args and args[0] in OLD_NAMES:
        six = "--channels" in args and args[args.index("--channels") + 1] == "all"
        six = six or any("drives-v2" in x for x in args)
        if six:
            rest = list(args[1:])
            if "--channels" in rest:
                i = rest.index("--channels")
                del rest[i:i + 2]
            return [OLD_NAMES[args[0]]] + rest
    if args and args[0] == "bench":
        return ["bench-qp"] + list(args[1:])
    return list(args)

# JSON/TOML keys whose values are allowed to differ (timings, paths, versions).
TIMING_KEYS = re.compile(
    r"(wall|elapsed|seconds|time_s$|_us$|_ms$|_ns$|us_per|median|p50|p90|p99|p999|mean_us|"
    r"max_us|min_us|timing|duration|path|file|dir|version|command|host|started|finished|date|"
    r"threads|load|per_second)",
    re.IGNORECASE,
)
MD_SKIP = re.compile(r"(wall|took|elapsed|µs|us/step| s\)|seconds|minutes|version|/tmp/)",
                     re.IGNORECASE)


# `--renamed-keys`: the configuration keys renamed to channel-neutral names (issue 23.8;
# `mca_cueing::config::OLD_KEYS`). The before side's outputs are read with these renamed, so
# that a written configuration (a tuning's best.toml, a report's TOML text, a runs.csv header)
# compares by value; everything else stays strict.
OLD_KEYS = {
    "pitch_target_tau": "rotation_target_tau",
    "limits.x_max": "limits.translation_max",
    "limits.v_max": "limits.velocity_max",
    "limits.a_max": "limits.acceleration_max",
    "limits.theta_max": "limits.rotation_max",
    "limits.w_max": "limits.rotation_rate_max",
    "limits.alpha_max": "limits.rotation_acceleration_max",
    "weights.x": "weights.translation",
    "weights.v": "weights.velocity",
    "weights.theta": "weights.rotation",
    "weights.a_x": "weights.acceleration",
    "weights.w_pitch": "weights.rotation_rate",
    "weights.da_x": "weights.d_acceleration",
    "weights.dw_pitch": "weights.d_rotation_rate",
    "plausible.a_max": "plausible.acceleration_max",
    "plausible.w_max": "plausible.rotation_rate_max",
    "plausible.theta_max": "plausible.tilt_max",
}
RENAME = {"on": False}


def renamed_name(s):
    """A dotted configuration path with its older key renamed (unchanged if not one)."""
    return OLD_KEYS.get(s, s) if RENAME["on"] else s


def renamed_tree(t, parent=None):
    """A JSON/TOML tree with the older keys of MPC tables renamed: `[limits]` tables that have
    `x_max` (not a washout's `f_max`/`w_max` table), `[plausible]` tables (an MPC's and a
    washout's), `[weights]` tables that have `w_pitch`
    (not the horizon tuning's `fitness.weights`, eq. 16-18, whose names stay),
    `pitch_target_tau` beside `decay_tau`, and keys or strings that are older dotted paths."""
    if not RENAME["on"]:
        return t
    if isinstance(t, list):
        return [renamed_tree(x, parent) for x in t]
    if isinstance(t, str):
        return renamed_name(t)
    if not isinstance(t, dict):
        return t
    out = {}
    for k, v in t.items():
        if parent == "fitness" and k == "weights":
            pass
        elif k in ("limits", "weights", "plausible") and isinstance(v, dict) and (
                "x_max" in v or "w_pitch" in v or "a_x" in v or "theta_max" in v):
            v = {OLD_KEYS.get(f"{k}.{f}", f"{k}.{f}").split(".", 1)[1]: renamed_tree(x, k)
                 for f, x in v.items()}
        elif isinstance(v, (dict, list, str)):
            v = renamed_tree(v, k)
        if k == "pitch_target_tau" and "decay_tau" in t:
            k = "rotation_target_tau"
        out[renamed_name(k)] = v
    return out


def renamed_text(x):
    """A line of text with the older dotted paths renamed."""
    if not RENAME["on"]:
        return x
    for old, new in OLD_KEYS.items():
        x = re.sub(r"(?<![\w.])" + re.escape(old) + r"(?![\w])", new, x)
    return x


def old_key_copy(path, work):
    """A copy of the configuration file `path` with today's keys written as the older ones
    (the reverse of `OLD_KEYS`: MPC `[limits]` and `[weights]` tables, not a washout's
    `[limits]`; every `[plausible]` table; `rotation_target_tau`), for a --before binary that knows only those.
    Returns the copy's path."""
    new_to_old = {}
    for old, new in OLD_KEYS.items():
        sec_new = new.split(".")
        sec_old = old.split(".")
        new_to_old[(sec_new[0] if len(sec_new) == 2 else "", sec_new[-1])] = sec_old[-1]
    lines, section = [], ""
    for x in open(os.path.join(ROOT, path)).read().splitlines():
        m = re.match(r"^\[(.*)\]\s*$", x)
        if m:
            section = m.group(1)
        else:
            k = re.match(r"^(\w+)(\s*=.*)$", x)
            last = section.split(".")[-1] if section else ""
            table = last if last in ("limits", "weights") and "washout" not in section else ""
            table = "plausible" if last == "plausible" else table
            if k and (table, k.group(1)) in new_to_old and (table or "." not in section):
                x = new_to_old[(table, k.group(1))] + k.group(2)
        lines.append(x)
    out = os.path.join(work, "old-keys", path.replace("/", "_"))
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    return out


def close(a, b, tol):
    if a == b:
        return True
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def num(s):
    try:
        return float(s)
    except ValueError:
        return None


def cmp_csv(pa, pb, tol, out):
    with open(pa, newline="") as fa, open(pb, newline="") as fb:
        ra, rb = list(csv.reader(fa)), list(csv.reader(fb))
    if len(ra) != len(rb):
        out.append(f"{pa}: {len(ra)} rows against {len(rb)}")
        return
    if ra:
        ra[0] = [renamed_name(h) for h in ra[0]]
    if ra and ra[0] != rb[0]:
        out.append(f"{pa}: header {ra[0]} against {rb[0]}")
        return
    skip = {j for j, h in enumerate(ra[0] if ra else []) if TIMING_KEYS.search(h)}
    worst = 0.0
    for i, (x, y) in enumerate(zip(ra, rb)):
        if len(x) != len(y):
            out.append(f"{pa}: row {i}: {len(x)} cells against {len(y)}")
            return
        for j, (u, v) in enumerate(zip(x, y)):
            if u == v or j in skip:
                continue
            nu, nv = num(u), num(v)
            if nu is None or nv is None:
                out.append(f"{pa}: row {i} col {j}: {u!r} against {v!r}")
                return
            if not close(nu, nv, tol):
                out.append(f"{pa}: row {i} col {j} ({ra[0][j] if ra else j}): {u} against {v}")
                return
            worst = max(worst, abs(nu - nv))
    return worst


def cmp_tree(a, b, tol, where, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if TIMING_KEYS.search(k):
                continue
            if k not in a or k not in b:
                out.append(f"{where}.{k}: only in {'after' if k in b else 'before'}")
                continue
            cmp_tree(a[k], b[k], tol, f"{where}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: {len(a)} items against {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            cmp_tree(x, y, tol, f"{where}[{i}]", out)
    elif isinstance(a, bool) or isinstance(b, bool):
        if a != b:
            out.append(f"{where}: {a!r} against {b!r}")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if not close(float(a), float(b), tol):
            out.append(f"{where}: {a} against {b}")
    elif isinstance(a, str) and isinstance(b, str) and a != b and "\n" in a and "=" in a:
        # A configuration written into a report as TOML text (e.g. a tuning's resume base):
        # compared as the TOML files are, its numbers to the tolerance.
        try:
            ta, tb = renamed_tree(tomllib.loads(a)), tomllib.loads(b)
        except tomllib.TOMLDecodeError:
            out.append(f"{where}: {a!r} against {b!r}")
            return
        cmp_tree(ta, tb, tol, f"{where}(toml)", out)
    elif a != b:
        out.append(f"{where}: {a!r} against {b!r}")


def md_lines(path, side_dir):
    """The lines of a Markdown file without wall-time lines, table cells under a timing
    header (e.g. `step (µs)`) blanked, and the side's own output directory (`side_dir`, which
    a report's `Command:` line names) written as `{out}`."""
    lines, skip = [], set()
    for x in open(path).read().replace(side_dir, "{out}").splitlines():
        if MD_SKIP.search(x) and not x.startswith("|"):
            continue
        if x.startswith("|"):
            cells = x.strip("|").split("|")
            if all(set(c.strip()) <= set("-:") for c in cells):
                pass
            elif any(TIMING_KEYS.search(c) or MD_SKIP.search(c) for c in cells) and not any(
                    num(c.strip()) is not None for c in cells):
                skip = {j for j, c in enumerate(cells)
                        if TIMING_KEYS.search(c) or MD_SKIP.search(c)}
            cells = ["" if j in skip else c for j, c in enumerate(cells)]
            x = "|".join(cells)
        else:
            skip = set()
        lines.append(x)
    return lines


def cmp_md(pa, pb, da, db, out):
    la, lb = [renamed_text(x) for x in md_lines(pa, da)], md_lines(pb, db)
    if la != lb:
        for i, (x, y) in enumerate(zip(la, lb)):
            if x != y:
                out.append(f"{pa}: line {i}: {x!r} against {y!r}")
                return
        out.append(f"{pa}: {len(la)} lines against {len(lb)}")


def cmp_npy(pa, pb, tol, out):
    try:
        import numpy as np
    except ImportError:
        return
    if TIMING_KEYS.search(os.path.basename(pa)) or os.path.basename(pa).startswith("step_us"):
        return
    a, b = np.load(pa), np.load(pb)
    if a.shape != b.shape:
        out.append(f"{pa}: shape {a.shape} against {b.shape}")
        return
    scale = np.maximum(1.0, np.maximum(np.abs(a), np.abs(b)))
    bad = ~((a == b) | (np.abs(a - b) <= tol * scale) | (np.isnan(a) & np.isnan(b)))
    if bad.any():
        i = np.argwhere(bad)[0]
        out.append(f"{pa}: {int(bad.sum())} values differ, first at {tuple(i)}: "
                   f"{a[tuple(i)]!r} against {b[tuple(i)]!r}")


def compare_dirs(da, db, tol, out):
    files = set()
    for d in (da, db):
        for root, _, names in os.walk(d):
            for n in names:
                files.add(os.path.relpath(os.path.join(root, n), d))
    for rel in sorted(files):
        pa, pb = os.path.join(da, rel), os.path.join(db, rel)
        if not (os.path.exists(pa) and os.path.exists(pb)):
            out.append(f"{rel}: only in {'after' if os.path.exists(pb) else 'before'}")
            continue
        ext = os.path.splitext(rel)[1]
        if ext == ".csv":
            cmp_csv(pa, pb, tol, out)
        elif ext == ".json":
            cmp_tree(renamed_tree(json.load(open(pa))), json.load(open(pb)), tol, rel, out)
        elif ext == ".toml":
            before = renamed_tree(tomllib.load(open(pa, "rb")))
            cmp_tree(before, tomllib.load(open(pb, "rb")), tol, rel, out)
        elif ext == ".md":
            cmp_md(pa, pb, da, db, out)
        elif ext == ".npy":
            cmp_npy(pa, pb, tol, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="the mca binary before the change")
    ap.add_argument("--after", required=True, help="the mca binary after the change")
    ap.add_argument("--work", required=True, help="a new directory for the outputs")
    ap.add_argument("--tol", type=float, default=1e-9, help="relative tolerance (default 1e-9)")
    ap.add_argument("--study", action="store_true", help="also `mca study --quick` (minutes)")
    ap.add_argument("--only", nargs="*", help="run only these cases (by name)")
    ap.add_argument("--renamed-keys", action="store_true",
                    help="--before writes the older configuration keys (x_max, weights.w_pitch, "
                         "…): read its outputs with them renamed")
    ap.add_argument("--old-cli", action="store_true",
                    help="--before has the older commands simulate6/compare6/bench-six-dof/bench-qp")
    a = ap.parse_args()
    RENAME["on"] = a.renamed_keys
    if os.path.exists(a.work):
        sys.exit(f"--work {a.work} exists; give a new directory")
    cases = CASES + ([STUDY] if a.study else [])
    if a.only:
        unknown = set(a.only) - {n for n, _ in cases}
        if unknown:
            sys.exit(f"unknown cases: {sorted(unknown)}; known: {[n for n, _ in cases]}")
        cases = [c for c in cases if c[0] in a.only]
    os.makedirs(a.work)
    # The 6-DoF default in legs mode (the coupled leg-constrained QP): a partial 6-DoF
    # configuration that the channels' defaults complete.
    legs = os.path.join(os.path.abspath(a.work), "legs.toml")
    with open(legs, "w") as f:
        f.write('limits = "legs"\n')
    failed = 0
    for name, args in cases:
        codes = {}
        for side, binary in (("before", a.before), ("after", a.after)):
            d = os.path.join(a.work, side, name)
            argv = old_cli(args) if side == "before" and a.old_cli else args
            if side == "before" and a.renamed_keys:
                argv = [old_key_copy(x, a.work) if x.endswith(".toml")
                        and os.path.exists(os.path.join(ROOT, x)) else x for x in argv]
            cmd = [os.path.abspath(binary)]
            cmd += [x.replace("{out}", d).replace("{legs}", legs) for x in argv]
            p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
            codes[side] = p.returncode
            if p.returncode not in (0, 3, 4, 5):
                print(f"{name} ({side}) failed with {p.returncode}:\n{p.stderr[-2000:]}")
        diffs = []
        if codes["before"] != codes["after"]:
            diffs.append(f"exit status {codes['before']} against {codes['after']}")
        compare_dirs(os.path.join(a.work, "before", name), os.path.join(a.work, "after", name),
                     a.tol, diffs)
        if diffs:
            failed += 1
            print(f"DIFFER {name}:")
            for x in diffs[:20]:
                print(f"  {x}")
        else:
            print(f"same   {name} (exit {codes['after']})")
    print(f"{len(cases) - failed} of {len(cases)} cases identical to {a.tol:g}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
