"""geotrace.Paths: a traced batch as numpy columns, one row per point or per path."""
import numpy as np

_PER_POINT = ("points", "surface_points", "faces", "bary", "crossing")
_PER_PATH = ("seed", "direction", "direction_xyz", "length_mesh", "length_surface", "steps",
             "fallback_steps")


class Path:
    """One path of a Paths: its point rows (views into the batch's arrays) and its values."""

    def __init__(self, paths, i):
        rows = slice(int(paths.offsets[i]), int(paths.offsets[i + 1]))
        for name in _PER_POINT:
            setattr(self, name, getattr(paths, name)[rows])
        for name in _PER_PATH:
            setattr(self, name, getattr(paths, name)[i])
        self.termination = str(paths.termination[i])
        self.message = paths.message[i]
        self.index = i

    def curve(self):
        """The M-hat curve: the surface points of the method's steps, without the crossing rows
        (whose surface point is the patch at the flat point's face coordinates, off the curve)."""
        return self.surface_points[~self.crossing]

    def __len__(self):
        return len(self.points)

    def __repr__(self):
        return "geotrace.Path(%d, %d points, %s)" % (self.index, len(self), self.termination)


class Paths:
    """The paths of one Model.trace call, path after path (seed-major).

    Per point (P rows, path i is rows offsets[i]:offsets[i + 1]): points (P, 3) on the mesh M,
    surface_points (P, 3) on M-hat, faces (P,), bary (P, 3) in each face's corner order,
    crossing (P,) bool: an inserted edge or vertex crossing. Per path (n rows): offsets (n + 1,),
    termination (str: length, boundary, max_steps, degenerate), length_mesh, length_surface,
    steps, fallback_steps, seed and direction (indices), direction_xyz (n, 3) the unit tangent it
    started with, message (why, for degenerate paths). The values equal `geotrace trace`'s JSON.

    A crossing row carries the patch point at the flat point's face coordinates, not a point of
    the M-hat curve: plot curve(i), not every surface_points row.
    """

    def __init__(self, arrays):
        for name in _PER_POINT + _PER_PATH + ("offsets",):
            setattr(self, name, arrays[name])
        names = np.array(arrays["termination_names"])
        self.termination = names[arrays["termination_code"]]
        self.message = list(arrays["message"])
        self.mesh, self.method, self.length = arrays["mesh"], arrays["method"], arrays["length"]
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

    def __repr__(self):
        return "geotrace.Paths(%d paths, %d points, %s)" % (len(self), len(self.points), self.method)
