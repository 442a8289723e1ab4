"""The end state of every path through Python: Paths' frames (start and end tangent and normal),
its end as a start point (end_surface_face, end_surface_bary), per-point tangents, transport, and chaining the
ends of one batch into the starts of the next (pairs=True). Against exact answers on the unit
icosphere (642 vertices, exact normals, h = 0.151): great circles, and Gauss-Bonnet for a
geodesic triangle of three chained sides; chaining across the seam of a Moebius strip. The values
in the comments were measured with these workloads; bounds leave at least 2x room, and say what
sets them."""
import numpy as np
import pytest

import geotrace
from conftest import SPOT, icosphere, moebius

L = 3 ** 0.5
FRAME = 1e-9  # the engine's path_check::frame: each vector normalised or projected once, a few ulps off


@pytest.fixture(scope="module")
def sphere():
    V, F, N = icosphere(3)
    seeds = np.random.default_rng(1).choice(len(V), 20, replace=False)
    return geotrace.Model(V, F, N), V, seeds


@pytest.fixture(scope="module")
def spot():
    return geotrace.Model.load(SPOT)


def rowdot(a, b):
    return np.einsum("ij,ij->i", a, b)


def unit_rows(a):
    return np.abs(np.linalg.norm(a, axis=1) - 1).max() < FRAME


def turned(t, n, degrees):
    """t turned counter-clockwise about n by `degrees` (rows; degrees one or one per row)."""
    a = np.radians(np.asarray(degrees, dtype=float)).reshape(-1, 1)
    return np.cos(a) * t + np.sin(a) * np.cross(n, t)


@pytest.mark.parametrize("method", ["png1", "straightest"])
def test_frames_are_per_path_unit_and_orthogonal(spot, method):
    p = spot.trace(["v:3", "f:12:0.2,0.3,0.5", "e:0,1:0.25"], 1.5, n_directions=5, method=method)
    n = len(p)
    for name in ("start_tangent", "start_normal", "end_tangent", "end_normal", "end_surface_bary"):
        a = getattr(p, name)
        assert a.shape == (n, 3) and a.dtype == np.float64, name
    assert p.end_surface_face.shape == (n,) and p.end_surface_face.dtype == np.int64
    assert p.tangents is None and p[0].tangents is None
    for t, nn in ((p.start_tangent, p.start_normal), (p.end_tangent, p.end_normal)):
        assert unit_rows(t) and unit_rows(nn) and np.abs(rowdot(t, nn)).max() < FRAME
    q = p[4]
    assert np.array_equal(q.end_tangent, p.end_tangent[4]) and q.end_surface_face == p.end_surface_face[4]
    if method == "png1":
        # the direction asked for, projected into M-hat's tangent plane once more by the tracer
        # (measured 4.6e-15 at vertices, where the automatic start moves into the fan face the
        # direction enters)
        assert np.abs(p.start_tangent - p.direction_xyz).max() < 1e-13
    else:
        # straightest sets off in the start face's plane, not M-hat's: a different vector
        assert np.abs(p.start_tangent - p.direction_xyz).max() > 1e-2


def test_straightest_frames_are_the_flat_faces(sphere):
    m, V, _ = sphere
    F = icosphere(3)[1]
    p = m.trace(["f:%d:0.2,0.3,0.5" % f for f in (5, 100, 900)], 1.0, n_directions=3, method="straightest")
    corners = V[F[p.faces[p.offsets[:-1]]]]  # the start faces' corners
    face_normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    face_normal /= np.linalg.norm(face_normal, axis=1)[:, None]
    assert np.abs(p.start_normal - face_normal).max() < 1e-14  # the start face's winding side
    assert np.abs(rowdot(p.start_tangent, face_normal)).max() < 1e-14
    # the end: the last point's face and barycentrics
    last = p.offsets[1:] - 1
    assert np.array_equal(p.end_surface_face, p.faces[last]) and np.array_equal(p.end_surface_bary, p.bary[last])


@pytest.mark.parametrize("method", ["png1", "straightest"])
def test_tangents_are_one_unit_vector_per_point_and_change_nothing_else(spot, method):
    plain = spot.trace([3, 500], 2.0, n_directions=4, method=method)
    p = spot.trace([3, 500], 2.0, n_directions=4, method=method, tangents=True)
    assert p.tangents.shape == p.points.shape and unit_rows(p.tangents)
    for name in ("points", "surface_points", "faces", "bary", "crossing", "offsets", "end_tangent", "end_normal",
                 "end_surface_face", "end_surface_bary", "start_tangent"):
        assert np.array_equal(getattr(plain, name), getattr(p, name)), name
    first, last = p.offsets[:-1], p.offsets[1:] - 1
    assert np.array_equal(p.tangents[first], p.start_tangent)
    assert np.array_equal(p.tangents[last], p.end_tangent)
    assert np.array_equal(p[2].tangents, p.tangents[p.offsets[2]:p.offsets[3]])
    # a crossing row (png1's inserted edge and vertex crossings) carries its step's start tangent:
    # the tangent of the step row before it
    rows = np.arange(len(p.points))
    step_row = np.maximum.accumulate(np.where(p.crossing, 0, rows))
    assert p.crossing.any() == (method == "png1")
    assert np.array_equal(p.tangents, p.tangents[step_row])


def test_tangents_of_great_circles_are_tangent_to_the_sphere(sphere):
    # At the step rows, M-hat's tangent planes: off the sphere's by M-hat's normal error (measured
    # 2.8e-4, the end normals' 3.0e-4 above); straightest's lie in the flat faces (9.5e-2 off).
    m, V, seeds = sphere
    p = m.trace(seeds[:4], 2.0, n_directions=4, tangents=True)
    step = ~p.crossing
    x = p.surface_points[step]
    assert np.abs(rowdot(p.tangents[step], x / np.linalg.norm(x, axis=1)[:, None])).max() < 6e-4


def test_end_frame_of_a_great_circle_is_the_analytic_one(sphere):
    # The great circle from seed s along d ends at x = s cos L + d sin L with tangent
    # -s sin L + d cos L and normal x. M-hat is not the sphere: its normal at the end is off the
    # sphere's by e_N (measured up to 3.0e-4), the end point by e_x (1.0e-4), and the tangent,
    # perpendicular to the normal and along the curve, by at most their sum again (the C++
    # test's bound): measured 3.4e-4 (mean 1.0e-4), bound 2 (e_N + e_x) and 7e-4 absolutely.
    m, V, seeds = sphere
    p = m.trace(seeds, L, n_directions=12)
    assert set(p.termination) == {"length"}
    s, d = V[seeds[p.seed]], p.start_tangent
    x, t = s * np.cos(L) + d * np.sin(L), -s * np.sin(L) + d * np.cos(L)
    end, _ = m.eval(p.end_surface_face, p.end_surface_bary)
    e_x = np.linalg.norm(end - x, axis=1)
    e_n = np.linalg.norm(p.end_normal - end / np.linalg.norm(end, axis=1)[:, None], axis=1)
    e_t = np.linalg.norm(p.end_tangent - t, axis=1)
    assert np.all(e_t <= 2 * (e_n + e_x)) and e_t.max() < 7e-4
    assert np.abs(p.start_normal - s).max() < 1e-12  # the exact normal, outward: the faces' winding side
    assert e_x.max() < 2.5e-4  # measured 1.05e-4, as test_sphere.py's great circles


def test_end_face_and_bary_name_the_end_of_the_curve(sphere):
    # png1's end is an M-hat point; the last row of points is its foot on M, another point of M-hat
    m, V, seeds = sphere
    p = m.trace(seeds, L, n_directions=12)
    end, _ = m.eval(p.end_surface_face, p.end_surface_bary)
    last = np.array([q.curve()[-1] for q in p])
    assert np.abs(end - last).max() < 1e-12  # measured 7.8e-16
    assert np.abs(p.end_surface_bary.sum(axis=1) - 1).max() < 1e-12 and p.end_surface_bary.min() >= 0


def test_transport_keeps_length_and_angle_to_the_tangent(spot):
    p = spot.trace(np.arange(0, 800, 50), 2.0, n_directions=6)
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, len(p)))
    b0 = np.cross(p.start_normal, p.start_tangent)
    v = a[:, None] * p.start_tangent + b[:, None] * b0  # tangent vectors at the starts
    w = p.transport(v)
    assert w.shape == v.shape and w.dtype == np.float64
    assert np.abs(np.linalg.norm(w, axis=1) - np.hypot(a, b)).max() < 1e-14
    cos_v = rowdot(v, p.start_tangent) / np.hypot(a, b)
    cos_w = rowdot(w, p.end_tangent) / np.linalg.norm(w, axis=1)
    assert np.abs(cos_v - cos_w).max() < 1e-14
    assert np.abs(rowdot(w, p.end_normal)).max() < 1e-14  # tangent at the end
    # the normal goes to the normal, the start tangent to the end tangent, and Path.transport is row i
    assert np.abs(p.transport(p.start_normal) - p.end_normal).max() < 1e-15
    assert np.abs(p.transport(p.start_tangent) - p.end_tangent).max() < 1e-15
    assert np.array_equal(p[5].transport(v[5]), w[5])


def test_a_chained_geodesic_triangle_turns_its_transported_frame_by_its_area(sphere):
    # The octant triangle: three quarter circles with left turns of 90 degrees at the corners
    # (each side continuing from the last one's end face and barycentrics), enclosing pi / 2 of
    # the unit sphere; Gauss-Bonnet: a vector carried around comes back turned by pi / 2 and the
    # triangle closes. Measured on 92 triangles: holonomy off by up to 1.24e-4 and closing gap
    # 1.3e-4 with the default step, 1.0e-4 and 1.1e-4 with fixed h/16 steps: M-hat's deviation
    # from the sphere, not the step, sets them (the C++ test on the 2562-vertex icosphere: 5e-6).
    m, V, _ = sphere
    seeds = np.arange(0, len(V), 7)
    side = m.trace(seeds, np.pi / 2, angles=np.full(len(seeds), 40.0), pairs=True)
    v0, n0 = side.start_tangent, side.start_normal
    carried = side.transport(v0)
    for _ in range(2):
        side = m.trace((side.end_surface_face, side.end_surface_bary), np.pi / 2,
                       directions=turned(side.end_tangent, side.end_normal, 90.0), pairs=True)
        carried = side.transport(carried)
    end, _ = m.eval(side.end_surface_face, side.end_surface_bary)
    angle = np.arctan2(rowdot(np.cross(v0, carried), n0), rowdot(v0, carried))
    assert np.abs(angle - np.pi / 2).max() < 3e-4
    assert np.linalg.norm(end - V[seeds], axis=1).max() < 3e-4


@pytest.mark.parametrize("step, bound", [
    # Default (automatic) steps: the continuation restarts the step controller, so the two step
    # sequences differ and so do their errors, each step's within the tolerance 1e-4 h = 1.5e-5:
    # measured up to 3.9e-5 (mean 4.6e-6) apart, below either path's own error against the great
    # circle (1.05e-4). Bound: 10 tolerances, 1.5e-4, still far below anything of the mesh (h).
    (None, 1.5e-4),
    # Fixed h/16 steps: only the first leg's last, shortened step and the shifted grid after it
    # differ; measured 3.0e-8.
    ("0.0625h", 1e-7),
])
def test_chaining_ends_into_starts_traces_the_path_of_the_summed_length(sphere, step, bound):
    m, V, seeds = sphere
    kw = {} if step is None else {"step": step}
    whole = m.trace(seeds, L, n_directions=12, **kw)
    w_end, _ = m.eval(whole.end_surface_face, whole.end_surface_bary)
    s, d = V[seeds[whole.seed]], whole.start_tangent
    error = np.linalg.norm(w_end - (s * np.cos(L) + d * np.sin(L)), axis=1)
    for l1 in (0.5, 1.0):
        first = m.trace(seeds, l1, n_directions=12, **kw)
        second = m.trace((first.end_surface_face, first.end_surface_bary), L - l1, directions=first.end_tangent, pairs=True, **kw)
        assert set(second.termination) == {"length"}
        assert np.abs(first.length_surface + second.length_surface - whole.length_surface).max() < 1e-12
        c_end, _ = m.eval(second.end_surface_face, second.end_surface_bary)
        chain = np.linalg.norm(c_end - w_end, axis=1)
        assert chain.max() < bound and chain.max() < error.max()
        assert np.linalg.norm(second.end_tangent - whole.end_tangent, axis=1).max() < bound
        # the start of the continuation is the end it continues, frame and all
        assert np.abs(second.start_tangent - first.end_tangent).max() < 1e-14
        assert np.abs(second.start_normal - first.end_normal).max() < 1e-14  # orientable: one side


def test_chaining_across_the_seam_of_a_moebius_strip():
    # Starts every 7th face, heading round the strip, 0.5 + 0.5. The bound: the whole path's own
    # error, estimated against the same path at a 16 times finer tolerance (measured up to 1.0e-4;
    # the chained end points 1.2e-5 from the whole's). A continuation starts on its start face's
    # side: where the first leg ended across the twisted edge its start normal is the first's
    # end normal negated (measured: exactly those 13 paths). Transport is unaffected, since it
    # uses each frame's normal only in pairs with its binormal n x t: carried along both legs a
    # vector ends where it ends carried along the whole (measured 2.8e-6 apart).
    V, F = moebius(100, 6)
    m = geotrace.Model(V, F)
    faces = np.arange(0, len(F), 7)
    bary = np.full((len(faces), 3), 1 / 3)
    c = V[F[faces]].mean(axis=1)
    u = np.arctan2(c[:, 1], c[:, 0])
    along = np.column_stack([-np.sin(u), np.cos(u), np.zeros(len(u))])
    whole = m.trace((faces, bary), 1.0, directions=along, pairs=True)
    finer = m.trace((faces, bary), 1.0, directions=along, pairs=True, tolerance="6.25e-6h")
    first = m.trace((faces, bary), 0.5, directions=along, pairs=True)
    second = m.trace((first.end_surface_face, first.end_surface_bary), 0.5, directions=first.end_tangent, pairs=True)
    ok = (whole.termination == "length") & (first.termination == "length") & (second.termination == "length")
    assert ok.sum() >= 50  # measured 87 of 172 (the others reach the boundary)
    end = {k: m.eval(p.end_surface_face, p.end_surface_bary)[0][ok] for k, p in (("whole", whole), ("finer", finer), ("chain", second))}
    chain, error = (np.linalg.norm(end[k] - end["whole"], axis=1).max() for k in ("chain", "finer"))
    assert chain < error
    _, stored = m.eval(first.end_surface_face, first.end_surface_bary)
    across = rowdot(first.end_normal, stored) < 0  # the first leg ended on the far side of the twist
    assert across[ok].sum() > 0
    flipped = rowdot(first.end_normal, second.start_normal) < 0
    assert np.array_equal(flipped, across)
    # The normal carried along both legs, the continuation's flipped back where it starts
    # flipped, is the whole path's, across the seam too.
    side = np.where(flipped, -1.0, 1.0)[:, None]
    n_chain = side * second.end_normal
    assert rowdot(n_chain, whole.end_normal)[ok].min() > 0.999
    # Unit tangent vectors carried along both legs and along the whole: apart by no more than
    # the two end frames (tangent, carried normal x tangent) are: their tangents measured up to
    # 3.0e-5 apart, the chaining's own difference. Had a flipped start normal not cancelled in
    # transport, the binormal part would flip: apart by up to 2.
    angle = np.random.default_rng(0).uniform(0, 360, len(faces))
    v = turned(whole.start_tangent, whole.start_normal, angle)
    apart = np.linalg.norm(second.transport(first.transport(v)) - whole.transport(v), axis=1)
    d_t = np.linalg.norm(second.end_tangent - whole.end_tangent, axis=1)
    d_b = np.linalg.norm(np.cross(n_chain, second.end_tangent) - np.cross(whole.end_normal, whole.end_tangent), axis=1)
    assert np.all((apart <= np.hypot(d_t, d_b) + 1e-14)[ok])
    assert apart[ok].max() < 1e-4
