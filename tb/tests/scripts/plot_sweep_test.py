#!/usr/bin/python3
"""Test of scripts/plot_sweep.py on sweep reports it generates itself.

Usage: plot_sweep_test.py PLOT_SCRIPT WORK_DIR

WORK_DIR is wiped first. Each check prints one line; the first failure prints the
script's exit status and output and ends the test with exit status 1.
"""

import json
import os
import shutil
import struct
import subprocess
import sys

PYTHON = "/usr/bin/python3"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# The paper's published figures: mesh -> (HLS ms, C++ ms), one iteration per frame;
# 32x32 at 96 iterations is 42.004 ms HLS, 129.2 ms C++.
PUBLISHED = {32: (0.499, 0.946), 64: (1.998, 3.546), 128: (8.006, 15.3), 256: (32.065, 65.5),
             512: (128.0, 264.5), 1024: (514.0, 1196.083)}
PUBLISHED_96 = (42.004, 129.2)

# variant -> kernel cycles per mesh (100 MHz), and the mesh from which it no longer fits.
VARIANTS = {
    "paper": ([49833, 199721, 800553, 3206441, 12835113, 51360041], 512),
    "paper-fixed": ([19143, 76871, 309063, 1240391, 4970823, 19902791], 512),
    "pipelined": ([9640, 36968, 146920, 588008, 2354920, 9427688], 1024),
    "streaming:4": ([1202, 4338, 16754, 66162, 263282, 1050738], None),
}
MESHES = [32, 64, 128, 256, 512, 1024]
NATIVE_1T = [0.0185, 0.0413, 0.0823, 0.351, 1.317, 6.2]


def point(variant, mesh, iterations, cycles, fits):
    ms = cycles * 1e-5
    return {"variant": variant, "mesh": mesh, "iterations": iterations, "kernel_cycles": cycles, "kernel_ms": ms,
            "frame_cycles": cycles + 2100, "frame_ms": (cycles + 2100) * 1e-5, "fits": fits, "bram18k": 36,
            "uram": 0, "dsp": 203, "wall_s": 0.01, "ref_max_distance_m": 0.0, "ref_rms_distance_m": 0.0,
            "published_ms": PUBLISHED[mesh][0] if variant == "paper" and iterations == 1 else None,
            "phases": [{"name": "copy_in", "cycles": 1026}, {"name": "update", "cycles": 1042}]}


def report(with_96=False):
    points = []
    for variant, (cycles, no_fit_from) in VARIANTS.items():
        for mesh, c in zip(MESHES, cycles):
            points.append(point(variant, mesh, 1, c, no_fit_from is None or mesh < no_fit_from))
    native = [{"kernel": "reference", "mesh": m, "iterations": 1, "threads": 1, "ms_per_frame": ms, "frames": 200}
              for m, ms in zip(MESHES, NATIVE_1T)]
    published = [{"mesh": m, "iterations": 1, "hls_ms": h, "cpp_ms": c} for m, (h, c) in PUBLISHED.items()]
    if with_96:
        points.append(point("paper", 32, 96, 4198010, True))
        points.append(point("paper-fixed", 32, 96, 1650000, True))
        points.append(point("streaming:4", 32, 96, 30500, False))  # a hollow bar
        native.append({"kernel": "reference", "mesh": 32, "iterations": 96, "threads": 1, "ms_per_frame": 1.62,
                       "frames": 50})
        published.append({"mesh": 32, "iterations": 96, "hls_ms": PUBLISHED_96[0], "cpp_ms": PUBLISHED_96[1]})
    return {"tool": "clothsim 0.1.0", "systemc": "3.0.1-Accellera", "clock_ns": 10.0, "points": points,
            "native": native, "published": published}


class Failed(Exception):
    pass


def main():
    if len(sys.argv) != 3:
        print("usage: plot_sweep_test.py PLOT_SCRIPT WORK_DIR", file=sys.stderr)
        return 2
    script, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, MPLBACKEND="Agg", MPLCONFIGDIR=os.path.join(work, "mplconfig"))

    def path(name):
        return os.path.join(work, name)

    def write_json(name, data):
        with open(path(name), "w") as f:
            json.dump(data, f)
        return path(name)

    def run(*args):
        return subprocess.run([PYTHON, script, *args], env=env, capture_output=True, text=True, timeout=100)

    def check(name, ok, result=None):
        print(("ok   " if ok else "FAIL ") + name)
        if not ok:
            if result is not None:
                print(f"  exit {result.returncode}\n  stdout: {result.stdout}\n  stderr: {result.stderr}",
                      file=sys.stderr)
            raise Failed(name)

    def png_size(file):
        """(width, height) from the IHDR chunk, or None when the file is not a PNG."""
        if not os.path.isfile(file):
            return None
        with open(file, "rb") as f:
            head = f.read(24)
        # 8-byte magic, then the first chunk: 4-byte length, b"IHDR", width, height (big-endian).
        if len(head) < 24 or head[:8] != PNG_MAGIC or head[12:16] != b"IHDR":
            return None
        return struct.unpack(">II", head[16:24])

    def leftovers():
        return sorted(name for name in os.listdir(work) if ".tmp." in name)

    def good_png(name, result):
        size = png_size(path(name))
        check(f"{name} is a PNG", size is not None, result)
        check(f"{name} is {size[0]}x{size[1]} px, plausible (> 400 each way)", size[0] > 400 and size[1] > 400,
              result)

    def bad_input(name, report_path, words):
        """A bad report: exit 1, an error on stderr naming the problem, no output file."""
        out = path(f"{name}.png")
        r = run(report_path, out)
        check(f"{name}: exits 1", r.returncode == 1, r)
        message = r.stderr.lower()
        check(f"{name}: 'plot_sweep: error:' names the problem ({', '.join(words)})",
              r.stderr.startswith("plot_sweep: error:") and all(w.lower() in message for w in words), r)
        check(f"{name}: no output file, no temp file", not os.path.lexists(out) and not leftovers(), r)

    try:
        # A good report: a PNG, nothing printed, no temp file left.
        good = write_json("good.json", report())
        r = run(good, path("good.png"))
        check("a good report exits 0", r.returncode == 0, r)
        good_png("good.png", r)
        check("nothing printed on success", r.stdout == "" and r.stderr == "", r)
        check("no leftover temp file", not leftovers(), r)

        # With a 96-iteration point (the bar panel), --title, --dpi and --verbose.
        with96 = write_json("with96.json", report(with_96=True))
        r = run(with96, path("with96.png"), "--title", "clothsoc sweep", "--dpi", "80", "--verbose")
        check("a report with a 96-iteration point exits 0", r.returncode == 0, r)
        good_png("with96.png", r)
        check("--verbose prints the output path", path("with96.png") in r.stdout, r)
        check("no leftover temp file", not leftovers(), r)

        # The bar panel makes the figure taller at the same dpi.
        r = run(with96, path("with96_100.png"))
        check("the 96-iteration report at the default dpi exits 0", r.returncode == 0, r)
        check("the bar panel makes the figure taller",
              png_size(path("with96_100.png"))[1] > png_size(path("good.png"))[1], r)

        # A minimal report: no native, no published, one point (a single mesh on the x axis).
        minimal = write_json("minimal.json", {"points": [point("paper", 64, 1, 199721, True)]})
        r = run(minimal, path("minimal.png"))
        check("a minimal report (one point, no native/published) exits 0", r.returncode == 0, r)
        good_png("minimal.png", r)

        # Into a directory that does not exist yet.
        r = run(good, path("sub/dir/out.png"))
        check("creates the output's directory", r.returncode == 0 and png_size(path("sub/dir/out.png")), r)

        # Bad inputs: exit 1, a message naming the problem, no output.
        bad_input("missing_file", path("no_such.json"), ["no such file"])
        bad_input("directory", work, ["directory"])
        with open(path("invalid.json"), "w") as f:
            f.write('{"points": [ {"variant": "paper",, } ]')
        bad_input("invalid_json", path("invalid.json"), ["not valid json", "line 1"])

        data = report()
        del data["points"][3]["kernel_ms"]
        bad_input("missing_kernel_ms", write_json("missing_kernel_ms.json", data), ["kernel_ms", "points[3]"])

        data = report()
        del data["points"]
        bad_input("missing_points", write_json("missing_points.json", data), ["missing key 'points'"])

        data = report()
        data["points"][5]["kernel_ms"] = -1.5
        bad_input("negative_latency", write_json("negative.json", data), ["kernel_ms", "points[5]", "positive"])

        data = report()
        data["points"][2]["kernel_ms"] = 0
        bad_input("zero_latency", write_json("zero.json", data), ["kernel_ms", "points[2]", "positive"])

        data = report()
        data["points"][1]["kernel_ms"] = "fast"
        bad_input("non_numeric_latency", write_json("non_numeric.json", data), ["kernel_ms", "points[1]", "number"])

        data = report()
        data["native"][0]["ms_per_frame"] = -0.1
        bad_input("negative_native", write_json("negative_native.json", data), ["ms_per_frame", "native[0]"])

        # A sweep without 1-iteration points (clothsim sweep --iterations 4): the main
        # panel draws the count with the most meshes, the others go to the bar panel.
        data = report(with_96=True)
        for p in data["points"]:
            if p["iterations"] == 1:
                p["iterations"] = 4
        r = run(write_json("only4.json", data), path("only4.png"))
        check("a sweep at 4 iterations (and 96 at one mesh) plots", r.returncode == 0, r)
        good_png("only4.png", r)

        # An existing output is not clobbered by a failed run.
        keep = path("keep.png")
        with open(keep, "wb") as f:
            f.write(b"previous plot")
        r = run(path("invalid.json"), keep)
        check("a bad report over an existing output exits 1", r.returncode == 1, r)
        with open(keep, "rb") as f:
            check("the existing output is untouched", f.read() == b"previous plot", r)
        check("no leftover temp file", not leftovers(), r)

        # An output that cannot be renamed into place (a directory): exit 1, the temp file removed.
        os.makedirs(path("taken.png"))
        r = run(good, path("taken.png"))
        check("an output path that is a directory exits 1",
              r.returncode == 1 and r.stderr.startswith("plot_sweep: error: cannot write"), r)
        check("the temp file is removed after a failed write", not leftovers() and os.path.isdir(path("taken.png")),
              r)

        # Bad command-line usage: exit 2 (argparse's status), no output.
        for args in (["--bogus"], ["--dpi", "0"], ["--dpi", "many"], []):
            out = path("usage.png")
            r = run(*([good, out] if args != [] else [good]), *args)
            check(f"bad usage {' '.join(args) or '(no output argument)'} exits 2",
                  r.returncode == 2 and "plot_sweep: error:" in r.stderr and not os.path.lexists(out), r)
    except Failed:
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
