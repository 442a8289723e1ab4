"""Model.trace and Model.info give exactly what `geotrace trace` and `geotrace info --json` write
for the same arguments: same paths in the same order, every number equal (JSON's numbers are
shortest round-trip decimals, so parsing them gives the very doubles)."""
import numpy as np
import pytest

import geotrace
from conftest import SPOT, cli_json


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
    assert_same_as_json(m.trace(seeds, length=0.3, directions=np.array(dirs)), doc)


def test_point_seeds_as_array_and_angles(binary):
    m = geotrace.Model.load(SPOT)
    doc = cli_json(binary, "trace", SPOT, "--seed", "p:0.1,0.2,0.3", "--angle", 10, "--angle", 200.5, "--length", 0.3,
                   "--step", "0.0625h", "--quiet")
    assert_same_as_json(m.trace(np.array([[0.1, 0.2, 0.3]]), length=0.3, angles=[10, 200.5]), doc)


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


def test_threads_do_not_change_the_result():
    m = geotrace.Model.load(SPOT)
    a = m.trace(np.arange(0, 800, 40), length=1.0, n_directions=12, threads=1)
    b = m.trace(np.arange(0, 800, 40), length=1.0, n_directions=12, threads=2)
    for name in ("points", "surface_points", "faces", "bary", "crossing", "offsets", "length_mesh", "steps"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
