#!/usr/bin/env python3
"""The Python module on the seed paper's workload: the 642-vertex unit icosphere with exact
normals, 100 random vertices x 60 directions, L = sqrt 3, png1 at h/16, png1 with the
automatic step and straightest, traced (a) by one Model.trace call on 1 and 2 threads and (b) by a Python loop of
GeodesicTracer.trace_geodesic_from_vertex calls (potpourri3d's interface, one path a call).
Reports paths/s and writes JSON (default bench/results/python.json). Best of --repeat runs.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--out FILE] [--repeat R] [--quick]
"""
import argparse
import datetime
import json
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python" / "tests"))
from conftest import icosphere  # noqa: E402  (the test suite's icosphere: one definition)

import geotrace  # noqa: E402
from machine import cpu_model  # noqa: E402  (bench/machine.py, beside this file)

L = 3 ** 0.5


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), times, out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parent / "results" / "python.json"))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="10 seeds x 6 directions (a smoke run)")
    args = parser.parse_args()

    V, F, N = icosphere(3)
    model = geotrace.Model(V, F, N)
    n_seeds, n_dirs = (10, 6) if args.quick else (100, 60)
    seeds = np.random.default_rng(1).choice(len(V), n_seeds, replace=False)
    count = n_seeds * n_dirs
    rows = []
    for method, step in (("png1", "0.0625h"), ("png1", "auto"), ("straightest", "0.0625h")):
        for threads in (1, 2):
            t, runs, batch = best(lambda: model.trace(seeds, length=L, n_directions=n_dirs, step=step, method=method,
                                                      threads=threads), args.repeat)
            rows.append({"api": "Model.trace", "method": method, "step": step, "threads": threads, "paths": count,
                         "time_s": t, "time_s_runs": runs, "paths_per_s": count / t, "points": int(len(batch.points))})
        # The loop: the same geodesics, one call each, with the batch's unit tangents scaled to
        # length L (potpourri3d's convention: the length is the direction's norm).
        tracer = geotrace.GeodesicTracer(V, F, N=N, method=method, step=step)
        starts, dirs = seeds[batch.seed], batch.direction_xyz * L

        def loop():
            return [tracer.trace_geodesic_from_vertex(int(s), d) for s, d in zip(starts, dirs)]

        t, runs, polylines = best(loop, args.repeat)
        # the same paths up to round-off (the loop's tangent is L d projected again)
        gap = max(np.abs(p[-1] - batch[i].points[-1]).max() for i, p in enumerate(polylines))
        rows.append({"api": "GeodesicTracer loop", "method": method, "step": step, "threads": 1, "paths": count,
                     "time_s": t, "time_s_runs": runs, "paths_per_s": count / t, "max_end_point_gap_to_batch": gap})
    for i in range(0, len(rows), 3):
        rows[i]["batch_over_loop"] = rows[i]["paths_per_s"] / rows[i + 2]["paths_per_s"]
        rows[i + 1]["speedup_2_threads"] = rows[i + 1]["paths_per_s"] / rows[i]["paths_per_s"]
    doc = {"benchmark": "python module, sphere 642 V (exact normals), %d vertices x %d directions, L = sqrt 3"
                        % (n_seeds, n_dirs),
           "machine": {"cpu": cpu_model(), "cores": os.cpu_count(),
                       "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")},
           "load_average": os.getloadavg()[0], "best_of": args.repeat, "rows": rows}
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    for r in rows:
        print("%-20s %-11s %-8s %d thread(s): %8.0f paths/s (%.3f s)" % (r["api"], r["method"], r["step"], r["threads"],
                                                                          r["paths_per_s"], r["time_s"]))


if __name__ == "__main__":
    main()
