"""Against analytic geodesics: on the unit icosphere (642 vertices) with exact normals, every
path is a great circle, s cos t + d sin t from seed s in direction d. The values in the comments
were measured with this workload (20 random vertices x 12 directions, L = sqrt 3); the bounds
leave about 2x room, and straightest geodesics on the flat mesh, measured alike, miss them by
far more."""
import numpy as np
import pytest

import geotrace
from conftest import icosphere, write_obj

L = 3 ** 0.5


@pytest.fixture(scope="module")
def sphere():
    V, F, N = icosphere(3)
    seeds = np.random.default_rng(1).choice(len(V), 20, replace=False)
    return V, F, N, seeds


def deviations(paths, V, seeds, use_curve):
    """Per path: mean distance of its points from the great circle's plane, and the distance of
    its last point from the great circle's point at arc length L."""
    plane, end = [], []
    for q in paths:
        s, d = V[seeds[q.seed]], q.direction_xyz
        n = np.cross(s, d)
        n /= np.linalg.norm(n)
        c = q.curve() if use_curve else q.points
        plane.append(np.abs(c @ n).mean())
        end.append(np.linalg.norm(c[-1] - (s * np.cos(L) + d * np.sin(L))))
    return np.array(plane), np.array(end)


@pytest.mark.parametrize("step, mean_bound, end_bound", [
    ("0.0625h", 1.5e-5, 2e-4),  # measured: plane mean 7.4e-6, max 3.5e-5; end max 8.5e-5
    ("auto", 2e-5, 2.5e-4),    # measured: plane mean 9.4e-6, max 4.3e-5; end max 1.1e-4
])
def test_png1_follows_great_circles(sphere, step, mean_bound, end_bound):
    V, F, N, seeds = sphere
    paths = geotrace.Model(V, F, N).trace(seeds, length=L, n_directions=12, step=step)
    assert set(paths.termination) == {"length"}
    assert np.all(paths.length_surface == L)
    plane, end = deviations(paths, V, seeds, use_curve=True)
    assert plane.mean() < mean_bound and plane.max() < 5 * mean_bound
    assert end.max() < end_bound
    # the points on M: M-hat's points moved onto the flat faces, within M-hat's distance from M
    assert np.abs(np.linalg.norm(paths.points, axis=1) - 1).max() < 0.01


def test_straightest_misses_them(sphere):
    V, F, N, seeds = sphere
    paths = geotrace.Model(V, F, N).trace(seeds, length=L, n_directions=12, method="straightest")
    plane, end = deviations(paths, V, seeds, use_curve=False)
    assert plane.mean() > 1e-3  # measured 5.5e-3: about 750x png1's
    assert end.mean() > 1e-2


def test_arrays_and_file_give_the_same_model(sphere, tmp_path):
    # The same up to the OBJ reader's rounding: tinyobjloader's decimal parser (which geotrace's
    # OBJ reader reproduces) is not correctly rounded, so coordinates differ by an ulp or so.
    # Fixed steps, which carry an ulp through as an ulp: the automatic step's discrete choices (a
    # step accepted or halved, the edge it ends on) turn it into a difference of the tolerance's
    # scale (measured 5.4e-6 here, tolerance 1e-4 h = 1.5e-5).
    V, F, N, seeds = sphere
    write_obj(tmp_path / "s.obj", V, F, N)
    a, b = geotrace.Model(V, F, N), geotrace.Model.load(tmp_path / "s.obj")
    assert {k: v for k, v in a.info().items() if k != "file"} == {k: v for k, v in b.info().items() if k != "file"}
    pa, pb = (m.trace(seeds[:3], length=1.0, n_directions=4, step="0.0625h") for m in (a, b))
    for i in range(len(pa)):
        assert np.abs(pa.curve(i)[-1] - pb.curve(i)[-1]).max() < 1e-12  # measured 2.2e-16


def test_without_normals_fitted_ones_match_exact_and_voronoi_is_worse(sphere):
    V, F, N, seeds = sphere
    exact, bare, voronoi = geotrace.Model(V, F, N), geotrace.Model(V, F), geotrace.Model(V, F, normals="voronoi")
    assert exact.info()["normals"] == "file" and bare.info()["normals"] == "fitted"
    assert voronoi.info()["normals"] == "voronoi"
    pe, pb, pv = (deviations(m.trace(seeds, length=L, n_directions=12), V, seeds, True)[0] for m in (exact, bare, voronoi))
    # measured (the default, automatic step) 2.0e-5 against exact normals' 9.3e-6 (issue 15's
    # bound for this sphere: 3e-5), Voronoi normals 3.1e-4; at h/16 1.9e-5, 7.4e-6 and 3.1e-4
    assert pb.mean() < 3e-5 and pb.mean() < 4 * pe.mean()
    assert pv.mean() > 10 * pb.mean()


def test_expmap_radius_is_the_geodesic_distance(sphere):
    V, F, N, seeds = sphere
    m = geotrace.Model(V, F, N)
    s = seeds[0]
    uv = m.expmap(int(s), radius=1.0, n_directions=60)
    inside = ~np.isnan(uv[:, 0])
    rho = np.linalg.norm(uv[inside], axis=1)
    true = np.arccos(np.clip(V[inside] @ V[s], -1, 1))
    assert inside.sum() > 50
    # measured 1.1e-3 (the default, automatic step: its longer steps interpolated linearly to the
    # samples h/16 apart), 6.7e-4 at h/16
    assert np.abs(rho - true).max() < 2e-3
    assert np.all(true[rho < 0.9] < 1.0 + 1e-3)


def test_eval_lies_on_the_sphere(sphere):
    V, F, N, _ = sphere
    m = geotrace.Model(V, F, N)
    faces = np.arange(0, len(F), 7)
    bary = np.tile([0.2, 0.3, 0.5], (len(faces), 1))
    points, normals = m.eval(faces, bary)
    r = np.linalg.norm(points, axis=1)
    assert np.abs(r - 1).max() < 1e-4  # M-hat's distance from the sphere: measured 1.4e-5
    assert np.abs(np.sum(normals * points, axis=1) / r - 1).max() < 1e-4
    flat = np.einsum("ij,ijk->ik", bary, V[F[faces]])
    assert np.abs(np.linalg.norm(flat, axis=1) - 1).max() > 1e-3  # the flat mesh is not
