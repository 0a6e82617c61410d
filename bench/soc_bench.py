#!/usr/bin/python3
"""The SoC model's frame time against the native kernel's (docs/bench-soc.md).

For every variant given (default: each registered variant at its default
parameters, and streaming at depths 1, 2 and 8), at one mesh size:
  - whether it fits the device at that size (`clothsim run --frames 0`; a design
    that does not fit is refused before simulating and is listed as such);
  - the SoC frame time with the physics (`clothsim run --scene paper --variant V`),
  - the SoC frame time with --timing-only (the model's own cost, no physics),
  - the native frame time (`clothsim run --native --threads 1 --kernel K`, K the
    functional kernel the variant runs, as the run's first line names it, on
    one thread as the SystemC process does).
Each is the median over REPEATS of (t_HI - t_LO) / (HI - LO), the wall time of
a run of HI frames less one of LO frames, which cancels start-up and exit.

  /usr/bin/python3 bench/soc_bench.py [--build build/release] [--mesh 1024] [--lo 2] [--hi 6]
      [--repeats 3] [--timing-hi 102] [--iterations K] [--variants a,b,...] [--json OUT]
"""
import argparse
import json
import os
import re
import subprocess
import sys

from frame_timing import per_frame  # bench/frame_timing.py, beside this script


def registered_variants(clothsim):
    out = subprocess.run([clothsim, "--list-variants"], check=True, capture_output=True, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--clothsim", help="the clothsim binary (default: BUILD/tb/clothsim)")
    ap.add_argument("--mesh", type=int, default=1024)
    ap.add_argument("--lo", type=int, default=2)
    ap.add_argument("--hi", type=int, default=6)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--timing-hi", type=int, default=102,
                    help="HI for the --timing-only runs (their frames take milliseconds: more of them, less noise)")
    ap.add_argument("--iterations", type=int, help="solver iterations (default: the paper scene's 96)")
    ap.add_argument("--variants", help="comma-separated variants (default: every registered one, and streaming:1,2,8)")
    ap.add_argument("--json", help="also write the figures to this file")
    a = ap.parse_args()
    if (a.mesh < 2 or a.lo < 0 or a.hi <= a.lo or a.timing_hi <= a.lo or a.repeats < 1
            or (a.iterations is not None and a.iterations < 0)):
        ap.error("need --mesh >= 2, 0 <= --lo < --hi, --lo < --timing-hi, --repeats >= 1 and --iterations >= 0")
    clothsim = a.clothsim or os.path.join(a.build, "tb", "clothsim")
    if not os.access(clothsim, os.X_OK):
        ap.error(f"{clothsim}: not an executable")
    variants = a.variants.split(",") if a.variants else registered_variants(clothsim) + [
        "streaming:1", "streaming:2", "streaming:8"]
    scene = ["--scene", "paper", "--mesh", str(a.mesh), "--quiet"]
    if a.iterations is not None:
        scene += ["--iterations", str(a.iterations)]
    natives = {}  # per functional kernel: a variant computes what its kernel computes, natively as well
    rows = []
    for v in dict.fromkeys(variants):  # in order, once each
        soc = [clothsim, "run", "--variant", v, "--max-mesh", str(a.mesh)] + scene
        probe = subprocess.run([x for x in soc if x != "--quiet"] + ["--frames", "0"], capture_output=True, text=True)
        if probe.returncode != 0:
            reason = probe.stderr.strip().splitlines()[-1] if probe.stderr.strip() else f"exit {probe.returncode}"
            rows.append({"variant": v, "fits": False, "reason": reason})
            continue
        found = re.search(r"kernel ([\w-]+)", probe.stdout)
        if not found:
            sys.exit(f"soc_bench: the run of {v} does not name its kernel: {probe.stdout!r}")
        kernel = found.group(1)
        if kernel not in natives:
            natives[kernel] = per_frame([clothsim, "run", "--native", "--threads", "1", "--kernel", kernel] + scene,
                                        a.lo, a.hi, a.repeats)
        row = {"variant": v, "fits": True, "kernel": kernel, "soc": per_frame(soc, a.lo, a.hi, a.repeats),
               "timing_only": per_frame(soc + ["--timing-only"], a.lo, a.timing_hi, a.repeats)}
        row["x_native"] = row["soc"]["median_s"] / natives[kernel]["median_s"]
        rows.append(row)

    iters = a.iterations if a.iterations is not None else "the scene's"
    load = os.getloadavg()[0]
    print(f"paper {a.mesh}x{a.mesh}, {iters} iterations; frames {a.hi} - {a.lo} ({a.timing_hi} - {a.lo} timing "
          f"only), median of {a.repeats}; load average {load:.1f} at the end")
    for kernel, nat in natives.items():
        print(f"native, kernel {kernel} (1 thread): {nat['median_s'] * 1e3:.1f} ms a frame "
              f"(range {nat['min_s'] * 1e3:.1f}-{nat['max_s'] * 1e3:.1f})")
    print()
    print("| variant | kernel | SoC ms a frame (range) | x native | --timing-only ms a frame (range) |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        if not r["fits"]:
            print(f"| {r['variant']} | | does not fit | | |")
            continue
        s, t = r["soc"], r["timing_only"]
        print(f"| {r['variant']} | {r['kernel']} | {s['median_s'] * 1e3:.1f} ({s['min_s'] * 1e3:.1f}-"
              f"{s['max_s'] * 1e3:.1f}) | {r['x_native']:.2f} | {t['median_s'] * 1e3:.1f} "
              f"({t['min_s'] * 1e3:.1f}-{t['max_s'] * 1e3:.1f}) |")
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump({"mesh": a.mesh, "iterations": a.iterations, "lo": a.lo, "hi": a.hi,
                       "timing_hi": a.timing_hi, "repeats": a.repeats, "load_average": load,
                       "native": natives, "variants": rows}, f, indent=2)
            f.flush()
            os.fsync(f.fileno())
        os.replace(a.json + ".tmp", a.json)


if __name__ == "__main__":
    main()
