#!/usr/bin/python3
"""Render the cloth frames of a simulator dump as PNG images or an animated GIF.

The dump is the CSV the simulator writes: the header
    frame,index,x,y,z,vx,vy,vz
then one row per vertex per dumped frame; the grid is N x N, row-major, with
N = sqrt(rows per frame). Each selected frame becomes a 3D wireframe of the
cloth (the unit sphere drawn faintly behind it), with the same axes limits in
every frame so frames are comparable.

Examples:
    render_frames.py dump.csv --out frames/            # frames/frame_00000.png, ...
    render_frames.py dump.csv --gif run.gif --frames 0-100:5
    render_frames.py dump.csv --out sel/ --frames 0,57,200 --no-sphere

Every PNG is written through a temporary beside it (checked, fsync'ed, renamed
into place); on a write error (a full disk) it exits with 1 naming the path and
the cause, and removes the PNGs it wrote in that run (older ones they replaced
are not restored).

Uses Debian's python3-matplotlib (and python3-pil for the GIF), no pip packages.
"""

import argparse
import csv
import io
import math
import os
import sys

from report_json import ReportError, remove_stale_temporaries, write_bytes_atomically

HEADER = ["frame", "index", "x", "y", "z", "vx", "vy", "vz"]
MAX_LINES = 48  # wireframe lines per direction; larger grids are strided


class DumpError(Exception):
    """A dump or an option that cannot be used; the message says why."""


def parse_frame_list(text):
    """'0,5,10-20,30-90:10' -> a set of frame numbers (ranges inclusive, optional step)."""
    frames = set()
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if "-" in part:
                span, _, step_text = part.partition(":")
                lo_text, _, hi_text = span.partition("-")
                lo, hi = int(lo_text), int(hi_text)
                step = int(step_text) if step_text else 1
                if lo < 0 or hi < lo or step < 1:
                    raise ValueError
                frames.update(range(lo, hi + 1, step))
            else:
                value = int(part)
                if value < 0:
                    raise ValueError
                frames.add(value)
        except ValueError:
            raise DumpError(f"--frames: '{part}' is not a frame number or a range like 10-20 or 10-20:2")
    if not frames:
        raise DumpError("--frames: no frame given")
    return frames


def read_dump(path, wanted):
    """Returns {frame: (n, xs, ys, zs)} for the frames in `wanted` (all when None)."""
    if not os.path.exists(path):
        raise DumpError(f"{path}: no such file")
    if os.path.isdir(path):
        raise DumpError(f"{path}: is a directory, not a dump CSV")
    rows = {}  # frame -> {index: (x, y, z)}
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise DumpError(f"{path}: empty file (expected the header {','.join(HEADER)})")
            if [h.strip() for h in header] != HEADER:
                raise DumpError(f"{path}: bad header '{','.join(header)}' (expected exactly {','.join(HEADER)})")
            for row in reader:
                line = reader.line_num
                if not row or (len(row) == 1 and not row[0].strip()):
                    continue
                if len(row) != len(HEADER):
                    raise DumpError(f"{path}:{line}: {len(row)} fields, expected {len(HEADER)}")
                try:
                    frame, index = int(row[0]), int(row[1])
                    x, y, z = float(row[2]), float(row[3]), float(row[4])
                except ValueError:
                    raise DumpError(f"{path}:{line}: not a number in '{','.join(row)}'")
                if frame < 0 or index < 0:
                    raise DumpError(f"{path}:{line}: negative frame or index")
                if wanted is not None and frame not in wanted:
                    continue
                vertices = rows.setdefault(frame, {})
                if index in vertices:
                    raise DumpError(f"{path}:{line}: vertex {index} of frame {frame} appears twice")
                vertices[index] = (x, y, z)
    except OSError as e:
        raise DumpError(f"{path}: {e.strerror}")
    except UnicodeDecodeError:
        raise DumpError(f"{path}: not a text CSV file")

    if wanted is not None:
        missing = sorted(wanted - rows.keys())
        if missing:
            shown = ", ".join(str(m) for m in missing[:10]) + (", ..." if len(missing) > 10 else "")
            raise DumpError(f"{path}: frames not in the dump: {shown}")
    if not rows:
        raise DumpError(f"{path}: no frame in the dump")

    frames = {}
    for frame, vertices in sorted(rows.items()):
        count = len(vertices)
        n = math.isqrt(count)
        if n * n != count or n < 2:
            raise DumpError(f"{path}: frame {frame} has {count} rows, not the N x N (N >= 2) of a square grid")
        if max(vertices) != count - 1:
            raise DumpError(f"{path}: frame {frame}: vertex indices are not 0..{count - 1}")
        ordered = [vertices[i] for i in range(count)]
        frames[frame] = (n, [p[0] for p in ordered], [p[1] for p in ordered], [p[2] for p in ordered])
    return frames


def axes_limits(frames, sphere):
    """One cube that holds every finite position of every frame (and the sphere)."""
    lo = [math.inf] * 3
    hi = [-math.inf] * 3
    for _, xs, ys, zs in frames.values():
        for k, values in enumerate((xs, ys, zs)):
            finite = [v for v in values if math.isfinite(v)]
            if finite:
                lo[k] = min(lo[k], min(finite))
                hi[k] = max(hi[k], max(finite))
    if sphere:
        lo = [min(a, -1.0) for a in lo]
        hi = [max(b, 1.0) for b in hi]
    if not all(math.isfinite(v) for v in lo + hi):
        return [(-2.5, 2.5)] * 3  # nothing finite to fit
    half = max(max(b - a for a, b in zip(lo, hi)) / 2.0, 1e-3) * 1.05
    return [((a + b) / 2.0 - half, (a + b) / 2.0 + half) for a, b in zip(lo, hi)]


def main(argv):
    parser = argparse.ArgumentParser(
        description="Render the frames of a clothsim dump CSV (frame,index,x,y,z,vx,vy,vz) as PNGs or a GIF.")
    parser.add_argument("csv", help="the dump CSV the simulator wrote")
    parser.add_argument("--out", metavar="DIR", help="write one PNG per frame into DIR (frame_NNNNN.png)")
    parser.add_argument("--gif", metavar="PATH", help="write an animated GIF of the frames to PATH")
    parser.add_argument("--frames", metavar="LIST",
                        help="frames to render: numbers and ranges, e.g. 0,57,100-200 or 0-300:10 (default: all)")
    parser.add_argument("--sphere", action=argparse.BooleanOptionalAction, default=True,
                        help="draw the unit sphere faintly (default: on)")
    parser.add_argument("--fps", type=float, default=20.0, help="GIF frames per second (default 20)")
    parser.add_argument("--dpi", type=int, default=100, help="image resolution (default 100)")
    args = parser.parse_args(argv)
    if not args.out and not args.gif:
        parser.error("nothing to write: give --out DIR and/or --gif PATH")
    if args.fps <= 0 or args.dpi <= 0:
        parser.error("--fps and --dpi must be positive")

    try:
        wanted = parse_frame_list(args.frames) if args.frames is not None else None
        frames = read_dump(args.csv, wanted)
    except DumpError as e:
        print(f"render_frames.py: error: {e}", file=sys.stderr)
        return 1

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        print(f"render_frames.py: error: {e} (fix: apt-get install python3-matplotlib)", file=sys.stderr)
        return 1

    limits = axes_limits(frames, args.sphere)
    fig = plt.figure(figsize=(6.4, 6.4))
    ax = fig.add_subplot(projection="3d")

    u, v = np.meshgrid(np.linspace(0.0, 2.0 * np.pi, 25), np.linspace(0.0, np.pi, 13))
    sphere_xyz = (np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v))

    def draw(frame):
        n, xs, ys, zs = frames[frame]
        ax.clear()
        if args.sphere:
            ax.plot_wireframe(*sphere_xyz, color="0.6", linewidth=0.4, alpha=0.3)
        stride = max(1, (n - 1) // MAX_LINES + 1)
        shape = (n, n)
        ax.plot_wireframe(np.reshape(xs, shape), np.reshape(ys, shape), np.reshape(zs, shape),
                          rstride=stride, cstride=stride, color="tab:blue", linewidth=0.6)
        ax.set_xlim(*limits[0])
        ax.set_ylim(*limits[1])
        ax.set_zlim(*limits[2])
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        bad = sum(1 for p in zip(xs, ys, zs) if not all(math.isfinite(c) for c in p))
        ax.set_title(f"frame {frame}  ({n}x{n})" + (f"  {bad} non-finite" if bad else ""))

    order = sorted(frames)
    written = []
    try:
        if args.out:
            os.makedirs(args.out, exist_ok=True)
            for frame in order:
                draw(frame)
                buf = io.BytesIO()
                fig.savefig(buf, format="png", dpi=args.dpi)
                path = os.path.join(args.out, f"frame_{frame:05d}.png")
                write_bytes_atomically(path, buf.getvalue())
                written.append(path)
            print(f"render_frames.py: wrote {len(order)} PNG(s) to {args.out}")
        if args.gif:
            from matplotlib.animation import FuncAnimation, PillowWriter
            parent = os.path.dirname(os.path.abspath(args.gif))
            os.makedirs(parent, exist_ok=True)
            remove_stale_temporaries(args.gif)
            # Through a temporary beside it (Pillow writes it; its write errors
            # raise), fsync'ed and renamed into place.
            tmp_gif = f"{args.gif}.tmp.{os.getpid()}{os.path.splitext(args.gif)[1]}"
            try:
                animation = FuncAnimation(fig, draw, frames=order, repeat=False)
                animation.save(tmp_gif, writer=PillowWriter(fps=args.fps), dpi=args.dpi)
                fd = os.open(tmp_gif, os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
                os.replace(tmp_gif, args.gif)
            except OSError as e:
                raise ReportError(f"cannot write {args.gif}: {e.strerror or e}")
            finally:
                if os.path.lexists(tmp_gif):
                    os.remove(tmp_gif)
            print(f"render_frames.py: wrote {len(order)} frame(s) to {args.gif}")
    except (OSError, ReportError) as e:
        # Nothing of a failed run stays: the frames it wrote are removed too.
        for path in written:
            try:
                os.remove(path)
            except OSError:
                pass
        if isinstance(e, OSError):
            e = f"cannot write {e.filename or 'output'}: {e.strerror or e}"
        print(f"render_frames.py: error: {e}", file=sys.stderr)
        return 1
    finally:
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
