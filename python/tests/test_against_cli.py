"""Model.trace, Model.expmap and Model.info give exactly what `geotrace trace`, `geotrace expmap`
and `geotrace info --json` write for the same arguments: same paths in the same order, every
number equal (JSON's numbers are shortest round-trip decimals, so parsing them gives the very
doubles; the expmap OBJ writes 17 significant digits, which round-trip too)."""
import numpy as np
import pytest

import geotrace
from conftest import SPOT, cli_json, run_cli


def assert_same_as_json(paths, doc, with_surface=True):
    assert len(paths) == len(doc["paths"])
    for i, p in enumerate(doc["paths"]):
        q = paths[i]
        assert (q.seed, q.direction) == (p["seed"], p["direction"])
        assert q.termination == p["termination"]
        assert q.steps == p["steps"] and q.fallback_steps == p["fallback_steps"]
        assert q.length_mesh == p["length_mesh"] and q.length_surface == p["length_surface"]
        assert q.direction_xyz.tolist() == p["direction_xyz"]
        pts = p["points"]
        assert len(q) == len(pts)
        assert q.points.tolist() == [x["xyz"] for x in pts]
        if with_surface:
            assert q.surface_points.tolist() == [x["surface_xyz"] for x in pts]
        assert q.faces.tolist() == [x["face"] for x in pts]
        assert q.bary.tolist() == [x["bary"] for x in pts]
        assert q.crossing.tolist() == [bool(x.get("crossing", False)) for x in pts]
        assert q.end_tangent.tolist() == p["end_tangent"] and q.end_normal.tolist() == p["end_normal"]
        assert int(q.end_surface_face) == p["end_surface_face"] and q.end_surface_bary.tolist() == p["end_surface_bary"]
        if q.tangents is not None:
            assert q.tangents.tolist() == [x["tangent"] for x in pts]
        else:
            assert not any("tangent" in x for x in pts)


@pytest.mark.parametrize("step", ["0.0625h", "0.25h", "auto"])
def test_png1_vertex_seeds_evenly(binary, step):
    m = geotrace.Model.load(SPOT)
    doc = cli_json(binary, "trace", SPOT, "--seed", "v:3", "--seed", "v:100", "--directions", 5, "--length", 0.4,
                   "--step", step, "--quiet")
    paths = m.trace([3, 100], length=0.4, n_directions=5, step=step)
    assert_same_as_json(paths, doc)
    assert paths.method == doc["method"] and paths.length == doc["length"]
    if step == "auto":
        assert paths.step == "auto" and paths.tolerance == doc["tolerance"]
    else:
        assert paths.step == doc["step"]


def test_every_seed_kind_and_vector_directions(binary):
    m = geotrace.Model.load(SPOT)
    seeds = ["v:7", "f:12:0.2,0.3,0.5", "e:0,1:0.25", "p:0.1,0.2,0.3"]
    dirs = [[1.0, 0.0, 0.0], [0.0, 0.3, -1.0]]
    args = ["trace", SPOT, "--length", 0.3, "--step", "0.0625h", "--quiet"]
    for s in seeds:
        args += ["--seed", s]
    for d in dirs:
        args += ["--dir", ",".join(map(repr, d))]
    doc = cli_json(binary, *args)
    assert_same_as_json(m.trace(seeds, length=0.3, directions=np.array(dirs), step="0.0625h"), doc)


def test_point_seeds_as_array_and_angles(binary):
    m = geotrace.Model.load(SPOT)
    doc = cli_json(binary, "trace", SPOT, "--seed", "p:0.1,0.2,0.3", "--angle", 10, "--angle", 200.5, "--length", 0.3,
                   "--step", "0.0625h", "--quiet")
    assert_same_as_json(m.trace(np.array([[0.1, 0.2, 0.3]]), length=0.3, angles=[10, 200.5], step="0.0625h"), doc)


def test_straightest(binary):
    m = geotrace.Model.load(SPOT)
    doc = cli_json(binary, "trace", SPOT, "--seed", "v:3", "--directions", 7, "--length", 0.6, "--method",
                   "straightest", "--quiet")
    paths = m.trace(3, length=0.6, n_directions=7, method="straightest")
    assert_same_as_json(paths, doc, with_surface=False)
    assert np.array_equal(paths.surface_points, paths.points)  # a flat method: M-hat is M


def test_boundary_and_nonorientable(binary, tmp_path):
    from conftest import moebius, write_obj
    V, F = moebius()
    path = tmp_path / "moebius.obj"
    write_obj(path, V, F)
    m = geotrace.Model.load(path)
    doc = cli_json(binary, "trace", path, "--seed", "v:2", "--seed", "v:50", "--directions", 6, "--length", 8,
                   "--step", "0.125h", "--quiet")
    paths = m.trace([2, 50], length=8, n_directions=6, step="0.125h")
    assert_same_as_json(paths, doc)
    assert "boundary" in set(paths.termination)  # some directions reach the strip's edge


def test_info_is_the_cli_document(binary):
    m = geotrace.Model.load(SPOT)
    assert m.info() == cli_json(binary, "info", SPOT, "--json")
    assert m.vertex_count == m.info()["vertices"] and m.face_count == m.info()["faces"]
    assert m.mean_edge_length == m.info()["mean_edge_length"]


@pytest.mark.parametrize("repair", [None, True, False])
def test_repair_normals_is_the_programs(binary, repair):
    """repair_normals=None/True/False is the program's default, --repair-normals and
    --no-repair-normals; spot has one vertex whose fitted normal grazes a face (§3.4)."""
    m = geotrace.Model.load(SPOT, repair_normals=repair)
    flags = {None: [], True: ["--repair-normals"], False: ["--no-repair-normals"]}[repair]
    assert m.info() == cli_json(binary, "info", SPOT, "--json", *flags)
    report = m.info()["normal_repair"]
    assert report["applied"] == (repair is not False)
    assert report["vertices"] == (0 if repair is False else 1)
    assert m.info()["folded_corners"] == 0


def test_threads_do_not_change_the_result():
    m = geotrace.Model.load(SPOT)
    a = m.trace(np.arange(0, 800, 40), length=1.0, n_directions=12, threads=1)
    b = m.trace(np.arange(0, 800, 40), length=1.0, n_directions=12, threads=2)
    for name in ("points", "surface_points", "faces", "bary", "crossing", "offsets", "length_mesh", "steps"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


SEEDS = ["v:3", "f:12:0.2,0.3,0.5", "e:0,1:0.25", "p:0.1,0.2,0.3", "v:400"]
DIRS = [[1.0, 0.0, 0.0], [0.0, 0.3, -1.0], [-0.2, 1.0, 0.5]]


def test_default_arguments_trace_the_programs_paths(binary):
    # One default everywhere: neither side names a step, a tolerance or a method.
    args = ["trace", SPOT, "--length", 0.7, "--quiet"]
    for s in SEEDS:
        args += ["--seed", s]
    for d in DIRS:
        args += ["--dir", ",".join(map(repr, d))]
    doc = cli_json(binary, *args)
    paths = geotrace.Model.load(SPOT).trace(SEEDS, 0.7, directions=DIRS)
    assert doc["step"] == "auto" and paths.step == "auto"
    assert paths.tolerance == doc["tolerance"] == 1e-4 * geotrace.Model.load(SPOT).mean_edge_length
    assert_same_as_json(paths, doc)


def test_default_expmap_is_the_programs(binary, tmp_path):
    m = geotrace.Model.load(SPOT)
    out = tmp_path / "expmap.obj"
    run_cli(binary, "expmap", SPOT, "--seed", "v:100", "--radius", 0.5, "--out", out)
    vt = [[float(x) for x in line.split()[1:]] for line in out.read_text().splitlines() if line.startswith("vt ")]
    uv = m.expmap(100, 0.5)
    inside = ~np.isnan(uv[:, 0])
    assert inside.sum() > 20
    assert uv[inside].tolist() == vt
    assert np.array_equal(uv, m.expmap(100, 0.5, step="auto"), equal_nan=True)
    assert not np.array_equal(uv, m.expmap(100, 0.5, step="0.0625h"), equal_nan=True)


def test_adaptive_alone_steps_like_the_programs_adaptive(binary):
    # adaptive=True without a step: h/16 to adapt, as `geotrace trace --adaptive` without --step.
    doc = cli_json(binary, "trace", SPOT, "--seed", "v:3", "--directions", 4, "--length", 0.5, "--adaptive", "--quiet")
    paths = geotrace.Model.load(SPOT).trace(3, 0.5, n_directions=4, adaptive=True)
    assert paths.step == doc["step"] == 0.0625 * geotrace.Model.load(SPOT).mean_edge_length
    assert_same_as_json(paths, doc)


@pytest.mark.parametrize("method", ["png1", "straightest"])
def test_pairs_with_lengths_and_tangents_are_a_jobs_file(binary, tmp_path, method):
    # `--jobs` (one SEED DIRECTION LENGTH per line) is pairs=True with a length per path; the
    # per-point tangents are --tangents'.
    lengths = [0.3, 0.9, 0.05, 0.6, 1.2]
    jobs = tmp_path / "jobs.txt"
    jobs.write_text("# seed direction length\n" + "".join(
        "%s %s %r\n" % (s, ",".join(map(repr, DIRS[i % 3])), lengths[i]) for i, s in enumerate(SEEDS)))
    doc = cli_json(binary, "trace", SPOT, "--jobs", jobs, "--length", 1.0, "--tangents", "--method", method, "--quiet")
    dirs = [DIRS[i % 3] for i in range(len(SEEDS))]
    paths = geotrace.Model.load(SPOT).trace(SEEDS, np.array(lengths), directions=dirs, pairs=True, tangents=True,
                                            method=method)
    assert_same_as_json(paths, doc, with_surface=method == "png1")
    assert paths.seed.tolist() == paths.direction.tolist() == list(range(len(SEEDS)))
    assert paths.lengths.tolist() == lengths and paths.length is paths.lengths


def test_pairs_of_angles_are_a_jobs_file_of_angles(binary, tmp_path):
    jobs = tmp_path / "jobs.txt"
    jobs.write_text("v:3 angle:10\nv:3 angle:200.5\nf:12:0.2,0.3,0.5 angle:-45\n")
    doc = cli_json(binary, "trace", SPOT, "--jobs", jobs, "--length", 0.4, "--quiet")
    seeds = ["v:3", "v:3", "f:12:0.2,0.3,0.5"]
    paths = geotrace.Model.load(SPOT).trace(seeds, 0.4, angles=[10, 200.5, -45], pairs=True)
    assert_same_as_json(paths, doc)
