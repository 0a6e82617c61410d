#!/usr/bin/python3
"""Turns kernel_bench's JSON (--benchmark_out=F --benchmark_out_format=json) into
the Markdown table of docs/bench-kernel.md: ms per frame and constraint
projections per second, with the ratio to the paper's C++ (5.5 M/s)."""
import json
import sys

PAPER_CPP = 5.5e6


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: kernel_report.py BENCH.json")
    try:
        with open(sys.argv[1]) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"kernel_report.py: cannot read {sys.argv[1]}: {e}")
    rows = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name, *args = b["run_name"].split("/")
        params = dict(a.split(":") for a in args if ":" in a)
        key = (int(params["n"]), int(params["iters"]))
        ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] / 1e6
        rows.setdefault(key, {})[name.removeprefix("BM_")] = (ms, b["proj/s"])
    names = ["ReferenceScalar", "ReferenceFused1T", "ReferenceFusedAllT", "ColoredGs1T"]
    print("| mesh | iterations | " + " | ".join(f"{n} ms (M proj/s, x paper C++)" for n in names) + " |")
    print("| --- | --- |" + " --- |" * len(names))
    for (n, it), cols in sorted(rows.items()):
        cells = []
        for name in names:
            if name in cols:
                ms, rate = cols[name]
                cells.append(f"{ms:.3g} ({rate / 1e6:.0f}, {rate / PAPER_CPP:.0f}x)")
            else:
                cells.append("-")
        print(f"| {n}x{n} | {it} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
