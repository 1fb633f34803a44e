#!/usr/bin/env python3
"""Regenerate library v2, ``data/drives-v2/`` (issue 22): 6-DoF drives with vehicle dynamics.

Every drive is a 9-column mca recording (``#`` comment lines, then
``t,a_x,a_y,a_z,w_roll,w_pitch,w_yaw,phi,theta`` at 100 Hz from t = 0), made by the generator in
``scripts/drivegen/`` from the speed traces shipped in fastsim 2.1.5 (as ``scripts/make_drives.py``)
— driver, powertrain with gear shifts and shunt, brakes, single-track lateral model with tyre lag,
7-DoF ride model on ISO 8608 roads, an automotive MEMS IMU. docs/drives.md ("Library v2")
documents the models, their parameters and sources.

Usage (numpy pinned in scripts/requirements-drives-v2.txt):
    python3 -m venv /tmp/drives-v2 && /tmp/drives-v2/bin/pip install --no-deps -r scripts/requirements-drives-v2.txt
    /tmp/drives-v2/bin/python scripts/make_drives_v2.py            # write data/drives-v2/
    /tmp/drives-v2/bin/python scripts/make_drives_v2.py --check    # compare, exit 1 on a difference
    /tmp/drives-v2/bin/python scripts/make_drives_v2.py --only NAME [NAME ...]   # some drives
    /tmp/drives-v2/bin/python scripts/make_drives_v2.py --longitudinal /tmp/v2-long
        # also write the t,a_x,w_pitch,theta columns (for `mca simulate --scenario`, which
        # accepts only those) to DIR/<split>/<name>.csv
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from drivegen import library, output, simulate  # noqa: E402
import make_drives as MD  # noqa: E402

REPO = HERE.parent
OUT_DIR = REPO / "data" / "drives-v2"
SEED = 20260222  # the library seed (any integer; each drive's stream also hashes its name)
SPLITS = ("train", "validation", "test")


def table(results) -> str:
    rows = [
        "| file | split | s | kinds | road | source (fastsim 2.1.5 file), window | v max m/s | "
        "peak \\|a_x\\| / \\|a_y\\| / \\|a_z\\| m/s² | shifts |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        sp = r.spec
        src = simulate.SOURCES[sp.source]
        pk = [float(np.abs(r.cols[c]).max()) for c in ("a_x", "a_y", "a_z")]
        rows.append(
            f"| `{sp.split}/{sp.name}.csv` | {sp.split} | {r.stats['duration']:.2f} | "
            f"{', '.join(sp.kinds)} | {sp.road} | "
            f"`{src.path.removeprefix('fastsim/resources/cycles/')}`, {output.window_text(r)} | "
            f"{r.stats['v_max']:.1f} | {pk[0]:.2f} / {pk[1]:.2f} / {pk[2]:.2f} | {r.stats['shifts']} |"
        )
    return "\n".join(rows) + "\n"


def readme(results) -> str:
    total = sum(r.stats["duration"] for r in results)
    per = {s: [r for r in results if r.spec.split == s] for s in SPLITS}
    cover = []
    for kind in library.KINDS:
        counts = [sum(kind in r.spec.kinds for r in per[s]) for s in SPLITS]
        cover.append(f"| {kind} | " + " | ".join(str(c) for c in counts) + " |")
    srcs = []
    for key, src in simulate.SOURCES.items():
        used = [r.spec.name for r in results if r.spec.source == key]
        if used:
            srcs.append(f"- `{src.path}` — {src.title}. Origin: {src.origin}. Used by: {', '.join(used)}.")
    return f"""# Drive library v2 (issue 22)

Six-degree-of-freedom drives with vehicle dynamics — road roughness after ISO 8608 through a
7-DoF ride model, a powertrain with gear shifts and driveline shunt, brake dive and squat, a
single-track lateral model with tyre lag on routes with corners, lane changes and roundabouts, and
an automotive MEMS IMU — for tuning (**train**), choosing between configurations (**validation**)
and a final report (**test**, never used for either). Format: `#` comment lines, the header
`t,a_x,a_y,a_z,w_roll,w_pitch,w_yaw,phi,theta`, 100 Hz rows from `t = 0` (s, m/s², rad/s, rad;
body axes x forward, y right, z down, accelerations without gravity, [model.md](../../docs/model.md) §8), read by
`mca simulate --channels all --scenario FILE` (the longitudinal `mca simulate --scenario` accepts only
`t,a_x,w_pitch[,theta]`: write those columns with `--longitudinal DIR`, below). Each file's
comment lines give its source (package, version, file, window, SHA-256), licence, the generator
command and seed, the models and every manoeuvre. How the drives are made, the parameters and
their sources, and the realism check: [`docs/drives.md`](../../docs/drives.md), "Library v2".

{len(results)} drives, {total:.0f} s ({total / 60:.1f} min) in all: {len(per['train'])} train
({sum(r.stats['duration'] for r in per['train']):.0f} s), {len(per['validation'])} validation
({sum(r.stats['duration'] for r in per['validation']):.0f} s), {len(per['test'])} test
({sum(r.stats['duration'] for r in per['test']):.0f} s). No source file is in two splits.

{table(results)}
`s`: duration; `v max`: the simulated car's speed; peaks over the 100 Hz rows (IMU point, noise
included); `shifts`: gear shifts within the drive.

Drives per kind and split (every kind is in every split):

| kind | train | validation | test |
|---|---|---|---|
{chr(10).join(cover)}

## Sources and licences

The speed traces are files of the PyPI package **{MD.PACKAGE} {MD.PACKAGE_VERSION}** (NREL's
FASTSim), licensed **Apache-2.0** (Copyright 2020 Alliance for Sustainable Energy, LLC;
`fastsim-2.1.5.dist-info/license_files/LICENSE` and `NOTICE`); the drives here are derived from
them and redistributed under that licence's terms (attribution: this file and each CSV's
comments; changes: the models of docs/drives.md). Road profiles, manoeuvres and sensor noise are
synthetic, made by `scripts/drivegen` (this repository, MIT OR Apache-2.0). The vehicle's
parameters are the numbers of CommonRoad's vehicle 2 (BMW 320i; `commonroad-vehicle-models`
3.0.2, BSD), cited in `scripts/drivegen/params.py`.

{chr(10).join(srcs)}

## Regenerate

```sh
python3 -m venv /tmp/drives-v2
/tmp/drives-v2/bin/pip install --no-deps -r scripts/requirements-drives-v2.txt
/tmp/drives-v2/bin/python scripts/make_drives_v2.py            # all drives and this README
/tmp/drives-v2/bin/python scripts/make_drives_v2.py --only NAME   # one drive (same bytes)
/tmp/drives-v2/bin/python scripts/make_drives_v2.py --check    # compare, exit 1 on a difference
/tmp/drives-v2/bin/python scripts/make_drives_v2.py --longitudinal /tmp/v2-long  # + 4-column copies
```

The library seed is {SEED}; each drive's random streams are
`numpy.random.Generator(PCG64(SeedSequence([{SEED}, crc32(name)])))` (road, IMU, lane keeping), so a drive
does not change when others are added. With the pinned numpy the output is byte for byte the
committed files.
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the files, write nothing")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="only these drives (no README)")
    ap.add_argument("--out", type=Path, default=OUT_DIR, help="output folder (default data/drives-v2)")
    ap.add_argument("--seed", type=int, default=SEED, help=f"library seed (default {SEED})")
    ap.add_argument("--wheel", type=Path, help=f"read the sources from a {MD.PACKAGE} wheel file")
    ap.add_argument("--longitudinal", type=Path, metavar="DIR",
                    help="also write t,a_x,w_pitch,theta copies to DIR/<split>/<name>.csv")
    args = ap.parse_args()
    reader = MD.SourceReader(args.wheel)
    names = {d.name for d in library.DRIVES}
    if len(names) != len(library.DRIVES):
        sys.exit("duplicate drive names in drivegen/library.py")
    drives = library.DRIVES
    if args.only:
        unknown = sorted(set(args.only) - names)
        if unknown:
            sys.exit(f"unknown drive(s): {', '.join(unknown)} (see scripts/drivegen/library.py)")
        drives = [d for d in drives if d.name in set(args.only)]
    results = []
    for d in drives:
        r = simulate.simulate(d, reader, args.seed)
        if not 30.0 <= r.stats["duration"] <= 120.0:
            sys.exit(f"{d.name}: duration {r.stats['duration']} s outside 30–120 s")
        results.append(r)
        print(f"{d.split}/{d.name}: {r.stats['duration']:.2f} s", file=sys.stderr)
    outputs: dict[Path, str] = {}
    for r in results:
        outputs[args.out / r.spec.split / f"{r.spec.name}.csv"] = output.csv_text(r)
        if args.longitudinal:
            p = args.longitudinal / r.spec.split / f"{r.spec.name}.csv"
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(output.longitudinal_text(r), encoding="utf-8", newline="\n")
    if not args.only:
        outputs[args.out / "README.md"] = readme(results)
    stale = []
    for path, text in outputs.items():
        old = path.read_text(encoding="utf-8") if path.exists() else None
        if old == text:
            continue
        stale.append(path)
        if not args.check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8", newline="\n")
    extra = []
    if not args.only:
        known = {p for p in outputs if p.suffix == ".csv"}
        extra = [p for p in args.out.glob("*/*.csv") if p not in known]
    for path in stale:
        print(f"{'differs' if args.check else 'wrote'}: {path}")
    for path in extra:
        print(f"not made by this script: {path}")
    if args.check:
        ok = not stale and not extra
        print("drive library v2 up to date" if ok else "drive library v2 out of date")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
