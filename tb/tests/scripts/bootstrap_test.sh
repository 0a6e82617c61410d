#!/usr/bin/env bash
# Failure paths of scripts/bootstrap.sh: each must end with a clear message, a
# non-zero exit and no half-installed SystemC. Usage: bootstrap_test.sh CASE WORKDIR
set -uo pipefail
case_name=$1
work=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
rm -rf -- "$work"
mkdir -p "$work"
# An empty deps folder of its own, no SystemC to find, no package installs.
export CLOTHSOC_DEPS_DIR=$work/deps
unset SYSTEMC_HOME CMAKE_PREFIX_PATH CLOTHSOC_SYSTEMC_TARBALL CLOTHSOC_APT_MIRROR
export CLOTHSOC_NO_APT=1

expect_failure() { # expected-message-regex, command...
  local pattern=$1
  shift
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  printf '%s\n' "$out"
  if ((rc == 0)); then
    echo "FAIL: expected a non-zero exit" >&2
    exit 1
  fi
  if ! grep -Eq -- "$pattern" <<<"$out"; then
    echo "FAIL: expected a message matching: $pattern" >&2
    exit 1
  fi
  # Nothing half-installed: no SystemC prefix, no partial prefix or download, no build folder.
  local leftovers
  leftovers=$(find "$CLOTHSOC_DEPS_DIR" -maxdepth 2 \( -name 'systemc-3*' -o -name '*.partial' -o -name 'systemc-build.*' \) 2>/dev/null)
  if [[ -n $leftovers ]]; then
    printf 'FAIL: left behind:\n%s\n' "$leftovers" >&2
    exit 1
  fi
  echo "PASS ($case_name): exit $rc"
}

case $case_name in
checksum_mismatch)
  printf 'not the systemc tarball\n' >"$work/systemc_3.0.1.orig.tar.xz"
  expect_failure 'error: checksum mismatch: .* expected 10804a3635ca8130e6a816b99f223811b5921ec7da8040f35900bdb539ef6605' \
    "$root/scripts/bootstrap.sh" --systemc-tarball "$work/systemc_3.0.1.orig.tar.xz"
  ;;
unreachable_source)
  # Port 9 (discard) on loopback: nothing listens, the connection is refused at once.
  CLOTHSOC_APT_MIRROR=http://127.0.0.1:9/debian \
    expect_failure 'error: cannot read the Debian source index .* \(no network' "$root/scripts/bootstrap.sh"
  ;;
missing_compiler)
  CXX=/nonexistent/g++ expect_failure "error: no C\+\+ compiler: '/nonexistent/g\+\+' not found" "$root/scripts/bootstrap.sh"
  ;;
missing_tarball)
  expect_failure 'error: --systemc-tarball: no such file' "$root/scripts/bootstrap.sh" --systemc-tarball "$work/none.tar.xz"
  ;;
bad_option)
  expect_failure "error: unknown option '--frobnicate'" "$root/scripts/bootstrap.sh" --frobnicate
  ;;
*)
  echo "unknown case $case_name" >&2
  exit 2
  ;;
esac
