#!/usr/bin/env bash
# Sets everything up (scripts/bootstrap.sh), builds the release preset and runs
# clothsim, the project's main job, with the given arguments. Relative paths in
# the arguments are relative to the directory you run this from.
set -Eeuo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
(
  cd "$root"
  scripts/bootstrap.sh --quiet
  cmake --preset release >/dev/null
  cmake --build --preset release >/dev/null
)
exec "$root/build/release/tb/clothsim" "$@"
