#!/usr/bin/python3
"""The GTKWave save files clothsim writes, opened by GTKWave itself (under
Xvfb) for every variant: a small traced run, its three files (NAME.vcd,
NAME.gtkw, NAME.phases.txt) copied to another folder and opened from a third
working directory (so only the save file's relative names can find the trace
and the filter), then asked through GTKWave's Tcl interface that

  - the trace loaded is the copy beside the save file;
  - the visible window starts at 0 and ends at or after the run's end, but not
    past 1.25 times it (the whole run fitted, not zoomed out far beyond);
  - the primary marker and named marker B sit on the first rise of
    accel.ap_done, named marker A on the first rise of accel.ap_start (as the
    VCD has them), B's name carries the kernel latency clothsim printed;
  - every signal the save file names is displayed (a multi-PE design's PEs and
    a streaming design's stages among them);
  - accel.phase shows each code the run went through by the name its filter gives.

GTKWave or Xvfb missing is a failure, not a skip: the CI installs them
(scripts/bootstrap.sh).

usage: gtkwave_view_test.py CLOTHSIM WORKDIR"""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vcd_check  # noqa: E402  (its VCD reader)

GTKWAVE_TIMEOUT = 60


def fail(msg):
    print(f"gtkwave_view_test: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def first_rise(names, changes, name):
    for t, v in changes.get(names.get("SystemC." + name, ""), []):
        if v == "1":
            return t
    fail(f"{name} never rises in the trace")


def tcl_quote(s):
    return "{" + s + "}"


def check_variant(clothsim, work, variant):
    name = variant.split(":")[0]
    gen, copy, elsewhere = (os.path.join(work, name, d) for d in ("gen", "copy", "elsewhere"))
    for d in (gen, copy, elsewhere):
        os.makedirs(d)
    vcd = os.path.join(gen, name + ".vcd")
    run = subprocess.run([clothsim, "run", "--scene", "paper", "--mesh", "16", "--iterations", "1", "--frames", "2",
                          "--variant", variant, "--vcd", vcd], capture_output=True, text=True, timeout=300)
    if run.returncode != 0:
        fail(f"{variant}: clothsim exited with {run.returncode}: {run.stderr.strip()}")
    m = re.search(r"^kernel latency \(ap_start to ap_done\): (\d+) cycles", run.stdout, re.M)
    if not m:
        fail(f"{variant}: no kernel latency in clothsim's output")
    cycles = int(m.group(1))
    files = [name + ext for ext in (".vcd", ".gtkw", ".phases.txt")]
    for f in files:
        if not os.path.isfile(os.path.join(gen, f)):
            fail(f"{variant}: clothsim wrote no {f}")
        shutil.copy(os.path.join(gen, f), copy)
    shutil.rmtree(gen)  # only the copies are left to find

    unit_ns, names, changes = vcd_check.parse(os.path.join(copy, name + ".vcd"))
    # GTKWave counts in the timescale's unit without its multiplier (10 ns: ns).
    scale = 10 if unit_ns == 10 else 1
    end = max(t for ch in changes.values() for t, _ in ch)
    body = open(os.path.join(copy, name + ".vcd")).read().split("$enddefinitions", 1)[1]
    end = max(end, max(int(t) for t in re.findall(r"^#(\d+)", body, re.M))) * scale
    start_rise = first_rise(names, changes, "accel.ap_start") * scale
    done_rise = first_rise(names, changes, "accel.ap_done") * scale
    legend = {}
    for line in open(os.path.join(copy, name + ".phases.txt")):
        if line.strip() and not line.startswith("#"):
            code, label = line.split(None, 1)
            legend[code] = label.strip()
    # A time inside each phase the run went through (its first change to it).
    phase_times = {}
    for t, v in changes[names["SystemC.accel.phase"]]:
        code = str(int(v, 2))
        phase_times.setdefault(code, t * scale)
    unknown = set(phase_times) - set(legend)
    if unknown:
        fail(f"{variant}: phases {sorted(unknown)} in the trace have no name in {name}.phases.txt")
    wanted = [l for l in open(os.path.join(copy, name + ".gtkw")).read().splitlines() if l.startswith("SystemC.")]
    if variant.startswith("multi-pe") and not any(".pe" in w for w in wanted):
        fail(f"{variant}: the save file shows no processing elements")
    if variant.startswith("streaming") and not any(".stage" in w for w in wanted):
        fail(f"{variant}: the save file shows no pipeline stages")

    out = os.path.join(work, name, "gtkwave.out")
    tcl = os.path.join(work, name, "check.tcl")
    with open(tcl, "w") as f:
        f.write(f"set f [open {tcl_quote(out)} w]\n")
        for key, cmd in (("start", "getWindowStartTime"), ("end", "getWindowEndTime"), ("marker", "getMarker"),
                         ("dumpfile", "getDumpFileName"), ("signals", "getDisplayedSignals")):
            f.write(f"puts $f \"{key}\\t[gtkwave::{cmd}]\"\n")
        for m in "AB":
            f.write(f"puts $f \"named{m}\\t[gtkwave::getNamedMarker {m}]\"\n")
        for code, t in sorted(phase_times.items()):
            f.write(f"gtkwave::setMarker {t}\n")
            f.write(f"puts $f \"phase{code}\\t[gtkwave::getTraceValueAtMarkerFromName "
                    f"{tcl_quote('SystemC.accel.phase[31:0]')}]\"\n")
        f.write("close $f\ngtkwave::/File/Quit\n")
    try:
        g = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x900x24", "gtkwave", "-S", tcl,
                            os.path.join("..", "copy", name + ".gtkw")],
                           cwd=elsewhere, capture_output=True, text=True, timeout=GTKWAVE_TIMEOUT)
    except subprocess.TimeoutExpired:
        fail(f"{variant}: GTKWave did not quit within {GTKWAVE_TIMEOUT} s")
    if g.returncode != 0 or not os.path.isfile(out):
        fail(f"{variant}: GTKWave exited with {g.returncode} and no answers: {(g.stderr or g.stdout).strip()[-400:]}")
    got = dict(l.split("\t", 1) for l in open(out).read().splitlines() if "\t" in l)

    if os.path.realpath(got.get("dumpfile", "")) != os.path.realpath(os.path.join(copy, name + ".vcd")):
        fail(f"{variant}: GTKWave loaded '{got.get('dumpfile')}', not the trace beside the save file")
    w0, w1 = int(got["start"]), int(got["end"])
    if w0 != 0 or w1 < end or w1 > 1.25 * end:
        fail(f"{variant}: the window shows {w0} to {w1}, not the whole run 0 to {end} (at most 25% more)")
    if int(got["marker"]) != done_rise or int(got["namedB"]) != done_rise or int(got["namedA"]) != start_rise:
        fail(f"{variant}: markers at {got['marker']} (primary), A {got['namedA']}, B {got['namedB']}; "
             f"the trace has ap_start rising at {start_rise} and ap_done at {done_rise}")
    if f"[markername] Bap_done rises: kernel latency {cycles} cycles" not in open(
            os.path.join(copy, name + ".gtkw")).read():
        fail(f"{variant}: marker B is not named with the kernel latency of {cycles} cycles")
    shown = got["signals"].split()
    missing = [w for w in wanted if w not in shown]
    if missing:
        fail(f"{variant}: GTKWave does not show {missing}")
    for code in sorted(phase_times):
        if got.get("phase" + code) != legend[code]:
            fail(f"{variant}: accel.phase {code} shows as '{got.get('phase' + code)}', not '{legend[code]}'")
    print(f"gtkwave_view_test: {variant}: window 0-{w1} for a run to {end}, markers at {start_rise} and {done_rise} "
          f"({cycles} cycles), {len(wanted)} signals shown, phases {', '.join(legend[c] for c in sorted(phase_times))}")


def main():
    if len(sys.argv) != 3:
        print(__doc__.rsplit("usage: ", 1)[1], file=sys.stderr)
        sys.exit(2)
    clothsim, work = sys.argv[1], os.path.abspath(sys.argv[2])
    for tool, package in (("gtkwave", "gtkwave"), ("xvfb-run", "xvfb")):
        if shutil.which(tool) is None:
            fail(f"{tool} is not installed (Debian package {package}; scripts/bootstrap.sh installs it)")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    listed = subprocess.run([clothsim, "--list-variants"], capture_output=True, text=True, timeout=60)
    variants = [l.split()[0] for l in listed.stdout.splitlines() if l.strip()]
    if listed.returncode != 0 or not variants:
        fail(f"clothsim --list-variants gave no variants: {listed.stderr.strip()}")
    for v in variants:
        check_variant(clothsim, work, v)
    print(f"gtkwave_view_test: PASS: {len(variants)} variants open fitted, marked and with phases by name")


if __name__ == "__main__":
    main()
