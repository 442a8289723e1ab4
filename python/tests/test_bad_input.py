"""Every bad input raises ValueError (geotrace.InputError or TopologyError) with a one-line
message naming the argument and the element at fault; nothing crashes or answers silently."""
import numpy as np
import pytest

import geotrace
from conftest import SPOT, icosphere

V, F, N = icosphere(1)


@pytest.fixture(scope="module")
def m():
    return geotrace.Model(V, F, N)


def raises(match, f, *args, **kwargs):
    with pytest.raises(ValueError, match=match) as e:
        f(*args, **kwargs)
    assert "\n" not in str(e.value)
    return e.value


def test_errors_are_value_errors():
    assert issubclass(geotrace.InputError, ValueError) and issubclass(geotrace.TopologyError, ValueError)


@pytest.mark.parametrize("V_, F_, N_, match", [
    (V[:, :2], F, None, r"V: expected an array of shape \(n, 3\), got \(42, 2\)"),
    ([["a", "b", "c"]], F, None, "V: expected numbers"),
    (V, F.astype(float), None, "F: expected integer vertex indices, got an array of dtype float64"),
    (V, F[:, :2], None, r"F: expected an array of shape \(m, 3\)"),
    (V, np.vstack([F, [[0, 1, -1]]]), None, "F: face 80: vertex index -1 out of range"),
    (V, np.vstack([F, [[0, 1, 42]]]), None, "face 80: vertex index 42 out of range"),
    (V, np.vstack([F, [[0, 1, 42]]]).astype(np.uint32), None, "face 80: vertex index 42 out of range"),
    (np.where(np.arange(42)[:, None] == 5, np.nan, V), F, None, "vertex 5"),
    (V, F, N[:10], "N: 10 normals for 42 vertices"),
    (V, F, np.full_like(N, np.inf), "normal"),
])
def test_bad_arrays(V_, F_, N_, match):
    raises(match, geotrace.Model, V_, F_, N_)


def test_non_manifold_mesh_names_the_vertex():
    # two tetrahedra sharing one vertex: vertex 0 has two separate fans
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]], float)
    T = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 5, 4], [0, 4, 6], [0, 6, 5], [4, 5, 6]])
    e = raises("vertex 0.*split_nonmanifold=True", geotrace.Model, P, T)
    assert isinstance(e, geotrace.TopologyError)
    assert geotrace.Model(P, T, split_nonmanifold=True).vertex_count == 8


def test_bad_files_and_options(tmp_path):
    raises("cannot|no such|not found", geotrace.Model.load, tmp_path / "missing.obj")
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    raises("bad.obj", geotrace.Model.load, bad)
    raises("unknown normal source 'nope'", geotrace.Model.load, SPOT, normals="nope")
    raises("surface 'x'", geotrace.Model.load, SPOT, surface="x")
    raises(r'normals="file", but the file has no normals', geotrace.Model, V, F, normals="file")


@pytest.mark.parametrize("kwargs, match", [
    (dict(seeds=[99], n_directions=3), "seed 'v:99': vertex 99 out of range"),
    (dict(seeds=[-1], n_directions=3), "vertex -1 out of range"),
    (dict(seeds=["v:x"], n_directions=3), "seed 'v:x'"),
    (dict(seeds=["f:0:0.5,0.5,0.5"], n_directions=3), "sum to 1"),
    (dict(seeds=[[np.nan, 0, 0]], n_directions=3), "finite"),
    (dict(seeds=[True], n_directions=3), "dtype bool"),
    (dict(seeds=[], n_directions=3), "no seeds"),
    (dict(seeds=["v:1", 3], n_directions=3), r"seeds\[1\]: expected a seed string"),
    (dict(seeds=[1]), "exactly one of directions, n_directions or angles"),
    (dict(seeds=[1], n_directions=3, angles=[1]), "exactly one of"),
    (dict(seeds=[1], n_directions=0), "n_directions must be a positive integer"),
    (dict(seeds=[1], n_directions=2.5), "n_directions must be a positive integer"),
    (dict(seeds=[1], directions=[[0, 0, 0]]), r"directions\[0\]: the direction is zero"),
    (dict(seeds=[1], directions=[[1, 0, 0], [np.inf, 0, 0]]), r"directions\[1\]"),
    (dict(seeds=[1], directions=[[1, 2]]), r"directions: expected an array of shape \(n, 3\)"),
    (dict(seeds=[1], angles=[np.nan]), r"angles\[0\] must be finite"),
    (dict(seeds=[1], n_directions=3, length=-1), "length must be a positive finite number"),
    (dict(seeds=[1], n_directions=3, length=np.nan), "length must be a positive finite number"),
    (dict(seeds=[1], n_directions=3, step="fast"), "step 'fast'"),
    (dict(seeds=[1], n_directions=3, step=0), "step must be positive"),
    (dict(seeds=[1], n_directions=3, step="auto", tolerance="-1h"), "tolerance '-1h'"),
    (dict(seeds=[1], n_directions=3, step="auto", adaptive=True), "exclude each other"),
    (dict(seeds=[1], n_directions=3, tolerance="0h"), "tolerance '0h'"),
    (dict(seeds=[1], n_directions=3, step="1e-12h", length=10), "needs"),
    (dict(seeds=[1], n_directions=3, method="mmp"), "method 'mmp'"),
    (dict(seeds=[1], n_directions=3, threads=-2), "threads"),
])
def test_bad_trace_arguments(m, kwargs, match):
    kwargs.setdefault("length", 0.5)
    raises(match, m.trace, **kwargs)


def test_direction_along_the_normal(m):
    raises(r"seed 'v:1': directions\[0\] is parallel to the surface normal", m.trace, [1], 0.5, directions=[V[1]])


GOOD_BARY = [[0.2, 0.3, 0.5], [1.0, 0.0, 0.0], [0.5, 0.5, 0.0]]


@pytest.mark.parametrize("kwargs, match", [
    # pairs: one direction or angle per seed
    (dict(seeds=[1, 2], directions=[[1, 0, 0]] * 3, pairs=True), r"pairs=True: 2 seeds but 3 directions"),
    (dict(seeds=[1, 2, 3], angles=[10, 20], pairs=True), r"pairs=True: 3 seeds but 2 angles"),
    (dict(seeds=[1, 2], directions=[[1, 0, 0]] * 3, pairs=True, length=[0.5] * 3),
     r"pairs=True: 2 seeds but 3 directions"),
    (dict(seeds=[1, 2], n_directions=2, pairs=True), "pairs=True takes directions or angles, one per seed"),
    (dict(seeds=[1, 2], directions=[[1, 0, 0], V[2]], pairs=True), r"seed 'v:2': directions\[1\] is parallel"),
    (dict(seeds=([0, 5], GOOD_BARY[:2]), directions=[[1, 0, 0], [0, 0, 0]], pairs=True),
     r"directions\[1\]: the direction is zero"),
    # lengths: one per path, each positive, finite and within the step guard
    (dict(seeds=[1, 2], n_directions=3, length=[0.5, 0.5]), r"length: 2 lengths for 6 paths"),
    (dict(seeds=[1, 2], directions=[[1, 0, 0]] * 2, pairs=True, length=[0.5, 0.5, 0.5]),
     r"length: 3 lengths for 2 paths"),
    (dict(seeds=[1, 2, 3], n_directions=1, length=[0.5, -1.0, 0.5]),
     r"length\[1\]: length must be a positive finite number, got -1"),
    (dict(seeds=[1, 2, 3], n_directions=1, length=[0.5, 0.5, np.nan]),
     r"length\[2\]: length must be a positive finite number, got nan"),
    (dict(seeds=[1, 2, 3], n_directions=1, length=np.array([np.inf, 1, 1])),
     r"length\[0\]: length must be a positive finite"),
    (dict(seeds=[1, 2, 3], n_directions=1, length=[0.5, 0.0, 0.5]), r"length\[1\]: length must be a positive finite"),
    (dict(seeds=[1, 2], n_directions=1, length=[0.5, 1e9], step="0.001h"), r"length\[1\]: length 1e\+09 needs"),
    (dict(seeds=[1], n_directions=1, length=[[0.5]]),
     r"length: expected a number or a 1-D array of one per path, got shape \(1, 1\)"),
    (dict(seeds=[1], n_directions=1, length=[]), "length: no lengths given"),
    (dict(seeds=[1], n_directions=1, length=["1"]), "length: expected numbers, got an array of dtype <U1"),
    (dict(seeds=[1], n_directions=1, length=True), "length must be a number"),
    # (faces, bary): the face ids in range, each row barycentrics of the face, as many rows as faces
    (dict(seeds=([0, 80, 1], GOOD_BARY), n_directions=1),
     r"seeds\[1\]: face 80 out of range \(the mesh has 80 faces\)"),
    (dict(seeds=([0, 1, -1], GOOD_BARY), n_directions=1), r"seeds\[2\]: face -1 out of range"),
    (dict(seeds=([0, 1, 2], [[0.2, 0.3, 0.5], [0.5, 0.6, 0.0], [1, 0, 0]]), n_directions=1),
     r"seeds\[1\]: barycentric coordinates must sum to 1"),
    (dict(seeds=([0, 1, 2], [[0.2, 0.3, 0.5], [1, 0, 0], [1.5, -0.5, 0]]), n_directions=1),
     r"seeds\[2\]: barycentric coordinates must not be negative"),
    (dict(seeds=([0, 1], [[np.nan, 0.5, 0.5], [1, 0, 0]]), n_directions=1),
     r"seeds\[0\]: barycentric coordinates must be finite"),
    (dict(seeds=([0, 1, 2], GOOD_BARY[:2]), n_directions=1), r"seeds: 3 faces but 2 barycentric rows"),
    (dict(seeds=([0, 1], [[0.5, 0.5], [1, 0]]), n_directions=1),
     r"seeds: bary: expected an array of shape \(n, 3\), got \(2, 2\)"),
    (dict(seeds=([0.0, 1.0], GOOD_BARY[:2]), n_directions=1),
     "seeds: faces: expected integer ids, got an array of dtype float64"),
    (dict(seeds=([[0, 1]], GOOD_BARY[:2]), n_directions=1), r"seeds: faces: expected a 1-D array"),
    (dict(seeds=(np.zeros(0, int), np.zeros((0, 3))), n_directions=1), "seeds: no seeds given"),
])
def test_bad_pairs_lengths_and_face_seeds(m, kwargs, match):
    kwargs.setdefault("length", 0.5)
    raises(match, m.trace, **kwargs)


def test_bad_transport_vectors(m):
    p = m.trace([1, 2, 3], 0.5, n_directions=1)
    raises(r"vectors: 2 vectors for 3 paths \(one per path\)", p.transport, np.ones((2, 3)))
    raises(r"vectors: expected an array of shape \(n, 3\), got \(3, 2\)", p.transport, np.ones((3, 2)))
    raises(r"vectors: expected an array of shape \(n, 3\), got \(1, 2\)", p[0].transport, [1.0, 0.0])


def test_bad_expmap_and_eval(m):
    raises("vertex 500 out of range", m.expmap, 500, 0.5)
    raises("radius", m.expmap, 0, -1.0)
    raises("one seed", m.expmap, [0, 1], 0.5)
    raises(r"faces\[1\]: face 80 out of range", m.eval, [0, 80], [[1, 0, 0], [1, 0, 0]])
    raises(r"faces\[0\]: barycentric coordinates must sum to 1", m.eval, [0], [[1, 1, 0]])
    raises("2 faces but 1 barycentric rows", m.eval, [0, 1], [[1, 0, 0]])
    raises("faces: expected integer ids", m.eval, [0.5], [[1, 0, 0]])


def test_bad_tracer_arguments():
    t = geotrace.GeodesicTracer(V, F)
    raises("vertex 42 out of range", t.trace_geodesic_from_vertex, 42, [1, 0, 0])
    raises("start_vert must be an integer id", t.trace_geodesic_from_vertex, 1.5, [1, 0, 0])
    raises("direction_xyz: zero, not finite or normal", t.trace_geodesic_from_vertex, 1, [0, 0, 0])
    raises("direction_xyz: zero, not finite or normal", t.trace_geodesic_from_vertex, 1, V[1])
    raises("direction_xyz: zero, not finite or normal", t.trace_geodesic_from_vertex, 1, [np.nan, 0, 0])
    raises("face 80 out of range", t.trace_geodesic_from_face, 80, [1, 0, 0], [1, 0, 0])
    raises("barycentric", t.trace_geodesic_from_face, 0, [0.5, 0.6, 0], [1, 0, 0])
    raises("max_iterations must be positive", t.trace_geodesic_from_vertex, 1, [1, 0, 0], max_iterations=0)
