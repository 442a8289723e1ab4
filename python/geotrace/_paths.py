"""geotrace.Paths: a traced batch as numpy columns, one row per point or per path."""
import numpy as np

from . import _geotrace

_PER_POINT = ("points", "surface_points", "faces", "bary", "crossing")
_PER_PATH = ("seed", "direction", "direction_xyz", "length_mesh", "length_surface", "steps",
             "fallback_steps", "start_tangent", "start_normal", "end_tangent", "end_normal",
             "end_surface_face", "end_surface_bary")
_FRAMES = ("start_tangent", "start_normal", "end_tangent", "end_normal")


class Path:
    """One path of a Paths, paths[i]: its p point rows (views into the batch's arrays) and its
    row of the per-path values, with the names and meanings of Paths' (help(geotrace.Paths)).

    Per point: points, surface_points, bary, and with tangents=True tangents, float64 (p, 3);
    faces int64 (p,); crossing bool (p,); tangents None without tangents=True.
    Its values: seed, direction, steps, fallback_steps, end_surface_face (numpy int64);
    length_mesh, length_surface (numpy float64, mesh units); direction_xyz, start_tangent,
    start_normal, end_tangent, end_normal, end_surface_bary (float64 (3,)); length (float, the
    arc length asked for); termination (str: "length", "boundary", "max_steps" or
    "degenerate"); message (str, why for a degenerate path, else ""); index (int, i).
    """

    def __init__(self, paths, i):
        rows = slice(int(paths.offsets[i]), int(paths.offsets[i + 1]))
        for name in _PER_POINT:
            setattr(self, name, getattr(paths, name)[rows])
        self.tangents = None if paths.tangents is None else paths.tangents[rows]
        for name in _PER_PATH:
            setattr(self, name, getattr(paths, name)[i])
        self.length = float(paths.lengths[i])
        self.termination = str(paths.termination[i])
        self.message = paths.message[i]
        self.index = i

    def curve(self):
        """The M-hat curve: the surface points of the method's steps, without the crossing rows
        (whose surface point is the patch at the flat point's face coordinates, off the curve).
        Returns a (q, 3) float64 array, q <= len(self)."""
        return self.surface_points[~self.crossing]

    def transport(self, vector):
        """A vector at the start carried to the end along the path (see Paths.transport).

        vector: a (3,) float vector, components in 3D (mesh axes).
        Returns a (3,) float64 vector."""
        frames = [getattr(self, name)[None] for name in _FRAMES]
        return _geotrace.transport(*frames, np.asarray(vector, dtype=float).reshape(1, -1))[0]

    def __len__(self):
        """p, the path's number of point rows."""
        return len(self.points)

    def __repr__(self):
        return "geotrace.Path(%d, %d points, %s)" % (self.index, len(self), self.termination)


class Paths:
    """The paths of one Model.trace call, path after path (seed-major, or pair after pair):
    n paths of P points in all, as numpy columns. The values equal `geotrace trace`'s JSON.
    Lengths are in mesh units; every vector is 3D, in the mesh's axes.

    Per point (P rows, path i is rows offsets[i]:offsets[i + 1]):
    points          float64 (P, 3)  the point on the mesh M
    surface_points  float64 (P, 3)  the point on the smooth surface M-hat
    faces           int64 (P,)      its face
    bary            float64 (P, 3)  its barycentrics, in the face's corner order
    crossing        bool (P,)       an inserted edge or vertex crossing, not a step of the method
    tangents        float64 (P, 3)  the unit tangent at each point with tangents=True, else None

    Per path (n rows):
    offsets         int64 (n + 1,)  path i's point rows are offsets[i]:offsets[i + 1]
    seed, direction int64 (n,)      its seed's index and its direction's for that seed (with
                                    pairs=True both i)
    direction_xyz   float64 (n, 3)  the unit tangent asked for (in M-hat's tangent plane)
    lengths         float64 (n,)    the arc length asked for
    termination     str (n,)        how it ended: "length", "boundary", "max_steps", "degenerate"
    message         list of n str   why, for degenerate paths ("" for the others)
    length_mesh     float64 (n,)    the length of the polyline on M
    length_surface  float64 (n,)    the arc length travelled on M-hat
    steps           int64 (n,)      integration steps (png1) or faces crossed (straightest)
    fallback_steps  int64 (n,)      png1 steps taken as a walk along the tangent
    start_tangent, start_normal, end_tangent, end_normal
                    float64 (n, 3)  the unit frames at the two ends (docs/mathematics.md §4.7)
    end_surface_face  int64 (n,)    the end as a start point: its face
    end_surface_bary  float64 (n, 3)  and its barycentrics

    The batch's arguments: mesh (str, the file or "arrays"), method (str), length (the argument:
    a float, or with a length array lengths), step (float, the fixed step's length, or "auto"),
    tolerance (float, the automatic steps' tolerance in mesh units, else None).

    start_tangent is the direction the path set off in: direction_xyz for png1, the direction
    in the start face's plane for straightest. The normals are those of the surface the method
    traces on (png1: M-hat; straightest: the flat faces), the end normal carried continuously
    along the path: across the seam of a non-orientable mesh it may be opposite to the stored
    normals' side. A path that ends at the boundary or degenerates has the end state of its last
    point. end_surface_face and end_surface_bary name the end of the traced curve (png1: the M-hat
    point), not the last row of points (its foot on M): the start that continues the path,
    m.trace((p.end_surface_face, p.end_surface_bary), L, directions=p.end_tangent, pairs=True).

    A crossing row carries the patch point at the flat point's face coordinates, not a point of
    the M-hat curve: plot curve(i), not every surface_points row.

    len(paths) is n; paths[i] is a Path; iterating gives the paths in order as Path. Paths(arrays) is
    built by Model.trace and geotrace.dask.read_shards from the extension's dict of columns.
    """

    def __init__(self, arrays):
        for name in _PER_POINT + _PER_PATH + ("offsets",):
            setattr(self, name, arrays[name])
        self.tangents = arrays.get("tangents")
        self.lengths = arrays["path_length"]
        names = np.array(arrays["termination_names"])
        self.termination = names[arrays["termination_code"]]
        # The codes and their names as the library numbers them, for the npy folders (_npy.py).
        self._termination_code, self._termination_names = arrays["termination_code"], list(arrays["termination_names"])
        self.message = list(arrays["message"])
        self.mesh, self.method = arrays["mesh"], arrays["method"]
        self.length = arrays["length"] if arrays["length"] is not None else self.lengths
        self.step, self.tolerance = arrays["step"], arrays["tolerance"]

    def __len__(self):
        """n, the number of paths."""
        return len(self.offsets) - 1

    def __getitem__(self, i):
        """Path i (an int, negative from the end), a Path of views; IndexError out of range."""
        if not isinstance(i, (int, np.integer)):
            raise TypeError("Paths index must be an integer")
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError("path %d out of range (%d paths)" % (i, n))
        return Path(self, int(i))

    def __iter__(self):
        """The paths in order, as Path objects."""
        return (Path(self, i) for i in range(len(self)))

    def curve(self, i):
        """Path i's M-hat curve, a (q, 3) float64 array (see Path.curve)."""
        return self[i].curve()

    def transport(self, vectors):
        """Vectors at the starts, (n, 3) floats, one per path, carried to the ends: row i's
        components in path i's start frame (start_tangent, start_normal x start_tangent,
        start_normal) put on its end frame (end_tangent, end_normal x end_tangent, end_normal),
        the C++ geotrace::transport. Along a geodesic this is parallel transport: a tangent vector
        keeps its length and its angle to the path's tangent; a normal part goes to the end
        normal. Returns (n, 3) float64."""
        return _geotrace.transport(*(getattr(self, name) for name in _FRAMES), vectors)

    def __repr__(self):
        return "geotrace.Paths(%d paths, %d points, %s)" % (len(self), len(self.points), self.method)
