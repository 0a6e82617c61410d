#!/usr/bin/python3
"""A reader of the VCD files clothsim writes, for the tests. Checks that

  - the interval from the first rise of accel.ap_start to the first rise of
    accel.ap_done is the kernel latency clothsim reported, in cycles of the
    10 ns clock;
  - with --ddr-read / --ddr-written: the trace's DDR byte counters end at the
    totals clothsim reported, and the AXI read and write channels both show
    bursts (valid pulses, lengths of 1 to 256 beats, none left active);
  - with --bram: some on-chip buffer shows busy ports while the kernel runs;
  - with --gtkw FILE: every signal the GTKWave save file names is in the trace.

usage: vcd_check.py TRACE.vcd KERNEL_CYCLES [--ddr-read N --ddr-written N] [--bram] [--gtkw FILE]"""
import argparse
import re
import sys


def fail(msg):
    print(f"vcd_check: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def parse(path):
    """Returns (unit_ns, {full name: id}, {id: [(time, value)]})."""
    try:
        text = open(path).read()
    except OSError as e:
        fail(f"cannot read {path}: {e}")
    m = re.search(r"\$timescale\s+(\d+)\s*(s|ms|us|ns|ps|fs)\s+\$end", text)
    if not m:
        fail("no $timescale")
    unit_ns = int(m.group(1)) * {"s": 1e9, "ms": 1e6, "us": 1e3, "ns": 1, "ps": 1e-3, "fs": 1e-6}[m.group(2)]
    if "$enddefinitions" not in text:
        fail("no $enddefinitions: not a complete VCD header")
    header, body = text.split("$enddefinitions", 1)
    scopes = []
    names = {}
    for tok in re.finditer(r"\$scope\s+\w+\s+(\S+)\s+\$end|\$upscope\s+\$end|\$var\s+\w+\s+\d+\s+(\S+)\s+(\S+)", header):
        if tok.group(1):
            scopes.append(tok.group(1))
        elif tok.group(2):
            names[".".join(scopes + [tok.group(3)])] = tok.group(2)
        else:
            scopes.pop()
    changes = {}
    now = 0
    tokens = body.split()
    i = 0
    while i < len(tokens):
        t = tokens[i]
        if t.startswith("#"):
            now = int(t[1:])
        elif t[0] in "br":
            changes.setdefault(tokens[i + 1], []).append((now, t[1:]))
            i += 1
        elif t[0] in "01xz" and len(t) > 1:
            changes.setdefault(t[1:], []).append((now, t[0]))
        i += 1
    return unit_ns, names, changes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("trace")
    ap.add_argument("cycles", type=int)
    ap.add_argument("--ddr-read", type=int)
    ap.add_argument("--ddr-written", type=int)
    ap.add_argument("--bram", action="store_true")
    ap.add_argument("--gtkw")
    args = ap.parse_args()
    unit_ns, names, changes = parse(args.trace)

    def signal(name):
        full = "SystemC." + name
        if full not in names:
            fail(f"no signal {name} in the trace")
        return changes.get(names[full], [])

    def rises(name):
        out, last = [], None
        for t, v in signal(name):
            if v == "1" and last == "0":
                out.append(t)
            last = v
        return out

    def final(name):
        values = signal(name)
        if not values:
            fail(f"{name} never has a value")
        v = values[-1][1]
        return float(v) if "." in v or "e" in v else int(v, 2)

    for name in ("ap_start", "ap_done", "ap_idle", "ap_ready", "interrupt", "phase", "iteration"):
        signal("accel." + name)
    start, done = rises("accel.ap_start"), rises("accel.ap_done")
    if not start or not done:
        fail(f"no rise of ap_start and ap_done in the trace: {start} {done}")
    interval_ns = (done[0] - start[0]) * unit_ns
    if abs(interval_ns - args.cycles * 10.0) > 1e-6:
        fail(f"ap_start rises at {start[0]}, ap_done at {done[0]} ({unit_ns} ns units): "
             f"{interval_ns} ns, expected {args.cycles} cycles x 10 ns = {args.cycles * 10} ns")
    print(f"vcd_check: ap_start to ap_done = {interval_ns:.0f} ns = {args.cycles} cycles x 10 ns")

    if args.ddr_read is not None:
        got = (final("ddr.read_bytes"), final("ddr.written_bytes"))
        if got != (args.ddr_read, args.ddr_written):
            fail(f"the trace's DDR counters end at read {got[0]}, written {got[1]}; "
                 f"clothsim reported {args.ddr_read}, {args.ddr_written}")
        for ch in ("read", "write"):
            bursts = final(f"axi.{ch}.bursts")
            pulses = rises(f"axi.{ch}.valid")
            if bursts <= 0 or not pulses or len(pulses) > bursts:
                fail(f"AXI {ch}: {bursts} bursts, {len(pulses)} rises of valid")
            if final(f"axi.{ch}.active") != 0:
                fail(f"AXI {ch}: bursts still active at the end of the trace")
            lengths = {int(v, 2) for _, v in signal(f"axi.{ch}.len") if v != "0"}
            if not lengths or max(lengths) > 256:
                fail(f"AXI {ch}: burst lengths {sorted(lengths)}")
            print(f"vcd_check: AXI {ch}: {bursts} bursts, lengths {sorted(lengths)}")
        print(f"vcd_check: DDR read {got[0]} and written {got[1]} bytes, as reported")

    if args.bram:
        busy = [n for n, ident in names.items() if n.startswith("SystemC.bram.")
                and any(float(v) > 0 for _, v in changes.get(ident, []))]
        if not busy:
            fail("no on-chip buffer shows busy ports")
        print(f"vcd_check: busy ports shown for {len(busy)} buffers")

    if args.gtkw:
        try:
            lines = open(args.gtkw).read().splitlines()
        except OSError as e:
            fail(f"cannot read {args.gtkw}: {e}")
        wanted = [re.sub(r"\[\d+:\d+\]$", "", l) for l in lines if l.startswith("SystemC.")]
        missing = [w for w in wanted if w not in names]
        if not wanted or missing:
            fail(f"{args.gtkw} names signals the trace does not have: {missing or 'none at all'}")
        print(f"vcd_check: all {len(wanted)} signals of {args.gtkw} are in the trace")


if __name__ == "__main__":
    main()
