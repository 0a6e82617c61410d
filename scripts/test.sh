#!/usr/bin/env bash
# Sets everything up (scripts/bootstrap.sh), builds with a CMake preset and runs
# the whole test suite. Usage: scripts/test.sh [--preset release|debug|asan] [ctest args...]
set -Eeuo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
preset=release
if [[ ${1:-} == --preset ]]; then
  (($# >= 2)) || { echo "test.sh: --preset needs a name (release, debug, asan)" >&2; exit 2; }
  preset=$2
  shift 2
fi
case $preset in release | debug | asan) ;; *)
  echo "test.sh: unknown preset '$preset' (release, debug, asan)" >&2
  exit 2
  ;;
esac
scripts/bootstrap.sh
echo "test.sh: configuring and building the '$preset' preset"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset"
echo "test.sh: running the tests"
ctest --preset "$preset" "$@"
