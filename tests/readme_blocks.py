#!/usr/bin/env python3
"""Runs the code blocks of a page of documentation as a user pastes them, from a fresh folder.

    tests/readme_blocks.py PAGE.md BUILD_DIR      (README.md, docs/cli.md, docs/python.md, ...)

The fresh folder stands for the repository root: `examples/` is the repository's, `build/` the
build folder (also first on PATH, so `geotrace` is the build's program), and `../shared/data/meshes`
the shared meshes (GEOTRACE_SHARED_MESHES, else the folder beside the checkout). One folder serves
a whole page, so a block may read what an earlier block of the page wrote.

Only fenced blocks are examples. Each ```python block is written to a file and run with the
interpreter that runs this script (ctest: the one the module is built for), with the build's module
on PYTHONPATH; each ```sh (or bash, shell) block runs with `bash -euo pipefail`. Left out, each with
a line saying why:
  - the two commands of "Install and run" (`.ci/install-deps`: CI runs them; they install and build),
    other builds (`cmake -S`), cluster runs (`mpirun`) and Slurm scripts (`#!/bin/bash`);
  - benchmarks (`bench/...` and `build/bench_*`): they run for minutes and write bench/results/ of
    the repository; bench/run runs every one;
  - blocks that read ../shared/data/meshes when it does not exist (a failure instead under
    GEOTRACE_REQUIRE_SHARED=1, as for the C++ tests);
  - C++ and CMake blocks (examples/consumer is that code, built against the installed package by CI),
    and blocks that are not code (formulas, diagrams).
Exits 1 naming the block's line when a block fails, 77 (ctest: skipped) when every block was left
out, else 0. The folder is removed unless a block failed."""
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = "../shared/data/meshes"
SKIP = (("install-deps", "one of the two commands of \"Install and run\", which CI runs (they install and build)"),
        ("cmake -S", "a build of its own"),
        ("pip install", "a pip build of its own (.ci/run installs the package with pip into a fresh venv)"),
        ("ppr:", "a cluster run"),
        ("mpirun", "a run under MPI (ctest -L mpi runs this page's blocks with --mpi, in the MPI build)"),
        ("#!/bin/bash", "a Slurm script"),
        ("bench/", "a benchmark: it runs for minutes and writes bench/results/ (bench/run runs every one)"),
        ("build/bench_", "a benchmark: it runs for minutes and writes bench/results/ (bench/run runs every one)"))
KINDS = {"python": "python", "sh": "shell", "bash": "shell", "shell": "shell", "cpp": "cpp", "c++": "cpp",
         "cmake": "cmake"}
TIMEOUT_S = 600


def blocks(text):
    """(line of the first code line, kind, code) for every fenced block, indented ones (in list items) too."""
    lines = text.split("\n")
    n, found = 0, []
    while n < len(lines):
        fence = re.match(r"(\s*)```\s*([\w+-]*)", lines[n])
        if not fence:
            n += 1
            continue
        indent, end = len(fence.group(1)), n + 1
        while end < len(lines) and not lines[end].lstrip().startswith("```"):
            end += 1
        kind = KINDS.get(fence.group(2).lower(), "text" if not fence.group(2) else fence.group(2))
        found.append((n + 2, kind, "\n".join(line[indent:] for line in lines[n + 1:end])))
        n = end + 1
    return found


def fresh_folder(build):
    """A temporary folder laid out like the repository root, and the shared meshes' place beside it."""
    top = tempfile.mkdtemp(prefix="geotrace-docs-")
    work = os.path.join(top, "main")
    os.mkdir(work)
    os.symlink(os.path.join(REPO, "examples"), os.path.join(work, "examples"))
    os.symlink(build, os.path.join(work, "build"))
    shared = os.environ.get("GEOTRACE_SHARED_MESHES") or os.path.join(os.path.dirname(REPO), "shared", "data", "meshes")
    has_shared = os.path.isdir(shared)
    if has_shared:
        os.makedirs(os.path.join(top, "shared", "data"))
        os.symlink(os.path.abspath(shared), os.path.join(top, "shared", "data", "meshes"))
    return work, has_shared


def run(command, work, env):
    """(exit code, output, seconds); on a timeout the block's whole process group is stopped."""
    start = time.monotonic()
    child = subprocess.Popen(command, cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, start_new_session=True)
    try:
        output, _ = child.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        output, _ = child.communicate()
        output += "\n(stopped after %d s)" % TIMEOUT_S
    return child.returncode, output, time.monotonic() - start


def main():
    page, build = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    mpi = sys.argv[3:] == ["--mpi"]  # BUILD is a GEOTRACE_MPI build: its mpirun blocks run, as build-mpi/
    name = os.path.relpath(page, REPO)
    work, has_shared = fresh_folder(build)
    if mpi:
        os.symlink(build, os.path.join(work, "build-mpi"))
    require_shared = os.environ.get("GEOTRACE_REQUIRE_SHARED") == "1"
    env = dict(os.environ, PATH=build + os.pathsep + os.environ["PATH"], PYTHONPATH=os.path.join(build, "python"))
    if mpi:  # Open MPI as root (CI), and more ranks than cores where a block asks for them
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
    passed = failed = left_out = 0
    for line, kind, code in blocks(open(page, encoding="utf-8").read()):
        why = next((reason for needle, reason in SKIP if needle in code and not (mpi and needle == "mpirun")), None)
        if kind in ("cpp", "cmake"):
            why = "C++/CMake: examples/consumer is that code, built against the installed package and run by CI"
        elif kind not in ("python", "shell"):
            why = "not code (%s)" % kind
        elif why is None and SHARED in code and not has_shared:
            if require_shared:
                failed += 1
                print("%s line %d: FAILED: it reads %s, which is missing (GEOTRACE_REQUIRE_SHARED=1)" % (name, line, SHARED))
                continue
            why = "it reads %s, which is not beside this checkout" % SHARED
        if why:
            left_out += 1
            print("%s line %d: left out, %s" % (name, line, why))
            continue
        if kind == "python":
            script = os.path.join(work, "block_line_%d.py" % line)
            with open(script, "w", encoding="utf-8") as f:
                f.write(code + "\n")
            command = [sys.executable, os.path.basename(script)]
        else:
            command = ["bash", "-euo", "pipefail", "-c", code]
        status, output, seconds = run(command, work, env)
        if status != 0:
            failed += 1
            print("%s line %d: the %s block FAILED (exit %d, %.1f s):\n%s" % (name, line, kind, status, seconds,
                                                                            output[-4000:]))
        else:
            passed += 1
            print("%s line %d: the %s block ran (%.1f s)" % (name, line, kind, seconds))
    print("%s: %d passed, %d failed, %d left out" % (name, passed, failed, left_out))
    if failed:
        print("%s: the blocks' folder is kept for a look: %s" % (name, work))
        return 1
    shutil.rmtree(os.path.dirname(work))
    return 0 if passed else 77


if __name__ == "__main__":
    sys.exit(main())
