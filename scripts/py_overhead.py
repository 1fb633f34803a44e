#!/usr/bin/env python3
"""The Python binding's overhead on a `simulate` (issue 26: ≤ 5 % of the Rust run on a 60 s
drive): the wall time of `mca.simulate(...)` as Python sees it against the library call's own
wall time inside it (`run_ms`: set-up and closed loop). The difference is the binding: the
recording's copy into the library's types, the GIL release, and the trajectory's and metrics'
conversion to numpy arrays and dicts.

    python scripts/py_overhead.py [DRIVE.csv] [--repeats 7]

Default drive: data/drives-v2/train/udds_roundabout.csv (60 s at 100 Hz, 9 columns). Prints the
median over the repeats per configuration (longitudinal MPC, washout, 6-DoF MPC).
"""

import argparse
import statistics
import time

import mca


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("drive", nargs="?", default="data/drives-v2/train/udds_roundabout.csv")
    p.add_argument("--repeats", type=int, default=7)
    a = p.parse_args()
    rec = mca.Recording.from_csv(a.drive)
    cases = [
        ("MPC (default)", dict()),
        ("washout", dict(algorithm="washout")),
        ("6-DoF MPC (six-dof)", dict(config=mca.Config.preset("six-dof"))),
    ]
    print(f"{rec.name}: {len(rec)} samples ({len(rec) * rec.dt:.0f} s), {a.repeats} repeats, medians")
    for label, kw in cases:
        mca.simulate(rec, **kw)  # warm up (page faults, caches)
        walls, libs = [], []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            r = mca.simulate(rec, **kw)
            walls.append((time.perf_counter() - t0) * 1e3)
            libs.append(r["run_ms"])
        over = [(w - l) / l for w, l in zip(walls, libs)]
        print(
            f"  {label:<22} Python {statistics.median(walls):8.1f} ms, library {statistics.median(libs):8.1f} ms, "
            f"overhead {100 * statistics.median(over):5.2f} % (max {100 * max(over):.2f} %)"
        )


if __name__ == "__main__":
    main()
