"""Shared fixtures: meshes written here (an icosphere with exact normals, a Moebius strip), the
bundled spot mesh, the geotrace program of this build (GEOTRACE_BINARY, set by ctest)."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE = pathlib.Path(os.environ.get("GEOTRACE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SPOT = SOURCE / "examples" / "data" / "spot_low_resolution.obj"


def icosphere(level):
    """The unit icosphere subdivided `level` times (10 * 4^level + 2 vertices), its exact
    normals (the positions) and its faces."""
    t = (1 + 5 ** 0.5) / 2
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
         (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    V = [np.array(v, float) / np.linalg.norm(v) for v in V]
    for _ in range(level):
        mid, G = {}, []

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = V[a] + V[b]
                V.append(p / np.linalg.norm(p))
                mid[key] = len(V) - 1
            return mid[key]

        for a, b, c in F:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            G += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = G
    V = np.array(V)
    return V, np.array(F, dtype=np.int64), V.copy()


def moebius(n=40, w=4):
    """A Moebius strip (non-orientable, with one boundary loop), n x w quads split in two."""
    V = []
    for i in range(n):
        u = 2 * np.pi * i / n
        for j in range(w + 1):
            s = -0.3 + 0.6 * j / w
            V.append(((1 + s * np.cos(u / 2)) * np.cos(u), (1 + s * np.cos(u / 2)) * np.sin(u), s * np.sin(u / 2)))
    F = []
    for i in range(n):
        for j in range(w):
            a, b = i * (w + 1) + j, i * (w + 1) + j + 1
            if i + 1 < n:
                c, d = a + w + 1, b + w + 1
            else:  # the half twist: column j meets column w - j
                c, d = w - j, w - j - 1
            F += [(a, c, b), (b, c, d)]
    return np.array(V), np.array(F, dtype=np.int64)


def write_obj(path, V, F, N=None):
    with open(path, "w") as f:
        for v in V:
            f.write("v %.17g %.17g %.17g\n" % tuple(v))
        if N is not None:
            for n in N:
                f.write("vn %.17g %.17g %.17g\n" % tuple(n))
        for t in F + 1:
            if N is None:
                f.write("f %d %d %d\n" % tuple(t))
            else:
                f.write("f %d//%d %d//%d %d//%d\n" % (t[0], t[0], t[1], t[1], t[2], t[2]))


@pytest.fixture(scope="session")
def binary():
    b = os.environ.get("GEOTRACE_BINARY")
    if not b or not os.path.exists(b):
        pytest.skip("GEOTRACE_BINARY (the geotrace program of this build) is not set")
    return b


def run_cli(binary, *args):
    """Runs geotrace; returns its standard output (raises with stderr on failure)."""
    r = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError("geotrace %s failed (%d): %s" % (" ".join(map(str, args)), r.returncode, r.stderr))
    return r.stdout


def cli_json(binary, *args):
    return json.loads(run_cli(binary, *args))


@pytest.fixture(scope="session")
def sphere_obj(tmp_path_factory):
    """The 642-vertex unit icosphere with exact normals, as an OBJ file."""
    path = tmp_path_factory.mktemp("meshes") / "sphere642.obj"
    V, F, N = icosphere(3)
    write_obj(path, V, F, N)
    return path


def interrupted_after(script, *args, timeout=120):
    """Runs `script` (which prints "ready", then works until interrupted and prints
    "interrupted SECONDS") in a Python of its own, sends it SIGINT half a second after "ready",
    and returns the seconds it took to stop."""
    import signal
    import sys
    import time
    p = subprocess.Popen([sys.executable, "-c", script, *map(str, args)], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=timeout)
    assert out.startswith("interrupted"), out
    return float(out.split()[1])
