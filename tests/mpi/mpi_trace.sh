#!/usr/bin/env bash
# geotrace trace under mpirun (a GEOTRACE_MPI build), against one process of the same binary:
#   mpi_trace.sh BINARY same NP   every format (json, csv, obj, npy, --summary, standard output and
#                                 /dev/stdout) byte-identical for NP ranks with --threads 1 and 2, on
#                                 a closed and an open surface, grids of seeds x directions and --jobs
#                                 files, with --tangents, and a batch of many claims and windows
#   mpi_trace.sh BINARY errors    bad input and usage errors: one "geotrace:" line, exit 1 or 2, no file,
#                                 also when only rank 1 finds the error
#   mpi_trace.sh BINARY killed    kill -9 of one rank mid-run (rank 1, then rank 0; files, the npy
#                                 folder, standard output): mpirun fails, no output and no temporary left
set -uo pipefail
binary=$(realpath "$1")
mode=$2
# As root, Open MPI refuses to start without these; -q drops its banners; 2 cores run 3 ranks
# only oversubscribed; bound to one core each (mpirun's default for up to 2 ranks) a rank's
# --threads 2 would get one thread.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpirun=(mpirun -q --oversubscribe --bind-to none)
work=$(mktemp -d) inputs=$(mktemp -d)
trap 'rm -rf "$work" "$inputs"' EXIT
cd "$work"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# Paired jobs (--jobs), read by every rank: on the sphere vertex, face and point seeds with vectors
# and angles, some lines with their own LENGTH, the others --length's; on the Moebius band every
# line with its own, so no --length (and the paths that cross its seam carry their normal across).
for i in $(seq 0 119); do
  case $((i % 3)) in
    0) echo "v:$((i * 7 % 642)) angle:$((i * 37 % 360)) 0.$((i % 9 + 1))" ;;
    1) echo "f:$((i * 11 % 1280)):0.2,0.3,0.5 1,$((i % 4)),0.5   # the default length" ;;
    2) echo "p:0,0.6,0.8 angle:$i 2.$((i % 7))" ;;
  esac
done >"$inputs/sphere_jobs.txt"
for i in $(seq 0 79); do echo "v:$((i * 5 % 96)) angle:$((i * 23 % 360)) $((i % 4 + 1)).5"; done >"$inputs/moebius_jobs.txt"

# The batches: the seed paper's sphere (all paths reach their length) and a Moebius band (paths end
# on its boundary), png1 at a fixed step and with automatic steps; then the same surfaces' jobs
# files, with a tangent per point.
batches=("icosphere:3 --random-seeds 12 --directions 10 --length 1.7320508 --step 0.0625h"
         "moebius:48,0.3 --random-seeds 10 --directions 8 --length 3"
         "icosphere:3 --jobs $inputs/sphere_jobs.txt --length 1.2 --step 0.0625h --tangents"
         "moebius:48,0.3 --jobs $inputs/moebius_jobs.txt --tangents"
         # 6000 paths, 0.4 M points: tens of claims and windows per run, OBJ vertex numbers of 1 to 6 digits
         "icosphere:3 --random-seeds 100 --directions 60 --length 3 --step 0.25h")

same() {
  local np=$1
  for b in "${!batches[@]}"; do
    local batch=${batches[$b]}
    "$binary" trace $batch --threads 2 --quiet --out one.json --summary one.csv || fail "one process: $batch"
    "$binary" trace $batch --threads 2 --quiet --out one.obj || fail "one process obj"
    "$binary" trace $batch --threads 2 --quiet --out one_points.csv || fail "one process csv"
    "$binary" trace $batch --threads 2 --quiet --format npy --out one_npy || fail "one process npy"
    for threads in 1 2; do
      local tag="batch $b, -np $np, --threads $threads"
      "${mpirun[@]}" -np "$np" "$binary" trace $batch --threads $threads --quiet --out mpi.json --summary mpi.csv ||
        fail "$tag: json + summary exit $?"
      "${mpirun[@]}" -np "$np" "$binary" trace $batch --threads $threads --quiet --out mpi.obj || fail "$tag: obj"
      "${mpirun[@]}" -np "$np" "$binary" trace $batch --threads $threads --quiet --out mpi_points.csv || fail "$tag: csv"
      "${mpirun[@]}" -np "$np" "$binary" trace $batch --threads $threads --quiet --format npy --out mpi_npy ||
        fail "$tag: npy"
      cmp -s one.json mpi.json || fail "$tag: json differs"
      cmp -s one.csv mpi.csv || fail "$tag: summary differs"
      cmp -s one.obj mpi.obj || fail "$tag: obj differs"
      cmp -s one_points.csv mpi_points.csv || fail "$tag: csv differs"
      diff -r one_npy mpi_npy >/dev/null || fail "$tag: npy differs"
      rm -rf mpi.* mpi_*
    done
    # Standard output, by the straightest method, and OBJ to /dev/stdout.
    "${mpirun[@]}" -np "$np" "$binary" trace $batch --threads 1 --method straightest >mpi_stdout.json ||
      fail "batch $b, -np $np: stdout"
    "$binary" trace $batch --method straightest >one_stdout.json
    cmp -s one_stdout.json mpi_stdout.json || fail "batch $b, -np $np: standard output differs"
    "${mpirun[@]}" -np "$np" "$binary" trace $batch --threads 1 --quiet --format obj --out /dev/stdout >mpi_stdout.obj ||
      fail "batch $b, -np $np: /dev/stdout"
    cmp -s one.obj mpi_stdout.obj || fail "batch $b, -np $np: obj on /dev/stdout differs"
    rm -rf one.* one_* mpi_stdout.*
  done
  [ -n "$(ls -A)" ] && fail "files left behind: $(ls -A)"
}

# A failing run under mpirun: exit code $1, exactly one line on stderr, "geotrace: ..." , no file.
expect_error() {
  local code=$1
  shift
  "${mpirun[@]}" -np 2 "$binary" trace "$@" 2>err.txt >out.txt
  local got=$?
  [ "$got" = "$code" ] || fail "$*: exit $got, expected $code"
  [ "$(wc -l <err.txt)" = 1 ] && grep -q '^geotrace: ' err.txt || fail "$*: stderr was: $(cat err.txt)"
  [ -s out.txt ] && fail "$*: wrote to standard output"
  rm -f err.txt out.txt
  [ -n "$(ls -A)" ] && fail "$*: left $(ls -A)"
  rm -rf ./* ./.[!.]*
}

# A --$1 file (one line, $2) that rank 0 reads and rank 1 cannot (a node without it): exit 1, rank
# 0 prints rank 1's one line, no file; the rest of the arguments are the trace's other options.
unreadable_on_rank_1() {
  local kind=$1 line=$2
  shift 2
  echo "$line" >"$kind.txt"
  "${mpirun[@]}" -np 1 "$binary" trace icosphere:2 --"$kind" "$kind.txt" "$@" --length 1 --out e.json : \
    -np 1 "$binary" trace icosphere:2 --"$kind" elsewhere.txt "$@" --length 1 --out e.json 2>err.txt
  local got=$?
  [ "$got" = 1 ] || fail "a $kind file rank 1 cannot read: exit $got"
  [ "$(cat err.txt)" = "geotrace: error: elsewhere.txt: cannot read the $kind file" ] ||
    fail "a $kind file rank 1 cannot read: stderr was: $(cat err.txt)"
  [ -e e.json ] && fail "a $kind file rank 1 cannot read: e.json written"
  rm -f "$kind.txt" err.txt
  [ -n "$(ls -A)" ] && fail "a $kind file rank 1 cannot read: left $(ls -A)"
}

errors() {
  local ok="icosphere:2 --seed v:1 --directions 3 --length 1"
  expect_error 1 icosphere:2 --seed v:99999 --directions 3 --length 1 --out e.json --summary s.csv
  expect_error 1 icosphere:2 --seed v:1 --directions 3 --length 0 --out e.json
  expect_error 1 no_such_mesh.obj --seed v:1 --directions 3 --length 1 --out e.json
  expect_error 1 $ok --out missing_folder/e.json
  expect_error 1 $ok --out e.json --summary missing_folder/s.csv
  expect_error 1 $ok --format npy --out e.json
  expect_error 2 $ok --out e.json --bogus
  expect_error 2 $ok --threads 0 --out e.json
  expect_error 2 $ok --render e.png
  # A bad --jobs line, and --jobs with a seed option.
  printf 'v:1 1,0,0 1\nv:1 0,0,0 1\n' >"$inputs/bad_jobs.txt"
  expect_error 1 icosphere:2 --jobs "$inputs/bad_jobs.txt" --out e.json --summary s.csv
  grep -q "bad_jobs.txt: line 2: direction '0,0,0': the direction is zero" <("${mpirun[@]}" -np 2 "$binary" trace \
    icosphere:2 --jobs "$inputs/bad_jobs.txt" --out e.json 2>&1) || fail "bad jobs line: not named"
  rm -f e.json
  expect_error 2 icosphere:2 --jobs "$inputs/bad_jobs.txt" --seed v:1 --out e.json
  # Input only rank 1 cannot read (a node without the file): rank 0 reports rank 1's error.
  unreadable_on_rank_1 seeds "v:1" --directions 3
  unreadable_on_rank_1 jobs "v:1 angle:30"
}

# kill -9 of rank $1 once the batch is under way; the rest of the arguments are the outputs
# (standard output goes through a temporary in the current folder).
kill_rank() {
  local victim=$1
  shift
  "${mpirun[@]}" -np 2 "$binary" trace icosphere:3 --random-seeds 100 --directions 60 --length 1.7320508 \
    --step 0.0625h --threads 1 "$@" 2>/dev/null >/dev/null &
  local launcher=$! killed=""
  for _ in $(seq 100); do  # until both ranks have started writing (at most 10 s)
    [ -n "$(ls -A)" ] && break
    sleep 0.1
  done
  sleep 0.3
  for p in $(pgrep -P "$launcher"); do
    [ "$(tr '\0' '\n' <"/proc/$p/environ" | sed -n 's/^OMPI_COMM_WORLD_RANK=//p')" = "$victim" ] && kill -9 "$p" && killed=$p
  done
  [ -n "$killed" ] || fail "rank $victim: not found to kill (finished already?)"
  wait "$launcher"
  local got=$?
  [ "$got" != 0 ] || fail "rank $victim killed: mpirun exit 0"
  [ -n "$(ls -A)" ] && fail "rank $victim killed: left $(ls -A)"
  rm -rf ./* ./.[!.]*
}

killed() {
  kill_rank 1 --out big.obj --summary big.csv
  kill_rank 0 --out big.obj --summary big.csv
  kill_rank 1 --format npy --out big_npy
  kill_rank 1 --format obj
}

case $mode in
  same) same "$3" ;;
  errors) errors ;;
  killed) killed ;;
  *) echo "unknown mode $mode" >&2; exit 2 ;;
esac
[ "$failures" = 0 ] && echo "ok: $mode ${3:-}" || exit 1
