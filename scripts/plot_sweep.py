#!/usr/bin/python3
"""Plot the kernel latency of a clothsim sweep report against mesh size, as one PNG.

The report is the sweep JSON the simulator writes:
    {"tool": ..., "systemc": ..., "clock_ns": 10.0,
     "points":    [{"variant", "mesh", "iterations", "kernel_ms", "fits", ...}, ...],
     "native":    [{"kernel", "mesh", "iterations", "threads", "ms_per_frame", ...}, ...],
     "published": [{"mesh", "iterations", "hls_ms", "cpp_ms"}, ...]}
Only the fields named above are read (and checked); the others are ignored.
"native" and "published" may be absent or empty, and hls_ms / cpp_ms may be null.

The main panel draws kernel ms (log scale) against N (log2 scale) for the points
with one iteration per frame (or, in a sweep without such points, those of the
iteration count with the most meshes): a line per variant (hollow markers where the design
does not fit the device), the paper's published Vitis HLS and C++ figures, and the
native kernels timed on this machine. Points with another iteration count (the
paper's 96 iterations at 32x32) go to a second, smaller bar panel, with the
published and native figures of the same mesh and iteration count.

Examples:
    plot_sweep.py sweep.json sweep.png
    plot_sweep.py sweep.json out/latency.png --title "clothsoc variants" --dpi 150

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

PROG = "plot_sweep"
DEFAULT_TITLE = "Kernel latency per frame against mesh size"
HLS_LABEL = "published HLS (paper)"
CPP_LABEL = "published C++, i7-9750H (paper)"
HOLLOW_NOTE = "hollow: does not fit the device"
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "h"]


from report_json import EntryChecker, ReportError, is_number, load_report, save_figure  # noqa: E402


class SweepChecker(EntryChecker):
    def latency(self, key, nullable=False):
        """A positive, finite number of milliseconds (or None where null is allowed)."""
        return self.positive_ms(key, "latency", nullable)


def entry_list(path, report, key, required):
    """report[key] as a list (absent and not required: empty)."""
    if key not in report:
        if required:
            raise ReportError(f"{path}: missing key '{key}' (the list of sweep points)")
        return []
    value = report[key]
    if not isinstance(value, list):
        raise ReportError(f"{path}: '{key}' is a JSON {type(value).__name__}, not a list")
    return value


def read_sweep(path):
    """Checks the report and returns it as plain tuples:
    {"meta": {...}, "points": [(variant, mesh, iterations, ms, fits)],
     "native": [(kernel, threads, mesh, iterations, ms)], "published": [(mesh, iterations, hls, cpp)]}."""
    report = load_report(path, "sweep report")

    points, seen = [], {}
    raw_points = entry_list(path, report, "points", required=True)
    if not raw_points:
        raise ReportError(f"{path}: 'points' is empty: nothing to plot")
    for i, raw in enumerate(raw_points):
        c = SweepChecker(path, f"points[{i}]", raw)
        variant = c.string("variant")
        mesh = c.integer("mesh", 1)
        iterations = c.integer("iterations", 0)
        c.where = f"points[{i}] ({variant}, {mesh}x{mesh}, {iterations} iteration(s))"
        ms = c.latency("kernel_ms")
        fits = c.boolean("fits")
        key = (variant, mesh, iterations)
        if key in seen:
            c.fail(f"the same variant, mesh and iterations as points[{seen[key]}]")
        seen[key] = i
        points.append((variant, mesh, iterations, ms, fits))

    native, seen = [], {}
    for i, raw in enumerate(entry_list(path, report, "native", required=False)):
        c = SweepChecker(path, f"native[{i}]", raw)
        kernel = c.string("kernel")
        threads = c.integer("threads", 1)
        mesh = c.integer("mesh", 1)
        iterations = c.integer("iterations", 0)
        ms = c.latency("ms_per_frame")
        key = (kernel, threads, mesh, iterations)
        if key in seen:
            c.fail(f"the same kernel, threads, mesh and iterations as native[{seen[key]}]")
        seen[key] = i
        native.append((kernel, threads, mesh, iterations, ms))

    published, seen = [], {}
    for i, raw in enumerate(entry_list(path, report, "published", required=False)):
        c = SweepChecker(path, f"published[{i}]", raw)
        mesh = c.integer("mesh", 1)
        iterations = c.integer("iterations", 0)
        hls = c.latency("hls_ms", nullable=True)
        cpp = c.latency("cpp_ms", nullable=True)
        if (mesh, iterations) in seen:
            c.fail(f"the same mesh and iterations as published[{seen[(mesh, iterations)]}]")
        seen[(mesh, iterations)] = i
        published.append((mesh, iterations, hls, cpp))

    clock_ns = report.get("clock_ns")
    if clock_ns is not None and (not is_number(clock_ns) or not math.isfinite(clock_ns) or clock_ns <= 0):
        raise ReportError(f"{path}: clock_ns is {json.dumps(clock_ns)}, not a positive number of ns")
    meta = {k: report.get(k) for k in ("tool", "systemc", "scene") if isinstance(report.get(k), str)}
    meta["clock_ns"] = clock_ns
    substeps = report.get("substeps", 1)
    if not isinstance(substeps, int) or isinstance(substeps, bool) or substeps < 1:
        raise ReportError(f"{path}: substeps is {json.dumps(substeps)}, not a positive integer")
    meta["substeps"] = substeps
    return {"meta": meta, "points": points, "native": native, "published": published,
            "main_iterations": main_iterations(points)}


def main_iterations(points):
    """The iteration count the main panel draws: 1 (the paper's sweep) when the
    report has it, else the count with the most meshes (the smallest of equals);
    the points at other counts go to the bar panel."""
    counts = {p[2] for p in points}
    if not counts or 1 in counts:
        return 1
    meshes = {k: len({p[1] for p in points if p[2] == k}) for k in counts}
    return min(counts, key=lambda k: (-meshes[k], k))


# --- drawing --------------------------------------------------------------------------

def native_label(kernel, threads):
    return f"{kernel} kernel, this CPU, {threads} thread{'s' if threads != 1 else ''}"


def mesh_label(n):
    return f"{n}x{n}"


def format_ms(value, _pos=None):
    """Tick and bar labels in plain numbers (0.01, 1, 100) rather than 10^k."""
    return f"{value:g}"


def work_label(iterations, substeps):
    """What a frame runs: its iterations, and a textbook scene's steps."""
    it = f"{iterations} iteration{'s' if iterations != 1 else ''}"
    return f"{it} x {substeps} substeps per frame" if substeps > 1 else f"{it} per frame"


def subtitle(meta):
    parts = []
    if meta.get("scene"):
        parts.append(f"scene {meta['scene']}")
    if "tool" in meta:
        parts.append(meta["tool"])
    if "systemc" in meta:
        parts.append(f"SystemC {meta['systemc']}")
    if meta.get("clock_ns"):
        parts.append(f"{1e3 / meta['clock_ns']:g} MHz clock")
    return ", ".join(parts)


def assign_colors(sweep):
    """One colour per variant (from the start of tab10) and per native series (from its end),
    so the same series has the same colour in both panels."""
    palette = [f"C{k}" for k in range(10)]
    variants = list(dict.fromkeys(p[0] for p in sweep["points"]))
    series = list(dict.fromkeys((n[0], n[1]) for n in sweep["native"]))
    colors = {v: palette[k % 10] for k, v in enumerate(variants)}
    markers = {v: MARKERS[k % len(MARKERS)] for k, v in enumerate(variants)}
    for k, s in enumerate(series):
        colors[s] = palette[(9 - k) % 10]
    return variants, series, colors, markers


def draw_main(ax, sweep, variants, series, colors, markers):
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    handles = []
    meshes = set()

    # The paper's figures, thin and above the variants: the `paper` variant matches the
    # published HLS figures to within a fraction of a percent, and a line drawn under it
    # would vanish. The thin dashes and x markers show through the variant's line instead.
    k = sweep["main_iterations"]
    pub = sorted((m, h, c) for m, it, h, c in sweep["published"] if it == k)
    for index, label, style in ((1, HLS_LABEL, dict(color="black", linestyle="--", marker="x")),
                                (2, CPP_LABEL, dict(color="0.45", linestyle=":", marker="+"))):
        xy = [(p[0], p[index]) for p in pub if p[index] is not None]
        if xy:
            line, = ax.plot(*zip(*xy), linewidth=1.1, markersize=6, label=label, zorder=6, **style)
            handles.append(line)
            meshes.update(x for x, _ in xy)

    for s in series:
        xy = sorted((n[2], n[4]) for n in sweep["native"] if (n[0], n[1]) == s and n[3] == k)
        if xy:
            line, = ax.plot(*zip(*xy), color=colors[s], linestyle="-.", marker="*", markersize=8,
                            linewidth=1.3, label=native_label(*s), zorder=3)
            handles.append(line)
            meshes.update(x for x, _ in xy)

    any_hollow = False
    variant_handles = []
    for v in variants:
        pts = sorted((p[1], p[3], p[4]) for p in sweep["points"] if p[0] == v and p[2] == k)
        if not pts:
            continue  # the variant only ran at other iteration counts: bar panel only
        meshes.update(p[0] for p in pts)
        color, marker = colors[v], markers[v]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=color, linewidth=1.6, zorder=4)
        # Filled and hollow markers are separate calls: a Line2D has one face colour.
        for fits in (True, False):
            sel = [p for p in pts if p[2] == fits]
            if sel:
                ax.plot([p[0] for p in sel], [p[1] for p in sel], linestyle="none", marker=marker,
                        markersize=7, markeredgewidth=1.4, color=color,
                        markerfacecolor=color if fits else "white", zorder=5)
                any_hollow = any_hollow or not fits
        variant_handles.append(Line2D([], [], color=color, marker=marker, markersize=7, linewidth=1.6, label=v))

    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ticks = sorted(meshes)
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _pos: mesh_label(int(round(x)))))
    ax.xaxis.set_minor_locator(NullLocator())
    # Half an octave of margin either side (also gives a single mesh a sensible range).
    ax.set_xlim(ticks[0] / 2 ** 0.5, ticks[-1] * 2 ** 0.5)
    ax.yaxis.set_major_formatter(FuncFormatter(format_ms))
    ax.set_xlabel("mesh (N x N vertices)")
    ax.set_ylabel("kernel latency per frame (ms, log scale)")
    ax.grid(True, which="major", linewidth=0.6, alpha=0.6)
    ax.grid(True, which="minor", axis="y", linewidth=0.3, alpha=0.3)

    legend_handles = variant_handles
    if any_hollow:
        legend_handles = legend_handles + [Line2D([], [], linestyle="none", marker="o", markersize=7,
                                                  color="0.3", markerfacecolor="white", label=HOLLOW_NOTE)]
    legend_handles += handles
    # Outside the axes, to the right: with up to a dozen series no corner is ever free of data.
    ax.legend(handles=legend_handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
              fontsize="small", title=work_label(k, sweep["meta"]["substeps"]), title_fontsize="small")


def bar_entries(sweep, colors):
    """(label, ms, colour, hollow, group) for every bar of the panel of the other iteration counts."""
    groups = sorted({(p[1], p[2]) for p in sweep["points"] if p[2] != sweep["main_iterations"]})
    bars = []
    for mesh, iterations in groups:
        group = (mesh, iterations)
        for v, m, it, ms, fits in sweep["points"]:
            if (m, it) == group:
                bars.append((v, ms, colors[v], not fits, group))
        for m, it, hls, cpp in sweep["published"]:
            if (m, it) == group:
                if hls is not None:
                    bars.append((HLS_LABEL, hls, "black", False, group))
                if cpp is not None:
                    bars.append((CPP_LABEL, cpp, "0.6", False, group))
        for kernel, threads, m, it, ms in sweep["native"]:
            if (m, it) == group:
                bars.append((native_label(kernel, threads), ms, colors[(kernel, threads)], False, group))
    return groups, bars


def draw_bars(ax, groups, bars, substeps=1):
    from matplotlib.ticker import FuncFormatter

    def group_label(group):
        return f"{mesh_label(group[0])}, {work_label(group[1], substeps)}"

    # y positions top to bottom, with a gap between groups.
    ys, y, previous = [], 0.0, None
    for bar in bars:
        if previous is not None and bar[4] != previous:
            y += 0.6
        ys.append(y)
        y += 1.0
        previous = bar[4]

    values = [b[1] for b in bars]
    # Log scale when the bars span more than a decade, else the short ones would vanish.
    log = max(values) / min(values) > 10.0
    for (label, ms, color, hollow, _), yy in zip(bars, ys):
        if hollow:
            ax.barh(yy, ms, height=0.7, color="white", edgecolor=color, linewidth=1.4, hatch="//")
        else:
            ax.barh(yy, ms, height=0.7, color=color, edgecolor=color)
        ax.text(ms * (1.08 if log else 1.0) + (0 if log else max(values) * 0.01), yy, f" {ms:.4g} ms",
                va="center", fontsize="small")
    single = len(groups) == 1
    ax.set_yticks(ys)
    ax.set_yticklabels([b[0] if single else f"{b[0]} ({mesh_label(b[4][0])}, {b[4][1]} it.)" for b in bars],
                       fontsize="small")
    ax.invert_yaxis()
    if log:
        ax.set_xscale("log")
        ax.set_xlim(min(values) / 2.0, max(values) * 4.0)  # room for the value labels
    else:
        ax.set_xlim(0.0, max(values) * 1.25)
    ax.xaxis.set_major_formatter(FuncFormatter(format_ms))
    ax.set_xlabel("kernel latency per frame (ms" + (", log scale)" if log else ")"))
    ax.set_title(group_label(groups[0]) if single else "other iteration counts", fontsize="medium")
    ax.grid(True, axis="x", linewidth=0.6, alpha=0.6)
    ax.set_axisbelow(True)


def render(sweep, out_path, title, dpi):
    """Draws the figure and writes it to out_path atomically (report_json.save_figure)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    variants, series, colors, markers = assign_colors(sweep)
    groups, bars = bar_entries(sweep, colors)

    main_height = 5.6
    bar_height = 1.0 + 0.3 * len(bars) + 0.25 * len(groups) if bars else 0.0
    fig = plt.figure(figsize=(11.0, main_height + bar_height + 0.5), layout="constrained")
    try:
        if bars:
            # Subfigures rather than one grid: the main panel shares its row with the legend,
            # the bar panel gets the full width (its long labels need it) without being
            # aligned to the main panel's narrower axes.
            top, bottom = fig.subfigures(2, 1, height_ratios=[main_height, bar_height])
            ax_main, ax_bars = top.add_subplot(), bottom.add_subplot()
        else:
            ax_main, ax_bars = fig.add_subplot(), None
        draw_main(ax_main, sweep, variants, series, colors, markers)
        if ax_bars is not None:
            draw_bars(ax_bars, groups, bars, sweep["meta"]["substeps"])
        if title:
            fig.suptitle(title, fontsize="x-large")
        caption = subtitle(sweep["meta"])
        if caption:
            ax_main.set_title(caption, fontsize="small", color="0.35")

    except Exception:
        plt.close(fig)
        raise
    save_figure(fig, plt, out_path, dpi)


def main(argv):
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Plot kernel latency against mesh size from a clothsim sweep JSON report, as a PNG.")
    parser.add_argument("report", help="the sweep JSON report the simulator wrote")
    parser.add_argument("out", help="the PNG to write (replaced atomically)")
    parser.add_argument("--title", default=DEFAULT_TITLE, help=f"figure title (default: '{DEFAULT_TITLE}')")
    parser.add_argument("--dpi", type=int, default=100, help="image resolution, 10 to 1200 (default 100)")
    parser.add_argument("--verbose", action="store_true", help="print the output path on success")
    args = parser.parse_args(argv)
    if not 10 <= args.dpi <= 1200:
        parser.error(f"--dpi must be between 10 and 1200, got {args.dpi}")

    try:
        sweep = read_sweep(args.report)
    except ReportError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1

    try:
        render(sweep, args.out, args.title, args.dpi)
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
