#!/usr/bin/env bash
# bench/stress's JSON report: written through the checked, atomic writer (no
# temporary left, valid JSON), and an unwritable path refused before any run,
# naming the path and the cause.
# Usage: stress_smoke.sh STRESS_BINARY WORKDIR
set -uo pipefail
stress=$1
work=$2
rm -rf -- "$work"
mkdir -p "$work"
here=$(cd "$(dirname "$0")" && pwd)
cd "$work" || exit 1
fail() {
  echo "FAIL (stress smoke): $*" >&2
  exit 1
}
"$stress" --quick --sections coincident --mesh 8 --json s.json >run.log 2>&1 || fail "stress failed: $(cat run.log)"
/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1]))' s.json || fail "s.json is not valid JSON"
# Every number says its unit (tb/report.hpp; tb/tests/cli/report_units.py).
/usr/bin/python3 -B "$here/../cli/report_units.py" s.json || fail "s.json: numbers without a unit"
[[ $(ls -A) == $'run.log\ns.json' ]] || fail "left behind: $(ls -A | tr '\n' ' ')"
# The long sections would take minutes: the refusal must come first.
out=$(timeout 20 "$stress" --json /nonexistent-dir/s.json 2>&1)
rc=$?
((rc == 1)) || fail "--json /nonexistent-dir/s.json: exit status $rc, expected 1 (124: it ran)"
grep -qF "'/nonexistent-dir/s.json': No such file or directory" <<<"$out" || fail "the message: $out"
echo "PASS (stress smoke): JSON written atomically, an unwritable path refused before running"
