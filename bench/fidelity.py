#!/usr/bin/python3
"""Model fidelity against simulation speed: every modelling fidelity clothsim
offers (loosely timed with several temporal-decoupling quanta, with and without
DMI, polling; approximately timed; cycle-stepped), every variant, several
meshes. For each point it measures the wall time per simulated frame and the
error of the reported latencies against the cycle-stepped run:

  (a) kernel cycles (ap_start to ap_done, the accelerator's CYCLES register),
  (b) frame latency with transfers (the host's whole frame),
  (c) the kernel latency the host saw (its ap_start write to the interrupt, or
      to the poll that saw ap_done),

per frame, the worst frame kept (signed), in cycles, ns and %. The reference is
the cycle-stepped run with the default host (`ca`: interrupt, DMI, loosely
timed); the `*_same_host` columns compare a polling fidelity with the
cycle-stepped polling run instead, so the host's polling interval (a property
of the host software, not of the model's fidelity) is kept apart.

Each point is run once with `--report` (the per-frame latencies, from its JSON)
and `--repeats` times without it (the per-frame error metrics the report
computes cost wall time); wall_s_per_frame is clothsim's "simulated in X s
wall" (sc_start to the end, millisecond resolution) divided by the frames, the
fastest repeat (wall_s_per_frame_median: the median). Each timing run has a
one-frame run beside it, because the first frame carries one-time costs (the
first touch of the DDR pages and buffers, the functional kernel's set-up):
wall_s_marginal_per_frame = (wall(F) - wall(1)) / (F - 1), the steady-state
cost of a frame, and wall_s_setup the rest of wall(1); cpu_s_* are the same
from the child's user + system CPU time (whole process), less disturbed by
other load on the machine. The plot shows the steady-state figure. A run over
`--timeout` seconds is killed and recorded as "timed out"; a variant refused
under a fidelity (the streaming variants under --at) as "not supported" with
clothsim's message. Slow points (over 60 s for all repeats) get fewer repeats.

Usage:
    fidelity.py --clothsim build/release/tb/clothsim --out out/fidelity
    fidelity.py --clothsim PATH --out DIR --meshes 32,64 --variants paper,pipelined
    fidelity.py --clothsim PATH --out DIR --quick      (a tiny smoke run)

Writes DIR/fidelity.csv, DIR/fidelity.json (the same numbers, plus per-frame
values and the run's settings) and DIR/fidelity.png, each to a temporary file
renamed into place. Exit status: 0 when every run succeeded (or was refused or
timed out as recorded), 1 when the binary cannot be run or a run failed (the
outputs are still written, with the failures in them), 2 on bad usage.

Standard library plus Debian's python3-matplotlib (Agg backend).
"""

import argparse
import csv
import datetime
import io
import json
import math
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

PROG = "fidelity.py"

# name, label, clothsim options, family (for the plot's colours)
FIDELITIES = [
    ("lt-q10", "LT, quantum 10 ns", ["--quantum", "10"], "lt"),
    ("lt-q100", "LT, quantum 100 ns", ["--quantum", "100"], "lt"),
    ("lt-q1000", "LT, quantum 1 us (default)", [], "lt"),
    ("lt-q10000", "LT, quantum 10 us", ["--quantum", "10000"], "lt"),
    ("lt-q100000", "LT, quantum 100 us", ["--quantum", "100000"], "lt"),
    ("lt-nodmi", "LT, no DMI", ["--no-dmi"], "lt2"),
    ("lt-nodmi-q10", "LT, no DMI, quantum 10 ns", ["--no-dmi", "--quantum", "10"], "lt2"),
    ("lt-poll", "LT, polling", ["--poll"], "lt2"),
    ("at", "AT", ["--at"], "at"),
    ("at-nodmi", "AT, no DMI", ["--at", "--no-dmi"], "at"),
    ("at-poll", "AT, polling", ["--at", "--poll"], "at"),
    ("ca", "cycle-stepped (reference)", ["--cycle-accurate"], "ca"),
    ("ca-poll", "cycle-stepped, polling", ["--cycle-accurate", "--poll"], "ca"),
    ("ca-at", "cycle-stepped, AT", ["--cycle-accurate", "--at"], "ca"),
]
FID = {f[0]: f for f in FIDELITIES}
REFERENCE = "ca"
QUICK_FIDELITIES = ["lt-q1000", "ca"]
QUICK_MESH = 16
DEFAULT_MESHES = [32, 64, 128, 256]

WALL_RE = re.compile(r"^(\d+) frame\(s\) simulated in ([0-9.eE+-]+) s wall", re.M)

COLUMNS = [
    "fidelity", "label", "options", "variant", "mesh", "frames", "status", "message",
    "wall_s_per_frame", "wall_s_per_frame_median", "wall_s_marginal_per_frame", "wall_s_setup",
    "wall_repeats", "cpu_s_run", "cpu_s_marginal_per_frame",
    "kernel_cycles", "host_seen_ns", "frame_ns_first", "frame_ns_last",
    "reference", "kernel_err_cycles", "kernel_err_pct",
    "frame_err_ns", "frame_err_cycles", "frame_err_pct",
    "host_err_ns", "host_err_cycles", "host_err_pct",
    "reference_same_host", "frame_err_same_host_ns", "host_err_same_host_ns",
]


class UsageError(Exception):
    pass


class BinaryError(Exception):
    pass


def log(msg):
    print(f"{PROG}: {msg}", file=sys.stderr, flush=True)


# --- the command line ---------------------------------------------------------------

def parse_list(text, what):
    items = [s.strip() for s in text.split(",")]
    if not text.strip() or any(not s for s in items):
        raise UsageError(f"{what}: an empty item in '{text}'")
    return items


def parse_args(argv):
    p = argparse.ArgumentParser(prog=PROG, description="clothsim: simulation speed against latency error, per fidelity")
    p.add_argument("--clothsim", required=True, help="the clothsim binary (copy it first if others rebuild it)")
    p.add_argument("--out", required=True, help="folder for fidelity.csv, fidelity.json, fidelity.png")
    p.add_argument("--meshes", help=f"comma-separated N (default {','.join(map(str, DEFAULT_MESHES))})")
    p.add_argument("--variants", help="comma-separated variants (default: clothsim --list-variants)")
    p.add_argument("--fidelities", help="comma-separated fidelities (default all: " +
                   ",".join(f[0] for f in FIDELITIES) + "); the cycle-stepped references are always added")
    p.add_argument("--frames", type=int, help="frames per run (default: max(10, min(160, 327680 / N^2)))")
    p.add_argument("--repeats", type=int, default=3, help="timing runs per point, the fastest kept (default 3)")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per run before it is killed (default 120)")
    p.add_argument("--scenes-dir", help="CLOTHSOC_SCENES_DIR for clothsim (default: $CLOTHSOC_SCENES_DIR, "
                   "else the scenes/ folder beside this script's bench/)")
    p.add_argument("--nice", type=int, default=10, help="niceness increment for this run (default 10; 0: none)")
    p.add_argument("--quick", action="store_true",
                   help=f"a smoke run: {QUICK_MESH}x{QUICK_MESH}, fidelities {','.join(QUICK_FIDELITIES)}, "
                        "the first and last variant, 3 frames, 1 repeat")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    a = p.parse_args(argv)
    try:
        if a.meshes is not None:
            try:
                a.meshes = [int(s) for s in parse_list(a.meshes, "--meshes")]
            except ValueError:
                raise UsageError(f"--meshes: not a list of integers: '{a.meshes}'") from None
            if any(n < 2 for n in a.meshes):
                raise UsageError("--meshes: every N must be at least 2")
        else:
            a.meshes = [QUICK_MESH] if a.quick else list(DEFAULT_MESHES)
        if a.variants is not None:
            a.variants = parse_list(a.variants, "--variants")
        if a.fidelities is not None:
            a.fidelities = parse_list(a.fidelities, "--fidelities")
            unknown = [f for f in a.fidelities if f not in FID]
            if unknown:
                raise UsageError(f"--fidelities: unknown {', '.join(unknown)} (known: " +
                                 ", ".join(f[0] for f in FIDELITIES) + ")")
        else:
            a.fidelities = list(QUICK_FIDELITIES) if a.quick else [f[0] for f in FIDELITIES]
        if a.frames is not None and a.frames < 1:
            raise UsageError("--frames must be at least 1")
        if a.quick and a.frames is None:
            a.frames = 3
        if a.repeats < 1:
            raise UsageError("--repeats must be at least 1")
        if a.quick:
            a.repeats = 1
        if not a.timeout > 0:
            raise UsageError("--timeout must be positive")
        if a.nice < 0:
            raise UsageError("--nice must not be negative")
    except UsageError as e:
        p.print_usage(sys.stderr)
        print(f"{PROG}: error: {e}", file=sys.stderr)
        sys.exit(2)
    return a, p


def frames_for(n, override):
    if override is not None:
        return override
    return max(10, min(160, 327680 // (n * n)))


# --- running clothsim ---------------------------------------------------------------

def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, env, timeout):
    """(status, rc, stdout, stderr, cpu seconds); status is ok, failed or timed out."""
    cpu0 = child_cpu()
    try:
        p = subprocess.run(cmd, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        return "timed out", None, out, "", child_cpu() - cpu0
    except OSError as e:
        raise BinaryError(f"cannot run {cmd[0]}: {e}") from None
    return ("ok" if p.returncode == 0 else "failed"), p.returncode, p.stdout, p.stderr, child_cpu() - cpu0


def list_variants(clothsim, env):
    try:
        status, rc, out, err, _ = run([clothsim, "--list-variants"], env, 60)
    except BinaryError as e:
        raise BinaryError(f"{e} (give the clothsim binary with --clothsim)") from None
    if status != "ok":
        raise BinaryError(f"'{clothsim} --list-variants' {status}" + (f" (exit status {rc})" if rc is not None else "") +
                          (f": {err.strip()}" if err.strip() else ""))
    names = [line.split()[0] for line in out.splitlines() if line.strip()]
    if not names:
        raise BinaryError(f"'{clothsim} --list-variants' listed no variant")
    return names


def first_error_line(text):
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    for l in lines:
        if "error" in l.lower():
            return l
    return lines[0] if lines else "(no message)"


def ps(ms):
    """Milliseconds (a double from clothsim's JSON) as integer picoseconds, SystemC's default resolution."""
    return int(round(ms * 1e9))


def measure(clothsim, env, fid, variant, n, frames, repeats, timeout, tmpdir):
    name, label, opts, _ = FID[fid]
    def command(count):
        return [clothsim, "run", "--scene", "paper", "--iterations", "1", "--frames", str(count), "--keep-going",
                "--mesh", str(n), "--max-mesh", str(n), "--variant", variant] + opts

    base = command(frames)
    row = {"fidelity": name, "label": label, "options": " ".join(opts), "variant": variant, "mesh": n,
           "frames": frames, "message": ""}
    report = os.path.join(tmpdir, f"run-{name}-{variant.replace(':', '_')}-{n}.csv")
    started = time.monotonic()
    status, rc, out, err, _ = run(base + ["--report", report], env, timeout)
    refused_expected = variant.startswith("streaming") and "--at" in opts
    if status == "timed out":
        row.update(status="timed out", message=f"killed after {timeout:g} s")
        return row, None
    if status == "failed":
        msg = first_error_line(err or out)
        row.update(status="not supported" if refused_expected else "failed", message=msg)
        if not refused_expected:
            row["message"] = f"exit status {rc}: {msg}"
        return row, None
    try:
        with open(os.path.splitext(report)[0] + ".json") as f:
            rep = json.load(f)
        pf = rep["frames"]
        per_frame = {
            "kernel_cycles": [int(fr["kernel_cycles"]) for fr in pf],
            "kernel_ps": [ps(fr["kernel_ms"]) for fr in pf],
            "host_seen_ps": [ps(fr["host_seen_ms"]) for fr in pf],
            "frame_ps": [ps(fr["frame_ms"]) for fr in pf],
        }
    except (OSError, ValueError, KeyError, TypeError) as e:
        row.update(status="failed", message=f"unreadable report {os.path.splitext(report)[0]}.json: {e}")
        return row, None
    if len(pf) != frames:
        row.update(status="failed", message=f"the report holds {len(pf)} frames, {frames} were asked for")
        return row, None
    # Timing runs: without --report (its per-frame metrics cost wall time). A slow
    # point (the cycle-stepped runs at large meshes) gets fewer repeats.
    # A run of one frame beside each: the first frame carries one-time costs (the
    # first touch of the DDR pages and buffers, the kernel's set-up), so the
    # steady-state cost of a frame is (wall(F) - wall(1)) / (F - 1).
    walls, ones, cpus, cpu_ones = [], [], [], []
    once = time.monotonic() - started
    todo = repeats if once * repeats < 60 else max(1, int(60 // max(once, 1e-9)))
    for _ in range(todo):
        for count in ([frames, 1] if frames > 1 else [frames]):
            status, rc, out, err, cpu = run(command(count), env, timeout)
            if status != "ok":
                row.update(status="failed" if status == "failed" else "timed out",
                           message=(f"timing run: exit status {rc}: {first_error_line(err or out)}"
                                    if status == "failed" else f"timing run killed after {timeout:g} s"))
                return row, None
            m = WALL_RE.search(out)
            if not m or int(m.group(1)) != count:
                row.update(status="failed", message="no 'N frame(s) simulated in X s wall' line for "
                           f"{count} frame(s) in clothsim's output")
                return row, None
            if count == frames:
                walls.append(float(m.group(2)) / count)
                cpus.append(cpu)
            else:
                ones.append(float(m.group(2)))
                cpu_ones.append(cpu)
    marginal = (min(walls) * frames - min(ones)) / (frames - 1) if ones else None
    row.update(status="ok", wall_s_per_frame=min(walls), wall_s_per_frame_median=statistics.median(walls),
               wall_s_marginal_per_frame=marginal,
               wall_s_setup=(min(ones) - marginal) if ones else None,
               wall_repeats=len(walls), cpu_s_run=min(cpus),
               cpu_s_marginal_per_frame=(min(cpus) - min(cpu_ones)) / (frames - 1) if cpu_ones else None,
               kernel_cycles=per_frame["kernel_cycles"][-1],
               host_seen_ns=per_frame["host_seen_ps"][-1] / 1000.0,
               frame_ns_first=per_frame["frame_ps"][0] / 1000.0,
               frame_ns_last=per_frame["frame_ps"][-1] / 1000.0)
    return row, per_frame


# --- errors against the cycle-stepped runs ------------------------------------------

def worst(diffs, refs):
    """The signed difference of largest magnitude (the first such frame) and its reference value."""
    k = max(range(len(diffs)), key=lambda i: (abs(diffs[i]), -i))
    return diffs[k], refs[k]


def pct(d, ref):
    return 100.0 * d / ref if ref else (0.0 if d == 0 else None)


def add_errors(row, pf, ref_pf, same_pf, ref_name, same_name):
    row["reference"] = ref_name
    row["reference_same_host"] = same_name
    if pf is None or ref_pf is None:
        return
    clock_ps = ref_pf["kernel_ps"][0] / ref_pf["kernel_cycles"][0] if ref_pf["kernel_cycles"][0] else 10000.0
    d, r = worst([a - b for a, b in zip(pf["kernel_cycles"], ref_pf["kernel_cycles"])], ref_pf["kernel_cycles"])
    row["kernel_err_cycles"], row["kernel_err_pct"] = d, pct(d, r)
    for key, col in (("frame_ps", "frame"), ("host_seen_ps", "host")):
        d, r = worst([a - b for a, b in zip(pf[key], ref_pf[key])], ref_pf[key])
        row[f"{col}_err_ns"] = d / 1000.0
        row[f"{col}_err_cycles"] = d / clock_ps
        row[f"{col}_err_pct"] = pct(d, r)
    if same_pf is not None:
        for key, col in (("frame_ps", "frame"), ("host_seen_ps", "host")):
            d, _ = worst([a - b for a, b in zip(pf[key], same_pf[key])], same_pf[key])
            row[f"{col}_err_same_host_ns"] = d / 1000.0


# --- outputs ------------------------------------------------------------------------

def write_atomic(path, data, binary=False):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=d)
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"newline": ""})) as f:
            f.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 is not what a report wants
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def csv_text(rows):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: ("" if r.get(c) is None else (repr(r[c]) if isinstance(r[c], float) else r[c]))
                    for c in COLUMNS})
    return buf.getvalue()


def per_frame_s(row):
    """The steady-state wall seconds per frame (the first frame's one-time costs left out), or the
    plain average when that is not known or the noise made it non-positive."""
    m = row.get("wall_s_marginal_per_frame")
    return m if m is not None and m > 0 else row["wall_s_per_frame"]


def plot_png(rows, variants, meshes, fids):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"lt": plt.cm.Blues, "lt2": plt.cm.Greens, "at": plt.cm.Oranges, "ca": plt.cm.Reds}
    fam_count = {}
    for f in fids:
        fam_count[FID[f][3]] = fam_count.get(FID[f][3], 0) + 1
    fam_seen = {}
    style = {}
    markers = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "h", "*", "p", "d", "H"]
    for i, f in enumerate(fids):
        fam = FID[f][3]
        k = fam_seen.get(fam, 0)
        fam_seen[fam] = k + 1
        shade = 0.45 + 0.5 * (k / max(1, fam_count[fam] - 1)) if fam_count[fam] > 1 else 0.75
        style[f] = dict(color=colours[fam](shade), marker=markers[i % len(markers)])
    ok = {(r["fidelity"], r["variant"], r["mesh"]): r for r in rows if r["status"] == "ok"}

    panels = len(variants) + 1
    ncols = min(3, panels)
    nrows = math.ceil(panels / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 3.9 * nrows + 1.4), squeeze=False)
    axes = [a for line in axes for a in line]
    for ax, v in zip(axes, variants):
        for f in fids:
            xs = [n for n in meshes if (f, v, n) in ok]
            ys = [per_frame_s(ok[(f, v, n)]) * 1e3 for n in xs]
            if xs:
                ax.plot(xs, ys, label=FID[f][1], linewidth=1.2, markersize=5, alpha=0.9, **style[f])
        missing = [FID[f][1] for f in fids if not any((f, v, n) in ok for n in meshes)]
        ax.set_title(v + (f"\n(not run: {', '.join(missing)})" if missing and len(missing) < 4 else
                          ("\n(AT not supported)" if missing else "")), fontsize=10)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xticks(meshes)
        ax.set_xticklabels([f"{n}x{n}" for n in meshes], fontsize=8)
        ax.set_ylabel("wall ms per frame (steady state)")
        ax.grid(True, which="both", alpha=0.3)
    # The last panel: slowdown against the default (LT, 1 us quantum) at the
    # largest mesh (geometric mean over the variants each fidelity ran), with
    # the worst latency error against the cycle-stepped run.
    ax = axes[len(variants)]
    big = max(meshes)
    names, ratios, notes, cols = [], [], [], []
    for f in fids:
        rs = [per_frame_s(ok[(f, v, big)]) / per_frame_s(ok[("lt-q1000", v, big)])
              for v in variants if (f, v, big) in ok and ("lt-q1000", v, big) in ok
              and per_frame_s(ok[("lt-q1000", v, big)]) > 0 and per_frame_s(ok[(f, v, big)]) > 0]
        errs = [r for r in rows if r["fidelity"] == f and r["status"] == "ok" and r.get("kernel_err_cycles") is not None]
        if not rs and not errs:
            continue
        ke = max((abs(r["kernel_err_cycles"]) for r in errs), default=0)
        he = max(errs, key=lambda r: abs(r["host_err_ns"]), default=None)
        fe = max(errs, key=lambda r: abs(r["frame_err_ns"]), default=None)
        note = f"kernel {ke:+d} cyc" if ke else "kernel 0"
        note += f", host {he['host_err_ns']:+.0f} ns" if he and he["host_err_ns"] else ", host 0"
        note += f", frame {fe['frame_err_ns']:+.0f} ns" if fe and fe["frame_err_ns"] else ", frame 0"
        names.append(FID[f][1])
        ratios.append(statistics.geometric_mean(rs) if rs else float("nan"))
        notes.append(note)
        cols.append(style[f]["color"])
    ypos = list(range(len(names)))[::-1]
    ax.barh(ypos, [r if r == r else 0 for r in ratios], color=cols, edgecolor="black", linewidth=0.5)
    ax.set_yticks(ypos)
    ax.set_yticklabels(names, fontsize=7)
    ax.set_xscale("log")
    ax.axvline(1.0, color="black", linewidth=0.8)
    finite = [r for r in ratios if r == r and r > 0]
    if finite:
        ax.set_xlim(min(0.5, min(finite) / 1.5), max(finite) * 40)
    for y, r, note in zip(ypos, ratios, notes):
        ax.text((r if r == r and r > 0 else 1.0) * 1.08, y, f"x{r:.2f}  {note}" if r == r else note,
                va="center", fontsize=6.5)
    ax.set_xlabel(f"steady-state wall time per frame / the default's at {big}x{big}\n"
                  "(geometric mean over the variants)", fontsize=8)
    ax.set_title("slowdown, and worst latency error against the\ncycle-stepped run (interrupt), "
                 "all meshes and variants", fontsize=9)
    for extra in axes[panels:]:
        extra.axis("off")
    handles, labels = axes[0].get_legend_handles_labels()
    for ax2 in axes[1:len(variants)]:
        for h, l in zip(*ax2.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    fig.legend(handles, labels, loc="lower center", ncol=min(5, max(1, len(labels))), fontsize=8, frameon=False)
    fig.suptitle("clothsim: wall time per frame by modelling fidelity (paper scene, 1 iteration)", fontsize=12)
    legend_rows = math.ceil(len(labels) / 5)
    fig.tight_layout(rect=(0, 0.035 * legend_rows + 0.02, 1, 0.96))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


# --- main ---------------------------------------------------------------------------

def main(argv):
    a, parser = parse_args(argv)
    t_start = time.monotonic()
    if a.nice:
        try:
            os.nice(a.nice)
        except OSError:
            pass
    clothsim = a.clothsim if os.sep in a.clothsim else os.path.join(".", a.clothsim)
    out_dir = a.out
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        parser.print_usage(sys.stderr)
        print(f"{PROG}: error: --out {out_dir}: not a folder", file=sys.stderr)
        return 2
    env = dict(os.environ)
    scenes = a.scenes_dir or env.get("CLOTHSOC_SCENES_DIR") or os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes")
    if not os.path.isfile(os.path.join(scenes, "paper.json")):
        parser.print_usage(sys.stderr)
        print(f"{PROG}: error: no paper.json in the scenes folder {scenes} (give --scenes-dir)", file=sys.stderr)
        return 2
    env["CLOTHSOC_SCENES_DIR"] = scenes
    if not os.path.isfile(clothsim) or not os.access(clothsim, os.X_OK):
        log(f"--clothsim {a.clothsim}: not an executable file")
        return 1
    try:
        known = list_variants(clothsim, env)
    except BinaryError as e:
        log(str(e))
        return 1
    if a.variants is None:
        variants = [known[0], known[-1]] if a.quick and len(known) > 1 else known
    else:
        bases = {k.split(":")[0] for k in known}
        bad = [v for v in a.variants if v.split(":")[0] not in bases]
        if bad:
            parser.print_usage(sys.stderr)
            print(f"{PROG}: error: --variants: unknown {', '.join(bad)} (clothsim lists: {', '.join(known)})",
                  file=sys.stderr)
            return 2
        variants = a.variants
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        log(f"cannot create --out {out_dir}: {e}")
        return 1
    if not os.access(out_dir, os.W_OK):
        log(f"--out {out_dir}: not writable")
        return 1
    fids = list(a.fidelities)
    if REFERENCE not in fids:
        fids.append(REFERENCE)
    if any("--poll" in FID[f][2] for f in fids) and "ca-poll" not in fids:
        fids.append("ca-poll")
    fids = [f[0] for f in FIDELITIES if f[0] in fids]  # the canonical order
    # the references first, so that a slow one is known early
    order = [REFERENCE] + [f for f in fids if f != REFERENCE]

    load0 = os.getloadavg()
    rows, per_frame = [], {}
    total = len(order) * len(variants) * len(a.meshes)
    done = 0
    with tempfile.TemporaryDirectory(prefix="fidelity-") as tmpdir:
        for n in a.meshes:
            frames = frames_for(n, a.frames)
            for v in variants:
                for f in order:
                    done += 1
                    try:
                        row, pf = measure(clothsim, env, f, v, n, frames, a.repeats, a.timeout, tmpdir)
                    except BinaryError as e:
                        log(str(e))
                        return 1
                    rows.append(row)
                    per_frame[(f, v, n)] = pf
                    if not a.quiet:
                        if row["status"] == "ok":
                            what = (f"{row['wall_s_per_frame'] * 1e3:.3f} ms/frame, {row['kernel_cycles']} cycles, "
                                    f"host saw {row['host_seen_ns']:.0f} ns")
                        else:
                            what = f"{row['status']}: {row['message']}"
                        log(f"[{done}/{total}] {n}x{n} {v} {f}: {what}")
    # errors against the cycle-stepped runs
    for row in rows:
        key = (row["fidelity"], row["variant"], row["mesh"])
        same = "ca-poll" if "--poll" in FID[row["fidelity"]][2] else REFERENCE
        add_errors(row, per_frame.get(key), per_frame.get((REFERENCE, row["variant"], row["mesh"])),
                   per_frame.get((same, row["variant"], row["mesh"])), REFERENCE, same)
    # canonical order in the outputs: mesh, variant, fidelity
    rank = {f: i for i, f in enumerate(fids)}
    vrank = {v: i for i, v in enumerate(variants)}
    rows.sort(key=lambda r: (r["mesh"], vrank[r["variant"]], rank[r["fidelity"]]))
    total_wall = time.monotonic() - t_start
    doc = {
        "tool": PROG,
        "command": [os.path.basename(sys.argv[0])] + list(argv),
        "clothsim": os.path.abspath(clothsim),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "scene": "paper", "iterations": 1,
        "meshes": a.meshes, "variants": variants,
        "frames": {str(n): frames_for(n, a.frames) for n in a.meshes},
        "repeats": a.repeats, "timeout_s": a.timeout, "nice": a.nice,
        "cpus": os.cpu_count(), "loadavg_start": list(load0), "loadavg_end": list(os.getloadavg()),
        "fidelities": [{"name": f, "label": FID[f][1], "options": FID[f][2]} for f in fids],
        "reference": REFERENCE,
        "columns": COLUMNS,
        "rows": [dict({c: row.get(c) for c in COLUMNS},
                      per_frame=({k: vals for k, vals in per_frame[(row["fidelity"], row["variant"], row["mesh"])].items()}
                                 if per_frame.get((row["fidelity"], row["variant"], row["mesh"])) else None))
                 for row in rows],
    }
    try:
        png = plot_png(rows, variants, a.meshes, fids)
    except Exception as e:  # a plot that cannot be drawn must not lose the measurements
        log(f"cannot draw the plot: {e}")
        png = None
    doc["total_wall_s"] = round(time.monotonic() - t_start, 3)
    try:
        write_atomic(os.path.join(out_dir, "fidelity.csv"), csv_text(rows))
        write_atomic(os.path.join(out_dir, "fidelity.json"), json.dumps(doc, indent=1, allow_nan=False) + "\n")
        if png is not None:
            write_atomic(os.path.join(out_dir, "fidelity.png"), png, binary=True)
    except (OSError, ValueError) as e:
        log(f"cannot write the outputs in {out_dir}: {e}")
        return 1
    failed = [r for r in rows if r["status"] == "failed"]
    counts = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    log(f"{len(rows)} points ({', '.join(f'{v} {k}' for k, v in sorted(counts.items()))}) in {total_wall:.1f} s; "
        f"wrote {os.path.join(out_dir, 'fidelity.csv')}, fidelity.json" + (", fidelity.png" if png else ""))
    if failed:
        for r in failed:
            log(f"FAILED {r['mesh']}x{r['mesh']} {r['variant']} {r['fidelity']}: {r['message']}")
        return 1
    return 0 if png is not None else 1


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except KeyboardInterrupt:
        log("interrupted: nothing written")
        sys.exit(130)
