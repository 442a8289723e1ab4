#!/usr/bin/env python3
"""Runs the README's code blocks as a user pastes them, from a fresh folder beside the build.

    tests/readme_blocks.py README.md BUILD_DIR

Each ```python block runs with Debian's /usr/bin/python3 and the build's module (PYTHONPATH); each
indented shell block runs with bash, `geotrace` being the build's program and `build/` the build
folder. Left out, and said so: the two commands of "Install and run" (CI runs them: they install
and build), other builds (`cmake -S`), cluster runs (`mpirun`, Slurm scripts), and the C++ and
CMake blocks (examples/consumer is that code, built against the installed package by CI).
Exits non-zero, naming the block's line, when a block fails."""
import os
import re
import subprocess
import sys
import tempfile

SKIP = (("install-deps", "one of the two commands CI runs"), ("cmake -S", "a build"), ("mpirun", "a cluster run"),
        ("#!/bin/bash", "a Slurm script"))


def blocks(text):
    """(first line number, kind, code) for every fenced and indented code block."""
    lines = text.split("\n")
    n, found = 0, []
    while n < len(lines):
        line = lines[n]
        fence = re.match(r"(\s*)```(\w*)", line)
        if fence:  # fenced, perhaps indented inside a list item
            indent, end = len(fence.group(1)), n + 1
            while not lines[end].lstrip().startswith("```"):
                end += 1
            kind = {"sh": "shell", "bash": "shell", "": "text"}.get(fence.group(2), fence.group(2))
            found.append((n + 2, kind, "\n".join(l[indent:] for l in lines[n + 1:end])))
            n = end + 1
            continue
        if line.startswith("    ") and line.strip() and (n == 0 or not lines[n - 1].strip()) and \
                not re.match(r"\s*([-*|]|\d+\.)\s", line) and (n < 2 or not lines[n - 2].startswith(("-", "  "))):
            end = n
            while end < len(lines) and (lines[end].startswith("    ") or not lines[end].strip()):
                end += 1
            code = "\n".join(l[4:] for l in lines[n:end]).strip("\n")
            found.append((n + 1, "shell", code))
            n = end
            continue
        n += 1
    return found


def main():
    readme, build = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    repo = os.path.dirname(readme)
    work = tempfile.mkdtemp(prefix="geotrace-readme-")
    os.symlink(os.path.join(repo, "examples"), os.path.join(work, "examples"))
    os.symlink(build, os.path.join(work, "build"))
    env = dict(os.environ, PATH=build + os.pathsep + os.environ["PATH"],
               PYTHONPATH=os.path.join(build, "python"))
    ran = failed = 0
    for line, kind, code in blocks(open(readme, encoding="utf-8").read()):
        why = next((reason for needle, reason in SKIP if needle in code), None)
        if kind in ("cpp", "cmake"):
            why = "C++/CMake: examples/consumer is built and run by CI"
        elif kind not in ("python", "shell"):
            why = "not code (%s)" % kind
        if why:
            print("README line %d: left out, %s" % (line, why))
            continue
        command = ["/usr/bin/python3", "-c", code] if kind == "python" else ["bash", "-euo", "pipefail", "-c", code]
        result = subprocess.run(command, cwd=work, env=env, capture_output=True, text=True, timeout=600)
        ran += 1
        if result.returncode != 0:
            failed += 1
            print("README line %d: the %s block failed (exit %d):\n%s%s" %
                  (line, kind, result.returncode, result.stdout[-2000:], result.stderr[-2000:]))
        else:
            print("README line %d: the %s block ran" % (line, kind))
    print("%d passed, %d failed" % (ran - failed, failed))
    return 1 if failed or not ran else 0


if __name__ == "__main__":
    sys.exit(main())
