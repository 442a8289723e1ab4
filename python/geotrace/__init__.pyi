# Type stubs of the geotrace package (PEP 561; py.typed beside it): the public API of
# __init__.py, _model.py, _paths.py, _expmaps.py, _tracer.py and the extension's exceptions, in
# one file so that `import geotrace` shows an editor everything. The docstrings are the modules'
# own (help(geotrace.Model.trace)); here are the types, with shapes in comments: n paths, P points,
# S seeds, K (seed, vertex) pairs, k seeds or face points. Lengths are in the mesh's units (after
# normalize=True, those of the normalized mesh); a length given as text is a number, or a multiple
# of the mean edge length h written "0.0625h". python/tests/test_stubs.py checks these stubs
# against the module: names, parameters, kinds and defaults.
from collections.abc import Iterator, Sequence
from os import PathLike
from typing import Any, Literal, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Model", "Paths", "Path", "ExpMaps", "GeodesicTracer", "InputError", "TopologyError", "__version__"]

__version__: str

_F64: TypeAlias = NDArray[np.float64]
_I64: TypeAlias = NDArray[np.int64]
_Normals: TypeAlias = Literal["auto", "file", "voronoi", "fitted"]
_Surface: TypeAlias = Literal["png1", "pn"]
_EdgePlane: TypeAlias = Literal["corners", "faces"]
_Method: TypeAlias = Literal["png1", "straightest"]
_Projection: TypeAlias = Literal["normal", "parametric"]
_Termination: TypeAlias = Literal["length", "boundary", "max_steps", "degenerate"]
# A length: a positive number in mesh units, or text ("0.01", "0.0625h").
_Length: TypeAlias = float | str
# Seeds: vertex ids (one int or an integer array), seed strings ("v:3", "f:F:B0,B1,B2",
# "e:V0,V1:T", "p:X,Y,Z"), (k, 3) points (each seeds at its closest mesh point), or a tuple
# (faces (k,) integer ids, bary (k, 3) barycentrics): the form of Paths' ends.
_Seeds: TypeAlias = int | str | Sequence[str] | ArrayLike | tuple[ArrayLike, ArrayLike]

class InputError(ValueError):
    """Bad input to geotrace: a file, an array, a seed, a length or an option. The one-line
    message names the argument and the element at fault. A ValueError."""

class TopologyError(ValueError):
    """A mesh geotrace cannot build: non-manifold edges or vertices (split_nonmanifold=True
    splits the vertices). A ValueError."""

class Model:
    def __init__(
        self,
        V: ArrayLike,  # (n, 3) float vertex positions
        F: ArrayLike,  # (m, 3) integer vertex ids, face ids are row numbers
        N: ArrayLike | None = None,  # (n, 3) vertex normals, or None
        normals: _Normals = "auto",
        normalize: bool = False,
        split_nonmanifold: bool = False,
        surface: _Surface = "png1",
        edge_plane: _EdgePlane = "corners",
        repair_normals: bool | None = None,
    ) -> None: ...
    @classmethod
    def load(
        cls,
        path: str | PathLike[str],
        normals: _Normals = "auto",
        normalize: bool = False,
        split_nonmanifold: bool = False,
        surface: _Surface = "png1",
        edge_plane: _EdgePlane = "corners",
        repair_normals: bool | None = None,
    ) -> Model: ...
    def info(self) -> dict[str, Any]: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def mean_edge_length(self) -> float: ...  # h, in mesh units
    def trace(
        self,
        seeds: _Seeds,
        length: float | ArrayLike,  # one arc length, or (n,) one per path in path order
        directions: ArrayLike | None = None,  # (d, 3) vectors; with pairs=True one per seed
        n_directions: int | None = None,  # d evenly spaced angles 360 k / d
        angles: ArrayLike | None = None,  # (d,) degrees; with pairs=True one per seed
        step: _Length | None = None,  # None: "auto" (with adaptive=True: "0.0625h")
        method: _Method = "png1",
        threads: int = 0,  # 0: all cores
        tolerance: _Length | None = None,  # automatic steps' local error; None: "0.0001h"
        adaptive: bool = False,
        projection: _Projection = "normal",
        pairs: bool = False,  # path i: seed i in direction i
        tangents: bool = False,  # fill Paths.tangents
    ) -> Paths: ...
    def expmap(
        self,
        seed: int | str | ArrayLike | tuple[ArrayLike, ArrayLike],  # one seed, any form of trace's
        radius: float,  # geodesic radius, mesh units
        n_directions: int | None = None,  # None: automatic; else >= 3 rays
        step: _Length = "auto",
        method: _Method = "png1",
        tolerance: _Length | None = None,
        threads: int = 0,
    ) -> _F64: ...  # (n_vertices, 2) uv = rho (cos theta, sin theta), NaN where unmapped
    def expmaps(
        self,
        seeds: _Seeds,
        radius: float,
        n_directions: int | None = None,
        step: _Length = "auto",
        method: _Method = "png1",
        threads: int = 0,
        tolerance: _Length | None = None,
    ) -> ExpMaps: ...
    def eval(
        self,
        faces: ArrayLike,  # (k,) integer face ids
        bary: ArrayLike,  # (k, 3) barycentrics in each face's corner order
    ) -> tuple[_F64, _F64]: ...  # points (k, 3) on M-hat, unit normals (k, 3)
    def __repr__(self) -> str: ...

class Paths:
    # Per point, P rows; path i is rows offsets[i]:offsets[i + 1].
    points: _F64  # (P, 3) on the mesh M
    surface_points: _F64  # (P, 3) on the smooth surface M-hat
    faces: _I64  # (P,) face ids
    bary: _F64  # (P, 3) barycentrics in each face's corner order
    crossing: NDArray[np.bool_]  # (P,) an inserted edge or vertex crossing
    tangents: _F64 | None  # (P, 3) unit tangents with tangents=True, else None
    # Per path, n rows.
    offsets: _I64  # (n + 1,)
    seed: _I64  # (n,) seed index
    direction: _I64  # (n,) direction index for that seed (pairs=True: the path's index)
    direction_xyz: _F64  # (n, 3) the unit tangent asked for, in M-hat's tangent plane
    lengths: _F64  # (n,) the arc length asked for
    length_mesh: _F64  # (n,) length of the polyline on M
    length_surface: _F64  # (n,) arc length travelled on M-hat
    steps: _I64  # (n,) integration steps (png1) or faces crossed (straightest)
    fallback_steps: _I64  # (n,) png1 steps taken as a walk along the tangent
    termination: NDArray[np.str_]  # (n,) "length", "boundary", "max_steps" or "degenerate"
    message: list[str]  # (n,) why, for degenerate paths; "" otherwise
    # The frames and the end as a start point (to continue the paths: pairs=True).
    start_tangent: _F64  # (n, 3)
    start_normal: _F64  # (n, 3)
    end_tangent: _F64  # (n, 3)
    end_normal: _F64  # (n, 3)
    end_surface_face: _I64  # (n,)
    end_surface_bary: _F64  # (n, 3)
    # The batch's arguments.
    mesh: str  # the file, or "arrays"
    method: _Method
    length: float | _F64  # the length argument, or lengths when it was an array
    step: float | Literal["auto"]  # the fixed step's length in mesh units, or "auto"
    tolerance: float | None  # automatic steps' tolerance in mesh units, else None
    def __init__(self, arrays: dict[str, Any]) -> None: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> Path: ...
    def __iter__(self) -> Iterator[Path]: ...
    def curve(self, i: int) -> _F64: ...  # (q, 3)
    def transport(self, vectors: ArrayLike) -> _F64: ...  # (n, 3) -> (n, 3)
    def __repr__(self) -> str: ...

class Path:
    # Per point, the path's p rows (views into the Paths' arrays).
    points: _F64  # (p, 3)
    surface_points: _F64  # (p, 3)
    faces: _I64  # (p,)
    bary: _F64  # (p, 3)
    crossing: NDArray[np.bool_]  # (p,)
    tangents: _F64 | None  # (p, 3) or None
    # Its row of the per-path arrays.
    seed: np.int64
    direction: np.int64
    direction_xyz: _F64  # (3,)
    length: float  # the arc length asked for
    length_mesh: np.float64
    length_surface: np.float64
    steps: np.int64
    fallback_steps: np.int64
    termination: _Termination
    message: str
    start_tangent: _F64  # (3,)
    start_normal: _F64  # (3,)
    end_tangent: _F64  # (3,)
    end_normal: _F64  # (3,)
    end_surface_face: np.int64
    end_surface_bary: _F64  # (3,)
    index: int  # its index in the Paths
    def __init__(self, paths: Paths, i: int) -> None: ...
    def curve(self) -> _F64: ...  # (q, 3)
    def transport(self, vector: ArrayLike) -> _F64: ...  # (3,) -> (3,)
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...

class _SeedMaps:
    def __init__(self, maps: ExpMaps) -> None: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> tuple[NDArray[np.uint32], _F64]: ...  # vertex ids (q,), uv (q, 2)
    def __iter__(self) -> Iterator[tuple[NDArray[np.uint32], _F64]]: ...

class ExpMaps:
    offsets: _I64  # (S + 1,)
    vertex: NDArray[np.uint32]  # (K,)
    uv: _F64  # (K, 2) rho (cos theta, sin theta), mesh units
    frame: _F64  # (S, 3, 3) rows e_u, e_v, unit normal
    unmapped: _I64  # (S,)
    ray_count: _I64  # (S,)
    radius: float
    rays: int
    method: _Method
    seeds: list[str]  # (S,) seed strings
    maps: _SeedMaps  # maps[i]: (vertex ids, uv) of seed i
    def __init__(self, arrays: dict[str, Any]) -> None: ...
    def __len__(self) -> int: ...
    def coo(self) -> tuple[_I64, _I64, _F64, _F64]: ...  # row, col, u, v, each (K,)
    def __repr__(self) -> str: ...

class GeodesicTracer:
    model: Model
    method: _Method
    step: _Length
    def __init__(
        self,
        V: ArrayLike,  # (n, 3)
        F: ArrayLike,  # (m, 3)
        method: _Method = "png1",
        step: _Length = "auto",
        **model_options: Any,  # Model's keywords: N, normals, normalize, ...
    ) -> None: ...
    def trace_geodesic_from_vertex(
        self,
        start_vert: int,
        direction_xyz: ArrayLike,  # (3,); its tangent part's norm is the length traced
        max_iterations: int | None = None,
    ) -> _F64: ...  # (N, 3) positions on the mesh, the start first
    def trace_geodesic_from_face(
        self,
        start_face: int,
        bary_coords: ArrayLike,  # (3,)
        direction_xyz: ArrayLike,  # (3,)
        max_iterations: int | None = None,
    ) -> _F64: ...  # (N, 3)
