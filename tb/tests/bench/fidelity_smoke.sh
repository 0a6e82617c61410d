#!/usr/bin/env bash
# Smoke test of bench/fidelity.py: its --quick matrix (a tiny mesh, the default
# loosely timed fidelity and the cycle-stepped one, two variants) against a
# clothsim binary; the CSV, JSON and PNG exist and agree, the cycle-stepped
# kernel cycles equal the loosely timed ones (and every latency error is zero),
# bad usage exits 2 and a binary that fails exits 1.
#
# Usage: fidelity_smoke.sh CLOTHSIM_PATH SCRIPT_PATH WORKDIR
set -u

if [ $# -ne 3 ]; then
  echo "usage: fidelity_smoke.sh CLOTHSIM_PATH SCRIPT_PATH WORKDIR" >&2
  exit 2
fi
clothsim=$1
script=$2
work=$3
py=/usr/bin/python3

fail() {
  echo "fidelity_smoke: FAIL: $*" >&2
  exit 1
}

[ -x "$clothsim" ] || fail "$clothsim: not an executable"
[ -f "$script" ] || fail "$script: no such file"
rm -rf "$work"
mkdir -p "$work" || fail "cannot create $work"
out=$work/out

# The quick matrix.
"$py" "$script" --clothsim "$clothsim" --out "$out" --quick --nice 0 >"$work/quick.log" 2>&1
rc=$?
[ $rc -eq 0 ] || { cat "$work/quick.log" >&2; fail "--quick exited $rc"; }
for f in fidelity.csv fidelity.json fidelity.png; do
  [ -s "$out/$f" ] || fail "$out/$f missing or empty"
done
ls -a "$out" | grep -q '\.tmp$' && fail "a temporary file was left in $out"

"$py" - "$out" <<'EOF' || fail "the outputs disagree (above)"
import csv, json, math, sys

out = sys.argv[1]
errors = []
with open(f"{out}/fidelity.png", "rb") as f:
    if f.read(8) != b"\x89PNG\r\n\x1a\n":
        errors.append("fidelity.png is not a PNG")
with open(f"{out}/fidelity.csv", newline="") as f:
    rows = list(csv.DictReader(f))
with open(f"{out}/fidelity.json") as f:
    doc = json.load(f)
jrows = doc["rows"]
if not rows:
    errors.append("fidelity.csv has no rows")
if len(rows) != len(jrows):
    errors.append(f"{len(rows)} CSV rows, {len(jrows)} JSON rows")
if list(rows[0].keys()) != doc["columns"]:
    errors.append(f"CSV header {list(rows[0].keys())} is not the JSON's columns {doc['columns']}")


def same(c, j):
    if j is None:
        return c == ""
    if isinstance(j, bool):
        return c == str(j)
    if isinstance(j, (int, float)):
        try:
            return math.isclose(float(c), float(j), rel_tol=0, abs_tol=0)
        except ValueError:
            return False
    return c == str(j)


for k, (c, j) in enumerate(zip(rows, jrows)):
    for col in doc["columns"]:
        if not same(c[col], j.get(col)):
            errors.append(f"row {k} column {col}: CSV '{c[col]}', JSON {j.get(col)!r}")
fids = {r["fidelity"] for r in rows}
if fids != {"lt-q1000", "ca"}:
    errors.append(f"fidelities {sorted(fids)}, expected ca and lt-q1000")
variants = {r["variant"] for r in rows}
if not 1 <= len(variants) <= 2:
    errors.append(f"variants {sorted(variants)}: expected 1 or 2")
by = {(r["fidelity"], r["variant"], r["mesh"]): r for r in rows}
for r in rows:
    if r["status"] != "ok":
        errors.append(f"{r['variant']} {r['mesh']} {r['fidelity']}: status {r['status']} ({r['message']})")
        continue
    if int(r["frames"]) < 2:
        errors.append(f"{r['variant']} {r['fidelity']}: only {r['frames']} frame(s)")
    if not float(r["wall_s_per_frame"]) >= 0:
        errors.append(f"{r['variant']} {r['fidelity']}: wall_s_per_frame {r['wall_s_per_frame']}")
    ca = by.get(("ca", r["variant"], r["mesh"]))
    if ca is None or ca["status"] != "ok":
        errors.append(f"{r['variant']} {r['mesh']}: no cycle-stepped run")
        continue
    if int(r["kernel_cycles"]) != int(ca["kernel_cycles"]) or int(r["kernel_cycles"]) <= 0:
        errors.append(f"{r['variant']} {r['mesh']} {r['fidelity']}: kernel cycles {r['kernel_cycles']}, "
                      f"cycle-stepped {ca['kernel_cycles']}")
    for col in ("kernel_err_cycles", "frame_err_ns", "host_err_ns", "frame_err_same_host_ns", "host_err_same_host_ns"):
        if r[col] == "" or float(r[col]) != 0:
            errors.append(f"{r['variant']} {r['mesh']} {r['fidelity']}: {col} = '{r[col]}', expected 0")
for j in jrows:
    pf = j.get("per_frame")
    if j["status"] == "ok" and (not pf or len(pf["kernel_cycles"]) != j["frames"]):
        errors.append(f"{j['variant']} {j['fidelity']}: per-frame values missing in the JSON")
if errors:
    print("\n".join(errors), file=sys.stderr)
    sys.exit(1)
print(f"fidelity_smoke: {len(rows)} rows agree; cycle-stepped kernel cycles = loosely timed")
EOF

# Bad usage: exit 2, nothing written.
"$py" "$script" --clothsim "$clothsim" --out "$work/bad" --meshes 16,x >"$work/bad.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "--meshes 16,x exited $rc, expected 2"
grep -q -- "--meshes" "$work/bad.log" || fail "the bad-usage message does not name --meshes"
[ ! -e "$work/bad/fidelity.csv" ] || fail "bad usage wrote $work/bad/fidelity.csv"
"$py" "$script" --out "$work/bad" >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "a missing --clothsim exited $rc, expected 2"

# A binary that fails: exit 1 with a message naming it.
printf '#!/bin/sh\necho "broken on purpose" >&2\nexit 3\n' >"$work/broken"
chmod +x "$work/broken"
"$py" "$script" --clothsim "$work/broken" --out "$work/broken-out" --quick >"$work/broken.log" 2>&1
rc=$?
[ $rc -eq 1 ] || fail "a failing binary exited $rc, expected 1"
grep -q "broken" "$work/broken.log" || fail "the failing-binary message does not name the binary or its error"
"$py" "$script" --clothsim "$work/no-such-binary" --out "$work/broken-out" --quick >/dev/null 2>&1
rc=$?
[ $rc -eq 1 ] || fail "a missing binary exited $rc, expected 1"

[ ! -e "$work/broken-out" ] || fail "a failing binary left $work/broken-out"

# A binary that lists its variants but fails every run: the failures are
# recorded in the outputs, and the exit status is 1.
printf '#!/bin/sh\nif [ "$1" = "--list-variants" ]; then exec "%s" "$@"; fi\necho "clothsim: error: run broken on purpose" >&2\nexit 1\n' \
  "$clothsim" >"$work/runfails"
chmod +x "$work/runfails"
"$py" "$script" --clothsim "$work/runfails" --out "$work/runfails-out" --quick --nice 0 >"$work/runfails.log" 2>&1
rc=$?
[ $rc -eq 1 ] || fail "a binary whose runs fail exited $rc, expected 1"
grep -q "FAILED" "$work/runfails.log" || fail "the failed runs are not reported on stderr"
grep -q "run broken on purpose" "$work/runfails-out/fidelity.csv" || fail "the failed runs are not recorded in the CSV"

echo "fidelity_smoke: ok"
