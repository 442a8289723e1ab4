"""GeodesicTracer keeps potpourri3d's conventions: (N, 3) float64 positions from the start, the
length traced is the norm of the direction's tangent part, a trace stops at the boundary,
max_iterations cuts it short. On a flat square grid every geodesic is a straight segment."""
import numpy as np
import pytest

import geotrace
from conftest import icosphere


def grid(n=10):
    """The unit square in the plane z = 0, n x n cells split in two."""
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    V = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    F = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1
            F += [(a, b, c), (a, c, d)]
    return V, np.array(F)


V, F = grid()
CENTRE = 5 * 11 + 5  # the vertex at (0.5, 0.5)


def polyline_length(P):
    return np.linalg.norm(np.diff(P, axis=0), axis=1).sum()


@pytest.mark.parametrize("method", ["png1", "straightest"])
def test_length_is_the_tangent_part(method):
    t = geotrace.GeodesicTracer(V, F, method=method)
    P = t.trace_geodesic_from_vertex(CENTRE, np.array([0.2, 0.1, 0.7]))  # tangent part (0.2, 0.1, 0)
    assert P.dtype == np.float64 and P.ndim == 2 and P.shape[1] == 3
    assert np.array_equal(P[0], V[CENTRE])
    assert abs(polyline_length(P) - np.hypot(0.2, 0.1)) < 1e-12
    assert np.abs(P[-1] - (V[CENTRE] + [0.2, 0.1, 0])).max() < 1e-12
    assert np.abs(P[:, 2]).max() == 0 and np.abs(np.cross(P[1:] - P[0], [0.2, 0.1, 0])[:, 2]).max() < 1e-12


@pytest.mark.parametrize("method", ["png1", "straightest"])
def test_stops_at_the_boundary(method):
    t = geotrace.GeodesicTracer(V, F, method=method)
    P = t.trace_geodesic_from_vertex(CENTRE, [2.0, 0.5, 0.0])
    assert abs(P[-1, 0] - 1.0) < 1e-12 and abs(P[-1, 1] - 0.625) < 1e-12
    assert polyline_length(P) < np.hypot(2.0, 0.5)


def test_from_face():
    t = geotrace.GeodesicTracer(V, F)
    b = np.array([0.2, 0.3, 0.5])
    P = t.trace_geodesic_from_face(17, b, [0.0, -0.3, 0.0])
    start = b @ V[F[17]]
    assert np.abs(P[0] - start).max() < 1e-15
    assert np.abs(P[-1] - (start + [0, -0.3, 0])).max() < 1e-12


def on_an_edge(p):
    """Whether a point of the grid lies on one of its edges: x or y a multiple of 0.1, or on a
    cell's diagonal (y - x a multiple of 0.1)."""
    return any(abs(c * 10 - round(c * 10)) < 1e-9 for c in (p[0], p[1], p[1] - p[0]))


@pytest.mark.parametrize("step", ["auto", "0.0625h"])
def test_max_iterations_cuts_a_prefix_at_an_edge(step):
    # Automatic steps end on the edges they cross (as step points, not inserted crossings), fixed
    # ones insert a crossing: either way the cut ends on the k-th edge crossed.
    t = geotrace.GeodesicTracer(V, F, step=step)
    full = t.trace_geodesic_from_vertex(CENTRE, [0.3, 0.2, 0.0])
    for k in (1, 3, 5):
        cut = t.trace_geodesic_from_vertex(CENTRE, [0.3, 0.2, 0.0], max_iterations=k)
        assert 1 < len(cut) < len(full)
        assert np.array_equal(cut, full[:len(cut)])
        assert on_an_edge(cut[-1])
        assert sum(map(on_an_edge, cut[1:])) == k  # every edge it crossed is a point of it


def test_the_default_step_is_the_automatic_one():
    Vs, Fs, Ns = icosphere(3)
    d = np.cross(Vs[7], [0.3, 0.1, 1.0])
    default, auto, fixed = (geotrace.GeodesicTracer(Vs, Fs, N=Ns, **kw).trace_geodesic_from_vertex(7, d)
                            for kw in ({}, {"step": "auto"}, {"step": "0.0625h"}))
    assert np.array_equal(default, auto)
    assert len(fixed) > 2 * len(default)  # h/16 steps: more points than the automatic step's


def test_curved_surface_png1_beats_straightest():
    # potpourri3d's users switch by changing the import: png1 on the smooth surface by default.
    Vs, Fs, Ns = icosphere(3)
    s = 7
    d = np.cross(Vs[s], [0.3, 0.1, 1.0])
    d *= 1.5 / np.linalg.norm(d)
    n = np.cross(Vs[s], d) / np.linalg.norm(np.cross(Vs[s], d))
    png1 = geotrace.GeodesicTracer(Vs, Fs, N=Ns).trace_geodesic_from_vertex(s, d)
    flat = geotrace.GeodesicTracer(Vs, Fs, N=Ns, method="straightest").trace_geodesic_from_vertex(s, d)
    assert np.abs(png1 @ n).max() < 1e-4  # measured 3.2e-5 (points on M, off the circle's plane)
    assert np.abs(flat @ n).max() > 1e-3  # measured 7.0e-3
