#!/usr/bin/python3
"""Markdown table of every variant at every mesh from a sweep report
(clothsim sweep --report sweep.csv) and the native reference kernel's frame
time from kernel_bench's JSON (BM_ReferenceFused1T, one iteration): cycles, ms
at 100 MHz, resources, fit, speed-up over `paper` and over the native kernel."""
import csv
import json
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: variants_table.py SWEEP.csv BENCH.json")
    try:
        with open(sys.argv[1]) as f:
            rows = list(csv.DictReader(f))
        with open(sys.argv[2]) as f:
            bench = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"variants_table.py: {e}")
    native = {}
    for b in bench.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name, *args = b["run_name"].split("/")
        params = dict(a.split(":") for a in args if ":" in a)
        if name == "BM_ReferenceFused1T" and params.get("iters") == "1":
            ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] / 1e6
            native[int(params["n"])] = ms
    rows = [r for r in rows if r["iterations"] == "1"]  # the native figures are for one iteration
    paper = {int(r["mesh"]): float(r["kernel_ms"]) for r in rows if r["variant"] == "paper"}
    print("| variant | mesh | kernel cycles | ms at 100 MHz | fits | BRAM_18K | URAM | DSP | x paper | x native (1 thread) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        n = int(r["mesh"])
        ms = float(r["kernel_ms"])
        xp = f"{paper[n] / ms:.1f}" if n in paper and ms > 0 else "-"
        xn = f"{native[n] / ms:.2f}" if n in native and ms > 0 else "-"
        print(f"| {r['variant']} | {n}x{n} | {int(r['kernel_cycles']):,} | {ms:.3f} | {r['fits']} | "
              f"{int(r['bram18k']):,} | {int(r['uram']):,} | {r['dsp']} | {xp} | {xn} |")


if __name__ == "__main__":
    main()
