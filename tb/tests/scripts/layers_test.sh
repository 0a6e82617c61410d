#!/usr/bin/env bash
# The layering check (cmake/check_layers.cmake) passes on the tree and fails, naming
# the file and the rule, on a copy of the tree with one forbidden include per layer.
# Usage: layers_test.sh SOURCE_DIR WORKDIR
set -euo pipefail
src=$1
work=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
cmake -DROOT="$src" -P "$src/cmake/check_layers.cmake" || fail "the tree itself breaks a rule"
rm -rf "$work"
mkdir -p "$work"
for layer in kernel hls model host; do
  cp -r "$src/$layer" "$work/$layer"
done
echo '#include <systemc>' >>"$work/hls/timing.cpp"
echo '#include "model/accel/accelerator.hpp"' >>"$work/hls/variant.cpp"
echo '#  include <tlm>' >>"$work/kernel/grid.cpp"
echo '#include "tb/soc.hpp"' >>"$work/model/accel/clock.cpp"
echo '#include "model/accel/control_regs.hpp"' >>"$work/host/host_cpu.cpp"
if cmake -DROOT="$work" -P "$src/cmake/check_layers.cmake" >"$work/out.txt" 2>&1; then
  fail "the check passed a tree with forbidden includes"
fi
for want in "hls/timing.cpp: #include <systemc>" "hls/variant.cpp: #include \"model/accel/accelerator.hpp\"" \
  "kernel/grid.cpp: #  include <tlm>" "model/accel/clock.cpp: #include \"tb/soc.hpp\"" \
  "host/host_cpu.cpp: #include \"model/accel/control_regs.hpp\"" "5 include(s) break the rules"; do
  grep -qF "$want" "$work/out.txt" || { cat "$work/out.txt" >&2; fail "the report does not name: $want"; }
done
echo "layers: the tree passes; 5 planted violations are each reported"
