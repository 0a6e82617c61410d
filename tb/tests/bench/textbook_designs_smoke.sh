#!/usr/bin/env bash
# Smoke test of bench/textbook_designs.py on tiny meshes: every design appears
# in the order it carries with its latency, resources, fit and the CPU ratio;
# the error table names every order; the JSON holds the same; --markdown
# rewrites only what is between its markers; bad usage exits 2.
#
# Usage: textbook_designs_smoke.sh CLOTHSIM_PATH SCRIPT_PATH WORKDIR
set -u
if [ $# -ne 3 ]; then
  echo "usage: textbook_designs_smoke.sh CLOTHSIM_PATH SCRIPT_PATH WORKDIR" >&2
  exit 2
fi
clothsim=$1
script=$2
work=$3
py=/usr/bin/python3
fail() {
  echo "textbook_designs_smoke: FAIL: $*" >&2
  exit 1
}
rm -rf "$work" && mkdir -p "$work" || fail "cannot create $work"
cd "$work" || fail "cannot enter $work"

printf 'before\n<!-- textbook-designs:begin: rendered by bench/textbook_designs.py; do not edit by hand -->\nold\n<!-- textbook-designs:end -->\nafter\n' >doc.md
$py "$script" --clothsim "$clothsim" --meshes 16,24 --error-mesh 12 --error-frames 30 --json t.json \
  --markdown doc.md >out.txt 2>&1 || fail "the small run failed: $(cat out.txt)"
[[ $(head -n 1 doc.md) == before && $(tail -n 1 doc.md) == after ]] || fail "--markdown touched what is outside the markers"
! grep -q '^old$' doc.md || fail "--markdown kept the old table"
for row in '`pipelined` | colored-gs | 16x16' '`multi-pe:4` | colored-gs | 24x24' '`paper` | gauss-seidel | 16x16' \
  '`streaming:4` | jacobi | 24x24'; do
  grep -qF "| $row |" doc.md || fail "no row '$row' in the table: $(cat doc.md)"
done
for order in colored-gs gauss-seidel jacobi; do
  grep -qE "^\| $order \| [0-9.]+ % \| [0-9.]+ % \| (yes|no) \|$" doc.md || fail "no error row for $order"
done
$py - t.json <<'PY' || fail "t.json: $(head -c 600 t.json)"
import json, math, sys
d = json.load(open(sys.argv[1]))
orders = {p["order"] for p in d["points"]}
assert orders == {"colored-gs", "gauss-seidel", "jacobi"}, orders
for p in d["points"]:
    assert p["frame_ms"] >= p["kernel_ms"] > 0 and p["cpu_1t_ms"] > 0, p
    assert math.isclose(p["x_cpu_1t"], p["cpu_1t_ms"] / p["frame_ms"]), p
    assert p["native_kernel"] == p["order"], p
assert set(d["errors_pct"]) == orders and all(e["frames"] == 30 for e in d["errors_pct"].values()), d["errors_pct"]
PY
! compgen -G "*.tmp" >/dev/null || fail "temporary files left"
for bad in "--meshes 16,16" "--meshes x" "--error-mesh 1" "--error-frames 0" "--scene paper" "--scene nosuch" \
  "--markdown nosuch.md"; do
  # shellcheck disable=SC2086
  $py "$script" --clothsim "$clothsim" $bad >bad.txt 2>&1
  rc=$?
  ((rc == 2)) || fail "textbook_designs.py $bad exited with $rc, expected 2: $(cat bad.txt)"
done
echo "textbook_designs_smoke: pass"
