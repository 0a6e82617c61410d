#!/usr/bin/env bash
# Screenshots of GTKWave opening each variant's trace with the save file
# clothsim writes beside it (docs/waveforms.md shows them): a small run per
# variant (16x16, one iteration, two frames), opened on a virtual display
# (Xvfb) of the save file's window size, grabbed with xwd and written as a
# palette PNG (Pillow, which python3-matplotlib brings). Also rewrites the
# kept save file traces/clothsoc.gtkw and its filter from the paper variant's.
# Usage: scripts/gtkwave_screenshots.sh [CLOTHSIM] (default build/release/tb/clothsim)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
clothsim=$(realpath "${1:-$root/build/release/tb/clothsim}")
out=$root/docs/waveforms
die() {
  echo "gtkwave_screenshots: $*" >&2
  exit 1
}
[[ -x $clothsim ]] || die "no clothsim at $clothsim (build it first, or give its path)"
for tool in gtkwave xvfb-run xwd; do
  command -v "$tool" >/dev/null || die "$tool is not installed (scripts/bootstrap.sh installs it)"
done
work=$(mktemp -d)
trap 'rm -rf -- "$work"' EXIT
mkdir -p "$out"

for v in $("$clothsim" --list-variants | awk '{print $1}'); do
  name=${v%%:*}
  (cd "$work" && "$clothsim" run --scene paper --mesh 16 --iterations 1 --frames 2 --variant "$v" \
    --vcd "$name.vcd" >/dev/null)
  # GTKWave drawn, then grabbed, then ended (by its own pid).
  # shellcheck disable=SC2016 # expanded by the inner shell
  (cd "$work" && timeout 60 xvfb-run -a -s "-screen 0 1600x900x24" bash -c '
    gtkwave "$1.gtkw" >/dev/null 2>&1 &
    pid=$!
    sleep 4
    xwd -root -silent >"$1.xwd"
    kill "$pid"
    wait "$pid" 2>/dev/null || true' grab "$name")
  /usr/bin/python3 - "$work/$name.xwd" "$out/$name.png" <<'EOF'
import struct
import sys

from PIL import Image

data = open(sys.argv[1], "rb").read()
# The XWD header: 25 big-endian 32-bit fields, the window name, the colour map.
f = struct.unpack(">25I", data[:100])
header, width, height, order, bpp, stride, ncolors = f[0], f[4], f[5], f[7], f[11], f[12], f[19]
if bpp != 32:
    sys.exit(f"gtkwave_screenshots: {bpp} bits per pixel, expected 32 (a 24-bit screen)")
pixels = data[header + 12 * ncolors:]
img = Image.frombuffer("RGB", (width, height), pixels, "raw", "BGRX" if order == 0 else "XRGB", stride, 1)
# A palette keeps the flat colours of a waveform view and the file small.
img.quantize(colors=32, method=Image.Quantize.MEDIANCUT).save(sys.argv[2], optimize=True)
EOF
  echo "gtkwave_screenshots: $out/$name.png ($v)"
  if [[ $v == paper ]]; then
    # The kept save file: the paper run's, naming no trace (give one on the
    # command line) and its filter by the kept name.
    sed -e '/^\[dumpfile\]/d' -e 's/^\[savefile\] .*/[savefile] "clothsoc.gtkw"/' \
      -e 's/^\^1 paper\.phases\.txt$/^1 clothsoc.phases.txt/' \
      -e 's/^\[\*\] clothsoc: .*/[*] clothsoc: the key signals of a paper-variant SoC trace, grouped, fitted to the 16x16 two-frame run of scripts\/gtkwave_screenshots.sh. Open a trace with it: gtkwave TRACE.vcd traces\/clothsoc.gtkw (clothsim also writes TRACE.gtkw beside each trace, fitted to it)/' \
      "$work/paper.gtkw" >"$root/traces/clothsoc.gtkw"
    cp "$work/paper.phases.txt" "$root/traces/clothsoc.phases.txt"
  fi
done
