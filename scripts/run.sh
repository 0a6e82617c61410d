#!/usr/bin/env bash
# Sets everything up (scripts/bootstrap.sh), builds the release preset and runs
# clothsim, the project's main job, with the given arguments.
set -Eeuo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
scripts/bootstrap.sh --quiet
cmake --preset release >/dev/null
cmake --build --preset release >/dev/null
exec build/release/tb/clothsim "$@"
