#!/usr/bin/env python3
"""The paper benchmark's smoke run (a ctest, bench/CMakeLists.txt):

    bench/smoke_test.py BENCH_PAPER

bench_paper --quick writes every result file as valid JSON with the keys the paper's tables and
figures need and finite numbers; bench/summarize.py turns them into summary.md and the plot tables;
a bad option is a usage error (exit 2). Without the shared mesh folder bench_paper skips (exit 77,
one line saying why) and so does this test. The numbers of the full benchmark (bench/run) are never
checked by a test.
"""

import json
import math
import os
import subprocess
import sys
import tempfile

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
    return ok


def numbers(row, keys, where):
    """Every key present and a finite number."""
    for key in keys:
        v = row.get(key)
        check(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v),
              "%s: %s missing or not a finite number in %s" % (where, key, json.dumps(row)[:200]))


def read(folder, name):
    path = os.path.join(folder, name)
    if not check(os.path.exists(path), "%s was not written" % name):
        return {}
    with open(path) as f:
        return json.load(f)


SURFACES = ("sphere", "ellipsoid", "hyperboloid", "torus")
PAPER_STEPS = ("h/2", "h/4", "h/8", "h/16", "adaptive")
AUTO_STEPS = ("auto 1e-4h", "auto 1e-5h", "auto 1e-6h", "auto 1e-7h", "auto 1e-8h", "auto 1e-9h")


def check_table1(t1):
    rows = t1.get("rows", [])
    cells = []
    for row in rows:
        method = row.get("method")
        check(method in ("png1", "straightest"), "table1.json: method %r" % method)
        numbers(row, ["vertices", "faces", "h", "time_s", "us_per_path", "steps_per_path", "deviation", "deviation_max"],
                "table1.json")
        if method == "png1":
            numbers(row, ["delta_L", "steps_per_second", "deviation_flat", "step_error"], "table1.json")
            if row["step"] in PAPER_STEPS:
                numbers(row, ["paper_delta_L", "paper_time_s"], "table1.json")
            if row.get("control") == "automatic":
                numbers(row, ["tolerance_in_h", "tolerance"], "table1.json")
            cells.append(row["surface"] + " " + row["step"])
    for surface in SURFACES:
        for step in PAPER_STEPS + AUTO_STEPS:
            check(cells.count(surface + " " + step) == 1, "table1.json: png1 %s %s not exactly once" % (surface, step))
    expected = len(SURFACES) * (len(PAPER_STEPS) + len(AUTO_STEPS) + 1)
    check(len(rows) == expected, "table1.json: %d rows, not 4 surfaces x (5 paper steps + 6 tolerances + straightest)"
          % len(rows))
    auto = t1.get("automatic_step", {})
    numbers(auto, ["sphere_deviation", "sphere_time_over_straightest", "torus_deviation_over_h16"],
            "table1.json automatic_step")
    numbers(auto.get("h16_sphere", {}), ["us_per_path", "paper_us_per_path", "speedup_vs_baseline"],
            "table1.json automatic_step h16_sphere")
    for surface in SURFACES:
        numbers(auto.get("surfaces", {}).get(surface, {}), ["deviation_over_h16", "time_over_straightest"],
                "table1.json automatic_step " + surface)


def check_costs(costs):
    parts = costs.get("parts", [])
    check(len(parts) > 0, "costs.json: no parts")
    for p in parts:
        numbers(p, ["ns"], "costs.json")


def check_figures(f8, f13, f16):
    check(len(f8.get("rows", [])) > 0, "fig8.json: no rows")
    for row in f8.get("rows", []):
        numbers(row, ["faces", "h", "step_length", "time_s", "steps_per_second"], "fig8.json")
    check(len(f13.get("rows", [])) > 0, "fig13.json: no rows")
    for row in f13.get("rows", []):
        numbers(row, ["h", "gap_area", "delta_L", "surface_distance_max", "deviation"], "fig13.json")
    for surface in ("sphere", "ellipsoid", "parabolic_cylinder", "hyperboloid", "torus"):
        if check(surface in f13.get("orders", {}), "fig13.json: no orders for " + surface):
            numbers(f13["orders"][surface], ["gap_area", "delta_L"], "fig13.json orders")
    check(len(f16.get("geodesics", [])) > 0, "fig16.json: no geodesics")
    for g in f16.get("geodesics", []):
        for c in g["curves"]:
            numbers(c, ["length", "gap_area", "mean_distance"], "fig16.json")
            check(len(c.get("profile", [])) >= 2, "fig16.json: a profile of fewer than 2 points")


def check_throughput(tp):
    numbers(tp.get("tracing", {}), ["steps_per_second_per_core", "paths_per_second_1_thread",
                                    "paths_per_second_2_threads", "speed_vs_paper_per_core"], "throughput.json")
    pre = tp.get("preprocessing", {})
    check(len(pre.get("rows", [])) > 0, "throughput.json: no preprocessing rows")
    for row in pre.get("rows", []):
        numbers(row, ["faces", "make_model_s", "bytes_per_face"], "throughput.json")
    numbers(pre.get("growth", {}), ["time_exponent", "memory_exponent"], "throughput.json growth")


def check_summary(folder):
    run = subprocess.run([sys.executable, os.path.join(HERE, "summarize.py"), folder, "--plot-data",
                          os.path.join(folder, "plot")], capture_output=True, text=True)
    if not check(run.returncode == 0, "summarize.py exited %d: %s" % (run.returncode, run.stderr.strip())):
        return
    with open(os.path.join(folder, "summary.md")) as f:
        md = f.read()
    check("## Table 1" in md, "summary.md has no Table 1")
    check("**Accuracy**" in md, "summary.md has no accuracy target")
    check("**Automatic step**" in md, "summary.md has no automatic step target")
    for name in ("fig8.dat", "fig13.dat", "fig16_0.dat", "pareto.dat", "counts.gp"):
        check(os.path.exists(os.path.join(folder, "plot", name)), "summarize.py wrote no plot/" + name)


def main():
    bench_paper = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="geotrace-bench-smoke-") as folder:
        run = subprocess.run([bench_paper, "--quick", "--out", folder], capture_output=True, text=True)
        if run.returncode == SKIP:
            print(run.stdout.strip())
            return SKIP
        if run.returncode != 0:
            print("bench_paper --quick exited %d:\n%s%s" % (run.returncode, run.stdout, run.stderr))
            return 1
        check_table1(read(folder, "table1.json"))
        check_figures(read(folder, "fig8.json"), read(folder, "fig13.json"), read(folder, "fig16.json"))
        check_throughput(read(folder, "throughput.json"))
        check_costs(read(folder, "costs.json"))
        check_summary(folder)
        bad = subprocess.run([bench_paper, "--no-such-option"], capture_output=True)
        check(bad.returncode == 2, "bench_paper --no-such-option exited %d, not 2" % bad.returncode)
    for f in failures:
        print("FAILED: " + f)
    print("bench_paper smoke run: %s" % ("%d checks failed" % len(failures) if failures else "all checks pass"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
