"""geotrace.dask: one Model.trace batch shared among the workers of a Dask cluster.

    from distributed import Client
    import geotrace.dask
    client = Client(...)                                  # any dask.distributed cluster
    geotrace.dask.trace_sharded(client, "mesh.obj", range(800), 1.0, "out", n_directions=60)
    paths = geotrace.dask.read_shards("out")              # == Model.load("mesh.obj").trace(...)

The batch is cut into shards, contiguous runs of its seeds (of its pairs with pairs=True), so
that the shards one after the other are the batch in its order. Each worker process loads the
model once (kept for later shards and later calls) and writes each shard it traces as an npy
folder, the layout of `geotrace trace --format npy`; read_shards joins them into the Paths one
Model.trace call over the batch returns, equal to it bit for bit. Dask is imported only by
trace_sharded, on the client and the workers: `import geotrace.dask` works without it.
docs/python.md, "Scaling out with Dask".
"""
import inspect
import json
import os
import re
import shutil
import threading
import types
import uuid

import numpy as np

from ._geotrace import InputError
from ._model import Model
from ._npy import read_folders, write_folder

# The keywords trace_sharded passes on, by the Model method that takes them (none takes both).
_LOAD_OPTIONS = frozenset(inspect.signature(Model.load).parameters) - {"path"}
_TRACE_OPTIONS = frozenset(inspect.signature(Model.trace).parameters) - {"self", "seeds", "length"}
assert not _LOAD_OPTIONS & _TRACE_OPTIONS, "a keyword of both Model.load and Model.trace"
# Shards per worker thread by default: a few, so that a shard of slow paths (long ones, ones
# circling a needle) holds up only its share while the others are traced; each shard costs a
# task and a folder (milliseconds), the model is loaded once per worker whatever the count.
_SHARDS_PER_THREAD = 4

INDEX = "shards.json"
_INDEX_FORMAT = "geotrace shards"
_SHARD = "shard-%05d"
# What a previous output of trace_sharded holds: the index, shard folders and their temporaries.
_OURS = re.compile(r"shards\.json(\.tmp\d+)?|shard-\d+|\.shard-\d+\.tmp\d+(\.old)?")


class Shards:
    """What trace_sharded wrote. out: the folder (str, absolute); folders: the shard folders in
    path order (list of str, each an npy folder numpy reads alone); paths, points: the batch's
    counts (int); loads: {worker address: how many times that worker process has loaded this
    model} (dict of str to int; 1 once it has: later shards and calls reuse it)."""

    def __init__(self, out, folders, paths, points, loads):
        self.out, self.folders, self.paths, self.points, self.loads = out, folders, paths, points, loads

    def __repr__(self):
        return "geotrace.dask.Shards(%r, %d shards, %d paths, %d points)" % (
            self.out, len(self.folders), self.paths, self.points)


# The models this process has loaded, for the shards of every call: (path, load options) ->
# ((mtime, size) of the file, Model), and how many times each was loaded (again when the file
# changed). The lock makes a worker with several threads load a model once.
_models = {}
_loads = {}
_models_lock = threading.Lock()


def _file_stamp(path):
    try:
        s = os.stat(path)
    except OSError:
        return None  # Model.load says what is wrong with the path
    return s.st_mtime_ns, s.st_size


def _model(path, load_options):
    """The process's Model of `path` with `load_options`, loaded on first use; and its load count."""
    key = (path, tuple(sorted(load_options.items())))
    stamp = _file_stamp(path)
    with _models_lock:
        cached = _models.get(key)
        if cached is None or cached[0] != stamp:
            _models[key] = (stamp, Model.load(path, **load_options))
            _loads[key] = _loads.get(key, 0) + 1
        return _models[key][1], _loads[key]


def _trace_shard(shard):
    """A worker's task: traces the shard, writes its folder, says what it wrote."""
    from distributed import get_worker

    model, loads = _model(shard.path, shard.load_options)
    # InputError and TopologyError (ValueErrors) keep the library's message, told which shard
    # (a seeds[i] in it counts from the shard's first seed).
    try:
        paths = model.trace(shard.seeds, shard.length, **shard.trace_options)
    except ValueError as e:
        if shard.count == 1:
            raise
        raise type(e)("shard %d of %d (the batch's seeds %d:%d): %s" % (
            shard.index, shard.count, shard.first_seed, shard.end_seed, e)) from None
    paths.seed = paths.seed + shard.first_seed
    if shard.pairs:
        paths.direction = paths.direction + shard.first_seed
    extra = {"shard": {"index": shard.index, "count": shard.count, "first_path": shard.first_path,
                       "first_seed": shard.first_seed}}
    write_folder(paths, os.path.join(shard.out, shard.name), extra)
    return {"name": shard.name, "paths": len(paths), "points": len(paths.points),
            "worker": get_worker().address, "loads": loads}


def _split_options(options):
    load = {k: v for k, v in options.items() if k in _LOAD_OPTIONS}
    trace = {k: v for k, v in options.items() if k in _TRACE_OPTIONS}
    unknown = sorted(set(options) - _LOAD_OPTIONS - _TRACE_OPTIONS)
    if unknown:
        raise TypeError("trace_sharded: unexpected keyword %s (Model.load's and Model.trace's are taken)" %
                        ", ".join(map(repr, unknown)))
    return load, trace


def _rank(value):
    """numpy's ndim of `value`, or None for what is no array (ragged lists)."""
    try:
        return np.ndim(value)
    except ValueError:
        return None


def _is_face_form(seeds):
    """(faces, bary) of k faces and (k, 3) barycentrics, as Model.trace reads a tuple."""
    return isinstance(seeds, tuple) and len(seeds) == 2 and _rank(seeds[1]) == 2


def _seed_count(seeds):
    """How many seeds `seeds` gives, in each form Model.trace takes, or None for a form that is
    not cut (one seed, or what Model.trace will refuse)."""
    if _is_face_form(seeds):
        faces, bary = seeds
        return len(bary) if _rank(faces) == 1 and len(faces) == len(bary) else None
    if isinstance(seeds, (str, bytes)) or _rank(seeds) in (None, 0):  # one seed string or id, or ragged
        return None
    values = np.asarray(seeds)
    return None if values.dtype.kind == "f" and values.ndim == 1 else len(values)  # one (3,) point


def _seed_range(seeds, a, b):
    if _is_face_form(seeds):
        return np.asarray(seeds[0])[a:b], np.asarray(seeds[1])[a:b]
    if isinstance(seeds, (list, tuple, np.ndarray)):
        return seeds[a:b]
    return np.asarray(seeds)[a:b]


# The direction keywords: how many directions a value gives, and the array rank of one per seed
# (a (d, 3) array of vectors, a (d,) array of angles) that pairs=True cuts with the seeds.
_DIRECTIONS = {"directions": 2, "angles": 1, "n_directions": None}


def _direction_count(trace_options):
    """(keyword, count) of the one direction keyword given, or None when none or several are
    (Model.trace then says what is wrong)."""
    given = [k for k in _DIRECTIONS if trace_options.get(k) is not None]
    if len(given) != 1:
        return None
    name, value = given[0], trace_options[given[0]]
    rank = _DIRECTIONS[name]
    if rank is None:
        whole = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
        return (name, int(value)) if whole else None
    if np.ndim(value) == rank - 1:  # one direction, or one angle
        return name, 1
    return (name, len(value)) if np.ndim(value) == rank else None


def _cuts(seeds, length, trace_options):
    """(seed count, paths per seed, the keyword cut with the seeds or None) when the batch can
    be cut between seeds; None when it cannot, and it is traced as one shard, so that
    Model.trace's own checks judge it."""
    k = _seed_count(seeds)
    directions = _direction_count(trace_options)
    if not k:
        return None
    if trace_options.get("pairs", False):
        # One direction per seed, as an array of k of them (not one vector, not n_directions).
        paired = None if directions is None else directions[0]
        rank = None if paired is None else _DIRECTIONS[paired]
        if rank is None or np.ndim(trace_options[paired]) != rank or directions[1] != k:
            return None
        per_seed = 1
    else:
        per_seed, paired = (None if directions is None else directions[1]), None
    if np.ndim(length) != 0 and (np.ndim(length) != 1 or per_seed is None or len(length) != k * per_seed):
        return None
    return k, per_seed, paired


def _shard_count(client, shards, units):
    if shards is None:
        threads = sum(client.nthreads().values())
        shards = _SHARDS_PER_THREAD * max(threads, 1)
    elif isinstance(shards, bool) or not isinstance(shards, (int, np.integer)) or shards < 1:
        raise InputError("shards must be a positive integer or None (%d per worker thread), got %r" %
                         (_SHARDS_PER_THREAD, shards))
    return max(1, min(int(shards), units))


def _prepare(out):
    """`out` as a folder for the shards: made if missing; a previous output's index removed
    first, so that a half-done run is never read as done."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise InputError("%s: exists and is not a folder" % out)
    os.makedirs(out, exist_ok=True)
    if any(not _OURS.fullmatch(e) for e in os.listdir(out)):
        raise InputError("%s: is a folder of other files (not replaced)" % out)
    if os.path.exists(os.path.join(out, INDEX)):
        os.remove(os.path.join(out, INDEX))


def _commit(out, done, mesh):
    """The index written last, then what a previous run left that this one did not write."""
    index = {"format": _INDEX_FORMAT, "version": 1, "mesh": mesh, "shards": [d["name"] for d in done],
             "paths": sum(d["paths"] for d in done), "points": sum(d["points"] for d in done)}
    temp = os.path.join(out, "%s.tmp%d" % (INDEX, os.getpid()))
    with open(temp, "w") as f:
        f.write(json.dumps(index, indent=2) + "\n")
    os.replace(temp, os.path.join(out, INDEX))
    for entry in set(os.listdir(out)) - set(index["shards"]) - {INDEX}:
        stale = os.path.join(out, entry)
        if os.path.isdir(stale):
            shutil.rmtree(stale, ignore_errors=True)
        else:
            os.remove(stale)
    return index


def _jobs(path, seeds, length, out, load_options, trace_options, cuts, count):
    """The shards' jobs, sent to the workers: shard i is the batch's seeds a:b (pairs a:b), its
    lengths and paired directions cut alike, written as folder shard-0000i in `out`."""
    pairs = bool(trace_options.get("pairs", False))
    if cuts is None:
        return [types.SimpleNamespace(index=0, count=1, name=_SHARD % 0, out=out, path=path, load_options=load_options,
                                      trace_options=trace_options, seeds=seeds, length=length, first_seed=0,
                                      end_seed=None, first_path=0, pairs=pairs)]
    k, per_seed, paired = cuts
    jobs = []
    for i in range(count):
        a, b = i * k // count, (i + 1) * k // count
        options = dict(trace_options)
        if paired is not None:
            options[paired] = np.asarray(options[paired])[a:b]
        cut_length = length if np.ndim(length) == 0 else np.asarray(length)[a * per_seed:b * per_seed]
        jobs.append(types.SimpleNamespace(index=i, count=count, name=_SHARD % i, out=out, path=path,
                                          load_options=load_options, trace_options=options,
                                          seeds=_seed_range(seeds, a, b), length=cut_length, first_seed=a, end_seed=b,
                                          first_path=None if per_seed is None else a * per_seed, pairs=pairs))
    return jobs


def trace_sharded(client, path, seeds, length, out, shards=None, **options):
    """Traces Model.load(path, ...).trace(seeds, length, ...) on the workers of `client` (a
    dask.distributed Client) and writes it in `out`, a folder: one npy folder per shard (the
    layout of `geotrace trace --format npy`, with Paths' start frames and lengths) and the index
    shards.json, written last. Returns Shards; read_shards(out) is the batch as one Paths.

    path: the mesh file (str or os.PathLike), opened by every worker (a relative path from each
    worker's working directory; Paths.mesh is it as given). seeds, length: as Model.trace takes
    them. options: the keywords of Model.load (normals, normalize, ...) and of Model.trace
    (directions, n_directions, angles, step, method, threads, tolerance, adaptive, projection,
    pairs, tangents), with their defaults there; threads counts per worker task (0: all cores of
    its machine). shards: how many, a positive int (None: 4 per worker thread of the cluster),
    at most one per seed (per pair): contiguous runs of seeds in path order. A batch that cannot
    be cut between seeds (one seed, or a count of lengths or paired directions that does not
    fit) is one shard, so that Model.trace's checks judge it.

    out: a folder (str or os.PathLike), made if missing; a previous output of trace_sharded is
    replaced, a folder of other files is refused. Every worker must see it (one machine, or a
    shared file system). Bad input raises the library's InputError (a ValueError) here, with the
    shard and its seeds named when there are several; the shards not yet begun are cancelled and
    shards.json is not written. Another keyword in options is a TypeError.
    """
    load_options, trace_options = _split_options(options)
    cuts = _cuts(seeds, length, trace_options)
    count = _shard_count(client, shards, 1 if cuts is None else cuts[0])
    out = os.path.abspath(out)
    _prepare(out)
    jobs = _jobs(str(path), seeds, length, out, load_options, trace_options, cuts, count)
    token = uuid.uuid4().hex
    futures = [client.submit(_trace_shard, job, key="geotrace-shard-%s-%d" % (token, job.index)) for job in jobs]
    try:
        done = client.gather(futures)
    except BaseException:
        client.cancel(futures)
        raise
    index = _commit(out, done, str(path))
    loads = {}
    for d in done:
        loads[d["worker"]] = max(loads.get(d["worker"], 0), d["loads"])
    return Shards(out, [os.path.join(out, name) for name in index["shards"]], index["paths"], index["points"], loads)


def read_shards(out):
    """The batch trace_sharded wrote in `out` (a folder: str or os.PathLike) as one Paths: the
    shards' rows one after the other, offsets counted on, equal bit for bit to one Model.trace
    call over the batch. InputError when `out` has no shards.json (not written by
    trace_sharded, or a run that failed)."""
    try:
        with open(os.path.join(out, INDEX)) as f:
            index = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError("%s: no %s of a finished trace_sharded (%s)" % (out, INDEX, e)) from None
    if index.get("format") != _INDEX_FORMAT:
        raise InputError("%s: %s is not a geotrace shards index" % (out, INDEX))
    paths = read_folders([os.path.join(out, name) for name in index["shards"]])
    if len(paths) != index["paths"] or len(paths.points) != index["points"]:
        raise InputError("%s: the shards hold %d paths and %d points, %s says %d and %d" % (
            out, len(paths), len(paths.points), INDEX, index["paths"], index["points"]))
    return paths
