"""Paired jobs, per-path lengths and (faces, bary) seeds: pairs=True traces seed i in direction i,
the very path the seeds x directions grid traces for that pair; a length array gives path i its
own length, the very path a batch of that one length traces; (faces, bary) seeds are the face
seeds "f:F:B0,B1,B2" without text, and the ends of one batch start the next."""
import numpy as np
import pytest

import geotrace
from conftest import SPOT

COLUMNS = ("points", "surface_points", "faces", "bary", "crossing", "length_mesh", "length_surface", "steps",
           "direction_xyz", "start_tangent", "start_normal", "end_tangent", "end_normal", "end_surface_face", "end_surface_bary")


@pytest.fixture(scope="module")
def m():
    return geotrace.Model.load(SPOT)


def assert_same_paths(a, b, rows_a=None, rows_b=None):
    """Paths a[rows_a] and b[rows_b] (all by default) are bit for bit the same."""
    rows_a = range(len(a)) if rows_a is None else rows_a
    rows_b = range(len(b)) if rows_b is None else rows_b
    assert len(rows_a) == len(rows_b)
    for i, j in zip(rows_a, rows_b):
        p, q = a[i], b[j]
        assert p.termination == q.termination
        for name in COLUMNS:
            assert np.array_equal(getattr(p, name), getattr(q, name)), (i, j, name)


@pytest.mark.parametrize("method", ["png1", "straightest"])
def test_a_pair_traces_what_the_grid_traces_for_it(m, method):
    seeds = ["v:3", "f:12:0.25,0.25,0.5", "e:0,1:0.25", "p:0.1,0.2,0.3", "v:500"]
    dirs = np.array([[1.0, 0, 0], [0, 0.3, -1], [-0.2, 1, 0.5], [0.5, 0.5, 0.5], [0, 0, 1]])
    k = len(seeds)
    pairs = m.trace(seeds, 0.8, directions=dirs, pairs=True, method=method)
    grid = m.trace(seeds, 0.8, directions=dirs, method=method)
    assert len(pairs) == k and len(grid) == k * k
    assert pairs.seed.tolist() == pairs.direction.tolist() == list(range(k))
    assert_same_paths(pairs, grid, rows_b=[i * k + i for i in range(k)])


def test_pairs_of_angles(m):
    angles = [0.0, 45.0, 200.5]
    pairs = m.trace([3, 40, 700], 0.6, angles=angles, pairs=True)
    grid = m.trace([3, 40, 700], 0.6, angles=angles)
    assert_same_paths(pairs, grid, rows_b=[0, 4, 8])


def test_a_length_array_gives_each_path_its_own_length(m):
    lengths = np.array([0.2, 1.5, 0.7, 0.2, 3.0, 0.05])
    p = m.trace([3, 100, 250], lengths, n_directions=2)  # one length per path of the grid, in path order
    assert p.lengths.tolist() == lengths.tolist() and p.length is p.lengths
    assert [q.length for q in p] == lengths.tolist()
    assert np.all(p.length_surface[p.termination == "length"] == lengths[p.termination == "length"])
    for L in np.unique(lengths):
        alone = m.trace([3, 100, 250], float(L), n_directions=2)
        assert alone.length == float(L) and isinstance(alone.length, float)
        rows = np.flatnonzero(lengths == L)
        assert_same_paths(p, alone, rows, rows)


def test_faces_and_bary_are_face_seeds(m):
    faces = np.array([12, 0, 1000])
    bary = np.array([[0.25, 0.25, 0.5], [1.0, 0.0, 0.0], [0.125, 0.375, 0.5]])
    strings = ["f:%d:%r,%r,%r" % (f, *b) for f, b in zip(faces, bary)]
    a = m.trace((faces, bary), 0.5, n_directions=3)
    assert_same_paths(a, m.trace(strings, 0.5, n_directions=3))
    # one face and its (3,) row; any integer dtype and a list of lists
    assert_same_paths(m.trace((12, bary[0]), 0.5, n_directions=3), a, rows_b=[0, 1, 2])
    assert_same_paths(m.trace((faces.astype(np.uint32), bary.tolist()), 0.5, n_directions=3), a)
    uv = m.expmap((12, bary[0]), 0.3)
    assert np.array_equal(uv, m.expmap(strings[0], 0.3), equal_nan=True)


def test_tuples_of_ids_strings_and_points_are_still_those(m):
    assert_same_paths(m.trace((3, 100), 0.5, n_directions=2), m.trace([3, 100], 0.5, n_directions=2))
    assert_same_paths(m.trace(("v:3", "v:100"), 0.5, n_directions=2), m.trace([3, 100], 0.5, n_directions=2))
    pts = ((0.1, 0.2, 0.3), (0.0, 0.4, -0.6))
    assert_same_paths(m.trace(pts, 0.5, n_directions=2), m.trace(np.array(pts), 0.5, n_directions=2))


def test_the_points_of_a_batch_seed_the_next(m):
    # Any rows of points, as (faces, bary), are start points; from a path's own rows they start
    # on its polyline on M.
    p = m.trace(3, 1.0, n_directions=2)
    q = m.trace((p.faces, p.bary), 0.2, n_directions=1)
    assert len(q) == len(p.points)
    # measured 1.1e-16, at one row: face_point renormalises barycentrics whose sum is an ulp off 1
    assert np.abs(q.points[q.offsets[:-1]] - p.points).max() < 1e-15


def test_the_ends_of_a_batch_continue_every_path(m):
    # m.trace((p.end_surface_face, p.end_surface_bary), L, directions=p.end_tangent, pairs=True): each path of p
    # continued from its end along its end tangent, starting at the M-hat point it ended at, with
    # the frame it ended with (Spot is orientable: one side throughout).
    p = m.trace(np.arange(0, 800, 80), 0.6, n_directions=3)
    q = m.trace((p.end_surface_face, p.end_surface_bary), 0.4, directions=p.end_tangent, pairs=True)
    assert len(q) == len(p)
    end, _ = m.eval(p.end_surface_face, p.end_surface_bary)
    assert np.abs(q.surface_points[q.offsets[:-1]] - end).max() < 1e-12  # measured 0: the same patch point
    assert np.abs(q.start_tangent - p.end_tangent).max() < 1e-14
    assert np.abs(q.start_normal - p.end_normal).max() < 1e-14
