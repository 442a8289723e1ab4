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

    Model(V, F, N=None, ...) builds from arrays, Model.load(path, ...) from a file; both take
    the same keywords. Lengths everywhere are in the mesh's units (those of the normalized mesh
    with normalize=True); h is the mean edge length.

    V: (n, 3) float vertex positions.
    F: (m, 3) integer vertex ids, one row per face (face ids are row numbers, corner order
        kept); negative or out-of-range ids are refused. A float64 C-order V (and N) and a
        uint32 C-order F are read in place, other integer or float dtypes converted.
    N: None or (n, 3) float vertex normals (used by normals="auto", like a file's vn).
    normals: "auto" (the file's or N's normals where every corner has one, else normals fitted
        to each vertex's two-ring), "file", "voronoi" (area-weighted averages) or "fitted".
    normalize: map the mesh into [-1, 1]^3 first.
    split_nonmanifold: split non-manifold vertices instead of refusing them (TopologyError).
    surface: "png1" or "pn" (plain PN triangles, for comparison).
    edge_plane: "corners" or "faces" (docs/mathematics.md §3.3).
    repair_normals: True repairs the normals that fold M-hat or tilt it too far from the faces
        (docs/mathematics.md §3.4), False keeps them as chosen; None (the default) repairs unless
        normals="file". What it changed is in info()["normal_repair"].

    Raises InputError for bad arrays or options, TopologyError for a non-manifold mesh.
    """

    def __init__(self, V, F, N=None, normals="auto", normalize=False, split_nonmanifold=False,
                 surface="png1", edge_plane="corners", repair_normals=None):
        self._core = _geotrace._Model.from_arrays(V, F, N, normals, normalize, split_nonmanifold,
                                                  surface, edge_plane, repair_normals)

    @classmethod
    def load(cls, path, normals="auto", normalize=False, split_nonmanifold=False, surface="png1",
             edge_plane="corners", repair_normals=None):
        """Reads an OBJ, PLY or OFF file (what `geotrace info` reads) and returns its Model.

        path: the file (str or os.PathLike); its vertex normals (OBJ vn) are the "file" normals.
        normals, normalize, split_nonmanifold, surface, edge_plane, repair_normals: as for
        Model(V, F, ...) (see help(geotrace.Model)).
        Raises InputError for a file that cannot be read or parsed (naming the file and line),
        TopologyError for a non-manifold mesh.
        """
        model = cls.__new__(cls)
        model._core = _geotrace._Model.load(str(path), normals, normalize, split_nonmanifold,
                                            surface, edge_plane, repair_normals)
        return model

    def info(self):
        """The keys and values of `geotrace info --json` for this model, as a dict: counts
        ("vertices", "faces", "edges", "boundary_loops", ...), topology ("orientable",
        "manifold", "component_details"), "mean_edge_length", "bbox_min", "bbox_max", the
        normals and their "normal_repair", the surface's "folded_corners" and "crease_edges"."""
        return json.loads(self._core.info_json())

    @property
    def vertex_count(self):
        """The number of vertices, int (more than the input's after split_nonmanifold)."""
        return self._core.vertex_count

    @property
    def face_count(self):
        """The number of faces, int (the rows of F)."""
        return self._core.face_count

    @property
    def mean_edge_length(self):
        """h, the mean edge length in mesh units, float: the unit of lengths written "…h"."""
        return self._core.mean_edge_length

    def trace(self, seeds, length, directions=None, n_directions=None, angles=None, step=None,
              method="png1", threads=0, tolerance=None, adaptive=False, projection="normal",
              pairs=False, tangents=False):
        """Traces every seed in every direction and returns the batch as Paths.

        Path i is seed i // d in direction i % d (d directions per seed), the order and
        numbering of `geotrace trace`; with pairs=True path i is seed i in direction i (as many
        directions or angles as seeds). m.trace((p.end_surface_face, p.end_surface_bary), L,
        directions=p.end_tangent, pairs=True) continues every path of a Paths p.

        seeds: k seeds, in one of these forms: vertex ids (an integer array or one int); seed
            strings, one or a list ("v:3", "f:F:B0,B1,B2", "e:V0,V1:T", "p:X,Y,Z"); a (k, 3)
            float array of points (each seeds at its closest mesh point); or a tuple
            (faces, bary) of (k,) integer face ids and (k, 3) float barycentrics in each face's
            corner order (or one id and one (3,) row), the form of Paths' points and ends.
        length: the arc length of every path (a positive float, mesh units), or a 1-D float
            array of one per path in path order (k * d of them, seed-major; with pairs=True k).
        Exactly one of:
        directions: (d, 3) float vectors (or one (3,) vector), each projected into the tangent
            plane at each seed; with pairs=True (k, 3), one per seed.
        n_directions: d (int >= 1) evenly spaced angles 360 j / d degrees.
        angles: (d,) float angles in degrees, counter-clockwise about the normal from the
            reference direction (at a vertex its first outgoing edge, in a face its first edge,
            projected into the tangent plane); with pairs=True (k,), one per seed.
        step: None (the default) is "auto", the error-controlled step (with adaptive=True:
            "0.0625h", fixed); else "auto", a fixed step as a multiple of h ("0.0625h") or an
            absolute length (a float or text like "0.01", mesh units). png1 only.
        method: "png1" (geodesics on the smooth surface M-hat) or "straightest" (straightest
            geodesics on the flat mesh).
        threads: worker threads, 0 for all cores; the result is the same for any count.
        tolerance: automatic steps' local error bound: None (the default "0.0001h"), a
            multiple of h ("0.0001h") or an absolute length (mesh units).
        adaptive: the seed paper's adaptive variation of a fixed step (refuses step="auto").
        projection: how png1's points on M-hat map onto M: "normal" (the foot along M-hat's
            normal) or "parametric" (the same face and barycentrics).
        pairs: seed i with direction i, one path per pair (directions or angles, not
            n_directions).
        tangents: also the unit tangent at every point (Paths.tangents, (P, 3)).

        Returns Paths (n = k * d paths, or k with pairs=True). Raises InputError for bad
        seeds, directions, lengths or options (the message names which). Ctrl-C stops a long
        batch with KeyboardInterrupt.
        """
        return Paths(self._core.trace(seeds, length, directions, n_directions, angles, step, tolerance,
                                      bool(adaptive), method, projection, int(threads), bool(pairs),
                                      bool(tangents)))

    def expmap(self, seed, radius, n_directions=None, step=_DEFAULT_STEP, method="png1",
               tolerance=None, threads=0):
        """The exponential map at one seed, dense: an (n_vertices, 2) float64 array of geodesic
        polar coordinates uv = rho (cos theta, sin theta) per vertex (rho in mesh units, theta
        counter-clockwise from the reference direction of trace's angles), NaN for vertices
        outside the disc of `radius` or where rays cross (docs/mathematics.md §7). For many
        seeds, expmaps() returns the same maps sparse.

        seed: one seed: a vertex id, a seed string, a (3,) point or one (face, bary).
        radius: the disc's geodesic radius, a positive float in mesh units.
        n_directions: None (the default: rays at most 3/2 h apart at the radius, bisected where
            they spread, the library's auto_directions) or an int from 3 to 1000000 rays.
        step: "auto" (the default: error-controlled steps, the rays sampled every h/4) or a
            fixed step ("0.0625h" or a length in mesh units), also the sample spacing.
        method: "png1" or "straightest", as for trace().
        tolerance: automatic steps' local error bound, as for trace() (None: "0.0001h").
        threads: 0 for all cores; the result is the same for any count.
        """
        return self._core.expmap(seed, float(radius), n_directions, step, tolerance, method, int(threads))

    def expmaps(self, seeds, radius, n_directions=None, step=_DEFAULT_STEP, method="png1",
                threads=0, tolerance=None):
        """The exponential maps of many seeds, sparse: ExpMaps with, for seed i, the vertices
        within `radius` and their geodesic polar coordinates uv = rho (cos theta, sin theta)
        about it (what `geotrace expmap --format npy` writes).

        seeds: every form trace() takes (vertex ids, seed strings, (k, 3) points, (faces, bary)).
        radius, n_directions, step, method, tolerance, threads: as for expmap(); the result is
        the same for any thread count. Ctrl-C stops a long batch with KeyboardInterrupt.
        """
        return ExpMaps(self._core.expmaps(seeds, float(radius), n_directions, step, tolerance, method,
                                          int(threads)))

    def eval(self, faces, bary):
        """The smooth surface M-hat at face points.

        faces: (k,) integer face ids (or one id).
        bary: (k, 3) float barycentrics in each face's corner order (or one (3,) row), checked
            like "f:" seeds.
        Returns (points, normals): (k, 3) float64 each, the points of M-hat and its unit normals
        there.
        """
        return self._core.eval(faces, bary)

    def __repr__(self):
        return "geotrace.Model(%r, %d vertices, %d faces)" % (self._core.path, self.vertex_count, self.face_count)
