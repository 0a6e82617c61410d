#!/usr/bin/python3
"""Smoke test of bench/pareto: a quick grid at 16x16, then its outputs.

    pareto_smoke.py PARETO_BINARY PLOT_SCRIPT WORKDIR CLOTHSIM SCENES_DIR

Checks that pareto-SCENE.csv, .json and .png exist for both scenes, that the
CSV and the JSON hold the same rows, that each scene has at least 5 variants
and 6 budgets (substeps x iterations), that the hardware variants have cycles
and the CPU-only kernels none, that every error is finite and non-negative,
that the CSV and the JSON are committed as one set, that a bad option exits
with status 2 and the usage, and that the plot script
(scripts/plot_pareto.py) refuses a bad report with status 1 and bad usage with
status 2, and that a few hardware rows' cycles are what `clothsim run` gives
for the same frame. Exit 0 when all hold.
"""

import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cli"))
from report_units import json_units_problems, units_problems  # noqa: E402

ERRORS = ["stretch_mean_frac", "stretch_max_avg_frac", "stretch_max_frac", "edge_mean_frac", "bend_mean_frac",
          "diagonal_mean_frac", "edge_max_avg_frac", "bend_max_avg_frac", "diagonal_max_avg_frac", "max_penetration_m",
          "max_energy_growth_frac", "non_finite", "dist_max_m", "dist_rms_m", "dist_before_contact_m"]
CPU_ONLY = {"jacobi", "gauss-seidel"}
failures = []


def check(cond, message):
    if not cond:
        failures.append(message)
    return cond


def same(a, b):
    """A CSV field against a JSON value: empty is null, numbers to 9 significant digits."""
    if b is None:
        return a == ""
    if isinstance(b, str):
        return a == b
    try:
        x = float(a)
    except ValueError:
        return False
    return math.isclose(x, float(b), rel_tol=1e-8, abs_tol=1e-300)


def check_scene(work, scene):
    stem = os.path.join(work, f"pareto-{scene}")
    for ext in ("csv", "json", "png"):
        check(os.path.isfile(f"{stem}.{ext}"), f"{scene}: {stem}.{ext} missing")
    if failures:
        return
    with open(f"{stem}.png", "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{scene}: {stem}.png is not a PNG")
    with open(f"{stem}.json", encoding="utf-8") as f:
        doc = json.load(f)
    with open(f"{stem}.csv", newline="", encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    rows = doc["rows"]
    check(doc["scene"] == scene, f"{scene}: the JSON names scene {doc['scene']}")
    check(doc["mesh"] == 16, f"{scene}: mesh {doc['mesh']}, not 16")
    check(len(rows) == len(table), f"{scene}: {len(rows)} JSON rows, {len(table)} CSV rows")
    check(list(table[0].keys()) == doc["columns"], f"{scene}: CSV header {list(table[0].keys())} != JSON columns")
    for i, (j, c) in enumerate(zip(rows, table)):
        for key in doc["columns"]:
            check(same(c[key], j[key]), f"{scene}: row {i} {key}: CSV '{c[key]}' vs JSON {j[key]!r}")
    variants = {r["variant"] for r in rows}
    budgets = {(r["substeps"], r["iterations"]) for r in rows}
    check(len(variants) >= 5, f"{scene}: only {len(variants)} variants: {sorted(variants)}")
    check(len(budgets) >= 6, f"{scene}: only {len(budgets)} budgets: {sorted(budgets)}")
    for r in rows:
        where = f"{scene}: {r['variant']} {r['substeps']}x{r['iterations']} {r['rsqrt']}"
        if r["variant"] in CPU_ONLY:
            check(r["cycles_per_frame"] is None and r["modelled_ms"] is None, f"{where}: a CPU kernel with cycles")
        else:
            ok = isinstance(r["cycles_per_frame"], int) and r["cycles_per_frame"] > 0
            if check(ok, f"{where}: no cycles"):
                check(math.isclose(r["modelled_ms"], r["cycles_per_frame"] * doc["clock_ns"] * 1e-6),
                      f"{where}: modelled_ms {r['modelled_ms']} is not cycles x clock")
        for key in ("native_ms", "native_min_ms"):
            check(isinstance(r[key], (int, float)) and r[key] > 0, f"{where}: {key} {r[key]}")
        check(r["native_min_ms"] <= r["native_ms"], f"{where}: fastest frame slower than the median")
        for key in ERRORS:
            v = r[key]
            check(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0, f"{where}: {key} = {v!r}")
        check(r["non_finite"] == 0, f"{where}: {r['non_finite']} non-finite vertices")
    if scene == "paper":
        check(any(r["variant"] == "paper" and r["iterations"] == 96 for r in rows), "paper: no paper 1x96 row")
        check(doc["paper_design"] == {"variant": "paper", "substeps": 1, "iterations": 96, "rsqrt": "quake1"},
              f"paper: paper_design is {doc['paper_design']}")
    check(doc["converged"]["stretch_mean_frac"] >= 0,
          f"{scene}: converged stretch {doc['converged']['stretch_mean_frac']}")
    # Every column and every number of the JSON says its unit (tb/report.hpp).
    check(not units_problems(list(table[0].keys())), f"{scene}: columns without a unit: "
          f"{units_problems(list(table[0].keys()))}")
    check(not json_units_problems(doc), f"{scene}: JSON numbers without a unit: {json_units_problems(doc)[:8]}")
    check("rule" in doc.get("units", {}), f"{scene}: no units legend in the JSON")
    check(doc["horizon"]["last_frame"] >= doc["horizon"]["first_frame"], f"{scene}: empty horizon {doc['horizon']}")


def check_cycles_are_clothsim_runs(work, clothsim, scenes_dir):
    """A few hardware rows' cycles against `clothsim run` of the same frame
    (the scene with the row's order, rsqrt, substeps and iterations)."""
    picks = {"drape": [("pipelined", 4, 1, "exact"), ("streaming:4", 2, 1, "exact"), ("paper", 1, 2, "exact"),
                       ("multi-pe:4", 4, 1, "quake1")],
             "paper": [("paper", 1, 96, "quake1"), ("streaming:4", 1, 4, "quake1")]}
    for scene, rows in picks.items():
        with open(os.path.join(work, f"pareto-{scene}.json"), encoding="utf-8") as f:
            doc = json.load(f)
        with open(os.path.join(scenes_dir, scene + ".json"), encoding="utf-8") as f:
            base = json.load(f)
        for variant, sub, it, rsqrt in rows:
            row = [r for r in doc["rows"] if (r["variant"], r["substeps"], r["iterations"], r["rsqrt"]) ==
                   (variant, sub, it, rsqrt)]
            if not check(len(row) == 1, f"{scene}: no row {variant} {sub}x{it} {rsqrt}"):
                continue
            row = row[0]
            file = os.path.join(work, f"{scene}-{variant.replace(':', '-')}.json")
            with open(file, "w", encoding="utf-8") as f:
                json.dump(dict(base, solver=row["solver"], rsqrt=rsqrt) if base.get("model") == "textbook" else base, f)
            cmd = [clothsim, "run", "--scene", file, "--variant", variant, "--mesh", str(doc["mesh"]),
                   "--iterations", str(it), "--substeps", str(sub), "--frames", "1", "--timing-only"]
            out = subprocess.run(cmd, capture_output=True, text=True)
            m = re.search(r"kernel latency \(ap_start to ap_done\): (\d+) cycles", out.stdout)
            if check(out.returncode == 0 and m, f"{' '.join(cmd)}: exit {out.returncode}: {out.stdout}{out.stderr}"):
                check(int(m.group(1)) == row["cycles_per_frame"],
                      f"{scene}: {variant} {sub}x{it} {rsqrt}: pareto has {row['cycles_per_frame']} cycles, "
                      f"clothsim run {m.group(1)}")


def main(argv):
    if len(argv) != 5:
        print("usage: pareto_smoke.py PARETO_BINARY PLOT_SCRIPT WORKDIR CLOTHSIM SCENES_DIR", file=sys.stderr)
        return 2
    binary, script, work, clothsim, scenes_dir = argv
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run = subprocess.run([binary, "--quick", "--mesh", "16", "--out", work], capture_output=True, text=True)
    if run.returncode != 0:
        print(f"pareto exited with {run.returncode}\n{run.stdout}\n{run.stderr}", file=sys.stderr)
        return 1
    for scene in ("drape", "paper"):
        check_scene(work, scene)
    if not failures:
        check_cycles_are_clothsim_runs(work, clothsim, scenes_dir)
    leftovers = [n for n in os.listdir(work) if ".tmp" in n]
    check(not leftovers, f"temporary files left behind: {leftovers}")

    # The CSV and the JSON are one set: with the JSON's path taken by a folder the
    # run fails naming it, and the CSV of the earlier run is kept as it was.
    one = os.path.join(work, "one_set")
    os.makedirs(os.path.join(one, "pareto-paper.json"))
    with open(os.path.join(one, "pareto-paper.csv"), "w", encoding="utf-8") as f:
        f.write("old\n")
    bad = subprocess.run([binary, "--quick", "--mesh", "8", "--scene", "paper", "--budgets", "1x1", "--no-plot",
                          "--out", one], capture_output=True, text=True)
    check(bad.returncode == 1 and "pareto-paper.json" in bad.stderr,
          f"JSON path a folder: status {bad.returncode}, {bad.stderr!r}")
    with open(os.path.join(one, "pareto-paper.csv"), encoding="utf-8") as f:
        check(f.read() == "old\n", "the CSV was replaced though its JSON failed (not one set)")
    check(sorted(os.listdir(one)) == ["pareto-paper.csv", "pareto-paper.json"],
          f"left behind: {sorted(os.listdir(one))}")

    bad = subprocess.run([binary, "--mesh", "1"], capture_output=True, text=True)
    check(bad.returncode == 2, f"--mesh 1 exited with {bad.returncode}, not 2")
    check("error" in bad.stderr and "--scene" in bad.stderr, f"--mesh 1: no message and usage: {bad.stderr!r}")
    bad = subprocess.run([binary, "--scene", "paper", "--budgets", "4x2", "--out", work], capture_output=True,
                         text=True)
    check(bad.returncode == 2 and "one step" in bad.stderr, f"paper with 4 substeps: {bad.returncode} {bad.stderr!r}")

    # A run that blows up (the reference model with a relaxation of 4) prints
    # "diverged", not a twenty-digit percentage.
    scene = os.path.join(work, "blowup.json")
    with open(scene, "w") as f:
        json.dump({"name": "blowup", "n": 8, "relaxation": 4.0}, f)
    blow = subprocess.run([binary, "--scene", scene, "--frames", "60", "--budgets", "1x8", "--variants", "paper",
                           "--no-plot", "--out", os.path.join(work, "blowup")], capture_output=True, text=True)
    check(blow.returncode == 0 and "stretch mean diverged" in blow.stdout,
          f"a blown-up run: {blow.returncode} {blow.stdout[-400:]!r} {blow.stderr[-400:]!r}")

    # The plot script on its own: a report without rows, a row with a negative
    # error, and no arguments at all.
    for name, doc in (("norows.json", {"tool": "pareto"}),
                      ("negative.json", {"rows": [{"variant": "paper", "kernel": "reference", "rsqrt": "exact",
                                                   "substeps": 1, "iterations": 1, "modelled_ms": 1.0,
                                                   "native_ms": 1.0, "stretch_mean_frac": -1.0}]})):
        path = os.path.join(work, name)
        with open(path, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        png = os.path.join(work, name + ".png")
        plot = subprocess.run([sys.executable, script, path, png], capture_output=True, text=True)
        check(plot.returncode == 1 and "plot_pareto: error:" in plot.stderr,
              f"plot of {name}: status {plot.returncode}, {plot.stderr!r}")
        check(not os.path.exists(png), f"plot of {name} left {png}")
    plot = subprocess.run([sys.executable, script], capture_output=True, text=True)
    check(plot.returncode == 2 and "usage" in plot.stderr, f"plot without arguments: status {plot.returncode}")

    for f in failures:
        print(f"FAIL: {f}", file=sys.stderr)
    if not failures:
        print("pareto smoke test: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
