"""geotrace.ExpMaps: many seeds' exponential maps as sparse numpy columns."""
import numpy as np


class _SeedMaps:
    """ExpMaps.maps: maps[i] is (vertex ids uint32 (q,), uv float64 (q, 2)) of seed i, views
    into the batch's columns; len() is S, negative indices count from the end."""

    def __init__(self, maps):
        self._maps = maps

    def __len__(self):
        return len(self._maps)

    def __getitem__(self, i):
        n = len(self._maps)
        i = int(i)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError("seed index %d out of range for %d seeds" % (i, n))
        rows = slice(int(self._maps.offsets[i]), int(self._maps.offsets[i + 1]))
        return self._maps.vertex[rows], self._maps.uv[rows]

    def __iter__(self):
        return (self[i] for i in range(len(self)))


class ExpMaps:
    """The exponential maps of S seeds, K (seed, vertex) pairs in all, the arrays of
    `geotrace expmap --format npy`:

    offsets  int64 (S + 1,)    seed i's rows are offsets[i]:offsets[i + 1]
    vertex   uint32 (K,)       the vertex, ascending within a seed
    uv       float64 (K, 2)    rho (cos theta, sin theta), lengths in the mesh's units
    frame    float64 (S, 3, 3) seed i's e_u, e_v and unit normal (rows): uv (u, v) is the 3D
                               direction u e_u + v e_v at the seed
    unmapped int64 (S,)        vertices certainly within the radius that got no uv (rays crossing,
                               a boundary in the way)
    ray_count int64 (S,)       rays traced from the seed (the automatic count bisects where
                               neighbouring rays spread apart)

    and radius (float, mesh units), rays (int: the count asked for, or the automatic count
    before bisection), method (str), seeds (list of S str, each seed as a seed string). theta is
    measured counter-clockwise from the reference direction of Model.trace's angles (e_u).
    len() is S; maps[i] is (vertex ids, uv) of seed i; coo() the (row, col, u, v) arrays of a
    sparse matrix. ExpMaps(arrays) is built by Model.expmaps from the extension's dict.
    """

    def __init__(self, arrays):
        self.offsets = arrays["offsets"]
        self.vertex = arrays["vertex"]
        self.uv = arrays["uv"]
        self.frame = arrays["frame"]
        self.unmapped = arrays["unmapped"]
        self.ray_count = arrays["ray_count"]
        self.radius = arrays["radius"]
        self.rays = arrays["rays"]
        self.method = arrays["method"]
        self.seeds = arrays["seeds"]
        self.maps = _SeedMaps(self)

    def __len__(self):
        """S, the number of seeds."""
        return len(self.offsets) - 1

    def coo(self):
        """(row, col, u, v): row the seed index (int64), col the vertex id (int64), u and v its
        coordinates (float64), one entry per (seed, vertex) pair, so that
        scipy.sparse.coo_matrix((u, (row, col)), shape=(len(maps), n_vertices)) is the patch
        operator's u part."""
        row = np.repeat(np.arange(len(self), dtype=np.int64), np.diff(self.offsets))
        return row, self.vertex.astype(np.int64), self.uv[:, 0].copy(), self.uv[:, 1].copy()

    def __repr__(self):
        return "geotrace.ExpMaps(%d seeds, %d vertices mapped, radius %g, %d rays each)" % (
            len(self), len(self.vertex), self.radius, self.rays)
