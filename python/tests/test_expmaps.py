"""Batch exponential maps (Model.expmaps): against the exact log map of the unit sphere, the same
maps as one seed at a time and as `geotrace expmap --format npy` (read back with numpy alone),
any thread count, the sparse views, bad input, Ctrl-C."""
import json
import textwrap

import numpy as np
import pytest

import geotrace
from conftest import SPOT, interrupted_after, icosphere, run_cli, write_obj


@pytest.fixture(scope="module")
def sphere():
    V, F, N = icosphere(3)
    return V, F, N, geotrace.Model(V, F, N)


def exact_uv(V, maps, i):
    """The exact log map of the unit sphere at seed i, in the seed's frame, for its vertices."""
    vertex, _ = maps.maps[i]
    p = V[vertex[0]] * 0 + V[int(maps.seeds[i][2:])]
    q = V[vertex]
    rho = np.arccos(np.clip(q @ p, -1, 1))
    t = q - np.outer(q @ p, p)
    norms = np.linalg.norm(t, axis=1)
    t[norms > 0] /= norms[norms > 0, None]
    e_u, e_v = maps.frame[i][0], maps.frame[i][1]
    return np.stack([rho * (t @ e_u), rho * (t @ e_v)], axis=1)


def test_expmaps_match_the_sphere_and_the_one_seed_map(sphere):
    V, F, N, m = sphere
    seeds = [0, 17, 200, 641]
    maps = m.expmaps(seeds, radius=0.8)
    assert len(maps) == 4 and len(maps.maps) == 4
    assert maps.offsets.dtype == np.int64 and maps.vertex.dtype == np.uint32 and maps.uv.dtype == np.float64
    assert maps.frame.shape == (4, 3, 3) and maps.unmapped.shape == (4,) and maps.ray_count.shape == (4,)
    assert list(maps.seeds) == ["v:0", "v:17", "v:200", "v:641"]
    assert np.all(maps.unmapped == 0)
    errors = []
    for i, s in enumerate(seeds):
        vertex, uv = maps.maps[i]
        assert np.all(np.diff(vertex.astype(np.int64)) > 0)  # ascending
        errors.append(np.linalg.norm(uv - exact_uv(V, maps, i), axis=1))
        dense = m.expmap(s, radius=0.8)  # the same map, dense
        assert np.array_equal(np.flatnonzero(~np.isnan(dense[:, 0])), vertex)
        assert np.array_equal(dense[vertex], uv)
    errors = np.concatenate(errors)
    # measured (2026-12-23, 642 vertices, r 0.8 = 5.3 h, 23 automatic rays): mean 6.4e-5, max 2.2e-4
    # (128 rays: 6.5e-6 and 2.9e-5; the 2562-vertex sphere's figures are in bench/README.md)
    assert errors.mean() < 1.3e-4 and errors.max() < 5e-4


def test_expmaps_are_the_same_on_any_thread_count_and_sparse_views_agree(sphere):
    V, F, N, m = sphere
    seeds = np.random.default_rng(2).choice(len(V), 30, replace=False)
    a = m.expmaps(seeds, radius=0.5, threads=1)
    b = m.expmaps(seeds, radius=0.5, threads=3)
    for name in ("offsets", "vertex", "uv", "frame", "unmapped", "ray_count"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    row, col, u, v = a.coo()
    assert row.dtype == np.int64 and col.dtype == np.int64 and len(row) == len(a.vertex)
    for i in (0, 7, 29, -1):
        vertex, uv = a.maps[i]
        k = i % len(a)
        assert np.array_equal(col[row == k], vertex) and np.array_equal(u[row == k], uv[:, 0])
    with pytest.raises(IndexError):
        a.maps[30]
    assert sum(1 for _ in a.maps) == 30


def test_expmaps_take_every_seed_form(sphere):
    V, F, N, m = sphere
    by_id = m.expmaps([5], radius=0.4)
    by_text = m.expmaps(["v:5"], radius=0.4)
    assert np.array_equal(by_id.uv, by_text.uv)
    on_faces = m.expmaps((np.array([3, 9]), np.array([[0.2, 0.3, 0.5], [1 / 3, 1 / 3, 1 / 3]])), radius=0.4)
    assert len(on_faces) == 2 and len(on_faces.vertex) > 10
    points = m.expmaps(V[[5]] * 1.0, radius=0.4)
    assert len(points) == 1


@pytest.mark.parametrize("kwargs, needle", [
    ({"radius": 0.0}, "radius"),
    ({"radius": -1.0}, "radius"),
    ({"radius": float("nan")}, "radius"),
    ({"radius": 0.5, "n_directions": 2}, "n_directions"),
    ({"radius": 0.5, "threads": -1}, "threads"),
    ({"radius": 0.5, "method": "nope"}, "method"),
])
def test_bad_expmaps_input_is_a_value_error(sphere, kwargs, needle):
    m = sphere[3]
    with pytest.raises(ValueError, match=needle):
        m.expmaps([0, 1], **kwargs)


def test_bad_seeds_are_value_errors(sphere):
    m = sphere[3]
    with pytest.raises(ValueError):
        m.expmaps([10 ** 6], radius=0.5)
    with pytest.raises(ValueError):
        m.expmaps(["v:x"], radius=0.5)


def test_the_npy_folder_reads_back_with_numpy_alone_as_python_gets_it(tmp_path, sphere, binary):
    V, F, N, m = sphere
    mesh = tmp_path / "ico.obj"
    write_obj(mesh, V, F, N)
    out = tmp_path / "maps"
    run_cli(binary, "expmap", mesh, "--normals", "file", "--seed", "v:3", "--seed", "v:99", "--random-seeds", "5",
            "--radius", "0.6", "--threads", "2", "--out", out)
    meta = json.loads((out / "meta.json").read_text())
    assert meta["format"] == "geotrace expmap npy" and meta["seed_count"] == 7
    arrays = {name: np.load(out / (name + ".npy")) for name in meta["arrays"]}
    for name, spec in meta["arrays"].items():
        assert list(arrays[name].shape) == spec["shape"], name
        assert arrays[name].dtype == np.dtype(spec["dtype"]), name
    py = geotrace.Model.load(str(mesh), normals="file").expmaps(meta["seeds"], radius=0.6)
    for name in ("offsets", "vertex", "uv", "frame", "unmapped", "ray_count"):
        assert np.array_equal(arrays[name], getattr(py, name)), name
    # csv: the same rows
    csv = tmp_path / "maps.csv"
    run_cli(binary, "expmap", mesh, "--normals", "file", "--seeds", _seed_file(tmp_path, meta["seeds"]),
            "--radius", "0.6", "--out", csv)
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert np.array_equal(rows[:, 1].astype(np.int64), py.vertex.astype(np.int64))
    assert np.array_equal(rows[:, 2:], py.uv)
    assert np.array_equal(rows[:, 0].astype(np.int64), py.coo()[0])


def _seed_file(tmp_path, seeds):
    path = tmp_path / "seeds.txt"
    path.write_text("# the seeds of meta.json\n" + "\n".join(seeds) + "\n")
    return path


def test_ctrl_c_stops_a_long_batch_of_maps():
    script = textwrap.dedent("""
        import sys, time, geotrace
        m = geotrace.Model.load(sys.argv[1])
        print("ready", flush=True)
        t = time.monotonic()
        try:
            for _ in range(1000):
                m.expmaps(list(range(829)), radius=20 * m.mean_edge_length, threads=1)
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted %.2f" % (time.monotonic() - t), flush=True)
    """)
    # stopped within a slab (~0.2 s of work) of the signal
    assert interrupted_after(script, SPOT) < 10


def test_the_automatic_ray_count_is_the_programs_on_a_mesh_that_needs_more_rays(tmp_path, binary):
    # Spot with fitted normals: rays spread around its ears and horns, and the automatic count
    # bisects there, in Python as in the program.
    out = tmp_path / "spot"
    run_cli(binary, "expmap", SPOT, "--random-seeds", "12", "--radius", "5h", "--quiet", "--out", out)
    meta = json.loads((out / "meta.json").read_text())
    m = geotrace.Model.load(str(SPOT))
    py = m.expmaps(meta["seeds"], radius=5 * m.mean_edge_length)
    assert py.rays == meta["rays"]
    assert np.array_equal(np.load(out / "ray_count.npy"), py.ray_count)
    assert py.ray_count.max() > py.rays  # some seeds got more rays than the start
    assert np.array_equal(np.load(out / "uv.npy"), py.uv)
