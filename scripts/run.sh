#!/usr/bin/env bash
# Sets everything up (scripts/bootstrap.sh), builds what the main job needs (the
# clothsim binary of the release preset, not the tests or benchmarks: those are
# scripts/test.sh's) and runs clothsim, the project's main job, with the given
# arguments. Each step says what it does on stderr, the build with its
# progress, so stdout is clothsim's alone. Relative paths in the arguments are
# relative to the directory you run this from.
set -Eeuo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
say() { printf 'run.sh: %s\n' "$*" >&2; }
(
  cd "$root"
  start=$SECONDS
  scripts/bootstrap.sh >&2
  say "configuring the release preset (build/release)"
  cmake --preset release >/dev/null
  say "building clothsim (the tests and benchmarks are built by scripts/test.sh)"
  cmake --build --preset release --target clothsim >&2
  say "set up in $((SECONDS - start)) s; running build/release/tb/clothsim $*"
)
exec "$root/build/release/tb/clothsim" "$@"
