#!/usr/bin/env bash
# Checksums of a fixed set of geotrace command outputs: every command, every trace format and
# method, summaries, pictures, per-point tangents, a jobs file. A refactor must leave every one
# byte-identical.
#   tests/golden/cli_checksums.sh BINARY            compare with tests/golden/cli_checksums.sha256
#   tests/golden/cli_checksums.sh BINARY --record   write that file anew
# Floating-point results depend on the compiler and the CPU's instruction set (Embree picks its
# kernels at run time), so the recorded sums hold for one build on one machine: record them with
# the build before the change, check with the build after it, on the same machine.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
bin=$(realpath "$1")
record=${2:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
cp "$repo/examples/data/spot_low_resolution.obj" spot.obj
spot=spot.obj

# Two small meshes written here: a torus with exact normals and a Moebius strip (non-orientable,
# with a boundary).
python3 - <<'PY'
import math
with open("torus.obj", "w") as f:
    nu, nv, R, r = 24, 12, 1.0, 0.4
    for i in range(nu):
        for j in range(nv):
            u, v = 2 * math.pi * i / nu, 2 * math.pi * j / nv
            f.write("v %.17g %.17g %.17g\n" % ((R + r * math.cos(v)) * math.cos(u), (R + r * math.cos(v)) * math.sin(u), r * math.sin(v)))
    for i in range(nu):
        for j in range(nv):
            u, v = 2 * math.pi * i / nu, 2 * math.pi * j / nv
            f.write("vn %.17g %.17g %.17g\n" % (math.cos(v) * math.cos(u), math.cos(v) * math.sin(u), math.sin(v)))
    idx = lambda i, j: (i % nu) * nv + (j % nv) + 1
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            f.write("f %d//%d %d//%d %d//%d\n" % (a, a, b, b, c, c))
            f.write("f %d//%d %d//%d %d//%d\n" % (a, a, c, c, d, d))
with open("moebius.obj", "w") as f:
    n, w = 40, 0.3
    for i in range(n):
        t = 2 * math.pi * i / n
        for s in (-w, w):
            c = 1 + s * math.cos(t / 2)
            f.write("v %.17g %.17g %.17g\n" % (c * math.cos(t), c * math.sin(t), s * math.sin(t / 2)))
    for i in range(n):
        a, b = 2 * i + 1, 2 * i + 2
        if i + 1 < n:
            c, d = 2 * i + 3, 2 * i + 4
        else:
            c, d = 2, 1  # the half twist
        f.write("f %d %d %d\nf %d %d %d\n" % (a, c, b, b, c, d))
PY

g() { "$bin" "$@"; }
g info "$spot" > info_spot.txt
g info "$spot" --json --normalize > info_spot.json
g info moebius.obj --json > info_moebius.json
g eval torus.obj --normals file --at f:0:0.2,0.3,0.5 --at f:7:1,0,0 > eval_torus.txt
g eval torus.obj --json --at f:3:0.1,0.1,0.8 --surface pn --edge-plane faces > eval_torus.json
common=(--normalize --random-seeds 12 --rng-seed 7 --directions 5 --length 1.2 --threads 2 --quiet)
g trace "$spot" "${common[@]}" --step 0.25h --out spot_png1.json
g trace "$spot" "${common[@]}" --step 0.25h --out spot_png1.csv --summary spot_png1_summary.csv
g trace "$spot" "${common[@]}" --step 0.25h --format obj --out spot_png1.obj
g trace "$spot" "${common[@]}" --method straightest --out spot_straightest.json
g trace "$spot" "${common[@]}" --method straightest --out spot_straightest.csv
g trace "$spot" "${common[@]}" --adaptive --step 0.5h --out spot_adaptive.json
g trace "$spot" "${common[@]}" --projection parametric --step 0.25h --out spot_parametric.csv
g trace torus.obj --normals file --seed v:5 --seed f:10:0.2,0.3,0.5 --seed e:0,1:0.25 --seed p:1.4,0,0.1 \
  --dir 0,0,1 --dir 1,1,0 --length 3 --step 0.0625h --out torus_dirs.json
g trace torus.obj --seed v:0 --angle 0 --angle 33.5 --length 2 --out torus_angles.json
g trace moebius.obj --seed f:3:0.3,0.3,0.4 --directions 8 --length 4 --step 0.125h --out moebius.json
g trace moebius.obj --seed f:3:0.3,0.3,0.4 --directions 8 --length 4 --method straightest --format csv > moebius_straightest.csv
g trace torus.obj --normals file --seed v:5 --directions 12 --length 2 --step 0.125h --summary torus_summary.csv \
  --render torus_render.png --render-width 160 --render-height 120 --render-samples 1 --quiet
# The end state and paired jobs: a tangent per point across the Moebius strip's seam; a jobs file
# of every seed kind, vectors and angles, lengths of their own and --length's.
g trace moebius.obj --seed f:3:0.3,0.3,0.4 --directions 6 --length 4 --tangents --out moebius_tangents.json
cat > jobs.txt <<'JOBS'
# SEED DIRECTION [LENGTH]
v:17 1,0,0 0.6
f:40:0.2,0.3,0.5  angle:30
e:0,1:0.25 angle:200 1.1   # an edge point
p:0.1,0.2,0.3 0,0,1
JOBS
g trace "$spot" --normalize --jobs jobs.txt --length 0.8 --threads 2 --quiet --format csv --out spot_jobs.csv \
  --summary spot_jobs_summary.csv
g expmap torus.obj --normals file --seed v:30 --radius 0.8 --directions 24 --step 0.125h --out torus_expmap.obj
g expmap "$spot" --seed p:0.1,0.2,0.3 --radius 0.3 --method straightest --out spot_expmap.obj
g render "$spot" --normalize --paths spot_png1.json --width 200 --height 150 --samples 4 --out spot_render.png
g render torus.obj --normals file --paths torus_dirs.json --paths torus_angles.json --wireframe --width 180 \
  --height 120 --path-style dashed --tube-radius 0.05h --checkerboard v:30 --radius 0.8 --out torus_checker.png
g render moebius.obj --paths moebius.json --view 0,0,1 --width 150 --height 100 --samples 1 --threads 1 \
  --background 000000 --mesh-color 808080 --out moebius_render.png

sha256sum $(ls | grep -v -e '^torus.obj$' -e '^moebius.obj$' -e '^spot.obj$' -e '^jobs.txt$' | sort) > sums
if [ "$record" = "--record" ]; then
  cp sums "$here/cli_checksums.sha256"
  echo "recorded $(wc -l < sums) checksums"
elif diff "$here/cli_checksums.sha256" sums; then
  echo "all $(wc -l < sums) outputs byte-identical"
else
  echo "outputs differ (< recorded, > now)" >&2
  exit 1
fi
