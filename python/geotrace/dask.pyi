# Type stubs of geotrace.dask (see geotrace/__init__.pyi; python/tests/test_stubs.py checks them).
from os import PathLike
from typing import Any

from numpy.typing import ArrayLike

from . import Paths, _Seeds

INDEX: str  # "shards.json", the index trace_sharded writes last

class Shards:
    out: str  # the folder, absolute
    folders: list[str]  # the shard folders in path order
    paths: int  # the batch's path count
    points: int  # the batch's point count
    loads: dict[str, int]  # worker address -> times that worker process loaded this model
    def __init__(self, out: str, folders: list[str], paths: int, points: int, loads: dict[str, int]) -> None: ...
    def __repr__(self) -> str: ...

def trace_sharded(
    client: Any,  # a distributed.Client
    path: str | PathLike[str],  # the mesh file, opened by every worker
    seeds: _Seeds,
    length: float | ArrayLike,  # as Model.trace takes it
    out: str | PathLike[str],  # the output folder, seen by every worker
    shards: int | None = None,  # None: 4 per worker thread
    **options: Any,  # Model.load's and Model.trace's keywords
) -> Shards: ...
def read_shards(out: str | PathLike[str]) -> Paths: ...
