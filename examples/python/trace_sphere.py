#!/usr/bin/env python3
"""geotrace from Python: a sphere built in numpy (with its exact normals), 100 geodesics traced
from one point, their accuracy against the great circles, the exponential map around the point,
and potpourri3d's tracer interface. Run from a build:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/trace_sphere.py [--out DIR]

With --out it also writes the M-hat curves as an OBJ of polylines (DIR/geodesics.obj)."""
import argparse
import pathlib

import numpy as np

import geotrace


def uv_sphere(n_lat=40, n_lon=80):
    """A latitude-longitude sphere of radius 1: positions, faces, exact normals."""
    theta = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    phi = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    V = np.column_stack([np.sin(t).ravel() * np.cos(p).ravel(), np.sin(t).ravel() * np.sin(p).ravel(), np.cos(t).ravel()])
    V = np.vstack([[0, 0, 1], V, [0, 0, -1]])
    ring = lambda i, j: 1 + i * n_lon + j % n_lon
    F = [(0, ring(0, j), ring(0, j + 1)) for j in range(n_lon)]
    for i in range(n_lat - 2):
        for j in range(n_lon):
            F += [(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)), (ring(i, j), ring(i + 1, j + 1), ring(i, j + 1))]
    south = len(V) - 1
    F += [(ring(n_lat - 2, j), south, ring(n_lat - 2, j + 1)) for j in range(n_lon)]
    return V, np.array(F, dtype=np.uint32), V.copy()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, help="folder for geodesics.obj")
    args = parser.parse_args()

    V, F, N = uv_sphere()
    model = geotrace.Model(V, F, N)  # float64 and uint32, C order: read in place
    print(model, "h = %.4f" % model.mean_edge_length)

    seed = 1000
    paths = model.trace([seed], length=np.pi / 2, n_directions=100)  # png1, automatic steps (the default)
    worst = 0.0
    for path in paths:
        normal = np.cross(V[seed], path.direction_xyz)
        worst = max(worst, np.abs(path.curve() @ (normal / np.linalg.norm(normal))).max())
    print("%d paths, %d points; farthest from its great circle's plane: %.2e" % (len(paths), len(paths.points), worst))
    assert set(paths.termination) == {"length"} and worst < 1e-3

    uv = model.expmap(seed, radius=0.5)
    inside = ~np.isnan(uv[:, 0])
    rho_error = np.abs(np.linalg.norm(uv[inside], axis=1) - np.arccos(V[inside] @ V[seed]))
    print("expmap: %d vertices within r = 0.5, radius error at most %.2e" % (inside.sum(), rho_error.max()))
    assert inside.sum() > 0 and rho_error.max() < 1e-2

    tracer = geotrace.GeodesicTracer(V, F, N=N)  # potpourri3d's interface
    points = tracer.trace_geodesic_from_vertex(seed, np.array([0.3, 0.5, 0.4]))
    print("GeodesicTracer: %d points, end %s" % (len(points), np.array2string(points[-1], precision=4)))

    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        with open(args.out / "geodesics.obj", "w") as f:
            first = 1
            for i in range(len(paths)):
                curve = paths.curve(i)  # the M-hat curve: the step points only
                f.writelines("v %.9g %.9g %.9g\n" % tuple(p) for p in curve)
                f.write("l " + " ".join(str(k) for k in range(first, first + len(curve))) + "\n")
                first += len(curve)
        print("wrote", args.out / "geodesics.obj")


if __name__ == "__main__":
    main()
