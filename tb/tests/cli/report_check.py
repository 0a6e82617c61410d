#!/usr/bin/python3
"""Checks that clothsim's CSV and JSON reports carry the same numbers, and that
every column and JSON number says its unit (report_units.py).

usage: report_check.py sweep PATH.csv   (PATH.csv, PATH-phases.csv, PATH-native.csv, PATH.json)
       report_check.py run PATH.csv     (PATH.csv, PATH-phases.csv, PATH.json)"""
import csv
import json
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_units import json_units_problems, units_problems  # noqa: E402


def fail(msg):
    print(f"report_check: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def same(a, b, what):
    if a is None and b in ("nan", "inf", "-inf"):
        return  # JSON has no NaN or Inf: null there, the value in the CSV
    if a is None or b is None or (isinstance(b, str) and b == ""):
        if not (a in (None, "") and b in (None, "")):
            fail(f"{what}: {a!r} against {b!r}")
        return
    x, y = float(a), float(b)
    if not (math.isclose(x, y, rel_tol=1e-6, abs_tol=1e-9) or (math.isnan(x) and math.isnan(y))):
        fail(f"{what}: JSON {a!r}, CSV {b!r}")


def rows(path):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            out = list(reader)
    except OSError as e:
        fail(f"cannot read {path}: {e}")
    bad = units_problems(reader.fieldnames or [])
    if bad:
        fail(f"{path}: columns without a unit: {', '.join(bad)} (end them with a unit, tb/report.hpp)")
    return out


def stem(path):
    base, ext = os.path.splitext(path)
    return base, ext


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("sweep", "run"):
        fail("usage: report_check.py sweep|run PATH.csv")
    kind, path = sys.argv[1], sys.argv[2]
    base, ext = stem(path)
    try:
        j = json.load(open(base + ".json"))
    except (OSError, ValueError) as e:
        fail(f"cannot read {base}.json: {e}")
    bad = json_units_problems(j)
    if bad:
        fail(f"{base}.json: numbers without a unit: {', '.join(bad[:8])} (tb/report.hpp)")
    if "rule" not in j.get("units", {}) or "_ms" not in j["units"]:
        fail(f"{base}.json: no units legend")
    main_rows = rows(path)
    phase_rows = rows(base + "-phases" + ext)
    checked = 0
    if kind == "sweep":
        pts = j["points"]
        if len(pts) != len(main_rows) or not pts:
            fail(f"{len(pts)} points in the JSON, {len(main_rows)} rows in the CSV")
        for p, r in zip(pts, main_rows):
            if (p["variant"], str(p["mesh"]), str(p["iterations"])) != (r["variant"], r["mesh"], r["iterations"]):
                fail(f"point order differs: {p['variant']} {p['mesh']} against {r['variant']} {r['mesh']}")
            for key in ("kernel_cycles", "kernel_ms", "published_ms", "frame_cycles", "frame_ms", "bram18k", "uram",
                        "dsp", "wall_s", "ref_max_distance_m", "ref_rms_distance_m", "non_finite_frame",
                        "non_finite_vertex"):
                same(p[key], r[key], f"{p['variant']} {p['mesh']}x{p['iterations']} {key}")
                checked += 1
            if ("yes" if p["fits"] else "no") != r["fits"]:
                fail(f"fits differs for {p['variant']} {p['mesh']}")
        flat = [(p["variant"], p["mesh"], p["iterations"], ph["name"], ph["cycles"]) for p in pts for ph in p["phases"]]
        csv_flat = [(r["variant"], int(r["mesh"]), int(r["iterations"]), r["phase"], int(r["cycles"])) for r in phase_rows]
        if flat != csv_flat:
            fail("the phases differ between the JSON and the -phases CSV")
        native_rows = rows(base + "-native" + ext)
        if len(native_rows) != len(j["native"]):
            fail(f"{len(j['native'])} native timings in the JSON, {len(native_rows)} in the CSV")
        for t, r in zip(j["native"], native_rows):
            for key in ("mesh", "iterations", "threads", "ms_per_frame", "frames"):
                same(t[key], r[key], f"native {t['mesh']} {key}")
                checked += 1
    else:
        frames = j["frames"]
        if len(frames) != len(main_rows) or not frames:
            fail(f"{len(frames)} frames in the JSON, {len(main_rows)} rows in the CSV")
        for f, r in zip(frames, main_rows):
            for key in ("frame", "kernel_cycles", "kernel_ms", "host_seen_ms", "frame_ms", "wall_ms",
                        "penetration_m", "non_finite"):
                same(f[key], r[key], f"frame {f['frame']} {key}")
                checked += 1
            for fam in ("edge", "bend", "diagonal"):
                for stat in ("mean", "p99", "max"):
                    same(f["stretch_frac"][fam][stat], r[f"{fam}_{stat}_frac"], f"frame {f['frame']} {fam}_{stat}_frac")
                    checked += 1
            for key, col in (("kinetic", "kinetic_j_per_kg"), ("potential", "potential_j_per_kg"),
                             ("total", "energy_j_per_kg")):
                same(f["energy_j_per_kg"][key], r[col], f"frame {f['frame']} energy {key}")
                checked += 1
        flat = [(f["frame"], ph["name"], ph["cycles"]) for f in frames for ph in f["phases"]]
        csv_flat = [(int(r["frame"]), r["phase"], int(r["cycles"])) for r in phase_rows]
        if flat != csv_flat:
            fail("the phases differ between the JSON and the -phases CSV")
    print(f"report_check: {checked} numbers and {len(phase_rows)} phase rows agree between CSV and JSON")


if __name__ == "__main__":
    main()
