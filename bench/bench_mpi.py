#!/usr/bin/env python3
"""geotrace trace under MPI on the seed paper's workload (the 642-vertex unit icosphere with exact
normals, 100 random vertices x 60 directions, L = sqrt 3, png1 at h/16): one process x 2 threads
against mpirun -np 2 x 1 thread (the cost of sharding on this machine's 2 cores), timed interleaved,
best of --repeat; the messages and bytes rank 0 exchanged (GEOTRACE_MPI_STATS); and from those
measurements a model of 10^8 paths on 1, 8 and 64 nodes of 32 cores, with what limits it.
Writes JSON (default bench/results/mpi.json).

    bench/bench_mpi.py --binary build-mpi/geotrace [--out FILE] [--repeat R] [--quick]
"""
import argparse
import datetime
import json
import os
import pathlib
import re
import shutil
import subprocess
import tempfile
import time

from machine import cpu_model

WORKLOAD = ["icosphere:3", "--random-seeds", "100", "--directions", "60", "--length", "1.7320508",
            "--step", "0.0625h", "--quiet"]
QUICK = ["icosphere:3", "--random-seeds", "10", "--directions", "12", "--length", "1.7320508",
         "--step", "0.0625h", "--quiet"]
# Open MPI as root, without its banners; mpirun binds each of 2 ranks to one core.
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
MPIRUN = ["mpirun", "-q", "-np", "2"]

# The model's machine: 10^8 paths on nodes of 32 cores. Assumed, not measured here:
PATHS_AT_SCALE = 10 ** 8
CORES_PER_NODE = 32
NODES = (1, 8, 64)
WRITE_BYTES_PER_S = 2e9    # one client writing one stream to a parallel file system (Lustre, GPFS): 1-3 GB/s
INGEST_BYTES_PER_S = 12e9  # what rank 0's node receives: 100 Gb/s InfiniBand (EDR)


def outputs(kind, folder):
    """The output options of each measured kind."""
    if kind == "summary":
        return ["--summary", f"{folder}/s.csv"]
    return ["--format", "npy", "--out", f"{folder}/p", "--summary", f"{folder}/s.csv"]


def folder_bytes(folder):
    return sum(f.stat().st_size for f in pathlib.Path(folder).rglob("*") if f.is_file())


def run(cmd, env=None):
    start = time.perf_counter()
    done = subprocess.run(cmd, env={**os.environ, **(env or {})}, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"bench_mpi: {' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    return elapsed, done.stderr


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--binary", required=True, help="geotrace built with GEOTRACE_MPI=ON")
    parser.add_argument("--out", default=str(pathlib.Path(__file__).parent / "results" / "mpi.json"))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="a 120-path workload, one run (smoke test)")
    args = parser.parse_args()
    binary = str(pathlib.Path(args.binary).resolve())
    workload = QUICK if args.quick else WORKLOAD
    paths = 120 if args.quick else 6000
    repeat = 1 if args.quick else args.repeat
    tmp = pathlib.Path(tempfile.mkdtemp())
    try:
        # Launch and mesh load alone: a one-path batch.
        tiny = ["icosphere:3", "--seed", "v:0", "--angle", "0", "--length", "0.01", "--quiet", "--summary"]
        launch = min(run([*MPIRUN, binary, "trace", *tiny, str(tmp / "t.csv"), "--threads", "1"], MPI_ENV)[0]
                     for _ in range(repeat))
        alone = min(run([binary, "trace", *tiny, str(tmp / "t.csv"), "--threads", "1"])[0] for _ in range(repeat))
        rows = []
        for kind in ("summary", "npy"):
            one = [binary, "trace", *workload, "--threads", "2"]
            sharded = [*MPIRUN, binary, "trace", *workload, "--threads", "1"]
            times = {"one process x 2 threads": [], "2 ranks x 1 thread": []}
            for _ in range(repeat):  # interleaved: the machine's load falls on both alike
                for name, cmd, env in (("one process x 2 threads", one, None), ("2 ranks x 1 thread", sharded, MPI_ENV)):
                    d = tmp / name.replace(" ", "_")
                    shutil.rmtree(d, ignore_errors=True)
                    d.mkdir()
                    times[name].append(run(cmd + outputs(kind, d), env)[0])
            d = tmp / "stats"
            shutil.rmtree(d, ignore_errors=True)
            d.mkdir()
            _, stderr = run(sharded + outputs(kind, d), {**MPI_ENV, "GEOTRACE_MPI_STATS": "1"})
            m = re.search(r"ranks (\d+) chunks (\d+) messages (\d+) bytes (\d+) serving_s ([0-9.]+)", stderr)
            if not m:
                raise SystemExit("bench_mpi: no GEOTRACE_MPI_STATS line from rank 0: " + stderr)
            ranks, chunks, messages, exchanged, serving = (int(m[1]), int(m[2]), int(m[3]), int(m[4]), float(m[5]))
            written = folder_bytes(d)
            t1, t2 = min(times["one process x 2 threads"]), min(times["2 ranks x 1 thread"])
            rows.append({"output": kind, "paths": paths,
                         "one_process_2_threads_s": t1, "one_process_runs_s": times["one process x 2 threads"],
                         "two_ranks_1_thread_s": t2, "two_ranks_runs_s": times["2 ranks x 1 thread"],
                         "sharded_over_one_process": t2 / t1,
                         "sharded_over_one_process_after_launch": (t2 - launch) / t1,
                         "chunks": chunks, "paths_per_chunk": paths / chunks,
                         "messages_per_path": messages / paths, "bytes_to_rank0_per_path": exchanged / paths,
                         "output_bytes_per_path": written / paths,
                         "rank0_serving_s": serving, "rank0_serving_us_per_path": 1e6 * serving / paths,
                         "core_s_per_path": 2 * t1 / paths})
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    model = []
    for r in rows:
        for nodes in NODES:
            limits = {
                "tracing": PATHS_AT_SCALE * r["core_s_per_path"] / (CORES_PER_NODE * nodes),
                "rank 0 serving": PATHS_AT_SCALE * r["rank0_serving_us_per_path"] * 1e-6,
                "rank 0 writing": PATHS_AT_SCALE * r["output_bytes_per_path"] / WRITE_BYTES_PER_S,
                "rank 0 network": PATHS_AT_SCALE * r["bytes_to_rank0_per_path"] / INGEST_BYTES_PER_S,
            }
            limit = max(limits, key=limits.get)
            model.append({"output": r["output"], "nodes": nodes, "cores": nodes * CORES_PER_NODE,
                          "time_s": limits[limit], "limited_by": limit,
                          "bounds_s": limits, "tracing_share": limits["tracing"] / limits[limit]})
    doc = {"benchmark": "geotrace trace under mpirun, sphere 642 V (exact normals), "
                        + ("10 x 12" if args.quick else "100 vertices x 60 directions") + ", L = sqrt 3, h/16",
           "machine": {"cpu": cpu_model(), "cores": os.cpu_count(),
                       "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")},
           "mpi": subprocess.run(["mpirun", "--version"], capture_output=True, text=True).stdout.splitlines()[0],
           "load_average": os.getloadavg()[0], "best_of": repeat,
           "launch_and_load_s": {"mpirun -np 2": launch, "one process": alone},
           "rows": rows,
           "model": {"paths": PATHS_AT_SCALE, "cores_per_node": CORES_PER_NODE,
                     "assumed": {"write_bytes_per_s": WRITE_BYTES_PER_S, "ingest_bytes_per_s": INGEST_BYTES_PER_S,
                                 "tracing": "core_s_per_path from one process x 2 threads, perfectly parallel",
                                 "rank 0 serving": "rank0_serving_us_per_path: the serving thread's processor time "
                                                   "at this chunk size (16 paths), serial"},
                     "rows": model}}
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    for r in rows:
        print("%-8s 1 process x 2 threads %.2f s, 2 ranks x 1 thread %.2f s (x%.2f, x%.2f after the launch); %.3f "
              "messages, %.0f bytes to rank 0 per path; rank 0 serving %.1f us/path"
              % (r["output"], r["one_process_2_threads_s"], r["two_ranks_1_thread_s"], r["sharded_over_one_process"],
                 r["sharded_over_one_process_after_launch"],
                 r["messages_per_path"], r["bytes_to_rank0_per_path"], r["rank0_serving_us_per_path"]))
    for m in model:
        print("%-8s %2d nodes: %8.0f s, limited by %s" % (m["output"], m["nodes"], m["time_s"], m["limited_by"]))


if __name__ == "__main__":
    main()
