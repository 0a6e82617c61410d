#!/usr/bin/python3
"""Test of scripts/plot_pareto.py's label placement on generated pareto reports.

Usage: plot_pareto_labels_test.py PLOT_SCRIPT WORK_DIR

A crowded report (six hardware variants whose fronts run through the same
corner, thirty budgets each, and two CPU kernels) must come out with no two
drawn labels overlapping, every label inside its panel and off the front
markers, the labels that found no room counted in the caption, and at least
one label left out or moved (the report is crowded: at the old fixed offset the
labels overlap). A sparse report must have every front point labelled. The
script must also write the PNG from the command line. WORK_DIR is wiped first.
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys

PYTHON = "/usr/bin/python3"
failures = []


def check(cond, message):
    print(("ok: " if cond else "FAIL: ") + message)
    if not cond:
        failures.append(message)
    return cond


def crowded_report():
    rows = []
    hardware = ["paper", "paper-fixed", "pipelined", "multi-pe:4", "streaming:4", "banked"]
    budgets = [(s, i) for s in (1, 2, 4, 8, 16, 32) for i in (1, 2, 4, 8, 16)]
    for v, variant in enumerate(hardware):
        for b, (sub, it) in enumerate(budgets):
            # Every budget a step faster and better than the last: all on the front,
            # and the variants' fronts interleaved (0.3 % apart in time).
            t = 0.1 * 1.06 ** b * (1 + 0.003 * v)
            rows.append({"variant": variant, "kernel": "reference" if v < 3 else "colored-gs", "rsqrt": "exact",
                         "substeps": sub, "iterations": it, "modelled_ms": t, "native_ms": 2 * t,
                         "stretch_mean_frac": 0.05 / 1.07 ** b * (1 + 0.01 * v)})
    for k, kernel in enumerate(("jacobi", "gauss-seidel")):
        for b, (sub, it) in enumerate(budgets):
            rows.append({"variant": kernel, "kernel": kernel, "rsqrt": "quake1" if b % 3 == 0 else "exact",
                         "substeps": sub, "iterations": it, "modelled_ms": None, "native_ms": 0.2 * 1.05 ** b,
                         "stretch_mean_frac": 0.04 / 1.06 ** b * (1 + 0.02 * k)})
    return {"tool": "pareto", "scene": "crowd", "model": "textbook", "mesh": 32, "frames": 10, "clock_ns": 10.0,
            "converged": {"substeps": 64, "iterations": 8, "stretch_mean_frac": 1e-4},
            "paper_design": {"variant": "paper", "substeps": 1, "iterations": 8, "rsqrt": "exact"}, "rows": rows}


def sparse_report():
    rows = []
    for v, variant in enumerate(("paper", "jacobi")):
        for b, it in enumerate((1, 4, 16)):
            rows.append({"variant": variant, "kernel": "reference" if v == 0 else "jacobi", "rsqrt": "exact",
                         "substeps": 1, "iterations": it, "modelled_ms": 10.0 ** b if v == 0 else None,
                         "native_ms": 3.0 ** b, "stretch_mean_frac": 0.1 / 10.0 ** b})
    return {"tool": "pareto", "scene": "sparse", "mesh": 8, "frames": 5, "clock_ns": 10.0,
            "converged": None, "paper_design": None, "rows": rows}


def drawn_labels(plot, fig):
    renderer = fig.canvas.get_renderer()
    out = []
    for ax in fig.axes:
        frame = ax.get_window_extent(renderer)
        texts = [t for t in ax.texts if t.get_gid() in (plot.LABEL_GID, plot.PAPER_GID)]
        out.append((ax, frame, [(t.get_text(), t.get_window_extent(renderer)) for t in texts]))
    return out


def check_report(plot, work, name, report, crowded):
    path = os.path.join(work, name + ".json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(report, f)
    parsed = plot.read_report(path, "stretch_mean_frac")
    fig, plt, stats = plot.build_figure(parsed, "stretch_mean_frac", "", 100)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        total = 0
        for ax, frame, labels in drawn_labels(plot, fig):
            total += len(labels)
            bad = [(a[0], b[0]) for i, a in enumerate(labels) for b in labels[i + 1:] if plot.overlaps(a[1], b[1])]
            check(not bad, f"{name}: no two labels overlap in '{ax.get_title()}' ({len(labels)} labels; {bad[:4]})")
            out = [t for t, box in labels
                   if box.x0 < frame.x0 or box.x1 > frame.x1 or box.y0 < frame.y0 or box.y1 > frame.y1]
            check(not out, f"{name}: every label inside its panel ({out[:4]})")
            # Off the front markers: every line's markers, as drawn.
            half = renderer.points_to_pixels(plot.MARKER_PT) / 2
            hit = []
            for line in ax.get_lines():
                if line.get_linestyle() == "None" or line.get_marker() in (None, "None", ""):
                    continue
                for px, py in ax.transData.transform(line.get_xydata()):
                    for t, box in labels:
                        if box.x0 < px + half and px - half < box.x1 and box.y0 < py + half and py - half < box.y1:
                            hit.append(t)
            check(not hit, f"{name}: no label on a front marker ({hit[:4]})")
        check(total == stats["placed"], f"{name}: {total} labels drawn, {stats['placed']} counted as placed")
        caption = fig._suptitle.get_text()
        if stats["omitted"]:
            check(f"{stats['omitted']} of {stats['placed'] + stats['omitted']} labels left out" in caption,
                  f"{name}: the caption counts the {stats['omitted']} labels left out: {caption!r}")
        else:
            check("every front point labelled" in caption, f"{name}: the caption says every point is labelled")
        if crowded:
            # The old placement, every label at (4, 3) points: overlapping here.
            naive = 0
            for ax, _, labels in drawn_labels(plot, fig):
                for line in ax.get_lines():
                    if line.get_linestyle() == "None" or line.get_label().startswith("_"):
                        continue
                    boxes = []
                    for x, y in line.get_xydata():
                        t = ax.annotate("16x16", (x, y), textcoords="offset points", xytext=(4, 3),
                                        fontsize=plot.LABEL_FONTSIZE)
                        boxes.append(t.get_window_extent(renderer))
                        t.remove()
                    naive += sum(plot.overlaps(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
            check(naive > 0, f"{name}: crowded (at the old fixed offset {naive} label pairs overlap)")
            check(stats["omitted"] > 0 and stats["placed"] > 20,
                  f"{name}: {stats['placed']} labels placed, {stats['omitted']} left out")
        else:
            check(stats["omitted"] == 0 and stats["placed"] == 9, f"{name}: all 9 front labels placed ({stats})")
    finally:
        plt.close(fig)
    png = os.path.join(work, name + ".png")
    run = subprocess.run([PYTHON, plot.__file__, path, png], capture_output=True, text=True)
    check(run.returncode == 0 and os.path.isfile(png), f"{name}: plot_pareto.py writes {png} ({run.stderr.strip()})")


def main(argv):
    if len(argv) != 2:
        print("usage: plot_pareto_labels_test.py PLOT_SCRIPT WORK_DIR", file=sys.stderr)
        return 2
    script, work = argv
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
    sys.path.insert(0, os.path.dirname(os.path.abspath(script)))
    spec = importlib.util.spec_from_file_location("plot_pareto", script)
    plot = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(plot)
    check_report(plot, work, "crowded", crowded_report(), True)
    check_report(plot, work, "sparse", sparse_report(), False)
    if failures:
        print(f"plot_pareto_labels_test: {len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print("plot_pareto_labels_test: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
