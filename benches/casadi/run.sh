#!/bin/sh
# CasADi against pgk (BENCHMARKS.md, "CasADi against pgk"): generates pgk's C and CasADi's
# C (two models of the robot, Newton-Euler and Lagrangian, in one file) for a robot without
# a drive, compiles them with the same flags into one harness, runs it. CasADi's file is
# compiled on its own first, timed, since the Lagrangian model's Jacobian makes it large.
#
#   python3 -m venv /tmp/casadi-venv && /tmp/casadi-venv/bin/pip install casadi
#   cargo build --release
#   PYTHON=/tmp/casadi-venv/bin/python benches/casadi/run.sh [ROBOT.toml] [OUT_DIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
robot=${1:-$root/robots/default.toml}
out=${2:-/tmp/pgk-casadi}
python=${PYTHON:-python3}
cflags=${CFLAGS:--O3}
rm -rf "$out"
mkdir -p "$out"
"$root/target/release/pgk" generate --lang c --robot "$robot" --out "$out/pgk"
"$python" "$here/generate.py" "$robot" "$out/casadi"
grep -E '^ \*   pgk_(inverse_dynamics|residual_derivatives|simulation_terms|platform_twist_partials|leg_twist_partials|pose_partials):' "$out/pgk/pgk_robot.h"
echo "cc $cflags; $(cc --version | head -1)"
start=$(date +%s)
# shellcheck disable=SC2086 # the flags are words
cc -std=c99 $cflags -c "$out/casadi/casadi_id.c" -o "$out/casadi/casadi_id.o"
echo "compiled casadi_id.c in $(($(date +%s) - start)) s"
# shellcheck disable=SC2086
cc -std=c99 $cflags -I"$out/pgk" -I"$out/casadi" "$here/harness.c" "$out/pgk/pgk_robot.c" \
    "$out/casadi/casadi_id.o" -lm -o "$out/harness"
"$out/harness"
