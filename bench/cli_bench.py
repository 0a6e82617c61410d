#!/usr/bin/python3
"""The CLI's frame time against the kernel benchmark's (docs/bench-kernel.md, "The CLI").

Runs `clothsim run --native --scene paper --mesh N --iterations 1 --threads 1 --quiet`
with --frames LO and --frames HI (the difference cancels start-up and exit), with
and without --report, REPEATS times each; the median of (t_HI - t_LO) / (HI - LO)
is the CLI's frame time. kernel_bench's BM_ReferenceFused1T/n:N/iters:1 (the paper scene's
kernel, `reference`, one thread, one iteration) gives the kernel's.

  /usr/bin/python3 bench/cli_bench.py [--build build/release] [--mesh 1024] [--lo 10] [--hi 40] [--repeats 5]
"""
import argparse
import json
import os
import subprocess
import tempfile

from frame_timing import per_frame  # bench/frame_timing.py, beside this script


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--mesh", type=int, default=1024)
    ap.add_argument("--lo", type=int, default=10)
    ap.add_argument("--hi", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    clothsim = os.path.join(a.build, "tb", "clothsim")
    bench = os.path.join(a.build, "bench", "kernel_bench")
    base = [clothsim, "run", "--native", "--scene", "paper", "--mesh", str(a.mesh), "--iterations", "1",
            "--threads", "1", "--quiet"]
    with tempfile.TemporaryDirectory() as tmp:
        report = ["--report", os.path.join(tmp, "run.csv")]
        rows = {}
        for name, extra in (("no report", []), ("--report", report)):
            t = per_frame(base + extra, a.lo, a.hi, a.repeats)
            rows[name] = (t["median_s"], t["startup_s"], t["min_s"], t["max_s"])
        out = os.path.join(tmp, "bench.json")
        subprocess.run([bench, f"--benchmark_filter=^BM_ReferenceFused1T/n:{a.mesh}/iters:1/real_time$", "--benchmark_repetitions=5",
                        "--benchmark_report_aggregates_only=true", f"--benchmark_out={out}",
                        "--benchmark_out_format=json"], check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            runs = json.load(f)["benchmarks"]
        med = next(r for r in runs if r.get("aggregate_name") == "median")
        scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[med["time_unit"]]
        kernel_s = med["real_time"] * scale
    print(f"paper {a.mesh}x{a.mesh}, 1 iteration, 1 thread; frames {a.hi} - {a.lo}, median of {a.repeats}")
    print(f"kernel_bench BM_ReferenceFused1T/n:{a.mesh}/iters:1 (median of 5): {kernel_s * 1e3:.2f} ms a frame")
    for name, (pf, st, lo, hi) in rows.items():
        print(f"clothsim {name:9s}: {pf * 1e3:6.2f} ms a frame (range {lo * 1e3:.2f}-{hi * 1e3:.2f}), "
              f"{pf / kernel_s:.2f}x the kernel; start-up and exit {st:.3f} s")


if __name__ == "__main__":
    main()
