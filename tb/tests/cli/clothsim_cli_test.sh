#!/usr/bin/env bash
# The clothsim command line: the frame dump's format, exit statuses and messages
# of bad options, dumps that are complete or absent, the listings, the textbook
# scenes and the renderer on a real dump.
# Usage: clothsim_cli_test.sh CASE CLOTHSIM_PATH WORKDIR SCRIPTS_DIR
set -uo pipefail
if (($# != 4)); then
  echo "usage: $0 CASE CLOTHSIM_PATH WORKDIR SCRIPTS_DIR" >&2
  exit 2
fi
case_name=$1
clothsim=$2
work=$3
scripts=$4
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf -- "$work"
mkdir -p "$work"
cd "$work" || exit 1

fail() {
  echo "FAIL ($case_name): $*" >&2
  exit 1
}
pass() {
  echo "PASS ($case_name): $*"
}

# cs ARGS...: runs clothsim (time-limited), stdout+stderr in $out, exit status in $rc.
out=
rc=0
cs() {
  out=$(timeout 300 "$clothsim" "$@" 2>&1)
  rc=$?
}
# long_traced_run TRACE [WRAPPER...]: a long traced run of clothsim in the background,
# under WRAPPER if given (e.g. timeout 300, which also restores SIGINT, ignored in a
# background job of a script), its pid (the wrapper's, else clothsim's, whose pid the
# temporary TRACE.tmp.PID.vcd carries) in $pid; returns once a temporary of TRACE
# exists (10 s at most) and half a second more has passed.
pid=
long_traced_run() {
  local trace=$1
  shift
  "$@" "$clothsim" run --scene paper --mesh 128 --frames 400 --vcd-limit 0 --vcd "$trace" >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 100); do
    compgen -G "$trace.tmp.*" >/dev/null && break
    sleep 0.1
  done
  sleep 0.5
}
# expect_ok ARGS...: cs and require exit status 0.
expect_ok() {
  cs "$@"
  if ((rc != 0)); then
    printf '%s\n' "$out"
    fail "clothsim $* exited with $rc, expected 0"
  fi
}

# check_dump FILE N FRAMES...: header, N*N rows per listed frame in that order, indices
# 0..N*N-1 in order, 8 fields a row, every number with at most 9 significant digits.
check_dump() {
  local file=$1 n=$2
  shift 2
  [[ -f $file ]] || fail "no dump at $file"
  local header
  header=$(head -n 1 -- "$file")
  [[ $header == "frame,index,x,y,z,vx,vy,vz" ]] || fail "$file: header is '$header', expected 'frame,index,x,y,z,vx,vy,vz'"
  local rows expected=$(($# * n * n))
  rows=$(($(wc -l <"$file") - 1))
  ((rows == expected)) || fail "$file: $rows data rows, expected $expected ($# frame(s) x $((n * n)) vertices)"
  local problem
  problem=$(awk -F, -v per=$((n * n)) -v frames="$*" '
    BEGIN { nf = split(frames, want, " ") }
    NR == 1 { next }
    {
      r = NR - 2
      f = want[int(r / per) + 1]
      if (NF != 8) { printf "line %d: %d fields, expected 8\n", NR, NF; exit }
      if ($1 != f) { printf "line %d: frame %s, expected %s\n", NR, $1, f; exit }
      if ($2 != r % per) { printf "line %d: index %s, expected %d\n", NR, $2, r % per; exit }
      for (i = 3; i <= 8; i++) {
        if ($i !~ /^-?[0-9]+(\.[0-9]+)?(e[-+][0-9]+)?$/) { printf "line %d: field %d is not a number: %s\n", NR, i, $i; exit }
        m = $i
        sub(/^-/, "", m); sub(/e.*/, "", m); sub(/\./, "", m); sub(/^0+/, "", m)
        if (length(m) > 9) { printf "line %d: field %d has %d significant digits (at most 9): %s\n", NR, i, length(m), $i; exit }
      }
    }' "$file")
  [[ -z $problem ]] || fail "$file: $problem"
}

# dump_row FILE FRAME INDEX: the row of that vertex in that frame, without frame and index.
dump_row() {
  awk -F, -v f="$2" -v i="$3" 'NR > 1 && $1 == f && $2 == i { sub(/^[^,]*,[^,]*,/, ""); print; exit }' "$1"
}

# no_files_like PATTERN-PREFIX: fails if any file whose name starts with it exists.
no_files_like() {
  local left
  left=$(compgen -G "$1*")
  [[ -z $left ]] || fail "left behind: $(tr '\n' ' ' <<<"$left")"
}

case $case_name in
dump_format)
  expect_ok run --native --scene paper --frames 60 --dump out.csv --dump-frames 0,1,10,50,60
  check_dump out.csv 32 0 1 10 50 60
  row=$(dump_row out.csv 0 0)
  [[ $row == "-2,-2,2,0,0,0" ]] || fail "frame 0, vertex 0 is '$row', expected '-2,-2,2,0,0,0'"
  row=$(dump_row out.csv 0 1023)
  [[ $row == "2,2,2,0,0,0" ]] || fail "frame 0, vertex 1023 is '$row', expected '2,2,2,0,0,0'"
  row=$(dump_row out.csv 0 $((15 * 32)))
  [[ ${row%%,*} == "-0.0645161867" ]] || fail "frame 0, vertex 480 is '$row', expected x = -0.0645161867"
  # The whole of frame 0 is the flat grid at rest at z = 2.
  bad=$(awk -F, 'NR > 1 && $1 == 0 && ($5 != 2 || $6 != 0 || $7 != 0 || $8 != 0) { print NR ": " $0; exit }' out.csv)
  [[ -z $bad ]] || fail "frame 0 is not the grid at rest at z = 2: line $bad"
  # One step of gravity: vz = -DT (the float 0.025 printed with 9 digits) everywhere.
  bad=$(awk -F, 'NR > 1 && $1 == 1 && $8 != "-0.0250000004" { print NR ": " $0; exit }' out.csv)
  [[ -z $bad ]] || fail "frame 1: vz is not -0.0250000004: line $bad"
  no_files_like out.csv.
  pass "header, 5 x 1024 rows in order, frame 0 grid, frame 1 vz, <= 9 significant digits"
  ;;
soc_matches_native)
  # The SoC path (the host drives the accelerator over the bus) reads back the
  # native kernel's positions, bit for bit, in every timing style.
  expect_ok run --native --scene paper --frames 60 --dump native.csv --dump-frames 1,10,50,60
  expect_ok run --scene paper --frames 60 --dump soc.csv --dump-frames 1,10,50,60
  check_dump soc.csv 32 1 10 50 60
  cmp -- native.csv soc.csv || fail "the SoC run's dump differs from the native run's"
  expect_ok run --scene paper --frames 12 --at --poll --no-dmi --dump soc_at.csv --dump-frames 12
  expect_ok run --native --scene paper --frames 12 --dump native12.csv --dump-frames 12
  cmp -- native12.csv soc_at.csv || fail "the approximately timed, polling, burst SoC run differs from native"
  # A textbook scene runs through the SoC on the first design that carries it
  # (drape: coloured Gauss-Seidel, which the paper's design cannot do), and
  # reads back what the native kernel of its order computes.
  expect_ok run --scene drape --mesh 16 --frames 3 --dump drape_soc.csv --dump-frames 1,3
  grep -q "variant pipelined" <<<"$out" || fail "drape through the SoC did not choose pipelined: $out"
  expect_ok run --native --scene drape --mesh 16 --frames 3 --dump drape_native.csv --dump-frames 1,3
  cmp -- drape_native.csv drape_soc.csv || fail "drape through the SoC differs from the native run"
  # A design that cannot run the scene is refused before anything is built,
  # naming what it lacks and the variants that can.
  cs run --scene drape --variant paper --frames 2 --dump refused.csv
  ((rc == 2)) || fail "drape on the paper's design exited with $rc, expected 2"
  grep -q "not colour by colour" <<<"$out" || fail "the refusal does not say what the paper's design lacks: $out"
  grep -q "variants that can: pipelined, multi-pe:4" <<<"$out" || fail "the refusal does not offer the variants that can: $out"
  [[ ! -e refused.csv ]] || fail "a refused run left a dump"
  # Buffers smaller than the mesh are refused up front (the kernel's
  # mesh-too-large error bit is soc_test's), no dump left.
  cs run --scene paper --mesh 32 --max-mesh 16 --frames 3 --dump big.csv
  ((rc == 2)) || fail "a mesh beyond the buffers exited with $rc, expected 2"
  grep -q "max-mesh 16 is smaller than the mesh (32)" <<<"$out" || fail "no clear message for a mesh beyond the buffers: $out"
  no_files_like big.csv
  # A design whose buffers do not fit the device is refused with the shortfall.
  cs run --scene paper --max-mesh 1024 --frames 1
  ((rc == 2)) || fail "a design that does not fit exited with $rc, expected 2"
  grep -q "does not fit the VU9P: .*short by" <<<"$out" || fail "no shortfall message: $out"
  pass "SoC dumps identical to native (LT+DMI+interrupt and AT+bursts+polling); textbook scene, oversize mesh and oversize design refused"
  ;;
mesh_builds_accelerator)
  # The accelerator is built for the run's mesh: no --max-mesh needed beyond
  # the old default of 256.
  expect_ok run --scene paper --mesh 512 --variant pipelined --frames 1 --timing-only
  grep -q "^kernel latency (ap_start to ap_done): [0-9]* cycles" <<<"$out" || fail "pipelined at 512x512: $out"
  expect_ok run --scene paper --mesh 1024 --variant streaming --frames 1 --timing-only
  grep -q "^scene paper through the SoC, 1024x1024" <<<"$out" || fail "streaming at 1024x1024: $out"
  # --max-mesh may say more than the mesh, never less (refused with the usage).
  expect_ok run --scene paper --mesh 32 --max-mesh 64 --frames 1 --timing-only
  cs run --scene paper --mesh 64 --max-mesh 32 --frames 1 --dump d.csv
  ((rc == 2)) || fail "--max-mesh 32 below --mesh 64 exited with $rc, expected 2"
  grep -q "^clothsim: error: --max-mesh 32 is smaller than the mesh (64).*--max-mesh 64 or more" <<<"$out" ||
    fail "no clear message for --max-mesh below the mesh: $out"
  grep -q "see 'clothsim run --help'" <<<"$out" || fail "--max-mesh below the mesh: no pointer to the help"
  no_files_like d.csv
  # A design that does not fit the VU9P (the paper's buffers at 1024x1024 take
  # 36,864 BRAM_18K of its 4,320) is refused before anything is simulated or
  # written, with the shortfall and the variants that fit there.
  cs run --scene paper --mesh 1024 --frames 1 --dump d.csv --report r.csv --vcd t.vcd --out o
  ((rc == 2)) || fail "paper at 1024x1024 exited with $rc, expected 2"
  (($(wc -l <<<"$out") == 1)) || fail "the refusal is not one line: $out"
  grep -q "^clothsim: error: variant paper built for 1024x1024 does not fit the VU9P: needs 36,864 BRAM_18K, the VU9P has 4,320: short by 32,544" <<<"$out" ||
    fail "the refusal does not name the shortfall: $out"
  grep -q "these fit (default parameters): streaming:4; choose one with --variant" <<<"$out" ||
    fail "the refusal does not list the variants that fit: $out"
  ! grep -q "kernel latency\|Usage" <<<"$out" || fail "simulated, or printed the usage: $out"
  [[ ! -e o ]] || fail "the refused run created --out o"
  no_files_like d.csv
  no_files_like r.csv
  no_files_like t.vcd
  # The list is the resource model's: the variants the sweep reports as fitting at 512x512.
  cs run --scene paper --mesh 512 --frames 1 --timing-only
  ((rc == 2)) || fail "paper at 512x512 exited with $rc, expected 2"
  listed=$(sed -n 's/.*these fit (default parameters): \([^;]*\);.*/\1/p' <<<"$out")
  expect_ok sweep --mesh 512 --timing-only --no-native --report s.csv
  fitting=$(awk -F, 'NR > 1 && $9 == "yes" { printf "%s%s", sep, $1; sep = " " }' s.csv)
  [[ -n $listed && $listed == "$fitting" ]] || fail "at 512x512 the refusal lists '$listed', the sweep fits '$fitting'"
  # Too much --max-mesh for a design that fits the run's mesh: says so.
  cs run --scene paper --mesh 64 --max-mesh 1024 --frames 1
  ((rc == 2)) && grep -q "built for the run's 64x64 it fits: drop --max-mesh" <<<"$out" ||
    fail "--max-mesh 1024 for a 64x64 run: rc $rc: $out"
  pass "built for the run's mesh up to 1024x1024; --max-mesh below the mesh and unfit designs ($fitting fit at 512) refused up front"
  ;;
one_line_errors)
  # cs2 ARGS...: clothsim with stdout in out.txt and stderr in err.txt; exit status in $rc.
  # Under the sanitizers, no leak report: a run ended by a model error leaves the
  # SystemC threads it stopped un-unwound, and LeakSanitizer would list their
  # locals at exit on stderr (not a leak of a run that finishes; the other cases
  # keep leak detection).
  cs2() {
    ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 timeout 300 "$clothsim" "$@" >out.txt 2>err.txt
    rc=$?
  }
  # one_line FILE PATTERN: FILE is exactly one line, matching PATTERN, with no SystemC
  # report details (source file, process, time).
  one_line() {
    (($(wc -l <"$1") == 1)) || fail "$1 is not one line: $(cat "$1")"
    grep -Eq -- "$2" "$1" || fail "$1 does not match '$2': $(cat "$1")"
    ! grep -Eq 'In file:|In process:|\.(cpp|hpp):[0-9]|/clothsoc/|^(Error|Warning):' "$1" ||
      fail "$1 has SystemC's report details: $(cat "$1")"
  }
  # full_report FILE PATTERN...: FILE has SystemC's report with each PATTERN.
  full_report() {
    local file=$1
    shift
    for p in "$@"; do
      grep -Eq -- "$p" "$file" || fail "$file has no '$p': $(cat "$file")"
    done
  }
  # The host's watchdog (a frame of 1300 iterations at 1 MHz takes over an hour
  # of simulated time), raised in its process during the simulation.
  watchdog=(run --scene paper --mesh 256 --iterations 1300 --clock 1000 --frames 1 --timing-only --report r.csv)
  cs2 "${watchdog[@]}"
  ((rc == 1)) || fail "the watchdog run exited with $rc, expected 1"
  one_line err.txt "^clothsim: error: watchdog: no interrupt from the accelerator within 3600 s$"
  ! grep -q "Error" out.txt || fail "an error on stdout: $(cat out.txt)"
  no_files_like r.csv
  cs2 "${watchdog[@]}" --verbose
  ((rc == 1)) || fail "the watchdog run with --verbose exited with $rc, expected 1"
  [[ $(head -n 1 err.txt) == "clothsim: error: watchdog: no interrupt from the accelerator within 3600 s" ]] ||
    fail "--verbose changed the error line: $(cat err.txt)"
  full_report err.txt "^Error: /clothsoc/host: watchdog" "^In file: .*host_cpu\.cpp:[0-9]+$" "^In process: soc\.host\.run @ [0-9]"
  # A configuration the accelerator would refuse while it is elaborated: refused
  # before anything is built (status 2), in its words, one line with or without
  # --verbose (there is no SystemC report to add), nothing written.
  for v in "" -v; do
    # shellcheck disable=SC2086
    cs2 run --scene paper --variant streaming --at --frames 1 --report r.csv --vcd t.vcd $v
    ((rc == 2)) || fail "streaming with --at $v exited with $rc, expected 2"
    one_line err.txt "^clothsim: error: the streaming variants are modelled loosely timed only: their read and write streams share one AXI master port"
    no_files_like r.csv
    no_files_like t.
  done
  # A warning: one line on stderr, the run goes on; the full report with --verbose.
  cs2 run --scene paper --mesh 64 --iterations 1 --frames 8 --vcd-limit 0.2 --vcd lim.vcd
  ((rc == 0)) || fail "the size-limited trace exited with $rc"
  one_line err.txt "^clothsim: warning: bus detail stopped at [0-9.e+]+ us of simulated time \(--vcd-window takes microseconds\)"
  ! grep -q "Warning" out.txt || fail "a warning on stdout: $(cat out.txt)"
  cs2 run --scene paper --mesh 64 --iterations 1 --frames 8 --vcd-limit 0.2 --vcd lim.vcd --verbose
  full_report err.txt "^clothsim: warning: bus detail stopped" "^Warning: /clothsoc/tb/trace: bus detail stopped" \
    "^In file: .*trace\.cpp:[0-9]+$" "^In process: .* @ [0-9]"
  # A sweep point failing in its own process: one line; --verbose passed on to it.
  sweep=(sweep --variants paper --mesh 256 --iterations 1300 --clock 1000 --timing-only --no-native)
  cs2 "${sweep[@]}"
  ((rc == 1)) || fail "the failing sweep exited with $rc, expected 1"
  one_line err.txt "^clothsim: error: sweep point paper at 256x256 failed: watchdog: no interrupt"
  cs2 "${sweep[@]}" --verbose
  ((rc == 1)) || fail "the failing sweep with --verbose exited with $rc, expected 1"
  full_report err.txt "^clothsim: error: sweep point paper at 256x256 failed: watchdog" \
    "^Error: /clothsoc/host: watchdog" "^In file: .*host_cpu\.cpp:[0-9]+$" "^In process: soc\.host\.run @ [0-9]"
  pass "errors (in a process, at elaboration, in a sweep point) and warnings: one line; --verbose: SystemC's report"
  ;;
sweep_report)
  # The latency sweep: one row per variant and point, the phases and the native
  # timings beside it, the same numbers in the JSON.
  expect_ok sweep --variants paper,paper-fixed --mesh 32:64 --extra 32@96 --report sweep.csv
  [[ $(head -n 1 sweep.csv) == "variant,mesh,iterations,kernel_cycles,kernel_ms,published_ms,frame_cycles,frame_ms,fits,bram18k,uram,dsp,wall_s,ref_max_distance_m,ref_rms_distance_m,non_finite_frame,non_finite_vertex" ]] ||
    fail "sweep.csv header: $(head -n 1 sweep.csv)"
  (($(wc -l <sweep.csv) == 7)) || fail "sweep.csv has $(($(wc -l <sweep.csv) - 1)) rows, expected 6"
  grep -q "^paper,32,1,49833,0.49833,0.499," sweep.csv || fail "paper at 32x32: $(grep '^paper,32' sweep.csv)"
  grep -q "^paper,32,96,4198008,41.98008,42.004," sweep.csv || fail "paper at 32x32 x 96: $(grep '^paper,32,96' sweep.csv)"
  [[ $(head -n 1 sweep-phases.csv) == "variant,mesh,iterations,phase,cycles" ]] || fail "sweep-phases.csv header"
  for ph in copy_in,1026 update,1042 validate,45715 copy_out,2050; do
    grep -q "^paper,32,1,$ph\$" sweep-phases.csv || fail "no phase row paper,32,1,$ph"
  done
  [[ $(head -n 1 sweep-native.csv) == "kernel,mesh,iterations,threads,ms_per_frame,frames" ]] || fail "sweep-native.csv header"
  grep -q "^reference,64,1,1," sweep-native.csv || fail "no native timing of the reference at 64x64"
  /usr/bin/python3 "$here/report_check.py" sweep sweep.csv || fail "the sweep's CSV and JSON disagree"
  # The clock is a parameter: the same cycles, half the time at 5 ns.
  expect_ok sweep --variants paper --mesh 32 --clock 5 --no-native --report clock.csv
  grep -q "^paper,32,1,49833,0.249165,," clock.csv || fail "paper at 32x32 and 5 ns: $(grep '^paper' clock.csv)"
  (($(wc -l <clock-native.csv) == 1)) || fail "--no-native still timed the kernel"
  cs sweep --mesh 32 --report /nonexistent-dir/sweep.csv
  ((rc == 1)) || fail "an unwritable report exited with $rc, expected 1"
  grep -q "/nonexistent-dir/sweep.csv" <<<"$out" || fail "the refusal does not name the path: $out"
  cs sweep --mesh 32 --plot p.png
  ((rc == 1)) && grep -q "give --report or --out" <<<"$out" || fail "--plot without a report: rc $rc: $out"
  for bad in "--variants warp" "--mesh 64:32" "--extra 32" "--extra 32@x" "--extra 32:64@2" "--vcd-level cycle" \
    "--vcd-level gate" "--trace-mesh 1"; do
    # shellcheck disable=SC2086
    cs sweep $bad
    ((rc == 2)) || fail "sweep $bad exited with $rc, expected 2"
    grep -q "see 'clothsim sweep --help'" <<<"$out" || fail "sweep $bad: no pointer to the help"
  done
  cs sweep --variants warp
  grep -q "unknown variant 'warp'" <<<"$out" || fail "no clear message for an unknown variant: $out"
  expect_ok --list-variants
  grep -q "^paper-fixed" <<<"$out" || fail "--list-variants does not list paper-fixed"
  pass "sweep rows, phases and native timings, CSV = JSON; bad report path, variant, range and points refused"
  ;;
default_job)
  # clothsim with no arguments: the paper's sweep into out/ and traces/.
  expect_ok
  out0=$out
  for f in out/sweep.csv out/sweep-phases.csv out/sweep-native.csv out/sweep.json out/latency.png; do
    [[ -s $f ]] || fail "the default run did not write $f"
  done
  [[ $(head -c 8 out/latency.png | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "out/latency.png is not a PNG"
  /usr/bin/python3 "$here/report_check.py" sweep out/sweep.csv || fail "the default run's CSV and JSON disagree"
  expect_ok --list-variants
  # Every variant of the default sweep (a design the registry keeps out of it says so).
  for v in $(grep -v '(not in the default sweep)$' <<<"$out" | awk '{print $1}'); do
    n=${v//:/-}
    [[ -s traces/$n-32x32.vcd && -s traces/$n-32x32.gtkw ]] || fail "no trace of $v at 32x32 in traces/"
    grep -q "^$v,1024,1," out/sweep.csv || fail "no $v at 1024x1024 in the report"
    grep -q "^$v,32,96," out/sweep.csv || fail "no $v at 32x32 x 96 in the report"
    # Bus level at 32x32, the phase level at every other point, all in the index.
    grep -q "^$n-32x32.vcd,$v,32,1,bus," traces/index.csv || fail "$v at 32x32 is not in the index at the bus level"
    for m in 64 128 256 512 1024; do
      grep -q "^$n-${m}x$m.vcd,$v,$m,1,phase," traces/index.csv || fail "no phase-level trace of $v at ${m}x$m"
      ! grep -Eq 'scope module (axi|ddr|bram)' "traces/$n-${m}x$m.vcd" || fail "$v at ${m}x$m: bus signals in a phase trace"
    done
    grep -q "^$n-32x32-96it.vcd,$v,32,96,phase," traces/index.csv || fail "no phase-level trace of $v at 32x32 x 96"
  done
  # The index's cycles are the report's; its sizes the files'.
  /usr/bin/python3 - <<'PY' || fail "traces/index.csv disagrees with the report or the files"
import csv, os
report = {(r["variant"], r["mesh"], r["iterations"]): r for r in csv.DictReader(open("out/sweep.csv"))}
for r in csv.DictReader(open("traces/index.csv")):
    assert report[(r["variant"], r["mesh"], r["iterations"])]["kernel_cycles"] == r["kernel_cycles"], r
    assert os.path.getsize("traces/" + r["file"]) == int(r["bytes"]), r
PY
  grep -qE "^traces: 35 \(5 at the bus level, 30 at the phase level\), [0-9.]+ MB in all \(budget 1000 MB\)" <<<"$out0" ||
    fail "the default run does not sum up its traces: $out0"
  ! grep -q '^paper-banked' out/sweep.csv || fail "the default sweep ran paper-banked, which its registry row keeps out"
  ! compgen -G "out/*.tmp.*" >/dev/null && ! compgen -G "traces/*.tmp.*" >/dev/null || fail "temporary files left"
  # Then drape-64x1 on every design that carries it, the CPU kernel of its order beside it, and its error.
  for f in out/drape-64x1/sweep.csv out/drape-64x1/sweep.json out/drape-64x1/latency.png; do
    [[ -s $f ]] || fail "the default run did not write $f"
  done
  for v in pipelined multi-pe:4; do
    grep -q "^$v,1024,1," out/drape-64x1/sweep.csv || fail "no $v at 1024x1024 in the drape-64x1 report"
  done
  (($(wc -l <out/drape-64x1/sweep.csv) == 13)) || fail "the drape-64x1 report has $(($(wc -l <out/drape-64x1/sweep.csv) - 1)) rows, expected 12"
  grep -q "^colored-gs,1024,1,1," out/drape-64x1/sweep-native.csv || fail "no CPU timing of colored-gs at 1024x1024"
  /usr/bin/python3 "$here/report_check.py" sweep out/drape-64x1/sweep.csv || fail "the drape-64x1 CSV and JSON disagree"
  grep -qE "^its error, natively at 64x64 over 300 frames .*stretch mean 0\.0976%, time-averaged max 3\.0275%" <<<"$out0" ||
    fail "the default run does not give drape-64x1's error: $out0"
  pass "the default run wrote the reports, the plot, a bus-level trace per variant at 32x32, a phase-level one of every other point, and their index; then drape-64x1 on every design that carries it with its error"
  ;;
sweep_scene)
  # Any scene through the sweep: a textbook one on every design that carries its
  # datapath, the points' physics the native kernel's of its order (distance 0),
  # the CPU timed on the same kernel; no published figures beside it.
  expect_ok sweep --scene drape --mesh 16,32 --report d.csv
  for v in pipelined multi-pe:4; do
    for m in 16 32; do
      grep -q "^$v,$m,4,[0-9]*,[0-9.e+-]*,," d.csv || fail "no $v at ${m}x$m x 4 without a published figure: $(cat d.csv)"
    done
  done
  (($(wc -l <d.csv) == 5)) || fail "d.csv has $(($(wc -l <d.csv) - 1)) rows, expected 4"
  awk -F, 'NR > 1 && $14 != 0 { bad = 1 } END { exit bad }' d.csv || fail "a design's frame differs from the native kernel's: $(cat d.csv)"
  grep -q "^colored-gs,32,4,1," d-native.csv || fail "the CPU is not timed on the colored-gs kernel: $(cat d-native.csv)"
  /usr/bin/python3 - <<'PY' || fail "the JSON does not name the scene or lists published figures"
import json
j = json.load(open("d.json"))
assert j["scene"] == "drape" and j["substeps"] == 8 and j["published"] == [], (j["scene"], j["substeps"], j["published"])
PY
  /usr/bin/python3 "$here/report_check.py" sweep d.csv || fail "the drape sweep's CSV and JSON disagree"
  # --iterations sets each step's.
  expect_ok sweep --scene freefall --variants streaming:4 --mesh 16 --iterations 2 --no-native --report j.csv
  grep -q "^streaming:4,16,2," j.csv || fail "--iterations 2 is not the points' iterations: $(cat j.csv)"
  cs sweep --scene drape --variants streaming:4 --mesh 16 --no-native
  ((rc == 2)) || fail "streaming:4 on drape (coloured Gauss-Seidel) exited with $rc, expected 2"
  grep -q "variants that can: pipelined, multi-pe:4" <<<"$out" || fail "the refusal does not offer the variants that can: $out"
  cs sweep --scene freefall --variants paper,streaming:4 --mesh 16 --no-native
  ((rc == 2)) && grep -q "variant paper cannot run it" <<<"$out" || fail "paper on freefall (Jacobi): rc $rc: $out"
  expect_ok sweep --scene freefall --mesh 16 --no-native --report f.csv
  grep -q "^streaming:4,16,8," f.csv || fail "freefall does not run on streaming:4: $(cat f.csv)"
  cs sweep --scene drap --mesh 16
  ((rc == 2)) && grep -q "did you mean 'drape'" <<<"$out" || fail "a misspelt scene: rc $rc: $out"
  pass "sweep --scene: the designs that carry it, distance 0 to the native kernel, the CPU on that kernel, refusals naming the variants that can"
  ;;
run_report)
  # Per-frame reports of SoC and native runs: CSV = JSON; refused before simulating when unwritable.
  expect_ok run --scene paper --iterations 2 --frames 3 --report soc.csv
  (($(wc -l <soc.csv) == 4)) || fail "soc.csv has $(($(wc -l <soc.csv) - 1)) frames, expected 3"
  cycles=$(sed -n 's/^kernel latency (ap_start to ap_done): \([0-9]*\) cycles.*/\1/p' <<<"$out")
  [[ $(awk -F, 'NR > 1 {print $2}' soc.csv | sort -u) == "$cycles" ]] || fail "the frames' kernel cycles are not $cycles"
  grep -q "^3,copy_out,2050," soc-phases.csv || fail "no copy_out phase of frame 3: $(tail -3 soc-phases.csv)"
  /usr/bin/python3 "$here/report_check.py" run soc.csv || fail "the SoC run's CSV and JSON disagree"
  expect_ok run --native --scene drape --frames 4 --report native.csv
  (($(wc -l <native.csv) == 5)) || fail "native.csv has $(($(wc -l <native.csv) - 1)) frames, expected 4"
  /usr/bin/python3 "$here/report_check.py" run native.csv || fail "the native run's CSV and JSON disagree"
  # Every column says its unit (report_check.py, tb/report.hpp): a column or a
  # JSON number without one is refused.
  [[ $(head -n 1 native.csv) == frame,kernel_cycles,kernel_ms,host_seen_ms,frame_ms,wall_ms,edge_mean_frac,edge_p99_frac,edge_max_frac,bend_mean_frac,bend_p99_frac,bend_max_frac,diagonal_mean_frac,diagonal_p99_frac,diagonal_max_frac,penetration_m,kinetic_j_per_kg,potential_j_per_kg,energy_j_per_kg,non_finite,saved_early_exit_cycles,saved_collision_cycles,saved_sleep_cycles ]] ||
    fail "native.csv header: $(head -n 1 native.csv)"
  [[ $(head -n 1 native-phases.csv) == frame,phase,cycles,ms ]] || fail "native-phases.csv header"
  mkdir -p unitless
  sed '1s/,penetration_m,/,penetration,/' native.csv >unitless/a.csv
  cp native-phases.csv unitless/a-phases.csv
  cp native.json unitless/a.json
  ! err=$(/usr/bin/python3 "$here/report_check.py" run unitless/a.csv 2>&1) && grep -q "columns without a unit: penetration " <<<"$err" ||
    fail "a column without a unit passed: $err"
  sed 's/"penetration_m"/"penetration"/' native.json >unitless/a.json
  sed '1s/,penetration_m,/,penetration,/' native.csv >unitless/a.csv
  ! err=$(/usr/bin/python3 "$here/report_check.py" run unitless/a.csv 2>&1) && grep -q "numbers without a unit: frames\[0\].penetration" <<<"$err" ||
    fail "a JSON number without a unit passed: $err"
  # The metrics of the SoC run's last frame are the native reference's.
  expect_ok run --native --scene paper --iterations 2 --frames 3 --report ref.csv
  [[ $(tail -1 soc.csv | cut -d, -f7-) == $(tail -1 ref.csv | cut -d, -f7-) ]] ||
    fail "the SoC run's metrics differ from the native run's: $(tail -1 soc.csv) / $(tail -1 ref.csv)"
  expect_ok run --scene paper --iterations 1 --frames 2 --out res
  [[ -s res/run.csv && -s res/run-phases.csv && -s res/run.json ]] || fail "--out res did not write res/run.*"
  cs run --scene paper --frames 2 --report /nonexistent-dir/r.csv
  ((rc == 1)) || fail "an unwritable report exited with $rc, expected 1"
  grep -q "/nonexistent-dir/r.csv" <<<"$out" || fail "the refusal does not name the path: $out"
  ! grep -q "kernel latency" <<<"$out" || fail "simulated before refusing the report"
  pass "per-frame reports of SoC and native runs agree between CSV and JSON; the SoC's metrics are the reference's"
  ;;
progress)
  # A status line on a terminal only.
  command -v script >/dev/null || fail "script(1) is needed to fake a terminal"
  script -qec "$clothsim sweep --variants paper --mesh 32:128 --no-native" tty.log >/dev/null
  grep -q $'\r''sweep \[' tty.log || fail "no status line on a terminal: $(head -c 300 tty.log)"
  expect_ok sweep --variants paper --mesh 32:128 --no-native
  ! grep -q $'\r' <<<"$out" || fail "a status line was printed without a terminal"
  script -qec "$clothsim sweep --variants paper --mesh 32:128 --no-native --quiet" quiet.log >/dev/null
  ! grep -q $'\r''sweep \[\|^paper ' quiet.log || fail "--quiet printed: $(head -c 300 quiet.log)"
  # A run's status line says how long is left (at the rate so far).
  script -qec "$clothsim run --native --scene paper --mesh 256 --frames 40" run.log >/dev/null
  grep -aqE $'\r''running paper 256x256 \[[#.]+\] [0-9]+/40 frames [0-9.]+ s, about [0-9.]+ s left' run.log ||
    fail "no time left on the status line: $(tr '\r' '\n' <run.log | head -c 600)"
  pass "status line with the time left on a terminal, none in a pipe or with --quiet"
  ;;
sigint_report)
  # Ctrl-C in the middle of a sweep: no report, no trace, no temporary file.
  # The traces of an earlier sweep stay as they were (the new set replaces them
  # whole or not at all), and the sweep says so, once (not once per point).
  mkdir -p rep tr
  echo "an earlier trace" >tr/paper_32.vcd
  timeout 300 "$clothsim" sweep --mesh 32:1024 --report rep/s.csv --traces tr >/dev/null 2>err.txt &
  pid=$!
  sleep 3
  kill -INT "$pid"
  wait "$pid"
  st=$?
  ((st == 130)) || fail "the interrupted sweep exited with $st, expected 130"
  sleep 1 # the point being simulated ends with the sweep
  [[ -z $(ls rep) ]] || fail "an interrupted sweep left: $(ls rep)"
  ! compgen -G "tr/*.tmp.*" >/dev/null || fail "an interrupted sweep left temporaries: $(ls tr)"
  [[ $(ls tr) == paper_32.vcd && $(cat tr/paper_32.vcd) == "an earlier trace" ]] || fail "the earlier traces changed: $(ls tr)"
  [[ $(grep -c "clothsim: interrupted: nothing was written; every file it would have replaced is as it was" err.txt) == 1 ]] ||
    fail "the interrupted sweep does not say (once) that nothing was written: $(cat err.txt)"
  pass "no report or temporary after Ctrl-C, the earlier traces kept, and said so once"
  ;;
vcd_trace)
  # For every variant at 32x32 (bus level, the default): the trace's
  # ap_start-to-ap_done interval is the reported kernel latency, its DDR
  # counters end at the reported totals, the AXI channels show bursts, buffers
  # show busy ports, the GTKWave save file beside it names only signals it has;
  # GTKWave's vcd2fst converts it and the round trip keeps the latency.
  expect_ok --list-variants
  variants=$(awk '{print $1}' <<<"$out")
  [[ -n $variants ]] || fail "no variants listed"
  for v in $variants; do
    expect_ok run --scene paper --iterations 1 --frames 2 --variant "$v" --vcd "$v.vcd"
    grep -qF "trace: $v.vcd, with its GTKWave save file $v.gtkw (open it with: gtkwave $v.gtkw)" <<<"$out" ||
      fail "$v: the run does not say where its trace went: $out"
    cycles=$(sed -n 's/^kernel latency (ap_start to ap_done): \([0-9]*\) cycles.*/\1/p' <<<"$out")
    read -r rd wr < <(sed -n 's/.*DDR read \([0-9]*\) bytes, written \([0-9]*\) bytes$/\1 \2/p' <<<"$out")
    [[ -n $cycles && -n $rd && -n $wr ]] || fail "$v: no kernel latency or DDR totals in the output: $out"
    [[ -s $v.vcd && -s $v.gtkw && -s $v.phases.txt ]] || fail "$v: no trace, GTKWave save file or phase filter written"
    /usr/bin/python3 "$here/vcd_check.py" "$v.vcd" "$cycles" --ddr-read "$rd" --ddr-written "$wr" --bram \
      --gtkw "$v.gtkw" || fail "$v: the trace disagrees"
    vcd2fst "$v.vcd" "$v.fst" >/dev/null || fail "$v: vcd2fst could not convert the trace"
    fst2vcd "$v.fst" >"$v.rt.vcd" 2>/dev/null || fail "$v: fst2vcd could not read the FST back"
    /usr/bin/python3 "$here/vcd_check.py" "$v.rt.vcd" "$cycles" >/dev/null || fail "$v: the FST round trip disagrees"
    [[ $v == paper ]] && paper_cycles=$cycles
  done
  # The save file in traces/ fits a paper trace.
  /usr/bin/python3 "$here/vcd_check.py" paper.vcd "$paper_cycles" --gtkw "$scripts/../traces/clothsoc.gtkw" >/dev/null ||
    fail "traces/clothsoc.gtkw names signals a paper trace does not have"
  cs run --native --scene paper --frames 1 --vcd native.vcd
  ((rc == 2)) || fail "--vcd with --native exited with $rc, expected 2"
  # Every other SoC option is refused with --native too, not ignored, and nothing is written.
  for o in "--variant pipelined" "--op fdiv=12" "--clock 5" --cycle-accurate --at --poll --no-dmi "--quantum 100" \
    "--max-mesh 64" "--vcd-level bus" "--vcd-window 0:1" "--vcd-limit 1"; do
    # shellcheck disable=SC2086
    cs run --native --scene paper --frames 1 --dump never.csv $o
    ((rc == 2)) || fail "$o with --native exited with $rc, expected 2"
    grep -q -- "${o%% *} is an option of the SoC model: it does not go with --native" <<<"$out" ||
      fail "$o with --native: $out"
    [[ ! -e never.csv ]] || fail "$o with --native wrote a dump"
  done
  cs run --scene paper --frames 1 --vcd /nonexistent-dir/t.vcd
  ((rc == 1)) || fail "an unwritable trace exited with $rc, expected 1"
  grep -q "/nonexistent-dir/t.vcd" <<<"$out" || fail "the refusal does not name the trace path: $out"
  pass "for $(tr '\n' ' ' <<<"$variants"): ap_start to ap_done = the kernel latency, DDR totals, bursts, ports, save file, FST"
  ;;
vcd_levels)
  # phase: no bus signals; cycle: needs --cycle-accurate and gives the same
  # latency; the size limit stops the bus detail with a warning; the window
  # keeps the bus detail inside it; bad values exit 2; Ctrl-C leaves no trace.
  expect_ok run --scene paper --iterations 1 --frames 1 --vcd-level phase --vcd phase.vcd
  cycles=$(sed -n 's/^kernel latency (ap_start to ap_done): \([0-9]*\) cycles.*/\1/p' <<<"$out")
  /usr/bin/python3 "$here/vcd_check.py" phase.vcd "$cycles" >/dev/null || fail "phase-level trace disagrees"
  ! grep -Eq 'scope module (axi|ddr|bram)' phase.vcd || fail "a phase-level trace has bus signals"
  cs run --scene paper --iterations 1 --frames 1 --vcd-level cycle --vcd c.vcd
  ((rc == 2)) || fail "--vcd-level cycle without --cycle-accurate exited with $rc, expected 2"
  grep -q "add --cycle-accurate" <<<"$out" || fail "no clear message for --vcd-level cycle alone: $out"
  expect_ok run --scene paper --mesh 16 --iterations 1 --frames 1 --variant pipelined --cycle-accurate \
    --vcd-level cycle --vcd cyc.vcd
  c2=$(sed -n 's/^kernel latency (ap_start to ap_done): \([0-9]*\) cycles.*/\1/p' <<<"$out")
  /usr/bin/python3 "$here/vcd_check.py" cyc.vcd "$c2" --bram >/dev/null || fail "cycle-level trace disagrees"
  for bad in "--vcd-level gate" "--vcd-window 9:3" "--vcd-window 1" "--vcd-limit -1"; do
    # shellcheck disable=SC2086
    cs run --scene paper --frames 1 --vcd bad.vcd $bad
    ((rc == 2)) || fail "$bad exited with $rc, expected 2"
    grep -q "see 'clothsim run --help'" <<<"$out" || fail "$bad: no pointer to the help"
  done
  [[ ! -e bad.vcd ]] || fail "a refused run left a trace"
  expect_ok run --scene paper --mesh 64 --iterations 1 --frames 8 --vcd-limit 0.2 --vcd lim.vcd
  grep -q "bus detail stopped" <<<"$out" || fail "no warning when the size limit stopped the bus detail: $out"
  grep -q "size limit of 0.2 MB" <<<"$out" || fail "the warning does not say the 0.2 MB limit: $out"
  grep -q "bus detail stopped" lim.vcd || fail "no comment in the trace where the bus detail stopped"
  size=$(stat -c %s lim.vcd)
  ((size < 400000)) || fail "the limited trace is $size bytes"
  expect_ok run --scene paper --iterations 1 --frames 2 --vcd-window 600:700 --vcd win.vcd
  /usr/bin/python3 - win.vcd <<'PY' || fail "bus activity outside the --vcd-window"
import re, sys
text = open(sys.argv[1]).read()
ident = re.search(r"\$var\s+\w+\s+\d+\s+(\S+)\s+bursts", text).group(1)
now, times = 0, []
for tok in text.split("$enddefinitions", 1)[1].split("\n"):
    if tok.startswith("#"):
        now = int(tok[1:])
    elif tok.endswith(" " + ident) and tok.startswith("b") and now > 0:
        times.append(now)
# 10 ns units: the window is 60000..70000
assert times and all(60000 <= t <= 70000 for t in times), times[:5]
PY
  # Ctrl-C in the middle of a long traced run: no trace, no save file, no temporary.
  long_traced_run int.vcd timeout 300
  kill -INT "$pid"
  wait "$pid"
  st=$?
  ((st == 130)) || fail "the interrupted run exited with $st, expected 130"
  leftovers=$(ls int.* 2>/dev/null)
  [[ -z $leftovers ]] || fail "an interrupted run left: $leftovers"
  pass "phase and cycle levels, size limit, window, bad values, no trace after Ctrl-C"
  ;;
skip_latency)
  # Collision culling through the SoC: the dump is the unculled run's bit for
  # bit; a culled frame's kernel latency drops by its collision loops and pays
  # for its test loops; after contact only the test is paid. No collider: no
  # collision loop at all.
  /usr/bin/python3 - "$scripts/../scenes/paper.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.update(name="paper-culled", cull_collision=True, iterations=2)
json.dump(s, open("culled.json", "w"))
s.update(name="paper-plain", cull_collision=False)
json.dump(s, open("plain.json", "w"))
s.update(name="paper-free")
del s["sphere"]
json.dump(s, open("free.json", "w"))
PY
  expect_ok run --scene ./culled.json --frames 70 --report c.csv --dump c-dump.csv --dump-frames 30,60,70
  expect_ok run --scene ./plain.json --frames 70 --report p.csv --dump p-dump.csv --dump-frames 30,60,70
  cmp -s c-dump.csv p-dump.csv || fail "culling changed the result"
  /usr/bin/python3 - c.csv c-phases.csv p.csv p-phases.csv <<'PY' || fail "culled latencies are not the plain ones minus the skipped loops"
import csv, sys
rows = lambda f: list(csv.DictReader(open(f)))
c, cph, p, pph = (rows(f) for f in sys.argv[1:])
def phase(ph, frame, name):
    return sum(int(r["cycles"]) for r in ph if int(r["frame"]) == frame and r["phase"] == name)
culled = contact = 0
for fc, fp in zip(c, p):
    f = int(fc["frame"])
    collision_plain = phase(pph, f, "validate.collision")
    collision_culled = phase(cph, f, "validate.collision")
    bounds = phase(cph, f, "validate.bounds")
    assert bounds > 0, f
    expect = int(fp["kernel_cycles"]) - collision_plain + collision_culled + bounds
    assert int(fc["kernel_cycles"]) == expect, (f, fc["kernel_cycles"], expect)
    assert int(fc["saved_collision_cycles"]) == int(fp["kernel_cycles"]) - int(fc["kernel_cycles"]), f
    culled += collision_culled == 0
    contact += collision_culled == collision_plain
assert culled > 40 and contact > 5, (culled, contact)
print(f"skip_latency: {culled} frames culled, {contact} in contact, latencies as the loops say")
PY
  expect_ok run --scene ./free.json --frames 3 --report f.csv
  ! grep -q "validate.collision" f-phases.csv || fail "a scene without a collider still runs the collision loop"
  grep -q "collision" <<<"$out" || fail "no saving reported for the missing collider: $out"
  pass "culling and no collider: identical results, latency minus the skipped loops"
  ;;
sleep_latency)
  # Sleeping through the SoC (the paper's design built with its sleeping
  # hardware): the result is the native kernel's bit for bit; each frame's
  # kernel latency is the plain design's minus the update trips the sleeping
  # vertices skipped, plus what the classifying copy-in loop (+9) and the
  # awake list's read (+2) add; the saved cycles add up to the integrations
  # the native run skipped. Data-dependent: no --timing-only; the streaming
  # design has no sleeping hardware.
  /usr/bin/python3 - "$scripts/../scenes/paper.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.update(name="paper-sleep", sleep_speed=0.1)
json.dump(s, open("sleep.json", "w"))
PY
  expect_ok run --scene ./sleep.json --frames 100 --report s.csv --dump s-dump.csv --dump-frames 100
  expect_ok run --native --scene ./sleep.json --frames 100 --dump n-dump.csv --dump-frames 100
  cmp -s s-dump.csv n-dump.csv || fail "the SoC's sleeping frames differ from the native kernel's"
  slept=$(sed -n 's/^sleeping: \([0-9]*\) of .*/\1/p' <<<"$out")
  [[ -n $slept ]] || fail "the native run printed no sleeping count: $out"
  expect_ok run --scene paper --frames 1 --report p.csv
  /usr/bin/python3 - s.csv p.csv "$slept" <<'PY' || fail "sleeping latencies are not the plain ones minus the skipped trips"
import csv, sys
rows = lambda f: list(csv.DictReader(open(f)))
s, p, slept = rows(sys.argv[1]), rows(sys.argv[2]), int(sys.argv[3])
plain = int(p[0]["kernel_cycles"])
total = 0
for r in s:
    saved = int(r["saved_sleep_cycles"])
    assert int(r["kernel_cycles"]) == plain - saved, (r["frame"], r["kernel_cycles"], plain, saved)
    total += saved + 9 + 2
assert total == slept, (total, slept)
assert slept > 1000, slept
print(f"sleep_latency: {slept} integrations skipped, the same cycles saved less 11 a frame")
PY
  /usr/bin/python3 "$here/report_check.py" run s.csv || fail "the sleeping report's CSV and JSON disagree"
  # The cycle-stepped and approximately timed models give the same cycles frame
  # by frame (16x16, 16 iterations: about 5 % of the integrations sleep).
  /usr/bin/python3 - <<'PY'
import json
s = json.load(open("sleep.json"))
s.update(n=16, iterations=16)
json.dump(s, open("sleep16.json", "w"))
PY
  for v in paper multi-pe:4; do
    expect_ok run --scene ./sleep16.json --frames 120 --variant "$v" --report f.csv
    expect_ok run --scene ./sleep16.json --frames 120 --variant "$v" --report c.csv --cycle-accurate
    expect_ok run --scene ./sleep16.json --frames 120 --variant "$v" --report a.csv --at
    [[ $(cut -d, -f1,2 f.csv) == $(cut -d, -f1,2 c.csv) && $(cut -d, -f1,2 f.csv) == $(cut -d, -f1,2 a.csv) ]] ||
      fail "$v: sleeping frames' cycles differ between closed form, cycle-stepped and AT"
    # multi-pe waits for its fullest strip, where little sleeps: only the paper's must save.
    [[ $v != paper ]] || awk -F, 'NR > 1 && $NF > 0 { n++ } END { exit !(n > 10) }' f.csv ||
      fail "$v: too few frames saved cycles by sleeping"
  done
  cs run --scene ./sleep.json --frames 1 --timing-only
  ((rc == 2)) && grep -q "sleep" <<<"$out" || fail "timing-only accepted a sleeping scene: $rc $out"
  cs run --scene ./sleep.json --frames 1 --variant streaming:4
  ((rc == 2)) && grep -q "error: variant streaming:4 has no sleeping hardware: its update is a stage of the streamed pass" <<<"$out" ||
    fail "streaming accepted a sleeping scene (or refused it only at elaboration): $rc $out"
  [[ $(wc -l <<<"$out") == 1 ]] || fail "streaming with a sleeping scene: not one line: $out"
  pass "sleeping: the native result, latency minus the skipped update trips ($slept)"
  ;;
timing_only)
  # --timing-only gives the same cycles as a full run for every variant, and
  # refuses what it cannot time.
  expect_ok --list-variants
  for v in $(awk '{print $1}' <<<"$out"); do
    expect_ok run --scene paper --iterations 2 --frames 2 --variant "$v" --report full.csv
    expect_ok run --scene paper --iterations 2 --frames 2 --variant "$v" --timing-only --report t.csv
    grep -q "timing only" <<<"$out" || fail "$v: the timing-only run does not say so"
    [[ $(cut -d, -f1-5 full.csv) == $(cut -d, -f1-5 t.csv) ]] || fail "$v: timing-only cycles differ: $(cat full.csv t.csv)"
    cmp -s full-phases.csv t-phases.csv || fail "$v: timing-only phases differ"
  done
  /usr/bin/python3 "$here/report_check.py" run t.csv || fail "the timing-only report's CSV and JSON disagree"
  expect_ok sweep --variants paper,streaming:4 --mesh 32:64 --no-native --report s1.csv
  expect_ok sweep --variants paper,streaming:4 --mesh 32:64 --no-native --timing-only --report s2.csv
  [[ $(cut -d, -f1-12 s1.csv) == $(cut -d, -f1-12 s2.csv) ]] || fail "the timing-only sweep's cycles differ"
  /usr/bin/python3 "$here/report_check.py" sweep s2.csv || fail "the timing-only sweep's CSV and JSON disagree"
  /usr/bin/python3 - "$scripts/../scenes/paper.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.update(name="paper-early", tolerance=1e-5)
json.dump(s, open("early.json", "w"))
PY
  cs run --scene ./early.json --frames 1 --timing-only
  ((rc == 2)) && grep -q "depends on the data" <<<"$out" || fail "timing-only accepted a data-dependent scene: $rc $out"
  for bad in "--native" "--dump d.csv"; do
    # shellcheck disable=SC2086
    cs run --scene paper --frames 1 --timing-only $bad
    ((rc == 2)) || fail "--timing-only $bad exited with $rc, expected 2"
  done
  pass "timing-only cycles = full cycles for every variant; data-dependent scenes refused"
  ;;
trains_identical)
  # Burst trains and replayed DDR epochs (the default) against --no-trains
  # (every burst a transaction of its own): for every variant, the same report
  # but for the wall time, the same dump, the same trace.
  expect_ok --list-variants
  for v in $(awk '{print $1}' <<<"$out"); do
    for extra in "" "--no-dmi" "--cycle-accurate"; do
      # shellcheck disable=SC2086
      expect_ok run --scene paper --mesh 24 --iterations 8 --frames 3 --variant "$v" $extra --report on.csv --dump on-dump.csv --dump-frames 1,3
      # shellcheck disable=SC2086
      expect_ok run --scene paper --mesh 24 --iterations 8 --frames 3 --variant "$v" $extra --no-trains --report off.csv --dump off-dump.csv --dump-frames 1,3
      [[ $(cut -d, -f1-5,7- on.csv) == $(cut -d, -f1-5,7- off.csv) ]] || fail "$v $extra: --no-trains changes the report: $(cat on.csv off.csv)"
      cmp -s on-phases.csv off-phases.csv || fail "$v $extra: --no-trains changes the phases"
      cmp -s on-dump.csv off-dump.csv || fail "$v $extra: --no-trains changes the dump"
    done
    expect_ok run --scene paper --mesh 16 --iterations 8 --frames 2 --variant "$v" --vcd on.vcd
    expect_ok run --scene paper --mesh 16 --iterations 8 --frames 2 --variant "$v" --vcd off.vcd --no-trains
    cmp -s <(sed '/^\$date/,/^\$end/d' on.vcd) <(sed '/^\$date/,/^\$end/d' off.vcd) || fail "$v: --no-trains changes the trace"
  done
  cs run --native --no-trains --frames 1
  ((rc == 2)) || fail "--native --no-trains exited with $rc, expected 2"
  pass "burst trains and replayed epochs give the burst-by-burst reports, dumps and traces for every variant"
  ;;
non_finite_report)
  # The paper's algorithm with one iteration per frame lets the cloth fall
  # through the sphere's centre, where the projection divides by ~0: both the
  # native and the SoC run name the frame and vertex where NaN first appears.
  expect_ok run --native --scene paper --iterations 1 --frames 210 --keep-going
  grep -q "non-finite values first appeared in frame 201 at vertex 267" <<<"$out" || fail "native: $out"
  expect_ok run --scene paper --iterations 1 --frames 210 --report r.csv --keep-going
  grep -q "non-finite values first appeared in frame 201 at vertex 267" <<<"$out" || fail "SoC: $out"
  [[ $(awk -F, 'NR > 1 && $20 > 0 {print $1; exit}' r.csv) == 201 ]] || fail "the report's first non-finite frame is not 201"
  /usr/bin/python3 "$here/report_check.py" run r.csv || fail "NaN metrics: CSV and JSON disagree"
  pass "NaN reported with its frame and vertex, native and SoC alike"
  ;;
drape_targets)
  # The fast-and-accurate targets: 64x64 drape, 64 substeps of 1 iteration:
  # mean stretch <= 0.3 %, time-averaged max stretch <= 4 %, as clothsim reports them.
  expect_ok run --native --scene drape-64x1
  line=$(grep "^over the run" <<<"$out")
  [[ -n $line ]] || fail "no run aggregates printed: $out"
  read -r mean tmax < <(sed -n 's/.*stretch mean \([0-9.]*\)% .*time-averaged max \([0-9.]*\)%.*/\1 \2/p' <<<"$line")
  awk -v m="$mean" -v t="$tmax" 'BEGIN { exit !(m <= 0.3 && t <= 4.0 && m > 0) }' ||
    fail "drape-64x1: mean $mean %, time-averaged max $tmax % (targets 0.3 %, 4 %)"
  grep -q "non-finite vertices 0" <<<"$out" || fail "drape-64x1 went non-finite"
  # Through the SoC, on every design that carries it: the same figures, and
  # its latency and fit.
  for v in pipelined multi-pe:4; do
    expect_ok run --scene drape-64x1 --variant "$v"
    soc=$(grep "^over the run" <<<"$out")
    [[ ${soc%%; max penetration*} == "${line%%; max penetration*}" ]] ||
      fail "drape-64x1 on $v: '$soc', natively '$line'"
    grep -q "^kernel latency (ap_start to ap_done): [0-9]* cycles" <<<"$out" || fail "drape-64x1 on $v: no latency: $out"
  done
  pass "drape 64x64, 64 x 1: mean stretch $mean %, time-averaged max $tmax %, natively and through the SoC on pipelined and multi-pe:4"
  ;;
threads_identical)
  for t in 1 2; do
    expect_ok run --native --scene paper --frames 80 --threads $t --dump t$t.csv --dump-frames 0,1,10,50,80 --report r$t.csv
    check_dump t$t.csv 32 0 1 10 50 80
  done
  # --threads 1 on a machine with a core to spare measures each frame's metrics
  # on a thread of their own beside the kernel; --threads 2 in line: the same figures.
  [[ $(cut -d, -f1-5,7- r1.csv) == $(cut -d, -f1-5,7- r2.csv) ]] || fail "the reports of --threads 1 and --threads 2 differ"
  # Frame 80 must be past the first contact with the unit sphere, or this shows little.
  closest=$(awk -F, 'NR > 1 && $1 == 80 { d = sqrt($3 * $3 + $4 * $4 + $5 * $5); if (m == "" || d < m) m = d } END { print m }' t1.csv)
  awk -v d="$closest" 'BEGIN { exit !(d < 1.01) }' || fail "no contact by frame 80: closest vertex at distance $closest from the sphere's centre"
  cmp -- t1.csv t2.csv || fail "the dumps of --threads 1 and --threads 2 differ"
  pass "--threads 1 and --threads 2 dumps identical (closest vertex at $closest from the sphere's centre)"
  ;;
default_dump_frame)
  expect_ok run --native --scene paper --frames 7 --dump final.csv
  grep -q "dump: 1 frame(s) written to final.csv" <<<"$out" || { printf '%s\n' "$out"; fail "the summary does not say 1 frame was dumped"; }
  check_dump final.csv 32 7
  expect_ok run --native --scene paper --frames 7 --dump explicit.csv --dump-frames 7 -q
  cmp -- final.csv explicit.csv || fail "--dump alone differs from --dump-frames 7"
  pass "--dump without --dump-frames dumps only the final frame (7)"
  ;;
hostile_options)
  # Every option of run and sweep, taken from their --help (so a new option cannot
  # be forgotten): empty, NaN, +-infinity, out of range and given twice, each
  # refused with status 2 and a message naming the option, in a folder left empty.
  # A valid value per option, for the "given twice" check (a new option needs one).
  declare -A valid=(
    [run --scene]=paper [run --mesh]=8 [run --iterations]=1 [run --substeps]=1 [run --frames]=1
    [run --kernel]=reference [run --threads]=1 [run --dump]=out.csv [run --dump-frames]=1 [run --report]=r.csv
    [run --out]=outdir [run --quantum]=1000 [run --max-mesh]=32 [run --variant]=paper [run --op]=fdiv=12
    [run --clock]=10 [run --vcd]=t.vcd [run --vcd-level]=bus [run --vcd-window]=0:1 [run --vcd-limit]=1
    [sweep --variants]=paper [sweep --mesh]=32:32 [sweep --iterations]=1 [sweep --extra]=32@96
    [sweep --report]=r.csv [sweep --out]=outdir [sweep --plot]=p.png [sweep --traces]=tdir [sweep --trace-mesh]=32 [sweep --traces-budget]=100
    [sweep --vcd-level]=bus [sweep --op]=fdiv=12 [sweep --clock]=10 [sweep --scene]=paper
  )
  # Values each list or text option refuses beyond the generic ones.
  declare -A extra=(
    [run --dump-frames]="1,1 1, nan inf -1 1,,2"
    [run --vcd-window]="nan:1 0:inf 0:-inf :5 5:1"
    [run --op]="fdiv=nan fdiv=inf fdiv=0 fdiv=1001 fdiv=1000000000000 fdiv=-5 fdiv="
    [run --kernel]="nosuch"
    [run --variant]="nosuch"
    [run --vcd-level]="nosuch"
    [sweep --variants]="paper,paper , paper, nosuch"
    [sweep --mesh]="6:12 32,32 32, nan inf 1:4 32:65536 8192"
    [sweep --extra]="32@96,32@96 32@nan nan@1 32@100001 32@ 8192@1"
    [sweep --op]="fdiv=nan fdiv=0 fdiv=1000000000000"
    [sweep --vcd-level]="nosuch cycle"
    [sweep --trace-mesh]="nan 1 32,32 alll 32:65536"
  )
  mkdir empty
  checked=0
  # refused OPTION ARGS...: status 2, an error line naming OPTION, nothing written.
  refused() {
    local opt=$1
    shift
    out=$(cd empty && timeout 60 "$clothsim" "$@" 2>&1)
    rc=$?
    ((rc == 2)) || fail "clothsim $*: exit status $rc, expected 2: $(head -n 3 <<<"$out")"
    grep -m1 "error" <<<"$out" | grep -qF -- "$opt" ||
      fail "clothsim $*: the error does not name $opt: $(grep -m1 error <<<"$out")"
    [[ -z $(ls -A empty) ]] || fail "clothsim $*: left files behind: $(ls -A empty)"
    checked=$((checked + 1))
  }
  # given_twice OPTION: the last refusal said so in one line, in clothsim's words.
  given_twice() {
    local line
    line=$(grep -m1 error <<<"$out")
    [[ $line =~ error:\ $1(\ or\ -[-a-z]+)?\ given\ twice\;\ give\ it\ once$ ]] ||
      fail "$1 given twice: '$line', expected '$1 given twice; give it once'"
  }
  for cmd in run sweep; do
    help=$("$clothsim" "$cmd" --help)
    # "  --mesh INT:INT in [2 - 46340]", "  -q,--quiet", "  --variants,--variant TEXT".
    mapfile -t lines < <(grep -E '^  +(-[a-zA-Z],)?--[a-z]' <<<"$help" | grep -v -- '--help')
    ((${#lines[@]} >= 10)) || fail "$cmd --help lists only ${#lines[@]} options"
    for line in "${lines[@]}"; do
      # The option's column ends at the first two spaces (the description follows).
      read -r names type _ <<<"$(sed -E 's/^ +//; s/  .*//' <<<"$line")"
      opt=$(grep -oE -- '--[a-z-]+' <<<"$names" | head -n 1)
      if [[ -z ${type:-} ]]; then # a flag
        refused "$opt" "$cmd" "$opt" "$opt"
        given_twice "$opt"
        continue
      fi
      key="$cmd $opt"
      [[ -n ${valid[$key]:-} ]] || fail "$key: no valid value in this test's table (a new option? add it)"
      refused "$opt" "$cmd" "$opt" ""
      # Twice with a valid value (--op repeats, but each operator once).
      refused "$opt" "$cmd" "$opt" "${valid[$key]}" "$opt" "${valid[$key]}"
      [[ $opt == --op ]] || given_twice "$opt"
      case $type in
      INT* | UINT* | FLOAT*)
        range=$(grep -oE 'in \[[^]]*\]' <<<"$line") || fail "$key: a number without a range in --help: $line"
        lo=$(sed -E 's/in \[([^ ]*) - .*/\1/' <<<"$range")
        hi=$(sed -E 's/.* - ([^]]*)\]/\1/' <<<"$range")
        for v in nan NaN inf -inf +inf infinity 1e400 abc \
          "$(awk -v h="$hi" 'BEGIN { printf "%.17g", h * 2 + 1 }')" \
          "$(awk -v l="$lo" 'BEGIN { printf "%.17g", l < 0 ? l * 2 - 1 : l - 1 }')"; do
          refused "$opt" "$cmd" "$opt" "$v"
        done
        ;;
      esac
      for v in ${extra[$key]:-}; do
        refused "$opt" "$cmd" "$opt" "$v"
      done
    done
  done
  # The top-level flags, given twice.
  for opt in --list-scenes --list-kernels --list-variants; do
    refused "$opt" "$opt" "$opt"
    given_twice "$opt"
  done
  # Three times, and under another of the option's names.
  refused --frames run --frames 1 --frames 2 --frames 3
  grep -q "error: --frames given 3 times; give it once" <<<"$out" || fail "--frames 3 times: $out"
  refused --variants sweep --variant paper --variants paper
  grep -q "error: --variants or --variant given twice; give it once" <<<"$out" || fail "--variant, --variants: $out"
  # --op repeats, each operator once.
  refused --op run --op fdiv=12 --op fdiv=13
  grep -q "error: --op: operator 'fdiv' is given twice" <<<"$out" || fail "--op fdiv twice: $out"
  pass "$checked hostile command lines over every option of run and sweep: status 2, the option named, nothing written"
  ;;
non_finite_status)
  # A scene with absurd but finite values runs to NaN: status 3 naming the first
  # frame and vertex, the dump and report written (the evidence); --keep-going: 0.
  for field in dt relaxation size; do
    printf '{"name": "absurd", "n": 8, "frames": 3, "%s": 1e23}\n' "$field" >absurd.json
    rm -f d.csv r.csv r-phases.csv r.json
    cs run --native --scene ./absurd.json --dump d.csv --report r.csv
    ((rc == 3)) || fail "native $field 1e23: exit status $rc, expected 3: $out"
    # Quiet and without a report the run computes no metrics, and still finds it.
    cs run --native --scene ./absurd.json --quiet
    ((rc == 3)) || fail "native $field 1e23 --quiet: exit status $rc, expected 3: $out"
    grep -qE "error: the state became non-finite in frame [0-9]+ at vertex [0-9]+" <<<"$out" || fail "native $field: $out"
    [[ -s d.csv && -s r.csv && -s r.json ]] || fail "native $field: the dump and report are not written"
    # On the SoC a size of 1e23 makes the diagonal rest length infinite, which the
    # accelerator's register cannot take: refused before simulating (status 2),
    # naming the key and the register, nothing written.
    if [[ $field == size ]]; then
      rm -f r.csv r-phases.csv r.json
      cs run --scene ./absurd.json --report r.csv -q
      ((rc == 2)) || fail "SoC size 1e23: exit status $rc, expected 2: $out"
      grep -q "error: scene 'absurd': 'size' 1e+23 gives a diagonal rest length of inf.*CONSTRAINT_DIA.*finite positive float32" <<<"$out" ||
        fail "SoC size 1e23: the message: $out"
      ((${#out} < 400)) && [[ $(wc -l <<<"$out") == 1 ]] || fail "SoC size 1e23: not one line: $out"
      [[ ! -e r.csv && ! -e r.json ]] || fail "SoC size 1e23: a report was written"
      printf '{"name": "absurd", "n": 8, "frames": 3, "size": 1e-30}\n' >tiny.json
      cs run --scene ./tiny.json -q
      ((rc == 2)) && grep -q "'size' 1e-30 gives a diagonal rest length of 0" <<<"$out" || fail "SoC size 1e-30: $rc $out"
    else
      cs run --scene ./absurd.json --report r.csv -q
      ((rc == 3)) || fail "SoC $field 1e23: exit status $rc, expected 3: $out"
      grep -qE "non-finite in frame [0-9]+ at vertex [0-9]+" <<<"$out" || fail "SoC $field: $out"
      [[ -s r.json ]] || fail "SoC $field: the report is not written"
    fi
    expect_ok run --native --scene ./absurd.json --keep-going
    grep -q "warning: non-finite values first appeared" <<<"$out" || fail "--keep-going: no warning: $out"
    echo "ok: $field 1e23 -> 3, --keep-going -> 0"
  done
  pass "a non-finite state exits with 3 (outputs written), 0 with --keep-going"
  ;;
sweep_non_finite)
  # The sweep's points run the scenes folder's paper scene: one with an absurd but
  # finite time step runs to NaN, which is flagged in the report (the first frame
  # and vertex) and exits with 3 after the report is written (0 with --keep-going,
  # with the warning); a size the registers cannot take is refused up front (2).
  mkdir scenes
  printf '{"name": "paper", "n": 32, "frames": 1, "sphere": {"center": [0, 0, 0], "radius": 1}, "dt": 1e23}\n' \
    >scenes/paper.json
  out=$(CLOTHSOC_SCENES_DIR=scenes timeout 60 "$clothsim" sweep --variants paper --mesh 8 --report s.csv --no-native -q 2>&1)
  rc=$?
  ((rc == 3)) || fail "a non-finite point: exit status $rc, expected 3: $out"
  grep -q "error: the state of 1 point(s) became non-finite, first paper at 8x8 x1 in frame 1 at vertex [0-9]" <<<"$out" ||
    fail "a non-finite point: the message: $out"
  [[ $(tail -n 1 s.csv) =~ ,1,[0-9]+$ ]] || fail "the CSV does not flag the point: $(tail -n 1 s.csv)"
  /usr/bin/python3 -c 'import json, sys; p = json.load(open(sys.argv[1]))["points"][0]; sys.exit(p["non_finite_frame"] != 1)' s.json ||
    fail "the JSON does not flag the point"
  /usr/bin/python3 "$here/report_check.py" sweep s.csv || fail "the flagged report's CSV and JSON differ"
  # Every line of the point's figures arrives (a "nan" distance once cut them short).
  [[ $(wc -l <s-phases.csv) -gt 4 ]] || fail "the flagged point has no phases: $(cat s-phases.csv)"
  [[ $(tail -n 1 s.csv) == *,yes,*,,,1,* ]] || fail "the flagged point's distances are not empty (NaN): $(tail -n 1 s.csv)"
  out=$(CLOTHSOC_SCENES_DIR=scenes timeout 60 "$clothsim" sweep --variants paper --mesh 8 --no-native -q --keep-going 2>&1)
  rc=$?
  ((rc == 0)) && grep -q "warning: the state of 1 point(s) became non-finite" <<<"$out" || fail "--keep-going: $rc $out"
  expect_ok sweep --variants paper --mesh 8 --report ok.csv --no-native -q
  [[ $(tail -n 1 ok.csv) == *,, ]] || fail "a finite point is flagged: $(tail -n 1 ok.csv)"
  printf '{"name": "paper", "n": 32, "frames": 1, "sphere": {"center": [0, 0, 0], "radius": 1}, "size": 1e23}\n' \
    >scenes/paper.json
  out=$(CLOTHSOC_SCENES_DIR=scenes timeout 60 "$clothsim" sweep --variants paper --mesh 8 --report b.csv --no-native 2>&1)
  rc=$?
  ((rc == 2)) && grep -q "error: scene 'paper': 'size' 1e+23 gives a diagonal rest length of inf on the 8x8 mesh" <<<"$out" ||
    fail "size 1e23: $rc $(grep -m1 error <<<"$out")"
  [[ ! -e b.csv ]] || fail "size 1e23: a report was written"
  pass "a sweep point that became non-finite: flagged in the report, status 3 (0 with --keep-going)"
  ;;
scene_file_limits)
  # Scene files that are not regular, too large or too deep: refused at once
  # (status 2), naming the limit; no crash, no hang, no memory exhaustion.
  mkfifo fifo
  python3 -c "print('[' * 100000 + ']' * 100000)" >deep.json
  python3 -c "print('{\"n\": ' + '{\"a\": ' * 100000 + '1' + '}' * 100001)" >deep_objects.json
  python3 -c "print('{\"name\": \"' + 'x' * 2000000 + '\"}')" >big.json
  python3 -c "print('{\"n\": \"' + 'x' * 900000 + '\"}')" >long_string.json
  checks=(
    "not a regular file \(a FIFO\)|./fifo"
    "not a regular file \(a character device\)|/dev/zero"
    "not a regular file|/dev/null"
    "nested more than 64 levels|./deep.json"
    "nested more than 64 levels|./deep_objects.json"
    "more than the limit of 1048576 bytes \(1 MiB\)|./big.json"
    "must be an integer, got string \"x{1,40}\.\.\.$|./long_string.json"
  )
  for entry in "${checks[@]}"; do
    pattern=${entry%%|*}
    path=${entry#*|}
    out=$(timeout 10 "$clothsim" run --native --scene "$path" 2>&1)
    rc=$?
    ((rc == 2)) || fail "--scene $path: exit status $rc, expected 2 (124: it hung): $(head -n 2 <<<"$out")"
    line=$(grep -m1 error <<<"$out")
    grep -Eq -- "$pattern" <<<"$line" || fail "--scene $path: '$line' does not match $pattern"
    ((${#line} < 400)) || fail "--scene $path: a message of ${#line} characters"
    echo "ok: --scene $path -> 2: $line"
  done
  pass "${#checks[@]} hostile scene files refused at once"
  ;;
size_limits)
  # Meshes and work beyond the SoC's DDR, the registers or the model: refused
  # before any work, naming the limit that binds; a long run is announced.
  start=$SECONDS
  checks=(
    "two frame buffers.*1024 MiB DDR.*4729|run --mesh 8192 --frames 1"
    "two frame buffers.*4729|run --variant streaming:4 --mesh 4730 --max-mesh 4730 --frames 1"
    "--iterations.*100000|run --iterations 1000000000"
    "--substeps.*100000|run --scene drape --substeps 1000000000"
    "'iterations'.*at most 100000|run --scene ./many.json"
    "--mesh 8192.*DDR|sweep --variants paper --mesh 32,8192 --no-native"
    "--extra mesh 8192.*DDR|sweep --variants paper --mesh 32 --extra 8192@1 --no-native"
    "12 bus-level traces.*1200 MB.*--traces-budget of 1000 MB|sweep --variants paper,streaming:4 --mesh 32:1024 --traces tt --trace-mesh all --no-native"
  )
  printf '{"n": 8, "iterations": 100001}\n' >many.json
  for entry in "${checks[@]}"; do
    pattern=${entry%%|*}
    read -ra args <<<"${entry#*|}"
    out=$(timeout 20 "$clothsim" "${args[@]}" 2>&1)
    rc=$?
    ((rc == 2)) || fail "clothsim ${args[*]}: exit status $rc, expected 2: $(head -n 2 <<<"$out")"
    grep -m1 error <<<"$out" | grep -Eq -- "$pattern" || fail "clothsim ${args[*]}: $(grep -m1 error <<<"$out")"
    [[ ! -e o ]] || fail "clothsim ${args[*]}: wrote o/"
    echo "ok: clothsim ${args[*]} -> 2: $(grep -m1 error <<<"$out")"
  done
  ((SECONDS - start < 30)) || fail "the refusals took $((SECONDS - start)) s"
  # A sweep at another iteration count plots it (the plot draws what the sweep holds).
  expect_ok sweep --variants paper,streaming:4 --mesh 32:64 --iterations 4 --extra 32@96 --out it4 --no-native
  [[ -s it4/latency.png ]] || fail "the sweep at 4 iterations has no plot"
  # The largest mesh the DDR holds is not refused for the DDR (only for the device).
  cs run --variant streaming:4 --mesh 4729 --frames 0
  grep -q "two frame buffers" <<<"$out" && fail "--mesh 4729 refused for the DDR: $out"
  # A run estimated over a minute says so before it starts (killed at once here).
  out=$(timeout 3 "$clothsim" run --native --scene paper --frames 1000000 2>&1)
  grep -qE "note: this run is estimated to take about [0-9.]+ (minutes|hours|days)" <<<"$out" || fail "no estimate: $out"
  grep -q "kernel reference at about" <<<"$out" || fail "the estimate does not name its kernel and rate: $out"
  out=$(timeout 3 "$clothsim" run --scene paper --mesh 256 --cycle-accurate --frames 400 2>&1)
  grep -qE "about [0-9.]+ hours .*kernel cycles stepped" <<<"$out" || fail "the cycle-accurate estimate misses the stepping: $out"
  pass "${#checks[@]} oversized meshes and runs refused before any work; a long run announced"
  ;;
bad_options)
  # Each entry: the regex its error line must match, then the arguments.
  checks=(
    "--bogus|--bogus"
    "--mesh|run --native --mesh 1"
    "mesh.*abc|run --native --mesh abc"
    "--iterations|run --native --iterations -1"
    "--frames|run --native --frames -5"
    "nosuchscene|run --native --scene nosuchscene"
    "threads|run --native --threads 0"
    "frame 'x'|run --native --dump-frames 1,x --dump out.csv"
    "frame 11|run --native --frames 10 --dump out.csv --dump-frames 11"
    "needs --dump|run --native --dump-frames 3"
    "kernel 'nosuch'|run --native --kernel nosuch"
    "'substeps'.*reference|run --native --scene paper --substeps 4"
    "unknown option '--frmaes'; did you mean '--frames'\?|run --native --frmaes 3"
    "unknown option '--list-variant'; did you mean '--list-variants'\?|--list-variant"
    "unknown command 'swep'; did you mean 'sweep'\?|swep"
    "did you mean 'streaming:4'\?|run --variant streming:4"
    "did you mean 'pipelined'\?|sweep --variants paper,pipelind"
    "did you mean 'drape'\?|run --native --scene drap"
    "did you mean 'reference'\?|run --native --kernel refrence"
  )
  for entry in "${checks[@]}"; do
    pattern=${entry%%|*}
    read -ra args <<<"${entry#*|}"
    cs "${args[@]}"
    if ((rc != 2)); then
      printf '%s\n' "$out"
      fail "clothsim ${args[*]}: exit status $rc, expected 2"
    fi
    if ! grep -E -- "error" <<<"$out" | grep -Eq -- "$pattern"; then
      printf '%s\n' "$out"
      fail "clothsim ${args[*]}: no error line matching: $pattern"
    fi
    # Two lines: the problem, and where the options are described (not the
    # whole usage, which buried the message).
    if [[ $(wc -l <<<"$out") -ne 2 ]] || ! grep -q "^see 'clothsim.* --help'$" <<<"$out" || grep -q "Usage" <<<"$out"; then
      printf '%s\n' "$out"
      fail "clothsim ${args[*]}: not one error line and a pointer to the help"
    fi
    no_files_like out.csv
    echo "ok: clothsim ${args[*]} -> 2: $(grep -m1 -E 'error' <<<"$out")"
  done
  pass "${#checks[@]} bad command lines: status 2, one telling error line (with a 'did you mean' for a slip) and where the help is"
  ;;
unwritable_dump)
  # expect_refused PATH: refused before simulating (100000 frames take minutes), the
  # message names the path, nothing is written.
  expect_refused() {
    local path=$1 start=$SECONDS
    out=$(timeout 20 "$clothsim" run --native --scene paper --frames 100000 --dump "$path" 2>&1)
    rc=$?
    printf '%s\n' "$out"
    ((rc != 124)) || fail "--dump $path: still running after 20 s (the dump must be opened before simulating)"
    ((rc == 1 || rc == 2)) || fail "--dump $path: exit status $rc, expected 1 or 2"
    grep -qF -- "'$path'" <<<"$out" || fail "--dump $path: the message does not name the path"
    no_files_like "$path"
    echo "ok: --dump $path refused with status $rc in $((SECONDS - start)) s"
  }
  [[ ! -e /nonexistent-dir ]] || fail "/nonexistent-dir exists on this machine; this check needs it absent"
  expect_refused /nonexistent-dir/out.csv
  mkdir ro
  chmod 555 ro
  if (($(id -u) == 0)); then
    echo "SKIP (read-only directory sub-check): running as root, for whom chmod 555 does not stop writes"
  else
    expect_refused "$work/ro/out.csv"
    [[ -z $(ls -A ro) ]] || fail "files written into the read-only directory: $(ls -A ro)"
  fi
  chmod 755 ro
  pass "unwritable dump paths refused before simulating, nothing written"
  ;;
no_partial_dump)
  # Job control, so the background job is in its own process group and gets SIGINT
  # (without it, bash starts background jobs with SIGINT ignored).
  set -m
  "$clothsim" run --native --scene paper --frames 2000000 --dump out.csv >run.log 2>&1 &
  pid=$!
  sleep 1
  if ! kill -0 "$pid" 2>/dev/null; then
    cat run.log
    fail "clothsim ended before the signal"
  fi
  echo "during the run: $(compgen -G 'out.csv*' | tr '\n' ' ')"
  kill -INT "$pid"
  wait "$pid"
  rc=$?
  set +m
  cat run.log
  echo "exit status after SIGINT: $rc"
  [[ ! -e out.csv ]] || fail "out.csv exists after an interrupted run (only complete dumps may appear)"
  no_files_like out.csv
  ((rc == 130)) || fail "exit status $rc after SIGINT, expected 130"
  pass "SIGINT: status 130, no out.csv and no temporary file"
  ;;
full_disk)
  # Every output on a full disk (a 64 KB tmpfs, filled to leave a few pages):
  # exit status 1, a message naming the path and "No space left on device",
  # nothing left (no target, no temporary); a set of files (the report of a
  # run or a sweep, a trace with its GTKWave save file) is all new or all as
  # before, whatever the free space. Needs mount (root): skipped (77) without.
  mkdir mnt
  if ! mount -t tmpfs -o size=64k tmpfs mnt 2>/dev/null; then
    echo "SKIP ($case_name): cannot mount a tmpfs here (needs root)"
    exit 77
  fi
  trap 'cd / && umount "$work/mnt"' EXIT
  # leave PAGES: fills mnt up to PAGES free 4 KB pages.
  leave() {
    rm -f mnt/fill
    dd if=/dev/zero of=mnt/fill bs=4096 2>/dev/null
    truncate -s "-$(($1 * 4096))" mnt/fill
  }
  # refused PATH: the last cs failed as it should for PATH.
  refused() {
    ((rc == 1)) || fail "exit status $rc on a full disk for $1, expected 1: $out"
    grep -qF -- "$1" <<<"$out" || fail "the message does not name $1: $out"
    grep -q "No space left on device" <<<"$out" || fail "the message does not give the cause: $out"
  }
  no_temporaries() {
    ! compgen -G "mnt/*.tmp.*" >/dev/null || fail "temporaries left: $(ls mnt)"
  }

  # The dump (native and SoC runs): 1024 rows a frame do not fit.
  for mode in --native ""; do
    leave 2
    # shellcheck disable=SC2086
    cs run $mode --scene paper --iterations 1 --frames 2 --dump mnt/d.csv
    refused mnt/d.csv
    no_files_like mnt/d.csv
  done
  no_temporaries

  # A report set: r.csv, r-phases.csv, r.json; an older set is there.
  # check_set WHAT FILES...: after a run with rc, the files are all new
  # (their first line is a header) or all still "old".
  failed=0 passed=0
  check_set() {
    local what=$1 f
    shift
    if ((rc == 0)); then
      for f in "$@"; do
        [[ $(head -c 3 "$f") != old ]] || fail "$what: $f is still the old one after a successful run"
      done
      passed=$((passed + 1))
    else
      refused "$(grep -o "'mnt/[^']*'" <<<"$out" | head -n 1 | tr -d "'")"
      for f in "$@"; do
        [[ $(cat "$f") == old ]] || fail "$what: $f is not the old one after a failed run (the set is not atomic)"
      done
      failed=$((failed + 1))
    fi
    no_temporaries
  }
  for free in 0 1 2 3 4 6; do
    rm -f mnt/r* mnt/fill
    for f in r.csv r-phases.csv r.json; do echo old >"mnt/$f"; done
    leave "$free"
    cs run --scene paper --iterations 1 --frames 2 --report mnt/r.csv
    check_set "run --report, $free page(s) free" mnt/r.csv mnt/r-phases.csv mnt/r.json
  done
  ((failed > 0 && passed > 0)) || fail "run --report: $failed failed and $passed passed runs, expected both"
  failed=0 passed=0
  for free in 0 1 2 3 4 5 6 8; do
    rm -f mnt/r* mnt/s* mnt/fill
    for f in s.csv s-phases.csv s-native.csv s.json; do echo old >"mnt/$f"; done
    leave "$free"
    cs sweep --variants paper --mesh 32:32 --report mnt/s.csv
    check_set "sweep --report, $free page(s) free" mnt/s.csv mnt/s-phases.csv mnt/s-native.csv mnt/s.json
  done
  ((failed > 0 && passed > 0)) || fail "sweep --report: $failed failed and $passed passed runs, expected both"

  # The trace (about 35 KB), its save file and the save file's phase filter: all
  # complete (the VCD the same as one written on a roomy disk, but for its date)
  # or none; the message names the one that did not fit (the save file is
  # written last, once the run's end is known).
  rm -f mnt/s*
  expect_ok run --scene paper --iterations 1 --frames 2 --vcd ref.vcd
  failed=0 passed=0
  for free in 0 2 8 9 10 11 12 14; do
    rm -f mnt/t.*
    leave "$free"
    cs run --scene paper --iterations 1 --frames 2 --vcd mnt/t.vcd
    if ((rc == 0)); then
      [[ -s mnt/t.gtkw && -s mnt/t.phases.txt ]] || fail "a trace without its GTKWave save file or its filter"
      cmp -s <(sed '/^\$date/,/^\$end/d' ref.vcd) <(sed '/^\$date/,/^\$end/d' mnt/t.vcd) ||
        fail "the trace written with $free page(s) free differs from the one on a roomy disk"
      passed=$((passed + 1))
    else
      refused mnt/t.
      grep -qE "'mnt/t\.(vcd|gtkw|phases\.txt)'" <<<"$out" || fail "the message names none of the trace's files: $out"
      no_files_like mnt/t.
      failed=$((failed + 1))
    fi
    no_temporaries
  done
  ((failed > 0 && passed > 0)) || fail "--vcd: $failed failed and $passed passed runs, expected both"

  if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
    export MPLBACKEND=Agg MPLCONFIGDIR=$work/mplconfig
    # The sweep's plot (a PNG of about 70 KB never fits): the report set is
    # written, the plot fails naming its path, no PNG, no temporary.
    rm -f mnt/t.* mnt/s*
    leave 6
    cs sweep --variants paper --mesh 32:32 --report mnt/s.csv --plot mnt/p.png
    refused mnt/p.png
    no_files_like mnt/p.png
    [[ -s mnt/s.json ]] || fail "the sweep's report is missing after its plot failed"
    # The plot scripts themselves.
    expect_ok sweep --variants paper --mesh 32:32 --report s.csv
    rm -f mnt/s*
    leave 0
    out=$(/usr/bin/python3 "$scripts/plot_sweep.py" s.json mnt/p.png 2>&1)
    rc=$?
    refused mnt/p.png
    no_files_like mnt/p.png
    expect_ok run --native --scene paper --frames 2 --dump dump.csv --dump-frames 0,1,2 -q
    leave 8
    out=$(timeout 240 /usr/bin/python3 "$scripts/render_frames.py" dump.csv --out mnt/frames 2>&1)
    rc=$?
    refused mnt/frames/frame_
    [[ -z $(ls -A mnt/frames) ]] || fail "render_frames.py left: $(ls -A mnt/frames)"
    leave 0
    out=$(timeout 240 /usr/bin/python3 "$scripts/render_frames.py" dump.csv --gif mnt/a.gif 2>&1)
    rc=$?
    refused mnt/a.gif
    no_files_like mnt/a.gif
    no_temporaries
  else
    echo "SKIP (plot sub-checks): /usr/bin/python3 cannot import matplotlib"
  fi
  pass "dump, report sets, trace and plots on a full disk: status 1, path and cause named, nothing partial left"
  ;;
outputs_one_set)
  # Everything one run writes (dump, report, trace and its save file) and a
  # sweep's traces with its report are one set: when the last file cannot be
  # moved into place (its path is a folder) the command exits with 1 naming it,
  # and none of the others is replaced or left.
  echo old >d.csv
  mkdir r.json
  for mode in --native ""; do
    vcd=()
    [[ -z $mode ]] && vcd=(--vcd t.vcd)
    # shellcheck disable=SC2086
    cs run $mode --scene paper --iterations 1 --frames 2 --dump d.csv --report r.csv "${vcd[@]}"
    ((rc == 1)) || fail "run $mode with r.json a folder: exit status $rc, expected 1: $out"
    grep -q "error: .*'r.json': Is a directory" <<<"$out" || fail "run $mode: the message: $out"
    [[ $(cat d.csv) == old ]] || fail "run $mode: the dump was replaced though the report failed"
    [[ $(ls -A) == $'d.csv\nr.json' ]] || fail "run $mode: left behind: $(ls -A | tr '\n' ' ')"
  done
  mkdir s.json
  cs sweep --variants paper --mesh 32:32 --report s.csv --traces tdir --no-native -q
  ((rc == 1)) || fail "sweep with s.json a folder: exit status $rc, expected 1: $out"
  grep -q "error: .*'s.json': Is a directory" <<<"$out" || fail "sweep: the message: $out"
  [[ -z $(ls -A tdir) ]] || fail "sweep: traces left though the report failed: $(ls -A tdir | tr '\n' ' ')"
  ! compgen -G "s*.csv*" >/dev/null || fail "sweep: report files left: $(ls -A | tr '\n' ' ')"
  rmdir r.json s.json
  expect_ok sweep --variants paper --mesh 32:32 --report s.csv --traces tdir --no-native -q
  [[ -s tdir/paper-32x32.vcd && -s tdir/paper-32x32.gtkw && -s s.json ]] || fail "sweep: $(ls -A . tdir)"
  # One set cannot write two files at one path: refused before the run.
  cs run --native --scene paper --frames 1 --dump x.csv --report x.csv
  ((rc == 2)) || fail "--dump and --report at one path: exit status $rc, expected 2: $out"
  grep -q "error: --dump and --report both write 'x.csv'" <<<"$out" || fail "one path twice: $out"
  [[ ! -e x.csv ]] || fail "one path twice: x.csv written"
  pass "a run's dump, report and trace, and a sweep's traces and report, are all written or none"
  ;;
stale_temporaries)
  # A run killed by SIGKILL leaves its temporaries; the next run writing the
  # same target removes those of dead processes and keeps those of live ones
  # (a concurrent run: here this shell) and every other name.
  sleep 0 &
  dead=$!
  wait "$dead"
  ! kill -0 "$dead" 2>/dev/null || fail "pid $dead still alive"
  live=$$
  mkdir -p out
  stale=(d.csv.tmp.$dead r.csv.tmp.$dead r-phases.csv.tmp.$dead r.json.tmp.$dead r.csv.tmp.$dead.old
    t.vcd.tmp.$dead.vcd t.gtkw.tmp.$dead t.vcd.tmp.probe.$dead s.csv.tmp.$dead s-native.csv.tmp.$dead
    s.json.tmp.$dead p.png.tmp.$dead.png)
  kept=(d.csv.tmp.$live r.json.tmp.$live t.vcd.tmp.$live.vcd p.png.tmp.$live.png d.csv.tmp.${dead}x
    d.csv.tmp.$dead.vcd xd.csv.tmp.$dead other.tmp.$dead d.csv.tmp.x$dead)
  for f in "${stale[@]}" "${kept[@]}"; do echo x >"out/$f"; done
  expect_ok run --scene paper --iterations 1 --frames 1 --dump out/d.csv --report out/r.csv --vcd out/t.vcd
  expect_ok sweep --variants paper --mesh 32:32 --report out/s.csv
  if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
    MPLBACKEND=Agg MPLCONFIGDIR=$work/mplconfig /usr/bin/python3 "$scripts/plot_sweep.py" out/s.json out/p.png ||
      fail "plot_sweep.py failed"
  else
    rm -f "out/p.png.tmp.$dead.png"
  fi
  for f in "${stale[@]}"; do
    [[ ! -e out/$f ]] || fail "the stale temporary $f of dead process $dead is still there"
  done
  for f in "${kept[@]}"; do
    [[ -e out/$f ]] || fail "$f was removed (a live process's temporary, or not one of ours)"
  done
  # The real thing: a run killed by SIGKILL while writing its trace.
  long_traced_run k.vcd
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null
  [[ -e k.vcd.tmp.$pid.vcd ]] || fail "no temporary of the killed run (k.vcd.tmp.$pid.vcd) to clean up"
  expect_ok run --scene paper --iterations 1 --frames 1 --vcd k.vcd
  [[ ! -e k.vcd.tmp.$pid.vcd ]] || fail "the next run kept the killed run's temporary"
  [[ -s k.vcd && -s k.gtkw ]] || fail "the next run wrote no trace"
  pass "stale temporaries of dead processes removed, those of live ones and other files kept"
  ;;
list_scenes)
  expect_ok --list-scenes
  printf '%s\n' "$out"
  for s in paper drape hanging freefall ground; do
    grep -Eq "^$s( |$)" <<<"$out" || fail "--list-scenes does not list $s"
  done
  expect_ok --list-kernels
  printf '%s\n' "$out"
  for k in reference colored-gs; do
    grep -Eq "^$k( |$)" <<<"$out" || fail "--list-kernels does not list $k"
  done
  expect_ok --version
  printf '%s\n' "$out"
  grep -q "SystemC 3\.0" <<<"$out" || fail "--version does not name SystemC 3.0: $out"
  pass "scenes, kernels and version listed"
  ;;
textbook_scenes)
  for s in drape hanging freefall ground; do
    expect_ok run --native --scene "$s" --frames 30 --mesh 16
    printf '%s\n' "$out"
    grep -Eq "non-finite vertices 0$" <<<"$out" || fail "scene $s: the summary does not say 'non-finite vertices 0'"
    ! grep -q "warning: non-finite" <<<"$out" || fail "scene $s: non-finite values appeared"
  done
  pass "drape, hanging, freefall and ground: 30 frames at 16x16, all finite"
  ;;
render)
  if ! /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
    echo "SKIP ($case_name): /usr/bin/python3 cannot import matplotlib (apt-get install python3-matplotlib)"
    exit 0
  fi
  expect_ok run --native --scene paper --frames 60 --dump dump.csv --dump-frames 0,30,60 -q
  export MPLBACKEND=Agg MPLCONFIGDIR=$work/mplconfig
  if ! timeout 240 /usr/bin/python3 "$scripts/render_frames.py" dump.csv --out frames; then
    fail "render_frames.py failed on the dump"
  fi
  pngs=$(compgen -G 'frames/*.png' | wc -l)
  ((pngs == 3)) || fail "$pngs PNG file(s) in frames/, expected 3: $(ls frames 2>&1 | tr '\n' ' ')"
  for f in 0 30 60; do
    png=$(printf 'frames/frame_%05d.png' "$f")
    [[ -s $png ]] || fail "no $png"
    [[ $(head -c 4 "$png" | od -An -tx1 | tr -d ' \n') == 89504e47 ]] || fail "$png is not a PNG"
  done
  pass "3 PNGs rendered from a 3-frame dump"
  ;;
new_variant_tutorial)
  # docs/new-variant.md's commands (the ```sh blocks after a "<!-- run -->" line),
  # run as a reader runs them, clothsim on the PATH; then the SoC's kernel cycles
  # in the sweep they wrote are the tutorial's table's.
  doc=$scripts/../docs/new-variant.md
  [[ -f $doc ]] || fail "no $doc"
  mkdir -p bin && ln -s "$clothsim" bin/clothsim
  /usr/bin/python3 - "$doc" >commands.sh <<'PY' || fail "cannot read the tutorial's commands"
import sys
lines = open(sys.argv[1]).read().split("\n")
run = False
inside = False
for line in lines:
    if inside:
        if line == "```":
            inside = False
        else:
            print(line)
    elif line.strip() == "<!-- run -->":
        run = True
    elif line == "```sh" and run:
        inside, run = True, False
    elif line.strip():
        run = False
PY
  n=$(grep -c . commands.sh)
  ((n >= 7)) || fail "only $n command(s) found in the tutorial"
  PATH=$PWD/bin:$PATH bash -e -o pipefail commands.sh >commands.out 2>&1 || {
    cat commands.out
    fail "a command of the tutorial failed"
  }
  [[ -s banked/sweep.csv ]] || fail "the tutorial's sweep wrote no banked/sweep.csv"
  /usr/bin/python3 - "$doc" banked/sweep.csv <<'PY' || fail "the tutorial's figures are not the SoC's"
import csv, re, sys
doc = open(sys.argv[1]).read()
block = doc[doc.index("<!-- new-variant-figures:begin"):doc.index("<!-- new-variant-figures:end")]
want = {}
for row in block.split("\n"):
    cells = [c.strip() for c in row.strip().strip("|").split("|")]
    if len(cells) == 8 and cells[0].startswith("`"):
        want[(cells[0].strip("`"), int(cells[1].split("x")[0]), int(cells[2]))] = int(cells[3].replace(",", ""))
got = {(r["variant"], int(r["mesh"]), int(r["iterations"])): int(r["kernel_cycles"]) for r in csv.DictReader(open(sys.argv[2]))}
bad = [(k, v, got.get(k)) for k, v in want.items() if got.get(k) != v]
if len(want) < 12 or bad:
    print("rows", len(want), "mismatches", bad)
    sys.exit(1)
for r in csv.DictReader(open(sys.argv[2])):
    assert float(r["ref_max_distance_m"]) == 0.0, r
print(len(want), "rows agree")
PY
  pass "the tutorial's $n commands ran; its figures are the SoC's"
  ;;
*)
  echo "unknown case $case_name" >&2
  exit 2
  ;;
esac
