"""Wall time per frame of a clothsim command, the way bench/cli_bench.py and
bench/soc_bench.py measure it: the command with --frames HI and with --frames LO,
REPEATS times; the median of (t_HI - t_LO) / (HI - LO) is the frame time (start-up
and exit cancel), t_LO - LO * that frame time the start-up and exit."""
import statistics
import subprocess
import time


def wall(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def per_frame(cmd, lo, hi, repeats):
    """{"median_s", "min_s", "max_s", "startup_s"} of cmd + ["--frames", N]."""
    frames, startup = [], []
    for _ in range(repeats):
        t_lo = wall(cmd + ["--frames", str(lo)])
        t_hi = wall(cmd + ["--frames", str(hi)])
        frames.append((t_hi - t_lo) / (hi - lo))
        startup.append(t_lo - lo * frames[-1])
    return {"median_s": statistics.median(frames), "min_s": min(frames), "max_s": max(frames),
            "startup_s": statistics.median(startup)}
