"""Reading clothsim's JSON reports and writing plots, for the plot scripts
(plot_sweep.py, plot_pareto.py): errors that name the file, the entry and the
key, and PNGs written atomically.

Uses the standard library only (the scripts bring matplotlib)."""

import io
import json
import math
import os
import re


class ReportError(Exception):
    """A report (or an output path) that cannot be used; the message says why."""


def is_number(value):
    # JSON true/false arrive as bool, a subclass of int: not a number here.
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def load_report(path, kind):
    """The parsed JSON object of the report at `path`; `kind` names it in errors ("sweep report")."""
    if not os.path.exists(path):
        raise ReportError(f"{path}: no such file")
    if os.path.isdir(path):
        raise ReportError(f"{path}: is a directory, not a {kind}")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise ReportError(f"{path}: cannot read: {e.strerror}")
    except UnicodeDecodeError:
        raise ReportError(f"{path}: not a UTF-8 text file (expected a JSON {kind})")
    if not text.strip():
        raise ReportError(f"{path}: empty file (expected a JSON {kind})")
    try:
        report = json.loads(text)
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON: {e.msg} at line {e.lineno} column {e.colno}")
    if not isinstance(report, dict):
        raise ReportError(f"{path}: the top level is a JSON {type(report).__name__}, not an object")
    return report


class EntryChecker:
    """Reads typed fields of one entry (points[i], rows[i], ...), naming it in errors."""

    def __init__(self, path, where, entry):
        self.path, self.where, self.entry = path, where, entry
        if not isinstance(entry, dict):
            self.fail(f"is a JSON {type(entry).__name__}, not an object")

    def fail(self, problem):
        raise ReportError(f"{self.path}: {self.where}: {problem}")

    def get(self, key):
        if key not in self.entry:
            self.fail(f"missing key '{key}'")
        return self.entry[key]

    def string(self, key):
        value = self.get(key)
        if not isinstance(value, str) or not value:
            self.fail(f"{key} is {json.dumps(value)}, not a non-empty string")
        return value

    def boolean(self, key):
        value = self.get(key)
        if not isinstance(value, bool):
            self.fail(f"{key} is {json.dumps(value)}, not true or false")
        return value

    def integer(self, key, minimum):
        value = self.get(key)
        # 64.0 is accepted as 64; 64.5, NaN and "64" are not.
        whole = is_number(value) and math.isfinite(value) and value == int(value)
        if not whole:
            self.fail(f"{key} is {json.dumps(value)}, not a whole number")
        if value < minimum:
            self.fail(f"{key} is {json.dumps(value)}, must be >= {minimum}")
        return int(value)

    def positive_ms(self, key, noun, nullable=False):
        """A positive, finite number of milliseconds (None where null is allowed); `noun` says of what."""
        value = self.get(key)
        if value is None and nullable:
            return None
        if not is_number(value):
            self.fail(f"{key} is {json.dumps(value)}, not a number (expected a {noun} in ms)")
        if not math.isfinite(value) or value <= 0:
            # json.dumps spells NaN and Infinity as JSON's own readers do.
            self.fail(f"{key} is {json.dumps(value)}, not a positive {noun} in ms")
        return float(value)


def remove_stale_temporaries(out_path):
    """Removes the temporaries of out_path (OUT.tmp.<pid>[.ext], clothsim's naming)
    left by processes that no longer exist (killed by SIGKILL); those of live
    processes (a concurrent run) and every other file are kept."""
    folder = os.path.dirname(os.path.abspath(out_path))
    base = os.path.basename(out_path) + ".tmp."
    ext = os.path.splitext(out_path)[1]
    pattern = re.compile(re.escape(base) + r"(?:probe\.)?([1-9][0-9]{0,8})(" + re.escape(ext) + r"|\.old)?")
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        m = pattern.fullmatch(name)
        if not m or int(m.group(1)) == os.getpid():
            continue
        try:
            os.kill(int(m.group(1)), 0)
        except ProcessLookupError:
            try:
                os.remove(os.path.join(folder, name))
            except OSError:
                pass
        except OSError:
            pass  # EPERM: alive, someone else's


def write_bytes_atomically(out_path, data):
    """Writes data to out_path through a temporary file beside it (every write
    checked, fsync'ed, closed) renamed into place, creating the folder. Raises
    ReportError naming the path and the cause (e.g. "No space left on device");
    a failed write leaves neither the file nor the temporary."""
    ext = os.path.splitext(out_path)[1]
    tmp_path = f"{out_path}.tmp.{os.getpid()}{ext}"
    try:
        os.makedirs(os.path.dirname(os.path.abspath(out_path)), exist_ok=True)
        remove_stale_temporaries(out_path)
        fd = os.open(tmp_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0), 0o666)
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp_path, out_path)
    except OSError as e:
        raise ReportError(f"cannot write {out_path}: {e.strerror or e}")
    finally:
        # Only still there when something failed before the rename.
        if os.path.lexists(tmp_path):
            try:
                os.remove(tmp_path)
            except OSError:
                pass


def save_figure(fig, plt, out_path, dpi):
    """Writes fig to out_path as PNG (write_bytes_atomically: drawn in memory,
    then written, checked and renamed into place); closes the figure. A failed
    write leaves no file."""
    try:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
    finally:
        plt.close(fig)
    write_bytes_atomically(out_path, buf.getvalue())
