#!/usr/bin/env bash
# Side-by-side QP timings: our native solver vs DAQP (warm-started) and quadprog on the very QPs
# a closed-loop MCA run solved, plus Clarabel through `mca bench-qp`.
#
#   bash benches/peers/run.sh [HORIZONS] [STEPS]      e.g. bash benches/peers/run.sh 300x3,570x18 1000
#
# REDUCED=1 exports the QPs on the rows our solver keeps (`mca export-qp --reduced`: the output
# rows implied by others left out), so the peers solve exactly the problem our solver solves.
# NO_CLARABEL=1 skips the Clarabel pass (slow at large horizons).
#
# Creates a virtual environment in benches/peers/.venv (numpy, daqp, quadprog from PyPI), builds
# `mca` in release mode, exports each horizon's QPs with `mca export-qp` and replays them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
horizons="${1:-300x3,450x9,570x18}"
steps="${2:-1000}"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet numpy daqp quadprog
fi
(cd "$root" && cargo build --release -p mca-cli --quiet)
target="${CARGO_TARGET_DIR:-$root/target}"
mca="$target/release/mca"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
IFS=',' read -ra hs <<< "$horizons"
for h in "${hs[@]}"; do
    np="${h%x*}"; nc="${h#*x}"
    extra=()
    if [ "${REDUCED:-0}" = "1" ]; then extra=(--reduced); fi
    "$mca" export-qp --np "$np" --nc "$nc" --steps "$steps" "${extra[@]}" --out "$work/$h" > /dev/null
    "$venv/bin/python" "$here/replay.py" "$work/$h"
    echo
done
if [ "${NO_CLARABEL:-0}" != "1" ]; then
    echo "Clarabel on the same closed loop (mca bench-qp --solver clarabel, $steps steps):"
    "$mca" bench-qp --horizons "$horizons" --steps "$steps" --solver clarabel
fi
