#!/usr/bin/python3
"""Every design on a textbook scene, each in the order it carries, against the
CPU kernel of that order on the same work (docs/textbook-designs.md).

The scene (default drape-64x1: 64 steps of one iteration a frame) is run in
each solver order (coloured Gauss-Seidel, Gauss-Seidel, Jacobi) as a scene file
of its own; for each order:
  - `clothsim sweep --scene FILE --mesh MESHES --timing-only` gives every design
    that carries the order (the sweep's default) its frame latency, resources
    and fit from the same code path that times `clothsim run`, and times the
    order's CPU kernel on this machine on the same work (median frame, one
    thread and every hardware thread);
  - `clothsim run --native --scene FILE --mesh ERROR_MESH` over the scene's
    frames gives the order's error (stretch mean over every constraint and
    frame, and the time-averaged max), which every design carrying it computes
    bit for bit (tb/tests/tb/soc_textbook_test.cpp).
Writes a Markdown table (stdout, or between the markers of --markdown FILE) and
the figures as JSON (--json).

  /usr/bin/python3 bench/textbook_designs.py [--clothsim build/release/tb/clothsim]
      [--scene drape-64x1] [--meshes 64,256,1024] [--error-mesh 64] [--error-frames N]
      [--json OUT] [--markdown docs/textbook-designs.md]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

ORDERS = ("colored-gs", "gauss-seidel", "jacobi")
BEGIN = "<!-- textbook-designs:begin: rendered by bench/textbook_designs.py; do not edit by hand -->"
END = "<!-- textbook-designs:end -->"
# The accuracy targets for drape-64x1 (docs/pareto.md).
MEAN_TARGET_PCT, MAX_TARGET_PCT = 0.3, 4.0


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"textbook_designs.py: {' '.join(cmd)} exited with {p.returncode}:\n{p.stdout}{p.stderr}")
    return p.stdout


def parse_meshes(text):
    try:
        meshes = [int(m) for m in text.split(",")]
    except ValueError:
        meshes = []
    if not meshes or any(m < 2 for m in meshes) or len(set(meshes)) != len(meshes):
        raise argparse.ArgumentTypeError(f"--meshes '{text}': a comma list of distinct sizes >= 2")
    return meshes


def error_of(clothsim, scene_file, mesh, frames):
    cmd = [clothsim, "run", "--native", "--scene", scene_file, "--mesh", str(mesh)]
    if frames is not None:
        cmd += ["--frames", str(frames)]
    out = run(cmd)
    m = re.search(r"over the run \((\d+) frames\): stretch mean ([0-9.e+-]+)%.*?time-averaged max ([0-9.e+-]+)%", out)
    if not m:
        sys.exit(f"textbook_designs.py: no run summary in:\n{out}")
    return {"frames": int(m.group(1)), "mean_stretch_pct": float(m.group(2)),
            "mean_max_stretch_pct": float(m.group(3))}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clothsim", default="build/release/tb/clothsim")
    ap.add_argument("--scenes", default=os.path.join(here, "..", "scenes"), help="the scenes folder")
    ap.add_argument("--scene", default="drape-64x1", help="a textbook scene of the scenes folder")
    ap.add_argument("--meshes", type=parse_meshes, default=[64, 256, 1024])
    ap.add_argument("--error-mesh", type=int, default=64)
    ap.add_argument("--error-frames", type=int, help="frames of the error runs (default: the scene's)")
    ap.add_argument("--json", help="also write the figures to this file")
    ap.add_argument("--markdown", help="rewrite the table between the markers of this file")
    a = ap.parse_args()
    if a.error_mesh < 2 or (a.error_frames is not None and a.error_frames < 1):
        ap.error("need --error-mesh >= 2 and --error-frames >= 1")
    if a.markdown:
        try:
            with open(a.markdown) as f:
                doc = f.read()
        except OSError as e:
            ap.error(f"--markdown: {e}")
        if doc.count(BEGIN) != 1 or doc.count(END) != 1:
            ap.error(f"--markdown {a.markdown}: needs one '{BEGIN}' and one '{END}'")
    try:
        with open(os.path.join(a.scenes, a.scene + ".json")) as f:
            base = json.load(f)
    except (OSError, ValueError) as e:
        ap.error(f"--scene {a.scene}: {e}")
    if base.get("model") != "textbook":
        ap.error(f"--scene {a.scene}: not a textbook scene")

    rows, native, errors = [], {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        os.mkdir(os.path.join(tmp, "scenes"))
        os.mkdir(os.path.join(tmp, "reports"))
        for order in ORDERS:
            scene = dict(base, name=f"{a.scene}-{order}", solver=order)
            scene_file = os.path.join(tmp, "scenes", order + ".json")
            with open(scene_file, "w") as f:
                json.dump(scene, f)
            report = os.path.join(tmp, "reports", order + ".csv")
            run([a.clothsim, "sweep", "--scene", scene_file, "--mesh", ",".join(map(str, a.meshes)), "--timing-only",
                 "--report", report, "-q"])
            with open(report[:-4] + ".json") as f:
                sweep = json.load(f)
            for p in sweep["points"]:
                rows.append({"order": order, **{k: p[k] for k in ("variant", "mesh", "kernel_ms", "frame_ms", "fits",
                                                                  "shortfall", "bram18k", "uram", "dsp")}})
            for t in sweep["native"]:
                native.setdefault(order, {}).setdefault(t["mesh"], {})[t["threads"]] = {
                    "kernel": t["kernel"], "ms_per_frame": t["ms_per_frame"]}
            for r in rows:
                if r["order"] == order:
                    r["native_kernel"] = native[order][r["mesh"]][1]["kernel"]
            errors[order] = error_of(a.clothsim, scene_file, a.error_mesh, a.error_frames)

    for r in rows:
        cpu = native[r["order"]][r["mesh"]][1]["ms_per_frame"]
        r["cpu_1t_ms"] = cpu
        r["x_cpu_1t"] = cpu / r["frame_ms"] if r["frame_ms"] > 0 else None
    # The fastest CPU order that meets the targets, per mesh (one thread).
    accurate = [o for o in ORDERS if errors[o]["mean_stretch_pct"] <= MEAN_TARGET_PCT
                and errors[o]["mean_max_stretch_pct"] <= MAX_TARGET_PCT]

    lines = [f"Scene `{a.scene}` ({base.get('substeps', 1)} steps of {base.get('iterations', 1)} iteration(s) a "
             f"frame), each design in the order it carries, at 100 MHz on the VU9P; the CPU is that order's kernel "
             f"on one core of this machine, the same work. Error: natively at {a.error_mesh}x{a.error_mesh} over "
             f"{errors[ORDERS[0]]['frames']} frames (targets: mean <= {MEAN_TARGET_PCT} %, time-averaged max <= "
             f"{MAX_TARGET_PCT} %).", "",
             "| order | stretch mean | time-averaged max | meets the targets |", "| --- | --- | --- | --- |"]
    for o in ORDERS:
        e = errors[o]
        lines.append(f"| {o} | {e['mean_stretch_pct']:.4f} % | {e['mean_max_stretch_pct']:.4f} % | "
                     f"{'yes' if o in accurate else 'no'} |")
    lines += ["", "| design | order | mesh | frame ms (with transfers) | kernel ms | DSP | BRAM_18K | URAM | fits | "
              "CPU ms (its order, 1 thread) | CPU / design | fastest accurate CPU / design |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]

    def ratio(x):
        if x is None:
            return ""
        text = f"{x:.2f}x" if x >= 0.1 else f"{x:.2g}x"
        return f"**{text}** (beats it)" if x > 1 else f"{text} (slower)"

    for mesh in a.meshes:
        best = min((native[o][mesh][1]["ms_per_frame"], o) for o in accurate) if accurate else None
        for r in (r for r in rows if r["mesh"] == mesh):
            r["best_cpu_order"] = best[1] if best else None
            r["x_best_cpu_1t"] = best[0] / r["frame_ms"] if best and r["frame_ms"] > 0 else None
            verdict = ratio(r["x_cpu_1t"])
            best_verdict = f"{ratio(r['x_best_cpu_1t'])} ({best[1]}, {best[0]:.3f} ms)" if best else "-"
            short = r["shortfall"]
            fits = "yes" if r["fits"] else "no: " + (short[short.index("needs"):] if "needs" in short else short)
            lines.append(f"| `{r['variant']}` | {r['order']} | {mesh}x{mesh} | {r['frame_ms']:.3f} | "
                         f"{r['kernel_ms']:.3f} | {r['dsp']:,} | {r['bram18k']:,} | {r['uram']:,} | {fits} | "
                         f"{r['cpu_1t_ms']:.3f} | {verdict} | {best_verdict} |")
    table = "\n".join(lines)
    if a.markdown:
        head, rest = doc.split(BEGIN)
        _, tail = rest.split(END)
        tmp_path = a.markdown + ".tmp"
        with open(tmp_path, "w") as f:
            f.write(head + BEGIN + "\n\n" + table + "\n\n" + END + tail)
        os.replace(tmp_path, a.markdown)
    else:
        print(table)
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump({"scene": a.scene, "error_mesh": a.error_mesh, "errors_pct": errors, "accurate_orders": accurate,
                       "points": rows, "native": native}, f, indent=1)
        os.replace(a.json + ".tmp", a.json)


if __name__ == "__main__":
    main()
