#!/usr/bin/python3
"""A reader of the VCD files clothsim writes, for the tests: checks that the
interval from the first rise of ap_start to the first rise of ap_done is the
kernel latency clothsim reported, in cycles of the 10 ns clock.

usage: vcd_check.py TRACE.vcd KERNEL_CYCLES"""
import re
import sys


def fail(msg):
    print(f"vcd_check: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def main():
    if len(sys.argv) != 3:
        fail("usage: vcd_check.py TRACE.vcd KERNEL_CYCLES")
    path, cycles = sys.argv[1], int(sys.argv[2])
    try:
        text = open(path).read()
    except OSError as e:
        fail(f"cannot read {path}: {e}")
    m = re.search(r"\$timescale\s+(\d+)\s*(s|ms|us|ns|ps|fs)\s+\$end", text)
    if not m:
        fail("no $timescale")
    unit_ns = int(m.group(1)) * {"s": 1e9, "ms": 1e6, "us": 1e3, "ns": 1, "ps": 1e-3, "fs": 1e-6}[m.group(2)]
    ids = dict((name, ident) for ident, name in re.findall(r"\$var\s+\w+\s+\d+\s+(\S+)\s+(\S+)", text))
    for name in ("ap_start", "ap_done", "ap_idle", "ap_ready", "interrupt", "phase", "iteration"):
        if name not in ids:
            fail(f"no signal {name} in the trace")
    body = text.split("$enddefinitions", 1)[1]
    now = 0
    value = {}
    rises = {"ap_start": None, "ap_done": None}
    for token in body.split():
        if token.startswith("#"):
            now = int(token[1:])
            continue
        if token[0] in "01" and len(token) > 1:
            ident, bit = token[1:], token[0]
            for name in rises:
                if ids[name] == ident and bit == "1" and value.get(ident) == "0" and rises[name] is None:
                    rises[name] = now
            value[ident] = bit
    if rises["ap_start"] is None or rises["ap_done"] is None:
        fail(f"no rise of ap_start and ap_done in the trace: {rises}")
    interval_ns = (rises["ap_done"] - rises["ap_start"]) * unit_ns
    if abs(interval_ns - cycles * 10.0) > 1e-6:
        fail(f"ap_start rises at {rises['ap_start']}, ap_done at {rises['ap_done']} ({unit_ns} ns units): "
             f"{interval_ns} ns, expected {cycles} cycles x 10 ns = {cycles * 10} ns")
    print(f"vcd_check: ap_start to ap_done = {interval_ns:.0f} ns = {cycles} cycles x 10 ns")


if __name__ == "__main__":
    main()
