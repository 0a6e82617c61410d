#!/usr/bin/python3
"""Smoke test of scripts/render_frames.py on tiny generated dumps.

Usage: render_frames_test.py RENDER_SCRIPT WORK_DIR
"""

import os
import shutil
import subprocess
import sys

HEADER = "frame,index,x,y,z,vx,vy,vz"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def write_dump(path, n=4, frames=(0, 1), header=HEADER, drop_last=False):
    lines = [header]
    for frame in frames:
        for r in range(n):
            for c in range(n):
                x = r * 4.0 / (n - 1) - 2.0
                y = c * 4.0 / (n - 1) - 2.0
                z = 2.0 - 0.25 * frame - 0.1 * frame * (x * x + y * y) / 8.0
                lines.append(f"{frame},{r * n + c},{x!r},{y!r},{z!r},0,0,{-0.025 * frame!r}")
    if drop_last:
        lines.pop()
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    script, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, MPLBACKEND="Agg", MPLCONFIGDIR=os.path.join(work, "mplconfig"))
    failures = []

    def run(*args):
        return subprocess.run([sys.executable, script, *args], env=env, capture_output=True, text=True, timeout=100)

    def check(name, ok, result=None):
        if not ok:
            detail = f"\n  exit {result.returncode}\n  stdout: {result.stdout}\n  stderr: {result.stderr}" if result else ""
            failures.append(f"{name}{detail}")
        print(("ok   " if ok else "FAIL ") + name)

    def is_png(path):
        if not os.path.isfile(path):
            return False
        with open(path, "rb") as f:
            return f.read(8) == PNG_MAGIC

    good = os.path.join(work, "good.csv")
    write_dump(good)

    # Every frame becomes a PNG.
    out = os.path.join(work, "png")
    r = run(good, "--out", out)
    check("renders a 4x4 grid of 2 frames", r.returncode == 0, r)
    for frame in (0, 1):
        check(f"frame_{frame:05d}.png is a PNG", is_png(os.path.join(out, f"frame_{frame:05d}.png")), r)

    # --frames selects, --no-sphere is accepted.
    sel = os.path.join(work, "sel")
    r = run(good, "--out", sel, "--frames", "1", "--no-sphere")
    check("--frames 1 --no-sphere renders", r.returncode == 0, r)
    check("--frames 1 writes only frame 1",
          sorted(os.listdir(sel)) == ["frame_00001.png"] if os.path.isdir(sel) else False, r)

    # An animated GIF.
    gif = os.path.join(work, "run.gif")
    r = run(good, "--gif", gif)
    check("--gif writes a GIF", r.returncode == 0 and os.path.isfile(gif) and open(gif, "rb").read(6) in
          (b"GIF89a", b"GIF87a"), r)

    # Failures: clear message, non-zero exit.
    bad_header = os.path.join(work, "bad_header.csv")
    write_dump(bad_header, header="frame,index,x,y,z")
    r = run(bad_header, "--out", os.path.join(work, "bad1"))
    check("a bad header exits non-zero", r.returncode != 0 and "header" in r.stderr, r)

    not_square = os.path.join(work, "not_square.csv")
    write_dump(not_square, drop_last=True)  # frame 1 has 15 rows
    r = run(not_square, "--out", os.path.join(work, "bad2"))
    check("a frame of 15 rows exits non-zero", r.returncode != 0 and "square" in r.stderr, r)

    r = run(os.path.join(work, "no_such.csv"), "--out", os.path.join(work, "bad3"))
    check("a missing file exits non-zero", r.returncode != 0 and "no such file" in r.stderr, r)

    r = run(good, "--out", os.path.join(work, "bad4"), "--frames", "7")
    check("a frame not in the dump exits non-zero", r.returncode != 0 and "not in the dump" in r.stderr, r)

    r = run(good)
    check("no output option exits non-zero", r.returncode != 0, r)

    if failures:
        print(f"{len(failures)} check(s) failed:\n" + "\n".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
