"""geotrace.Model: a mesh with its normals, smooth surface and BVH, built once, read-only after."""
import json

from . import _geotrace
from ._expmaps import ExpMaps
from ._paths import Paths

# The one default step of the library, the program and this module: error-controlled, with the
# library's default tolerance (1e-4 h).
_DEFAULT_STEP = "auto"


class Model:
    """A triangle mesh ready for tracing: the half-edge mesh, vertex normals, the smooth surface
    M-hat over it and Embree's BVH. Read-only once built: any number of Python threads may trace
    on one Model at once (each call releases the GIL).

    Model(V, F, N=None, ...) builds from arrays: V (n, 3) floats, F (m, 3) integer vertex ids
    (corner order kept, face ids are row numbers), N optional (n, 3) vertex normals. A float64
    C-order V and a uint32 C-order F are read in place, other dtypes converted.

    normals: "auto" (the file's or N's normals where every corner has one, else normals fitted
    to each vertex's two-ring), "file", "voronoi" (area-weighted averages) or "fitted". normalize: map into [-1, 1]^3. split_nonmanifold:
    split non-manifold vertices instead of refusing them. surface: "png1" or "pn" (plain PN
    triangles, for comparison). edge_plane: "corners" or "faces" (docs/mathematics.md §3.3).
    repair_normals: True repairs the normals that fold M-hat or tilt it too far from the faces
    (docs/mathematics.md §3.4), False keeps them as chosen; None (the default) repairs unless
    normals="file". What it changed is in info()["normal_repair"].
    """

    def __init__(self, V, F, N=None, normals="auto", normalize=False, split_nonmanifold=False,
                 surface="png1", edge_plane="corners", repair_normals=None):
        self._core = _geotrace._Model.from_arrays(V, F, N, normals, normalize, split_nonmanifold,
                                                  surface, edge_plane, repair_normals)

    @classmethod
    def load(cls, path, normals="auto", normalize=False, split_nonmanifold=False, surface="png1",
             edge_plane="corners", repair_normals=None):
        """Reads an OBJ, PLY or OFF file (what `geotrace info` reads)."""
        model = cls.__new__(cls)
        model._core = _geotrace._Model.load(str(path), normals, normalize, split_nonmanifold,
                                            surface, edge_plane, repair_normals)
        return model

    def info(self):
        """The keys and values of `geotrace info --json`, as a dict."""
        return json.loads(self._core.info_json())

    @property
    def vertex_count(self):
        return self._core.vertex_count

    @property
    def face_count(self):
        return self._core.face_count

    @property
    def mean_edge_length(self):
        """h, the unit of lengths written "…h"."""
        return self._core.mean_edge_length

    def trace(self, seeds, length, directions=None, n_directions=None, angles=None, step=None,
              method="png1", threads=0, tolerance=None, adaptive=False, projection="normal",
              pairs=False, tangents=False):
        """Traces every seed in every direction: path i is seed i // d in direction i % d
        (d directions per seed), the order and numbering of `geotrace trace`; with pairs=True
        path i is seed i in direction i (directions or angles, as many as seeds).

        seeds: vertex ids (an int array or one int), seed strings ("v:3", "f:F:B0,B1,B2",
        "e:V0,V1:T", "p:X,Y,Z"), (k, 3) points (their closest mesh points), or a tuple
        (faces, bary) of (k,) face ids and (k, 3) barycentrics, the form of Paths' points and
        ends: m.trace((p.end_surface_face, p.end_surface_bary), L, directions=p.end_tangent, pairs=True)
        continues every path of p.
        Exactly one of directions ((d, 3) vectors, projected into the tangent plane at each
        seed), n_directions (d evenly spaced angles) or angles (degrees from the reference
        direction). length: one arc length for every path, or a 1-D array of one per path (in
        path order). step: None, the default, is "auto" (error-controlled, with tolerance,
        default "0.0001h"), or "0.0625h" with adaptive=True, as on the command line; else
        "0.0625h" (a multiple of the mean edge length h), an absolute length, or "auto".
        method: "png1" or "straightest". threads: 0 for all cores; the result is the same for any
        count. tangents: also the unit tangent at every point (Paths.tangents).
        Returns Paths. Ctrl-C stops a long batch with KeyboardInterrupt.
        """
        return Paths(self._core.trace(seeds, length, directions, n_directions, angles, step, tolerance,
                                      bool(adaptive), method, projection, int(threads), bool(pairs),
                                      bool(tangents)))

    def expmap(self, seed, radius, n_directions=None, step=_DEFAULT_STEP, method="png1",
               tolerance=None, threads=0):
        """The exponential map at one seed (a vertex id, a seed string, a 3D point or one
        (face, bary)): an (n_vertices, 2) float array of geodesic polar coordinates
        rho (cos theta, sin theta), NaN for vertices outside the disc of `radius` or where rays
        cross (docs/mathematics.md §7). n_directions: None (the default: rays at most 3/2 h apart at
        the radius, geotrace.expmap_directions) or at least 3. step: "auto" (the default; the rays
        sampled every h/4) or a fixed step, also the sample spacing. threads: 0 for all cores.
        For many seeds, expmaps() returns the same maps sparse.
        """
        return self._core.expmap(seed, float(radius), n_directions, step, tolerance, method, int(threads))

    def expmaps(self, seeds, radius, n_directions=None, step=_DEFAULT_STEP, method="png1",
                threads=0, tolerance=None):
        """The exponential maps of many seeds, sparse: ExpMaps with, for seed i, the vertices
        within `radius` and their geodesic polar coordinates uv = rho (cos theta, sin theta)
        about it (what `geotrace expmap --format npy` writes). seeds: every form trace() takes
        (vertex ids, seed strings, (k, 3) points, (faces, bary)). n_directions, step, method,
        tolerance, threads: as for expmap(); the result is the same for any thread count.
        Ctrl-C stops a long batch with KeyboardInterrupt.
        """
        return ExpMaps(self._core.expmaps(seeds, float(radius), n_directions, step, tolerance, method,
                                          int(threads)))

    def eval(self, faces, bary):
        """The smooth surface at face points: faces (k,) ids, bary (k, 3) barycentrics in each
        face's corner order. Returns (points, normals), both (k, 3)."""
        return self._core.eval(faces, bary)

    def __repr__(self):
        return "geotrace.Model(%r, %d vertices, %d faces)" % (self._core.path, self.vertex_count, self.face_count)
