"""geotrace.GeodesicTracer: potpourri3d's tracing interface on geotrace's tracers."""
import operator

from ._geotrace import InputError
from ._model import Model


def _index(value, name):
    try:
        return operator.index(value)
    except TypeError:
        raise InputError("%s must be an integer id, got %r" % (name, value)) from None


class GeodesicTracer:
    """A drop-in for potpourri3d.GeodesicTracer: the same constructor and calls, png1 geodesics
    on the smooth surface by default (method="straightest" for the flat mesh's straightest
    geodesics, which is what potpourri3d traces).

    As in potpourri3d, direction_xyz is projected into the tangent plane at the start (here
    M-hat's) and the norm of that projection is the length traced; a trace stops at the
    boundary; the result is an (N, 3) float64 array of positions on the mesh, the start first.
    max_iterations cuts the path after that many edge crossings (png1: at its point on the k-th
    edge crossed) or faces (straightest). step is png1's step: "auto" (the default,
    error-controlled, as everywhere in geotrace), a multiple of h ("0.0625h") or an absolute
    length. Unlike potpourri3d, F may be non-manifold only with split_nonmanifold=True, may be
    non-orientable, and bad input raises ValueError.

    V: (n, 3) float vertex positions; F: (m, 3) integer vertex ids (as for geotrace.Model).
    method: "png1" or "straightest". step: as above (png1 only). model_options: the other
    keywords of geotrace.Model (N, normals, normalize, split_nonmanifold, surface, edge_plane,
    repair_normals). The Model built is the attribute model; method and step are kept as given.
    """

    def __init__(self, V, F, method="png1", step="auto", **model_options):
        self.model = Model(V, F, **model_options)
        self.method, self.step = method, step

    def trace_geodesic_from_vertex(self, start_vert, direction_xyz, max_iterations=None):
        """The geodesic from vertex `start_vert` (an int id) along `direction_xyz`, a (3,)
        float vector whose tangent part at the start gives the direction and, by its norm, the
        length traced (mesh units). max_iterations: None, or a positive int: cut after that
        many edge crossings (png1) or faces (straightest). Returns an (N, 3) float64 array of
        positions on the mesh, the start first."""
        return self.model._core.trace_from_vertex(_index(start_vert, "start_vert"), direction_xyz, max_iterations,
                                                  self.method, self.step)

    def trace_geodesic_from_face(self, start_face, bary_coords, direction_xyz, max_iterations=None):
        """The geodesic from the point of face `start_face` (an int id) at `bary_coords` ((3,)
        floats in the face's corner order, summing to 1) along `direction_xyz`, with
        max_iterations as for trace_geodesic_from_vertex. Returns an (N, 3) float64 array of
        positions on the mesh, the start first."""
        return self.model._core.trace_from_face(_index(start_face, "start_face"), bary_coords, direction_xyz,
                                                max_iterations, self.method, self.step)
