"""geotrace.Paths: a traced batch as numpy columns, one row per point or per path."""
import numpy as np

from . import _geotrace

_PER_POINT = ("points", "surface_points", "faces", "bary", "crossing")
_PER_PATH = ("seed", "direction", "direction_xyz", "length_mesh", "length_surface", "steps",
             "fallback_steps", "start_tangent", "start_normal", "end_tangent", "end_normal",
             "end_surface_face", "end_surface_bary")
_FRAMES = ("start_tangent", "start_normal", "end_tangent", "end_normal")


class Path:
    """One path of a Paths: its point rows (views into the batch's arrays) and its values."""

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
        (whose surface point is the patch at the flat point's face coordinates, off the curve)."""
        return self.surface_points[~self.crossing]

    def transport(self, vector):
        """A (3,) vector of the start's tangent plane carried to the end (see Paths.transport)."""
        frames = [getattr(self, name)[None] for name in _FRAMES]
        return _geotrace.transport(*frames, np.asarray(vector, dtype=float).reshape(1, -1))[0]

    def __len__(self):
        return len(self.points)

    def __repr__(self):
        return "geotrace.Path(%d, %d points, %s)" % (self.index, len(self), self.termination)


class Paths:
    """The paths of one Model.trace call, path after path (seed-major, or pair after pair).

    Per point (P rows, path i is rows offsets[i]:offsets[i + 1]): points (P, 3) on the mesh M,
    surface_points (P, 3) on M-hat, faces (P,), bary (P, 3) in each face's corner order,
    crossing (P,) bool: an inserted edge or vertex crossing; tangents (P, 3) the unit tangent at
    each point with tangents=True, else None. Per path (n rows): offsets (n + 1,), termination
    (str: length, boundary, max_steps, degenerate), length_mesh, length_surface, steps,
    fallback_steps, seed and direction (indices), direction_xyz (n, 3) the unit tangent asked for
    (in M-hat's tangent plane), lengths (n,) the arc length asked for, message (why, for
    degenerate paths), and the frames: start_tangent, start_normal, end_tangent, end_normal
    (n, 3), end_surface_face (n,), end_surface_bary (n, 3), the end as a start point. The values
    equal `geotrace trace`'s JSON.

    start_tangent is the direction the path set off in: direction_xyz for png1, the direction
    in the start face's plane for straightest. The normals are those of the surface the method
    traces on (png1: M-hat; straightest: the flat faces), the end normal carried continuously
    along the path: across the seam of a non-orientable mesh it may be opposite to the stored
    normals' side. A path that ends at the boundary or degenerates has the end state of its last
    point. end_surface_face and end_surface_bary name the end of the traced curve (png1: the M-hat
    point), not the last row of points (its foot on M): the start that continues the path.

    A crossing row carries the patch point at the flat point's face coordinates, not a point of
    the M-hat curve: plot curve(i), not every surface_points row.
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
        return len(self.offsets) - 1

    def __getitem__(self, i):
        if not isinstance(i, (int, np.integer)):
            raise TypeError("Paths index must be an integer")
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError("path %d out of range (%d paths)" % (i, n))
        return Path(self, int(i))

    def __iter__(self):
        return (Path(self, i) for i in range(len(self)))

    def curve(self, i):
        """Path i's M-hat curve (see Path.curve)."""
        return self[i].curve()

    def transport(self, vectors):
        """Vectors of the start tangent planes, (n, 3), one per path, carried to the ends: row i's
        components in path i's start frame (start_tangent, start_normal x start_tangent,
        start_normal) put on its end frame (end_tangent, end_normal x end_tangent, end_normal),
        the C++ geotrace::transport. Along a geodesic this is parallel transport: a tangent vector
        keeps its length and its angle to the path's tangent; a normal part goes to the end
        normal. Returns (n, 3) float64."""
        return _geotrace.transport(*(getattr(self, name) for name in _FRAMES), vectors)

    def __repr__(self):
        return "geotrace.Paths(%d paths, %d points, %s)" % (len(self), len(self.points), self.method)
