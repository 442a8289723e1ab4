#!/usr/bin/env python3
"""geotrace trace under MPI against threads, and a model of 10^8 paths on 1, 8 and 64 nodes.

The workload (issue 25): the 642-vertex unit icosphere with exact normals, 640 random seeds x 300
directions (192 000 paths), L = sqrt 3, the default step; once with --summary only, once with the
npy folder and the summary. 1 process x 2 threads against mpirun -np 2 x 1 thread, interleaved,
best of --repeat, each timed in wall time and in processor time (user + system of the process
and everything it started: mpirun, its ranks); mpirun's launch and the mesh's load measured
apart (a one-path batch). GEOTRACE_MPI_STATS gives rank 0's own cost (claims, window sums,
tests: its processor time outside tracing, formatting and writing its own paths), the bytes it
received and the claims. From these measurements and stated assumptions about the cluster (the
file system's bandwidth, a remote atomic's and a reduction's latency) a model of 10^8 paths on
nodes of 32 cores. Writes JSON (default bench/results/mpi.json).

    bench/bench_mpi.py --binary build-mpi/geotrace [--out FILE] [--repeat R] [--quick]
"""
import argparse
import datetime
import json
import math
import os
import pathlib
import re
import resource
import shutil
import subprocess
import tempfile
import time

from machine import cpu_model

WORKLOAD = ["icosphere:3", "--random-seeds", "640", "--directions", "300", "--length", "1.7320508", "--quiet"]
QUICK = ["icosphere:3", "--random-seeds", "20", "--directions", "30", "--length", "1.7320508", "--quiet"]
# Open MPI as root, without its banners; mpirun binds each of 2 ranks to one core.
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
MPIRUN = ["mpirun", "-q", "-np", "2"]

# The claims' sizes, as cli/mpi_trace.cpp sets them (kGuidedDivisor, kClaimSeconds,
# kClaimBytesPerThread, kClaimsPerRankPerWindow): the model replays them.
GUIDED_DIVISOR = 2
CLAIM_SECONDS = 0.25
CLAIM_BYTES_PER_THREAD = 4 * 2 ** 20
CLAIMS_PER_RANK_PER_WINDOW = 4

# The model's cluster: 10^8 paths on nodes of 32 cores, one rank of 1 thread per core (the most
# claims and the largest windows). Assumed, not measured here:
PATHS_AT_SCALE = 10 ** 8
CORES_PER_NODE = 32
NODES = (1, 8, 64)
FS_BYTES_PER_S = 50e9           # a parallel file system's aggregate write bandwidth (Lustre, GPFS; mid-size)
CLIENT_BYTES_PER_S = 5e9        # what one node's client writes to it
REMOTE_ATOMIC_S = 3e-6          # one MPI_Fetch_and_op + flush to rank 0 over InfiniBand (RDMA atomic)
ATOMICS_PER_S = 5e6             # rank 0's network card serves at most this many, one after another
REDUCE_LATENCY_S = 5e-6         # a reduction's latency per doubling of the ranks
REDUCE_BYTES_PER_S = 5e9        # and its bandwidth per rank
LAUNCH_S_AT_SCALE = {1: 0.5, 8: 1.0, 64: 2.0}  # mpirun/srun start and mesh load, not in the speed-up


def outputs(kind, folder):
    """The output options of each measured kind."""
    if kind == "summary":
        return ["--summary", f"{folder}/s.csv"]
    return ["--format", "npy", "--out", f"{folder}/p", "--summary", f"{folder}/s.csv"]


def folder_bytes(folder):
    return sum(f.stat().st_size for f in pathlib.Path(folder).rglob("*") if f.is_file())


def run(cmd, env=None):
    """Wall seconds, processor seconds (user + system of the command and its descendants), stderr."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, env={**os.environ, **(env or {})}, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"bench_mpi: {' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return elapsed, cpu, done.stderr


def best(runs):
    """The run of least wall time."""
    return min(runs, key=lambda r: r[0])


STATS = re.compile(r"ranks (\d+) paths (\d+) claims (\d+) windows (\d+) bytes_to_rank0 (\d+) "
                   r"rank0_coordination_s ([0-9.]+) rank0_claim_s ([0-9.]+) rank0_write_s ([0-9.]+)")


def claims_at_scale(paths, ranks, s_per_path, bytes_per_path):
    """The claims of a batch as cli/mpi_trace.cpp sizes them, replayed (ranks of 1 thread)."""
    by_time = max(1, int(CLAIM_SECONDS / s_per_path))
    by_bytes = max(1, int(CLAIM_BYTES_PER_THREAD / max(bytes_per_path, 1.0)))
    cap = min(by_time, by_bytes)
    left, claims = paths, 0
    while left > 0:
        guided = -(-left // (GUIDED_DIVISOR * ranks))
        size = max(1, min(guided, cap))
        if size == cap and guided > cap:  # a run of capped claims at once
            n = (left - GUIDED_DIVISOR * ranks * cap) // cap + 1
            claims += n
            left -= n * cap
            continue
        claims += 1
        left -= size
    return claims + ranks  # every rank's last claim finds nothing


def model_row(r, nodes):
    """10^8 paths on `nodes` nodes: the time of each part and what bounds the run."""
    ranks = nodes * CORES_PER_NODE
    s_per_path = r["core_s_per_path"]
    claims = claims_at_scale(PATHS_AT_SCALE, ranks, s_per_path, r["output_bytes_per_path"])
    windows = math.ceil(claims / (CLAIMS_PER_RANK_PER_WINDOW * ranks))
    window_bytes = CLAIMS_PER_RANK_PER_WINDOW * ranks * r["slot_bytes"]
    tracing = PATHS_AT_SCALE * s_per_path / ranks
    # A rank's own claims, each a remote atomic (one node: shared memory, as measured), and the
    # atomics rank 0's card serves one after another.
    claim_latency = r["claim_s_per_claim"] if nodes == 1 else REMOTE_ATOMIC_S
    claiming = max(claims / ranks * claim_latency, claims / ATOMICS_PER_S)
    # Every rank takes part in every window's sum.
    summing = windows * (REDUCE_LATENCY_S * math.log2(max(ranks, 2)) + 2 * window_bytes / REDUCE_BYTES_PER_S)
    # Testing the windows, per second of the run (measured: rank 0's coordination outside claims).
    testing = tracing * r["rank0_testing_share"]
    computing = tracing + claiming + summing + testing
    written = PATHS_AT_SCALE * r["output_bytes_per_path"]
    writing = written / min(FS_BYTES_PER_S, nodes * CLIENT_BYTES_PER_S)
    # Writes overlap the tracing (every window is written as soon as it is summed); the last
    # window's claims (a 2 x ranks-th of what is left, the guided tail) are written after.
    bounds = {"tracing": tracing, "claims": claiming, "window sums": summing, "tests": testing,
              "file system": writing}
    time_s = max(computing, writing)
    limit = "file system" if writing > computing else "tracing"
    return {"output": r["output"], "nodes": nodes, "cores": ranks, "claims": claims, "windows": windows,
            "paths_per_claim": PATHS_AT_SCALE / claims, "time_s": time_s, "computing_s": computing,
            "limited_by": limit, "parts_s": bounds,
            "launch_and_load_s": LAUNCH_S_AT_SCALE[nodes]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--binary", required=True, help="geotrace built with GEOTRACE_MPI=ON")
    parser.add_argument("--out", default=str(pathlib.Path(__file__).parent / "results" / "mpi.json"))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="a 600-path workload, one run (smoke test)")
    args = parser.parse_args()
    binary = str(pathlib.Path(args.binary).resolve())
    workload = QUICK if args.quick else WORKLOAD
    paths = 600 if args.quick else 192000
    repeat = 1 if args.quick else args.repeat
    tmp = pathlib.Path(tempfile.mkdtemp())
    try:
        # Launch and mesh load alone: a one-path batch.
        tiny = ["icosphere:3", "--seed", "v:0", "--angle", "0", "--length", "0.01", "--quiet", "--summary"]
        launch = best([run([*MPIRUN, binary, "trace", *tiny, str(tmp / "t.csv"), "--threads", "1"], MPI_ENV)
                       for _ in range(repeat)])
        alone = best([run([binary, "trace", *tiny, str(tmp / "t.csv"), "--threads", "1"]) for _ in range(repeat)])
        rows = []
        for kind in ("summary", "npy"):
            one = [binary, "trace", *workload, "--threads", "2"]
            sharded = [*MPIRUN, binary, "trace", *workload, "--threads", "1"]
            runs = {"one": [], "ranks": []}
            stats = None
            for _ in range(repeat):  # interleaved: the machine's load falls on both alike
                for name, cmd, env in (("one", one, None), ("ranks", sharded, {**MPI_ENV, "GEOTRACE_MPI_STATS": "1"})):
                    d = tmp / name
                    shutil.rmtree(d, ignore_errors=True)
                    d.mkdir()
                    result = run(cmd + outputs(kind, d), env)
                    runs[name].append(result)
                    if name == "ranks":
                        m = STATS.search(result[2])
                        if not m:
                            raise SystemExit("bench_mpi: no GEOTRACE_MPI_STATS line from rank 0: " + result[2])
                        stats = m
                        written = folder_bytes(d)
            if subprocess.run(["diff", "-r", str(tmp / "one"), str(tmp / "ranks")], capture_output=True).returncode:
                raise SystemExit(f"bench_mpi: {kind}: the ranks' output differs from one process's")
            (w1, c1, _), (w2, c2, _) = best(runs["one"]), best(runs["ranks"])
            ranks, claims, windows, to_rank0 = int(stats[1]), int(stats[3]), int(stats[4]), int(stats[5])
            coordination, claim_s = float(stats[6]), float(stats[7])
            buffers = 1 if kind == "summary" else 21  # written buffers: the summary; the npy files and the summary
            rows.append({
                "output": kind, "paths": paths,
                "one_process_2_threads": {"wall_s": w1, "cpu_s": c1, "runs": [r[:2] for r in runs["one"]]},
                "two_ranks_1_thread": {"wall_s": w2, "cpu_s": c2, "runs": [r[:2] for r in runs["ranks"]]},
                "wall_ratio": w2 / w1, "cpu_ratio": c2 / c1,
                "wall_ratio_after_launch": (w2 - launch[0]) / (w1 - alone[0]),
                "cpu_ratio_after_launch": (c2 - launch[1]) / (c1 - alone[1]),
                "claims": claims, "windows": windows, "paths_per_claim": paths / claims,
                "bytes_to_rank0": to_rank0, "bytes_to_rank0_per_path": to_rank0 / paths,
                "output_bytes_per_path": written / paths,
                "rank0_coordination_s": coordination, "rank0_us_per_path": 1e6 * coordination / paths,
                "claim_s_per_claim": claim_s / max(1, claims // ranks),
                "rank0_testing_share": max(0.0, coordination - claim_s) / w2,
                "slot_bytes": 8 * (buffers + 3),
                "core_s_per_path": 2 * (w1 - alone[0]) / paths})
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    model = [model_row(r, n) for r in rows for n in NODES]
    for r in rows:
        at = {m["nodes"]: m for m in model if m["output"] == r["output"]}
        r["model_speedup_1_to_64_nodes"] = at[1]["time_s"] / at[64]["time_s"]
        # Below the file system's bandwidth: what the ranks' own work allows.
        r["model_speedup_1_to_64_nodes_computing"] = at[1]["computing_s"] / at[64]["computing_s"]
    doc = {"benchmark": "geotrace trace under mpirun, sphere 642 V (exact normals), "
                        + ("20 x 30" if args.quick else "640 random seeds x 300 directions") + ", L = sqrt 3, default step",
           "machine": {"cpu": cpu_model(), "cores": os.cpu_count(),
                       "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")},
           "mpi": subprocess.run(["mpirun", "--version"], capture_output=True, text=True).stdout.splitlines()[0],
           "load_average": os.getloadavg()[0], "best_of": repeat,
           "launch_and_load": {"mpirun -np 2": {"wall_s": launch[0], "cpu_s": launch[1]},
                               "one process": {"wall_s": alone[0], "cpu_s": alone[1]}},
           "targets": {"wall_ratio": 1.15, "cpu_ratio": 1.10, "rank0_us_per_path": 0.1,
                       "model_speedup_1_to_64_nodes": 50},
           "rows": rows,
           "model": {"paths": PATHS_AT_SCALE, "cores_per_node": CORES_PER_NODE, "ranks_per_core": 1,
                     "assumed": {"fs_bytes_per_s": FS_BYTES_PER_S, "client_bytes_per_s": CLIENT_BYTES_PER_S,
                                 "remote_atomic_s": REMOTE_ATOMIC_S, "atomics_per_s": ATOMICS_PER_S,
                                 "reduce_latency_s": REDUCE_LATENCY_S, "reduce_bytes_per_s": REDUCE_BYTES_PER_S,
                                 "launch_and_load_s": LAUNCH_S_AT_SCALE,
                                 "tracing": "core_s_per_path measured (one process x 2 threads, launch and load "
                                            "taken off), perfectly parallel; the speed-up leaves out launch and load"},
                     "rows": model}}
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    print("launch and load: mpirun -np 2 %.2f s wall %.2f s cpu; one process %.2f s wall %.2f s cpu"
          % (launch[0], launch[1], alone[0], alone[1]))
    for r in rows:
        one, two = r["one_process_2_threads"], r["two_ranks_1_thread"]
        print("%-8s 1 process x 2 threads %.2f s (%.2f s cpu), 2 ranks x 1 thread %.2f s (%.2f s cpu): wall x%.3f, "
              "cpu x%.3f (after launch and load x%.3f, x%.3f); %d claims, %.0f bytes to rank 0; rank 0 %.4f us/path"
              % (r["output"], one["wall_s"], one["cpu_s"], two["wall_s"], two["cpu_s"], r["wall_ratio"], r["cpu_ratio"],
                 r["wall_ratio_after_launch"], r["cpu_ratio_after_launch"], r["claims"], r["bytes_to_rank0"],
                 r["rank0_us_per_path"]))
    for m in model:
        print("%-8s %2d nodes: %7.2f s (+ %.1f s launch), %d claims, %d windows, limited by %s"
              % (m["output"], m["nodes"], m["time_s"], m["launch_and_load_s"], m["claims"], m["windows"],
                 m["limited_by"]))
    for r in rows:
        print("%-8s model speed-up 1 -> 64 nodes: x%.1f (the ranks' work alone, below the file system's bandwidth: x%.1f)"
              % (r["output"], r["model_speedup_1_to_64_nodes"], r["model_speedup_1_to_64_nodes_computing"]))


if __name__ == "__main__":
    main()
