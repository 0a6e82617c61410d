#!/usr/bin/env bash
# Smoke test of bench/soc_bench.py on a tiny mesh: the table and the JSON name
# every variant asked for, each with its functional kernel and its frame
# times; a design that does not fit is listed as refused; bad usage exits 2.
#
# Usage: soc_bench_smoke.sh CLOTHSIM_PATH SCRIPT_PATH WORKDIR
set -u
if [ $# -ne 3 ]; then
  echo "usage: soc_bench_smoke.sh CLOTHSIM_PATH SCRIPT_PATH WORKDIR" >&2
  exit 2
fi
clothsim=$1
script=$2
work=$3
py=/usr/bin/python3
fail() {
  echo "soc_bench_smoke: FAIL: $*" >&2
  exit 1
}
rm -rf "$work" && mkdir -p "$work" || fail "cannot create $work"
cd "$work" || fail "cannot enter $work"

$py "$script" --clothsim "$clothsim" --mesh 24 --iterations 4 --lo 1 --hi 3 --timing-hi 5 --repeats 1 \
  --variants paper,pipelined,streaming:4 --json small.json >small.txt 2>&1 || fail "the small run failed: $(cat small.txt)"
$py - small.json <<'PY' || fail "small.json: $(cat small.json)"
import json, math, sys
d = json.load(open(sys.argv[1]))
rows = {r["variant"]: r for r in d["variants"]}
assert list(rows) == ["paper", "pipelined", "streaming:4"], rows
assert rows["pipelined"]["kernel"] == "colored-gs" and rows["paper"]["kernel"] == "reference", rows
for r in rows.values():  # a tiny mesh: the times are noise, but they are there
    assert r["fits"] and all(math.isfinite(r[k]["median_s"]) for k in ("soc", "timing_only")), r
    assert math.isfinite(r["x_native"]), r
assert set(d["native"]) == {"reference", "colored-gs"}, d["native"]
PY
grep -q "| pipelined | colored-gs |" small.txt || fail "the table misses pipelined: $(cat small.txt)"

# At 1024x1024 the paper's design does not fit the VU9P: refused, not timed.
$py "$script" --clothsim "$clothsim" --mesh 1024 --lo 1 --hi 2 --repeats 1 --variants paper --json big.json >big.txt 2>&1 ||
  fail "the refused run failed: $(cat big.txt)"
grep -q "| paper | | does not fit |" big.txt || fail "paper at 1024 not listed as refused: $(cat big.txt)"
$py -c 'import json,sys; r = json.load(open("big.json"))["variants"][0]; assert not r["fits"] and "does not fit" in r["reason"], r' ||
  fail "big.json: $(cat big.json)"

for bad in "--lo 3 --hi 2" "--repeats 0" "--mesh 1"; do
  # shellcheck disable=SC2086
  $py "$script" --clothsim "$clothsim" $bad >/dev/null 2>&1
  rc=$?
  [ $rc -eq 2 ] || fail "$bad exited with $rc, expected 2"
done
$py "$script" --clothsim /nonexistent >/dev/null 2>&1
[ $? -eq 2 ] || fail "a missing binary is not refused with 2"
echo "soc_bench_smoke: PASS"
