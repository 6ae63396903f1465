#!/usr/bin/env python3
"""Runs the shell and Python blocks of README.md and docs/*.md as a reader would.

Usage: scripts/check-docs.py --build BUILD [--source SRC] [--list] [FILE.md ...]

Every ```sh, ```bash and ```python block runs, in file order, in one fresh
work folder per Markdown file that looks like the source tree (its top-level
entries are symbolic links to the sources', `build` to BUILD), with BUILD's
apps on PATH, PYTHONPATH=BUILD/python and HOME inside the work folder (so
caches such as ~/.cache/invjac start empty and stay there). Shell blocks run
under `bash -e -o pipefail`. What the line before a block's opening fence
says changes that, visibly in the Markdown source:

  <!-- not run: REASON -->      the block is not run (REASON is required)
  <!-- file: NAME -->           the block's text is written to NAME in the work folder
  <!-- output of the block above -->
                                the block is compared with the stdout of the last
                                block run: its lines, in order, must be lines of
                                that output ("…" alone on a line stands for any lines)

A block that fails (exit status, output mismatch, 300 s) fails the check;
the report lists every block with what was done and how long it took.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RUN_LANGS = {"sh": "sh", "bash": "sh", "shell": "sh", "python": "python", "py": "python"}
FENCE = re.compile(r"^```([\w+-]*)[^\n]*\n(.*?)^```[ \t]*$", re.S | re.M)
MARK = re.compile(r"^<!--\s*(not run:(?P<reason>.*?)|file:\s*(?P<file>\S+)|(?P<output>output of the block above))\s*-->$")
TIMEOUT_S = 300


def blocks(path):
    """(line, lang, body, mark) for each fenced block; mark is the HTML comment on the line before it."""
    text = path.read_text()
    out = []
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1].strip()
        mark = MARK.match(before)
        if before.startswith("<!--") and not mark:
            raise SystemExit(f"{path}:{line - 1}: unknown marker {before!r} (known: 'not run: REASON', "
                             "'file: NAME', 'output of the block above')")
        out.append((line, m.group(1).lower(), m.group(2), mark))
    return out


def workspace(source, build, root):
    for entry in source.iterdir():
        if entry.name in ("build", "out", ".git", ".venv", "dist") or entry.name.startswith("build-"):
            continue
        (root / entry.name).symlink_to(entry)
    (root / "build").symlink_to(build)
    (root / "home").mkdir()


def environment(build, root):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONHOME", "VIRTUAL_ENV")}
    paths = [str(build / d) for d in ("apps", "bench", "compare") if (build / d).is_dir()]
    env["PATH"] = os.pathsep.join(paths + ["/usr/bin", "/bin", env.get("PATH", "")])
    env["PYTHONPATH"] = str(build / "python")
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["HOME"] = str(root / "home")
    env["PIP_NO_INDEX"] = "1"  # no download, ever
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def matches(expected, actual):
    """expected's lines appear in actual's, in order; a line "…" skips any number of lines."""
    want = [l.rstrip() for l in expected.strip("\n").splitlines()]
    have = [l.rstrip() for l in actual.splitlines()]
    i = 0
    skipping = False
    for w in want:
        if w == "…":
            skipping = True
            continue
        while i < len(have) and have[i] != w:
            if not skipping:
                return f"expected {w!r}, got {have[i]!r}"
            i += 1
        if i == len(have):
            return f"expected {w!r}, not in the output"
        i += 1
        skipping = False
    return None


def shown(md, source):
    try:
        return md.relative_to(source)
    except ValueError:
        return md


def check_file(md, source, build, keep):
    results = []
    root = Path(tempfile.mkdtemp(prefix="invjac-docs-"))
    try:
        workspace(source, build, root)
        env = environment(build, root)
        last_stdout = None
        for line, lang, body, mark in blocks(md):
            where = f"{shown(md, source)}:{line}"
            kind = RUN_LANGS.get(lang)
            if mark and mark.group("reason") is not None:
                reason = mark.group("reason").strip()
                if not reason:
                    results.append((where, "FAIL", 0.0, "'not run' without a reason"))
                else:
                    results.append((where, "not run", 0.0, reason))
                continue
            if mark and mark.group("file"):
                (root / mark.group("file")).write_text(body)
                results.append((where, "file", 0.0, mark.group("file")))
                continue
            if mark and mark.group("output"):
                if last_stdout is None:
                    results.append((where, "FAIL", 0.0, "an output block without a block run before it"))
                    continue
                problem = matches(body, last_stdout)
                results.append((where, "FAIL" if problem else "output ok", 0.0, problem or ""))
                continue
            if kind is None:
                continue  # JSON, C++, CMake, tables of numbers: read, not run
            cmd = ["bash", "-e", "-o", "pipefail", "-c", body] if kind == "sh" else ["/usr/bin/python3", "-c", body]
            t = time.monotonic()
            try:
                p = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
                seconds = time.monotonic() - t
                last_stdout = p.stdout
                if p.returncode != 0:
                    tail = (p.stdout[-1500:] + "\n" + p.stderr[-2500:]).strip()
                    results.append((where, "FAIL", seconds, f"exit status {p.returncode}\n{tail}"))
                else:
                    results.append((where, "ran", seconds, ""))
            except subprocess.TimeoutExpired:
                results.append((where, "FAIL", time.monotonic() - t, f"longer than {TIMEOUT_S} s"))
                last_stdout = None
    finally:
        if keep:
            print(f"check-docs: kept {root}", file=sys.stderr)
        else:
            shutil.rmtree(root, ignore_errors=True)
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, type=Path, help="a built build folder")
    ap.add_argument("--source", type=Path, default=Path(__file__).resolve().parents[1])
    ap.add_argument("--list", action="store_true", help="list the blocks and their markers, run nothing")
    ap.add_argument("--keep", action="store_true", help="keep the work folders")
    ap.add_argument("files", nargs="*", type=Path, help="Markdown files (default: README.md and docs/*.md)")
    a = ap.parse_args()
    source, build = a.source.resolve(), a.build.resolve()
    files = [f.resolve() for f in a.files] or [source / "README.md", *sorted((source / "docs").glob("*.md"))]
    if a.list:
        for md in files:
            for line, lang, _, mark in blocks(md):
                if lang in RUN_LANGS or mark:
                    print(f"{shown(md, source)}:{line} {lang or '-'} {mark.group(0) if mark else 'run'}")
        return 0
    results = []
    for md in files:
        results += check_file(md, source, build, a.keep)
    failed = [r for r in results if r[1] == "FAIL"]
    for where, what, seconds, note in results:
        first = note.splitlines()[0] if note else ""
        print(f"{what:>9}  {seconds:6.1f} s  {where}  {first}")
        if what == "FAIL":
            print("\n".join("           " + l for l in note.splitlines()[1:]))
    counts = {k: sum(1 for r in results if r[1] == k) for k in ("ran", "output ok", "file", "not run", "FAIL")}
    print("check-docs: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
