#!/usr/bin/python3
"""Turns kernel_bench's JSON (--benchmark_out=F --benchmark_out_format=json) into
the Markdown tables of docs/bench-kernel.md: ms per frame and constraint
projections per second, with the ratio to the paper's C++ (5.5 M/s); with
--beside, the orders beside the fused reference at each mesh and iteration
count measured (the reference's rate over theirs, on as many threads)."""
import json
import sys

PAPER_CPP = 5.5e6


# --beside: each row's name, and the reference it is set against.
BESIDE = [
    ("ReferenceFused1T", "ReferenceFused1T"),
    ("Jacobi1T", "ReferenceFused1T"),
    ("GaussSeidel1T", "ReferenceFused1T"),
    ("ColoredGs1T", "ReferenceFused1T"),
    ("TextbookJacobi1T", "ReferenceFused1T"),
    ("TextbookGaussSeidel1T", "ReferenceFused1T"),
    ("TextbookColoredGs1T", "ReferenceFused1T"),
    ("ReferenceFusedAllT", "ReferenceFusedAllT"),
    ("TextbookJacobiAllT", "ReferenceFusedAllT"),
    ("TextbookColoredGsAllT", "ReferenceFusedAllT"),
]


def beside(rows):
    for (n, it), cols in sorted(rows.items()):
        if "ReferenceFused1T" not in cols:
            continue
        print(f"\n{n}x{n}, {it} iteration{'s' if it != 1 else ''} a frame:\n")
        print("| kernel | ms a frame | M proj/s | reference's rate over this one |")
        print("| --- | --- | --- | --- |")
        for name, ref in BESIDE:
            if name not in cols:
                continue
            ms, rate = cols[name]
            ratio = f"{cols[ref][1] / rate:.2f}x" if ref in cols and name != ref else "-"
            print(f"| {name} | {ms:.3g} | {rate / 1e6:.0f} | {ratio} |")


def main():
    args = sys.argv[1:]
    side = "--beside" in args
    args = [a for a in args if a != "--beside"]
    if len(args) != 1:
        sys.exit("usage: kernel_report.py [--beside] BENCH.json")
    try:
        with open(args[0]) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"kernel_report.py: cannot read {args[0]}: {e}")
    rows = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name, *args = b["run_name"].split("/")
        params = dict(a.split(":") for a in args if ":" in a)
        key = (int(params["n"]), int(params["iters"]))
        ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] / 1e6
        rows.setdefault(key, {})[name.removeprefix("BM_")] = (ms, b["proj/s"])
    if side:
        beside(rows)
        return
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
