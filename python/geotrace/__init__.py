"""geotrace: geodesics on triangle meshes, traced from a point in a direction (the discrete
exponential map), on a smooth G1 surface of PNG1 patches over the mesh, in C++.

    import geotrace
    m = geotrace.Model.load("mesh.obj")
    paths = m.trace([0, 5], length=1.0, n_directions=60)     # seed-major, like `geotrace trace`
    paths.points[paths.offsets[0]:paths.offsets[1]]          # path 0 on the mesh

    maps = m.expmaps(range(m.vertex_count), radius=0.1)      # sparse log maps, every vertex a seed
    maps.maps[0]                                             # (vertex ids, uv) around vertex 0

Model, Paths, ExpMaps and GeodesicTracer (potpourri3d's tracing interface) are documented in
docs/python.md. Bad input raises InputError or TopologyError, both ValueError. geotrace.dask,
imported on its own, traces one batch on the workers of a Dask cluster.
"""
from ._geotrace import InputError, TopologyError, __version__
from ._expmaps import ExpMaps
from ._model import Model
from ._paths import Path, Paths
from ._tracer import GeodesicTracer

__all__ = ["Model", "Paths", "Path", "ExpMaps", "GeodesicTracer", "InputError", "TopologyError", "__version__"]
