#!/usr/bin/python3
"""Plot error against run time from a pareto report (bench/pareto), as one PNG.

The report is the JSON that `pareto` writes for one scene:
    {"tool": "pareto", "scene": "drape", "model": "textbook", "mesh": 32, "frames": 150,
     "clock_ns": 10.0,
     "converged": {"substeps", "iterations", "stretch_mean_frac", ...},
     "paper_design": {"variant": "paper", "substeps": 1, "iterations": 96, "rsqrt": "exact"} or null,
     "rows": [{"variant", "kernel", "rsqrt", "substeps", "iterations",
               "modelled_ms" (null for a CPU-only kernel), "native_ms", "stretch_mean_frac", ...}, ...]}
Only the fields named above are read (and checked); the others are ignored.

Two panels share the error axis (log scale): the modelled accelerator time per
frame of the hardware variants, and the native time per frame of the functional
kernels on this CPU (variants that share a kernel share its native curve). In
each, a variant's (kernel's) Pareto front, the points no faster point beats on
error, is drawn as a line with its budgets labelled; the dominated points are
faint. The paper's design is a black star in both panels, the converged
reference's own error a dashed line. Points whose error is null or 0 (no place
on a log axis) are left out and counted in the caption. The budget labels are
placed one at a time, each at the first of a few spots around its point where
its drawn text overlaps no label placed before it, no point of a front and no
edge of the panel (place_labels); a label with no such spot is left out, and
the caption says how many were.

Examples:
    plot_pareto.py out/pareto/pareto-drape.json out/pareto/pareto-drape.png
    plot_pareto.py report.json plot.png --metric stretch_max_avg_frac --dpi 150

Exit status: 0 on success, 1 on a bad report or an unwritable output (the message
on stderr names the problem), 2 on bad command-line usage. The output is written
to a temporary file next to it (every write checked, fsync'ed: a full disk is an
unwritable output) and renamed into place, so a failed run never leaves a
partial PNG nor touches an existing one.

Uses Debian's python3-matplotlib, no pip packages.
"""

import argparse
import json
import math
import sys

PROG = "plot_pareto"
METRICS = {
    "stretch_mean_frac": "mean stretch |l - l0| / l0, time-averaged (fraction)",
    "stretch_max_avg_frac": "largest stretch of a frame, time-averaged (fraction)",
    "stretch_max_frac": "largest stretch over the run (fraction)",
    "dist_rms_m": "RMS distance to the converged run over the horizon (m)",
    "dist_max_m": "largest distance to the converged run over the horizon (m)",
    "dist_before_contact_m": "largest distance to the converged run just before the first contact (m)",
}
STRETCH_METRICS = {"stretch_mean_frac", "stretch_max_avg_frac", "stretch_max_frac"}
# A run that blew up (the paper's algorithm with few iterations flings the hanging
# cloth away: stretch 1e17) would squash every other point into a sliver of the
# axis: errors above this are drawn on it, as open triangles, and counted.
CAP = {"stretch_mean_frac": 10.0, "stretch_max_avg_frac": 10.0, "stretch_max_frac": 10.0, "dist_rms_m": 100.0,
       "dist_max_m": 100.0, "dist_before_contact_m": 100.0}
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "h"]


from report_json import EntryChecker, ReportError, is_number, load_report, save_figure  # noqa: E402


class ParetoChecker(EntryChecker):
    def time_ms(self, key, nullable=False):
        return self.positive_ms(key, "time", nullable)

    def error(self, key):
        """A non-negative error, or None (null: the run had no finite value)."""
        value = self.get(key)
        if value is None:
            return None
        if not is_number(value) or not math.isfinite(value) or value < 0:
            self.fail(f"{key} is {json.dumps(value)}, not a non-negative number or null")
        return float(value)


def read_report(path, metric):
    report = load_report(path, "pareto report")
    rows_raw = report.get("rows")
    if "rows" not in report:
        raise ReportError(f"{path}: missing key 'rows' (the list of variant x budget points)")
    if not isinstance(rows_raw, list):
        raise ReportError(f"{path}: 'rows' is a JSON {type(rows_raw).__name__}, not a list")
    if not rows_raw:
        raise ReportError(f"{path}: 'rows' is empty: nothing to plot")
    rows, seen = [], {}
    for i, raw in enumerate(rows_raw):
        c = ParetoChecker(path, f"rows[{i}]", raw)
        row = {
            "variant": c.string("variant"),
            "kernel": c.string("kernel"),
            "rsqrt": c.string("rsqrt"),
            "substeps": c.integer("substeps", 1),
            "iterations": c.integer("iterations", 0),
        }
        c.where = f"rows[{i}] ({row['variant']}, {row['substeps']}x{row['iterations']}, {row['rsqrt']})"
        row["modelled_ms"] = c.time_ms("modelled_ms", nullable=True)
        row["native_ms"] = c.time_ms("native_ms")
        row["error"] = c.error(metric)
        key = (row["variant"], row["substeps"], row["iterations"], row["rsqrt"])
        if key in seen:
            c.fail(f"the same variant, budget and rsqrt as rows[{seen[key]}]")
        seen[key] = i
        rows.append(row)

    meta = {}
    for key in ("scene", "model", "tool"):
        if isinstance(report.get(key), str):
            meta[key] = report[key]
    for key in ("mesh", "frames"):
        if is_number(report.get(key)):
            meta[key] = int(report[key])
    clock = report.get("clock_ns")
    if clock is not None and (not is_number(clock) or not math.isfinite(clock) or clock <= 0):
        raise ReportError(f"{path}: clock_ns is {json.dumps(clock)}, not a positive number of ns")
    meta["clock_ns"] = clock

    converged = None
    if report.get("converged") is not None:
        c = ParetoChecker(path, "converged", report["converged"])
        converged = {"substeps": c.integer("substeps", 1), "iterations": c.integer("iterations", 0)}
        # The converged run has no distance to itself: only its stretch is drawn.
        converged["error"] = c.error(metric) if metric in STRETCH_METRICS else None

    paper = None
    if report.get("paper_design") is not None:
        c = ParetoChecker(path, "paper_design", report["paper_design"])
        want = (c.string("variant"), c.integer("substeps", 1), c.integer("iterations", 0), c.string("rsqrt"))
        matches = [r for r in rows if (r["variant"], r["substeps"], r["iterations"], r["rsqrt"]) == want]
        if not matches:
            c.fail(f"names {want[0]} at {want[1]}x{want[2]} ({want[3]}), which is not among the rows")
        paper = matches[0]
    return {"meta": meta, "rows": rows, "converged": converged, "paper": paper}


def pareto_front(points):
    """The points (time, error, ...) that no faster-or-equal point beats on error, by time."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda q: (q[0], q[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front


def budget_label(row):
    label = f"{row['substeps']}x{row['iterations']}"
    return label if row["rsqrt"] == row["scene_rsqrt"] else f"{label} {row['rsqrt']}"


# Where a budget label may go, in order of preference: (dx, dy) in points from
# its point, and the text's alignment there. The first spot is the old fixed
# one (up and to the right); then the other corners, above, below, beside, and
# the same further out.
LABEL_SPOTS = [(4, 3, "left", "bottom"), (4, -3, "left", "top"), (-4, 3, "right", "bottom"),
               (-4, -3, "right", "top"), (0, 5, "center", "bottom"), (0, -5, "center", "top"),
               (6, 0, "left", "center"), (-6, 0, "right", "center"),
               (9, 9, "left", "bottom"), (9, -9, "left", "top"), (-9, 9, "right", "bottom"),
               (-9, -9, "right", "top"), (0, 12, "center", "bottom"), (0, -12, "center", "top")]
PAPER_SPOTS = [(8, -12, "left", "center"), (12, 0, "left", "center"), (-12, 0, "right", "center"),
               (8, 12, "left", "center"), (-10, -14, "right", "center"), (-10, 14, "right", "center"),
               (0, 14, "center", "bottom"), (0, -14, "center", "top")]
LABEL_GID = "budget-label"  # the gid of every placed label (the test finds them by it)
PAPER_GID = "paper-label"
LABEL_FONTSIZE = 6.5
MARKER_PT = 6  # the front markers' size in points: a label keeps off them


def overlaps(a, b):
    """Whether two display-space Bboxes share more than an edge."""
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def place_labels(ax, renderer, requests, obstacles):
    """Draws the labels of `requests` (x, y, text, color, spots, gid, style) greedily, in
    order: each at the first of its spots where its text lies inside the panel and
    overlaps no label placed before and no obstacle (display-space Bboxes: the
    front markers, the star). Returns (placed, omitted)."""
    from matplotlib.transforms import Bbox

    frame = ax.get_window_extent(renderer)
    taken = list(obstacles)
    placed = omitted = 0
    for x, y, text, color, spots, gid, style in requests:
        for dx, dy, ha, va in spots:
            t = ax.annotate(text, (x, y), textcoords="offset points", xytext=(dx, dy), ha=ha, va=va, color=color,
                            zorder=8 if gid == PAPER_GID else 5, annotation_clip=False, **style)
            t.set_in_layout(False)
            box = t.get_window_extent(renderer)
            inside = (box.x0 >= frame.x0 and box.x1 <= frame.x1 and box.y0 >= frame.y0 and box.y1 <= frame.y1)
            if inside and not any(overlaps(box, o) for o in taken):
                t.set_gid(gid)
                # A point of padding around a placed label, so neighbours do not touch.
                pad = renderer.points_to_pixels(1.0)
                taken.append(Bbox.from_extents(box.x0 - pad, box.y0 - pad, box.x1 + pad, box.y1 + pad))
                placed += 1
                break
            t.remove()
        else:
            omitted += 1
    return placed, omitted


def marker_boxes(ax, renderer, points, size_pt):
    """Display-space boxes of markers of size_pt points at the data points."""
    from matplotlib.transforms import Bbox

    half = renderer.points_to_pixels(size_pt) / 2
    out = []
    for x, y in points:
        px, py = ax.transData.transform((x, y))
        out.append(Bbox.from_extents(px - half, py - half, px + half, py + half))
    return out


def draw_panel(ax, series, colors, markers, time_key, paper, converged, xlabel, ylabel, cap):
    """Draws the panel; returns what place_labels needs once the layout is fixed:
    (label requests, [(points, marker size in points)] to keep labels off)."""
    from matplotlib.ticker import FuncFormatter, LogLocator

    handles = []
    clipped = 0
    requests, keep_off = [], []
    for name, rows in series:
        pts = [(r[time_key], r["error"], r) for r in rows if r[time_key] is not None and r["error"]]
        if not pts:
            continue
        color, marker = colors[name], markers[name]
        front = pareto_front(pts)
        on_front = {id(p[2]) for p in front}
        faint = [p for p in pts if id(p[2]) not in on_front and p[1] <= cap]
        if faint:
            ax.plot([p[0] for p in faint], [p[1] for p in faint], linestyle="none", marker=marker, markersize=4,
                    color=color, alpha=0.22, zorder=2)
        over = [p for p in pts if p[1] > cap]
        clipped += len(over)
        if over:
            ax.plot([p[0] for p in over], [cap] * len(over), linestyle="none", marker="^", markersize=7,
                    color=color, markerfacecolor="white", zorder=3)
        line, = ax.plot([p[0] for p in front], [min(p[1], cap) for p in front], color=color, marker=marker,
                        markersize=6, linewidth=1.6, label=name, zorder=4)
        handles.append(line)
        keep_off.append(([(x, min(y, cap)) for x, y, _ in front], MARKER_PT))
        for x, y, r in front:
            if y <= cap:
                requests.append((x, y, budget_label(r), color, LABEL_SPOTS, LABEL_GID, {"fontsize": LABEL_FONTSIZE}))
    if paper is not None and paper[time_key] is not None and paper["error"]:
        star, = ax.plot([paper[time_key]], [min(paper["error"], cap)], linestyle="none", marker="*", markersize=17,
                        color="black", markerfacecolor="gold", markeredgewidth=1.2, zorder=7,
                        label=f"paper's design ({paper['variant']}, {paper['substeps']}x{paper['iterations']})")
        keep_off.append(([(paper[time_key], min(paper["error"], cap))], 14))  # the star, within its 17-point box
        # Placed first: the budget labels make way for it.
        requests.insert(0, (paper[time_key], min(paper["error"], cap), "paper's design", "black", PAPER_SPOTS,
                            PAPER_GID, {"fontsize": "small", "fontweight": "bold"}))
        handles.append(star)
    if converged is not None and converged["error"]:
        ref = ax.axhline(converged["error"], color="0.35", linestyle="--", linewidth=1.0, zorder=1,
                         label=f"converged reference ({converged['substeps']}x{converged['iterations']}, double)")
        handles.append(ref)
    ax.set_xscale("log")
    ax.set_yscale("log")
    plain = FuncFormatter(lambda v, _pos: f"{v:g}")
    ax.xaxis.set_major_formatter(plain)
    # Labelled minor ticks at 2 and 5 per decade: a panel may span less than a decade.
    ax.xaxis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 5.0)))
    ax.xaxis.set_minor_formatter(plain)
    ax.tick_params(axis="x", which="minor", labelsize="x-small")
    ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(True, which="major", linewidth=0.6, alpha=0.6)
    ax.grid(True, which="minor", linewidth=0.3, alpha=0.3)
    # Below the axes: the fronts fill the corners.
    if clipped:
        from matplotlib.lines import Line2D
        handles.append(Line2D([], [], linestyle="none", marker="^", markersize=7, color="0.3",
                              markerfacecolor="white", label=f"above {cap:g}: drawn on the line ({clipped})"))
        ax.axhline(cap, color="0.6", linewidth=0.8, linestyle=":", zorder=1)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize="small",
              frameon=False)
    return requests, keep_off


def build_figure(report, metric, title, dpi):
    """The figure of `report`, its layout fixed and its labels placed; returns
    (fig, plt, {"placed": N, "omitted": M}) (the caller closes fig)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = report["rows"]
    paper = report["paper"]
    scene_rsqrt = paper["rsqrt"] if paper is not None else None
    if scene_rsqrt is None:
        # The rsqrt most rows use is the scene's own (the others are the rsqrt sweep).
        counts = {}
        for r in rows:
            counts[r["rsqrt"]] = counts.get(r["rsqrt"], 0) + 1
        scene_rsqrt = max(counts, key=counts.get)
    for r in rows:
        r["scene_rsqrt"] = scene_rsqrt

    hardware = list(dict.fromkeys(r["variant"] for r in rows if r["modelled_ms"] is not None))
    kernels = list(dict.fromkeys(r["kernel"] for r in rows))
    # Native curves: one per functional kernel, named after the variants that use it,
    # from the rows of the first variant that uses it (the others repeat its runs).
    native_series = []
    for kern in kernels:
        users = list(dict.fromkeys(r["variant"] for r in rows if r["kernel"] == kern))
        first = users[0]
        name = kern if users == [kern] else f"{kern} ({', '.join(u for u in users if u != kern)})"
        native_series.append((name, [r for r in rows if r["variant"] == first]))
    modelled_series = [(v, [r for r in rows if r["variant"] == v]) for v in hardware]

    palette = [f"C{k}" for k in range(10)]
    colors, markers = {}, {}
    for k, (name, _) in enumerate(modelled_series):
        colors[name], markers[name] = palette[k % 10], MARKERS[k % len(MARKERS)]
    for k, (name, _) in enumerate(native_series):
        colors[name], markers[name] = palette[(9 - k) % 10], MARKERS[(k + 5) % len(MARKERS)]

    skipped = sum(1 for r in rows if not r["error"])
    meta = report["meta"]
    panels = 2 if modelled_series else 1
    # At the output's dpi: the labels are placed by their drawn sizes.
    fig, axes = plt.subplots(1, panels, figsize=(7.6 * panels, 7.6), sharey=True, layout="constrained",
                             squeeze=False, dpi=dpi)
    try:
        panel_labels = []
        ylabel = f"{METRICS[metric]} (log scale)"
        clock = meta.get("clock_ns")
        mhz = f" at {1e3 / clock:g} MHz" if clock else ""
        if modelled_series:
            panel_labels.append((axes[0][0], draw_panel(
                axes[0][0], modelled_series, colors, markers, "modelled_ms", paper, report["converged"],
                f"modelled accelerator time per frame (ms{mhz}, log scale)", ylabel, CAP[metric])))
        panel_labels.append((axes[0][panels - 1], draw_panel(
            axes[0][panels - 1], native_series, colors, markers, "native_ms", paper, report["converged"],
            "native time per frame on this CPU (ms, median frame, 1 thread, log scale)",
            None if modelled_series else ylabel, CAP[metric])))
        if modelled_series:
            axes[0][0].set_title("hardware variants (hls/registry.hpp)", fontsize="medium")
            axes[0][1].set_title("functional kernels on this CPU", fontsize="medium")
        parts = [p for p in (meta.get("scene") and f"scene {meta['scene']}",
                             meta.get("model") and f"{meta['model']} model",
                             meta.get("mesh") and f"{meta['mesh']}x{meta['mesh']}",
                             meta.get("frames") and f"{meta['frames']} frames") if p]
        heading = title if title else "Error against run time"
        caption = ("labels: substeps x iterations per step (and the rsqrt where not the scene's); "
                   "lines: each series' Pareto front, faint: dominated points")
        head = heading + (": " + ", ".join(parts) if parts else "") + "\n" + caption + "\n"
        # Three lines from the start: the last is filled in once the labels are placed,
        # and the layout, fixed before that, has room for it.
        sup = fig.suptitle(head + "every front point labelled", fontsize="medium")
        fig.canvas.draw()
        fig.set_layout_engine("none")
        renderer = fig.canvas.get_renderer()
        placed = omitted = 0
        for ax, (requests, keep_off) in panel_labels:
            boxes = [b for pts, size in keep_off for b in marker_boxes(ax, renderer, pts, size)]
            p, o = place_labels(ax, renderer, requests, boxes)
            placed, omitted = placed + p, omitted + o
        notes = []
        if omitted:
            notes.append(f"{omitted} of {placed + omitted} labels left out (no room beside their points)")
        else:
            notes.append("every front point labelled")
        if skipped:
            notes.append(f"{skipped} point(s) with a null or zero error left out")
        sup.set_text(head + "; ".join(notes))
    except Exception:
        plt.close(fig)
        raise
    return fig, plt, {"placed": placed, "omitted": omitted}


def render(report, out_path, metric, title, dpi):
    fig, plt, _ = build_figure(report, metric, title, dpi)
    save_figure(fig, plt, out_path, dpi)


def main(argv):
    parser = argparse.ArgumentParser(
        prog=PROG, description="Plot error against run time from a pareto JSON report, as a PNG.")
    parser.add_argument("report", help="the pareto JSON report (pareto-SCENE.json)")
    parser.add_argument("out", help="the PNG to write (replaced atomically)")
    parser.add_argument("--metric", default="stretch_mean_frac", choices=sorted(METRICS),
                        help="the error on the y axis (default: stretch_mean_frac)")
    parser.add_argument("--title", default="", help="figure title (default: 'Error against run time')")
    parser.add_argument("--dpi", type=int, default=100, help="image resolution, 10 to 1200 (default 100)")
    parser.add_argument("--verbose", action="store_true", help="print the output path on success")
    args = parser.parse_args(argv)
    if not 10 <= args.dpi <= 1200:
        parser.error(f"--dpi must be between 10 and 1200, got {args.dpi}")

    try:
        report = read_report(args.report, args.metric)
    except ReportError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    if not any(r["error"] for r in report["rows"]):
        print(f"{PROG}: error: {args.report}: no row has a positive {args.metric}: nothing to plot",
              file=sys.stderr)
        return 1
    try:
        render(report, args.out, args.metric, args.title, args.dpi)
    except ImportError as e:
        print(f"{PROG}: error: {e} (fix: apt-get install python3-matplotlib)", file=sys.stderr)
        return 1
    except ReportError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    if args.verbose:
        print(f"{PROG}: wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
