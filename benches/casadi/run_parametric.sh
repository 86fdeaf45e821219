#!/bin/sh
# CasADi's parametric models against pgk's Rust API (BENCHMARKS.md, "CasADi against pgk",
# its parametric subsection): generates CasADi's C with the robot's numbers an input p
# (generate.py --parametric), then builds pgk-cbench with PGK_CASADI_PARAMETRIC_C naming
# it (its build script compiles it at the bench profile's -O3) and runs the bench
# casadi_parametric, which checks CasADi's outputs against Robot's and times the pairs.
# The file is replaced only when its text changes, so a second run does not recompile it.
#
#   python3 -m venv /tmp/casadi-venv && /tmp/casadi-venv/bin/pip install casadi
#   PYTHON=/tmp/casadi-venv/bin/python benches/casadi/run_parametric.sh [OUT_DIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-/tmp/pgk-casadi-parametric}
python=${PYTHON:-python3}
mkdir -p "$out"
rm -rf "$out/new"
"$python" "$here/generate.py" --parametric "$out/new"
for f in casadi_par_id.c casadi_par_id.h; do
    cmp -s "$out/new/$f" "$out/$f" || cp "$out/new/$f" "$out/$f"
done
rm -rf "$out/new"
cd "$root"
PGK_CASADI_PARAMETRIC_C="$out/casadi_par_id.c" cargo bench -p pgk-cbench --bench casadi_parametric
