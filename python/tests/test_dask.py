"""geotrace.dask on a dask.distributed LocalCluster of two worker processes: a batch traced in
shards and read back equals one Model.trace call bit for bit, each worker loads the model once,
bad input is an InputError in the client, and a shard folder is the program's npy layout."""
import json
import logging
import os
import subprocess
import sys
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

import geotrace  # noqa: E402
import geotrace.dask  # noqa: E402
from conftest import SPOT, run_cli  # noqa: E402

MESH = str(SPOT)
# Debian's distributed 2022.12 on its tornado: a deprecation inside the cluster's event loop.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  memory_limit="512MiB", silence_logs=logging.ERROR) as cluster:
        with distributed.Client(cluster) as c:
            yield c


@pytest.fixture(scope="module")
def spot():
    return geotrace.Model.load(MESH)


def assert_same(sharded, whole):
    """Every attribute of two Paths equal: arrays in dtype, shape and bytes, the rest by ==."""
    assert sorted(vars(sharded)) == sorted(vars(whole))
    for name, value in vars(whole).items():
        other = getattr(sharded, name)
        if isinstance(value, np.ndarray):
            assert (other.dtype, other.shape) == (value.dtype, value.shape), name
            assert other.tobytes() == value.tobytes(), name
        else:
            assert other == value, name


def test_a_grid_of_seeds_and_directions_in_shards_equals_one_trace_bit_for_bit(client, spot, tmp_path):
    seeds = np.arange(0, 829, 23)  # 37 seeds x 6 directions, 222 paths, in 8 shards of 4 or 5 seeds
    shards = geotrace.dask.trace_sharded(client, MESH, seeds, 0.6, tmp_path / "out", shards=8, n_directions=6,
                                         threads=1, tangents=True)
    whole = spot.trace(seeds, 0.6, n_directions=6, threads=1, tangents=True)
    assert (len(shards.folders), shards.paths, shards.points) == (8, len(whole), len(whole.points))
    assert_same(geotrace.dask.read_shards(tmp_path / "out"), whole)
    # Each shard a contiguous run of seeds, numbered as in the batch, its offsets from 0.
    runs = [np.load(os.path.join(f, "seed.npy")) for f in shards.folders]
    assert np.array_equal(np.concatenate(runs), whole.seed)
    assert all(np.load(os.path.join(f, "offsets.npy"))[0] == 0 for f in shards.folders)


def test_pairs_with_a_length_each_continued_from_face_points_equal_one_trace(client, spot, tmp_path):
    first = spot.trace(np.arange(0, 829, 40), 0.3, n_directions=3, threads=1)  # 63 paths to continue
    lengths = np.linspace(0.05, 0.5, len(first))
    seeds = (first.end_surface_face, first.end_surface_bary)
    geotrace.dask.trace_sharded(client, MESH, seeds, lengths, tmp_path / "out", shards=5, directions=first.end_tangent,
                                pairs=True, step="0.0625h", threads=1)
    whole = spot.trace(seeds, lengths, directions=first.end_tangent, pairs=True, step="0.0625h", threads=1)
    assert_same(geotrace.dask.read_shards(tmp_path / "out"), whole)


def test_each_worker_loads_the_model_once_for_every_shard_and_call(client, tmp_path):
    options = dict(n_directions=4, normalize=True, threads=1)  # a model of its own (normalize)
    runs = [geotrace.dask.trace_sharded(client, MESH, np.arange(0, 800, 10), 0.5, tmp_path / "out", shards=16,
                                        **options) for _ in range(2)]
    assert len(client.nthreads()) == 2
    for run in runs:
        assert len(run.folders) == 16 and set(run.loads.values()) == {1}, run.loads
    assert len(runs[0].loads) == 2  # 16 shards on two single-threaded workers: both take some


def test_a_seed_out_of_range_is_an_input_error_in_the_client_and_nothing_is_read(client, tmp_path):
    start = time.monotonic()
    with pytest.raises(geotrace.InputError, match=r"shard \d of 6 .*vertex 99999 out of range"):
        geotrace.dask.trace_sharded(client, MESH, [0, 5, 99999, 7, 8, 9], 0.5, tmp_path / "out", n_directions=6)
    # Measured: 0.05 s on two workers; a hang would run into the margin of 20 s.
    assert time.monotonic() - start < 20
    with pytest.raises(geotrace.InputError, match="no shards.json"):
        geotrace.dask.read_shards(tmp_path / "out")
    # The same folder takes the next batch, and the cluster traces it.
    assert geotrace.dask.trace_sharded(client, MESH, [0, 5], 0.5, tmp_path / "out", n_directions=6).paths == 12


def test_a_batch_that_cannot_be_cut_gets_the_librarys_own_message(client, tmp_path):
    with pytest.raises(geotrace.InputError, match=r"^length: 3 lengths for 4 paths \(one per path\)$"):
        geotrace.dask.trace_sharded(client, MESH, [0, 1], [0.1, 0.2, 0.3], tmp_path / "out", n_directions=2)
    with pytest.raises(geotrace.InputError, match=r"^pairs=True: 2 seeds but 3 angles: give one per seed$"):
        geotrace.dask.trace_sharded(client, MESH, [0, 1], 0.2, tmp_path / "out", angles=[0, 1, 2], pairs=True)


def test_a_folder_of_other_files_is_refused_and_unknown_keywords_too(client, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(geotrace.InputError, match="is a folder of other files"):
        geotrace.dask.trace_sharded(client, MESH, [0], 0.5, tmp_path, n_directions=3)
    with pytest.raises(TypeError, match="'n_direction'"):
        geotrace.dask.trace_sharded(client, MESH, [0], 0.5, tmp_path / "out", n_direction=3)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_a_shard_folder_holds_the_programs_npy_files_with_the_same_values(client, binary, tmp_path):
    seeds = [3, 100, 500]
    run_cli(binary, "trace", MESH, *sum((["--seed", "v:%d" % s] for s in seeds), []), "--directions", 5,
            "--length", 0.4, "--tangents", "--format", "npy", "--out", tmp_path / "cli", "--quiet")
    shards = geotrace.dask.trace_sharded(client, MESH, seeds, 0.4, tmp_path / "out", shards=1, n_directions=5,
                                         tangents=True)
    ours, cli = shards.folders[0], tmp_path / "cli"
    meta = json.loads((cli / "meta.json").read_text())
    our_meta = json.loads(open(os.path.join(ours, "meta.json")).read())
    for name in meta["arrays"]:
        a, b = np.load(os.path.join(ours, name + ".npy")), np.load(cli / (name + ".npy"))
        assert (a.dtype, a.shape) == (b.dtype, b.shape) and a.tobytes() == b.tobytes(), name
        assert our_meta["arrays"][name] == meta["arrays"][name], name
    assert set(our_meta["arrays"]) - set(meta["arrays"]) == {"start_tangent", "start_normal", "lengths"}
    for key in set(meta) - {"arrays", "mesh"}:
        assert our_meta[key] == meta[key], key
    assert open(os.path.join(ours, "messages.jsonl")).read() == (cli / "messages.jsonl").read_text()


def test_geotrace_dask_imports_without_dask():
    blocked = "import sys; sys.modules['dask'] = sys.modules['distributed'] = None; import geotrace, geotrace.dask"
    subprocess.run([sys.executable, "-c", blocked], check=True, env=dict(os.environ))
