#!/usr/bin/python3
"""Runs every command that README.md and docs/*.md show, as a reader would.

The commands are read from the documents' ```sh blocks at test time, never
copied here. A line ending in a backslash continues on the next; a " # ..."
comment is dropped. Each document's blocks run in order, in a work folder of
their own that holds links to the tree's scripts/, bench/, scenes/, docs/ and
build/ and an empty traces/. `clothsim` there is the built binary. A command
passes when it exits with status 0.

A block may be preceded, on the line just above its fence, by

    <!-- doc-test: RULE; RULE ... -->

with these rules:
  skip WHY               the block is not run (a GUI, the test suite itself);
                         WHY is printed
  replace OLD => NEW     OLD is replaced by NEW in its commands before they run
                         (short frame counts for a long study, say). Any OLD
                         that is not found fails the test, so a rule cannot
                         outlive the command it shortens.
NEW may use {repo}, the tree's root.

  doc_commands_test.py REPO_ROOT WORK_DIR [--only FILE] [--list]
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import time

FENCE = re.compile(r"^```(\w*)\s*$")
RULE = re.compile(r"^<!--\s*doc-test:\s*(.*?)\s*-->\s*$")


class DocError(Exception):
    pass


def blocks_of(path):
    """[(line number of the first command, language, [command lines], rules)] of a markdown file."""
    lines = open(path, encoding="utf-8").read().splitlines()
    out = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m or not m.group(1):
            i += 1
            continue
        lang = m.group(1)
        rules = []
        if i > 0:
            r = RULE.match(lines[i - 1].strip())
            if r:
                rules = [x.strip() for x in r.group(1).split(";") if x.strip()]
        j = i + 1
        body = []
        while j < len(lines) and not lines[j].startswith("```"):
            body.append(lines[j])
            j += 1
        if j == len(lines):
            raise DocError(f"{path}:{i + 1}: a code block that never ends")
        out.append((i + 2, lang, body, rules))
        i = j + 1
    return out


def commands_of(first_line, body):
    """[(line, command)]: continuation lines joined, comments dropped, blank lines skipped."""
    out = []
    pending, start = "", first_line
    for k, raw in enumerate(body):
        line = raw.rstrip()
        if not pending:
            start = first_line + k
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        text = (pending + line).strip()
        pending = ""
        text = re.sub(r"\s+#\s.*$", "", text)  # a trailing comment
        if text and not text.startswith("#"):
            out.append((start, re.sub(r"\s+", " ", text)))
    return out


def apply_rules(where, commands, rules, repo):
    """(skip reason or None, commands after the replace rules)."""
    for rule in rules:  # every rule known, even beside a skip (a stray ';' would hide text otherwise)
        if not rule.startswith("skip") and not rule.startswith("replace "):
            raise DocError(f"{where}: unknown doc-test rule '{rule}' (skip WHY, replace OLD => NEW)")
    for rule in rules:
        if rule.startswith("skip"):
            reason = rule[4:].strip()
            if not reason:
                raise DocError(f"{where}: 'skip' needs a reason")
            return reason, commands
    for rule in rules:
        if not rule.startswith("replace "):
            raise DocError(f"{where}: unknown doc-test rule '{rule}' (skip WHY, replace OLD => NEW)")
        old, sep, new = rule[len("replace "):].partition(" => ")
        if not sep or not old:
            raise DocError(f"{where}: 'replace' needs OLD => NEW: '{rule}'")
        new = new.replace("{repo}", repo)
        if not any(old in c for _, c in commands):
            raise DocError(f"{where}: 'replace {old}' matches no command of the block (the doc changed?)")
        commands = [(n, c.replace(old, new)) for n, c in commands]
    return None, commands


def prepare(work, repo, build_clothsim):
    if os.path.lexists(work):
        shutil.rmtree(work)
    os.makedirs(os.path.join(work, "bin"))
    for d in ("scripts", "bench", "scenes", "docs", "build"):
        os.symlink(os.path.join(repo, d), os.path.join(work, d))
    os.makedirs(os.path.join(work, "traces"))
    os.symlink(build_clothsim, os.path.join(work, "bin", "clothsim"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("repo")
    ap.add_argument("work")
    ap.add_argument("--clothsim", help="the binary `clothsim` stands for (default: REPO/build/release/tb/clothsim)")
    ap.add_argument("--only", help="only this document (a path relative to REPO)")
    ap.add_argument("--list", action="store_true", help="print the commands that would run, run none")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds a command may take")
    a = ap.parse_args()
    repo = os.path.realpath(a.repo)
    clothsim = os.path.realpath(a.clothsim or os.path.join(repo, "build", "release", "tb", "clothsim"))
    docs = ["README.md"] + sorted(os.path.relpath(p, repo) for p in glob.glob(os.path.join(repo, "docs", "*.md")))
    if a.only:
        docs = [d for d in docs if d == a.only]
        if not docs:
            ap.error(f"--only {a.only}: not README.md or a docs/*.md")
    failures, ran, skipped = [], 0, 0
    t_all = time.monotonic()
    for doc in docs:
        path = os.path.join(repo, doc)
        try:
            blocks = [b for b in blocks_of(path) if b[1] in ("sh", "bash")]
        except DocError as e:
            failures.append(str(e))
            continue
        if not blocks:
            continue
        work = os.path.join(os.path.realpath(a.work), doc.replace("/", "_"))
        if not a.list:
            prepare(work, repo, clothsim)
        env = dict(os.environ, PATH=os.path.join(work, "bin") + os.pathsep + os.environ.get("PATH", ""))
        for first, _lang, body, rules in blocks:
            where = f"{doc}:{first}"
            try:
                reason, commands = apply_rules(where, commands_of(first, body), rules, repo)
            except DocError as e:
                failures.append(str(e))
                continue
            if reason is not None:
                skipped += len(commands)
                for n, c in commands:
                    print(f"skip {doc}:{n}: {c}  ({reason})")
                continue
            for n, c in commands:
                if a.list:
                    print(f"run  {doc}:{n}: {c}")
                    continue
                t0 = time.monotonic()
                try:
                    r = subprocess.run(["bash", "-c", c], cwd=work, env=env, capture_output=True, text=True,
                                       timeout=a.timeout)
                    status = r.returncode
                    tail = (r.stdout + r.stderr)[-1500:]
                except subprocess.TimeoutExpired:
                    status, tail = "timeout", f"over {a.timeout:.0f} s"
                ran += 1
                took = time.monotonic() - t0
                if status != 0:
                    failures.append(f"{doc}:{n}: `{c}` exited with {status}:\n{tail}")
                    print(f"FAIL {doc}:{n} ({took:.1f} s): {c}")
                else:
                    print(f"ok   {doc}:{n} ({took:.1f} s): {c}")
    if failures:
        print("\n".join(["", "doc_commands_test: FAIL"] + failures), file=sys.stderr)
        return 1
    print(f"doc_commands_test: PASS: {ran} command(s) run, {skipped} skipped, in {time.monotonic() - t_all:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
