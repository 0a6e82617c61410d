"""Units in the reports' names (tb/report.hpp): every CSV column and every JSON
key that carries a number ends with its unit's suffix, or is a name, a count or
a setting of a short list; in the JSON a number inside an object may instead
take the unit of the nearest enclosing key with a suffix ("stretch_frac":
{"edge": {"mean": ..}}), or that of a "unit" key beside it. Used by report_check.py (clothsim run and sweep
reports), bench/pareto_smoke.py, and as a command by the shell tests of
bench/stress and bench/xpbd (`report_units.py REPORT.json`).

    units_problems(names)       -> the CSV columns without a unit
    json_units_problems(doc)    -> the JSON paths of numbers without a unit
"""

# The suffixes the reports use (the JSON's "units" legend lists the same ones);
# a name may also be the unit alone (the phases' "cycles", "ms").
SUFFIXES = ("_cycles", "_ns", "_ms", "_s", "_m", "_frac", "_pct", "_j_per_kg", "_m_per_s", "_m_per_n", "_frame",
            "_vertex", "_vertices", "_ratio", "_bytes")
# A unit per frame ("ms_per_frame", "cycles_per_frame") says its unit too.
PER = ("_per_frame",)
# Names, counts and settings: dimensionless by what they name.
UNITLESS = {
    "frame", "phase", "name", "variant", "kernel", "solver", "rsqrt", "mode", "scene", "model", "tool",
    "mesh", "n", "iterations", "substeps", "threads", "frames", "fits", "shortfall", "trace",
    "non_finite", "non_finite_vertex", "bram18k", "uram", "dsp",
    "scene_substeps", "scene_damping", "scene_rsqrt", "damping", "precision", "limit_frames", "sweeps",
}


def has_unit(name):
    for per in PER:
        if name.endswith(per):
            name = name[: -len(per)]
    return name.endswith(SUFFIXES) or "_" + name in SUFFIXES


def units_problems(names):
    """The names of `names` (a CSV header) that neither say a unit nor are in UNITLESS."""
    return [n for n in names if not has_unit(n) and n not in UNITLESS]


def json_units_problems(doc, path="", unit=False):
    """The paths in `doc` of numbers whose key, or an enclosing key, says no unit.
    The "units" legend itself is left out."""
    out = []
    if isinstance(doc, dict):
        unit = unit or isinstance(doc.get("unit"), str)  # {"unit": "s", "value": 0.1}
        for k, v in doc.items():
            if k == "units" and path == "":
                continue
            ok = unit or has_unit(k)
            if isinstance(v, (dict, list)):
                out += json_units_problems(v, f"{path}.{k}" if path else k, ok)
            elif isinstance(v, (int, float)) and not isinstance(v, bool) and not ok and k not in UNITLESS:
                out.append(f"{path}.{k}" if path else k)
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            if isinstance(v, (dict, list)):
                out += json_units_problems(v, f"{path}[{i}]", unit)
            elif isinstance(v, (int, float)) and not isinstance(v, bool) and not unit:
                out.append(f"{path}[{i}]")
    return out


def main(argv):
    """report_units.py REPORT.json: exits 1 naming the numbers without a unit,
    or a missing "units" legend (for the shell tests of the bench tools)."""
    import json
    import sys

    if len(argv) != 2:
        sys.exit("usage: report_units.py REPORT.json")
    with open(argv[1], encoding="utf-8") as f:
        doc = json.load(f)
    bad = json_units_problems(doc)
    if bad or "rule" not in doc.get("units", {}):
        print(f"{argv[1]}: numbers without a unit: {bad[:8]}; units legend: {'units' in doc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    import sys

    sys.dont_write_bytecode = True
    sys.exit(main(sys.argv))
