#!/usr/bin/env bash
# Installs the build tree into a scratch prefix, builds tests/consumer against it with
# find_package(uavrhc), and runs it on a shipped scene: from PREFIX/bin (the library finds the
# installed solver worker beside it, PREFIX/libexec/uavrhc) and with UAVRHC_SOLVER_WORKER set.
set -euo pipefail
build_dir=$1
source_dir=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > "$scratch/install.log"
worker="$scratch/prefix/libexec/uavrhc/uavrhc-solver-worker"
[ -x "$worker" ]
cmake -S "$source_dir/tests/consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$scratch/configure.log"
cmake --build "$scratch/build" -j2 > "$scratch/build.log"
mkdir -p "$scratch/prefix/bin"
cp "$scratch/build/consumer" "$scratch/prefix/bin/consumer"
expected="paper-scene-one: 6 buildings, 6 boxes; strategies: full fixed adaptive fuel realtime
milp: optimal -2"
out=$("$scratch/prefix/bin/consumer" "$source_dir/scenes/paper_scene_one.json" 2> "$scratch/err")
echo "$out"; cat "$scratch/err"
[ "$out" = "$expected" ]
grep -qF "cbc (worker $worker)" "$scratch/err"
out=$(UAVRHC_SOLVER_WORKER="$worker" "$scratch/build/consumer" \
  "$source_dir/scenes/paper_scene_one.json" 2> "$scratch/err")
[ "$out" = "$expected" ]
grep -qF "cbc (worker $worker)" "$scratch/err"
