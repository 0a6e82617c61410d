#!/usr/bin/env bash
# bench/xpbd: a short study writes its table and a valid JSON report (XPBD and
# PBD rows for each iteration count and the converged one), bad options are
# refused with status 2 and an unwritable report path with 1, before any run.
# Usage: xpbd_smoke.sh XPBD_BINARY WORKDIR
set -uo pipefail
xpbd=$1
work=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf -- "$work"
mkdir -p "$work"
cd "$work" || exit 1
fail() {
  echo "FAIL (xpbd smoke): $*" >&2
  exit 1
}
"$xpbd" --mesh 8 --frames 60 --iterations 1,4 --converged 8 --json x.json >run.log 2>&1 || fail "xpbd failed: $(cat run.log)"
grep -q '^| 4 |' run.log || fail "no row for 4 iterations: $(cat run.log)"
/usr/bin/python3 - x.json <<'PY' || fail "x.json: wrong content"
import json, sys
r = json.load(open(sys.argv[1]))
rows = r["rows"]
assert [x["iterations"] for x in rows] == [1, 4, 8], rows
assert [x["converged"] for x in rows] == [False, False, True], rows
for x in rows:
    for model in ("pbd", "xpbd"):
        for fam in ("stretch", "shear", "bend"):
            v = x[f"{model}_{fam}_mean_frac"]
            assert 0 <= v < 1, (model, fam, v)
# drape-xpbd's bend is soft: XPBD bends further than PBD (the cloth reaches the sphere by frame 60).
assert all(x["xpbd_bend_mean_frac"] > x["pbd_bend_mean_frac"] for x in rows), rows
PY
# Every number says its unit (tb/report.hpp; tb/tests/cli/report_units.py).
/usr/bin/python3 -B "$here/../cli/report_units.py" x.json || fail "x.json: numbers without a unit"
[[ $(ls -A) == $'run.log\nx.json' ]] || fail "left behind: $(ls -A | tr '\n' ' ')"
for bad in "--iterations 2,2" "--compliance nan,0,0" "--compliance -1,0,0" "--scene paper" "--frames 0" "--mesh 1"; do
  # shellcheck disable=SC2086
  timeout 20 "$xpbd" $bad >out.log 2>&1
  rc=$?
  ((rc == 2)) || fail "$bad: exit status $rc, expected 2: $(cat out.log)"
done
timeout 20 "$xpbd" --json /nonexistent-dir/x.json >out.log 2>&1
rc=$?
((rc == 1)) || fail "--json /nonexistent-dir/x.json: exit status $rc, expected 1 (124: it ran)"
grep -qF "'/nonexistent-dir/x.json': No such file or directory" out.log || fail "the message: $(cat out.log)"
echo "PASS (xpbd smoke): table and JSON written, bad options refused before running"
