#!/usr/bin/env python3
"""A geodesic polygon walked on Spot, turtle style: trace a side, turn left by the exterior angle
360/n at its end (the end tangent turned about the end normal), trace the next side from where the
last one ended (its end face and barycentrics), n times. On a plane the polygon would close and a
vector carried round it (paths.transport, side after side) would come back unchanged. On a curved
surface it does neither: the carried vector comes back turned, by about the total Gaussian
curvature the polygon encloses (Gauss-Bonnet, exact for a closed loop), and as the turtle has
turned through 360 degrees and a geodesic's tangent is parallel, its last heading is that carried
vector. Several polygons are walked at once, one batch per side (pairs=True: polygon i's next side
starts where its last one ended). The script prints what it measured and draws the polygons with
`geotrace render`, which reads the paths JSON that `geotrace trace` writes. Run from a build:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/geodesic_polygon.py [--out DIR]
        [--png FILE] [--geotrace BINARY]

The program is --geotrace, else $GEOTRACE_BINARY, else the one of the build whose module is
imported (build/geotrace beside build/python); without one the picture is skipped."""
import argparse
import json
import os
import pathlib
import subprocess

import numpy as np

import geotrace

SPOT = pathlib.Path(__file__).resolve().parents[1] / "data" / "spot_low_resolution.obj"
# Where the polygons start (Spot normalised into [-1, 1]^3) and their sides: n sides of one length.
POLYGONS = [
    ("flank", "p:-0.6,0,0.1", 6, 0.2),
    ("thigh", "p:-0.45,-0.3,0.5", 6, 0.2),
    ("head", "p:-0.25,0.65,-0.6", 4, 0.15),
    ("cheek", "p:-0.3,0.4,-0.75", 4, 0.15),
]
VIEW = "-1,0.4,-0.6"


def turned(t, n, degrees):
    """The rows of t turned counter-clockwise about the rows of n by `degrees`."""
    a = np.radians(degrees)
    return np.cos(a) * t + np.sin(a) * np.cross(n, t)


def angle_about(u, v, n):
    """The angle from u to v counter-clockwise about n, rows, in degrees."""
    return np.degrees(np.arctan2(np.einsum("ij,ij->i", np.cross(u, v), n), np.einsum("ij,ij->i", u, v)))


def walk(model, seeds, sides, lengths):
    """The turtle's walk for every polygon at once. Returns the sides (a list of Paths, side k of
    polygon i in row i of the k-th), the start frame's tangent and binormal carried round, and the
    heading after the last turn."""
    turn = 360.0 / sides[:, None]
    legs = [model.trace(seeds, lengths, angles=np.zeros(len(seeds)), pairs=True)]
    first = legs[0]
    carried = [first.transport(first.start_tangent), first.transport(np.cross(first.start_normal, first.start_tangent))]
    for k in range(1, sides.max()):
        last = legs[-1]
        heading = turned(last.end_tangent, last.end_normal, turn)
        leg = model.trace((last.end_surface_face, last.end_surface_bary), lengths, directions=heading, pairs=True)
        done = (k >= sides)[:, None]  # polygons of fewer sides ride along, carried no further
        carried = [np.where(done, v, leg.transport(v)) for v in carried]
        legs.append(leg)
    ends = [legs[n - 1][i] for i, n in enumerate(sides)]  # each polygon's last side
    end_tangent, end_normal = np.array([p.end_tangent for p in ends]), np.array([p.end_normal for p in ends])
    return legs, carried, turned(end_tangent, end_normal, turn), ends


def json_path(seed, direction, path):
    """A path as the paths JSON of `geotrace trace` has it (what `geotrace render --paths` reads):
    its labels, and its points on the mesh with their faces and barycentrics."""
    points = [{"face": int(f), "bary": b.tolist(), "xyz": x.tolist()}
              for f, b, x in zip(path.faces, path.bary, path.points)]
    return {"seed": seed, "direction": direction, "points": points}


def polygons_json(model, legs, sides):
    """The sides, each a path: seed = the polygon, direction = the side."""
    paths = [json_path(i, k, legs[k][i]) for i, n in enumerate(sides) for k in range(n)]
    return {"mesh": model.info()["file"], "paths": paths}


def ticks_json(model, seeds, directions, lengths):
    """Short geodesics from the seeds in the directions, each of its own length."""
    ticks = model.trace(seeds, lengths, directions=directions, pairs=True)
    return {"mesh": model.info()["file"], "paths": [json_path(i, 0, q) for i, q in enumerate(ticks)]}


def geotrace_program(given):
    """The geotrace binary: as given, else $GEOTRACE_BINARY, else the imported module's build's."""
    for candidate in (given, os.environ.get("GEOTRACE_BINARY"),
                      pathlib.Path(geotrace.__file__).resolve().parents[2] / "geotrace"):
        if candidate and pathlib.Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("."), help="folder for the JSON files")
    parser.add_argument("--png", type=pathlib.Path, help="the picture (default: OUT/spot_polygon.png)")
    parser.add_argument("--geotrace", help="the geotrace program, for the picture")
    args = parser.parse_args()

    model = geotrace.Model.load(SPOT, normalize=True)
    print(model, "h = %.4f" % model.mean_edge_length)
    names = [p[0] for p in POLYGONS]
    seeds = [p[1] for p in POLYGONS]
    sides = np.array([p[2] for p in POLYGONS])
    lengths = np.array([p[3] for p in POLYGONS])

    legs, (carried, carried_inward), heading, ends = walk(model, seeds, sides, lengths)
    first = legs[0]
    start, _ = model.eval(first.faces[first.offsets[:-1]], first.bary[first.offsets[:-1]])
    end = np.array([model.eval([p.end_surface_face], [p.end_surface_bary])[0][0] for p in ends])
    gap = np.linalg.norm(end - start, axis=1)
    holonomy = angle_about(first.start_tangent, carried, first.start_normal)
    # The turtle turned through 360 degrees in all, and a geodesic's tangent is parallel: its last
    # heading is the start tangent carried round, to round-off (transport and the end frames agree).
    misfit = np.abs(angle_about(carried, heading, first.start_normal))
    for i, name in enumerate(names):
        terminations = {str(legs[k].termination[i]) for k in range(sides[i])}
        perimeter = sides[i] * lengths[i]
        print("%-5s %d sides of %.2f: closing gap %.4f (%.1f%% of the perimeter), holonomy %+6.2f degrees; "
              "last heading off the carried tangent by %.0e degrees"
              % (name, sides[i], lengths[i], gap[i], 100 * gap[i] / perimeter, holonomy[i], misfit[i]))
        assert terminations == {"length"}, terminations
    assert misfit.max() < 1e-9

    args.out.mkdir(parents=True, exist_ok=True)
    polygons, ticks = args.out / "spot_polygons.json", args.out / "spot_polygon_ticks.json"
    polygons.write_text(json.dumps(polygons_json(model, legs, sides)))
    # At each start corner, into the polygon: the start frame's binormal (normal x tangent, to the
    # left of the first side) and the same carried round; the angle between them is the holonomy.
    tick_lengths = np.tile(0.8 * lengths, 2)
    inward = np.vstack([np.cross(first.start_normal, first.start_tangent), carried_inward])
    ticks.write_text(json.dumps(ticks_json(model, seeds + seeds, inward, tick_lengths)))
    print("wrote", polygons, "and", ticks)

    program = geotrace_program(args.geotrace)
    if program is None:
        print("no geotrace program (give --geotrace or set GEOTRACE_BINARY): no picture")
        return
    png = args.png or args.out / "spot_polygon.png"
    subprocess.run([program, "render", SPOT, "--normalize", "--paths", polygons, "--paths", ticks,
                    "--color-by", "seed", "--path-color", "auto", "--path-color", "202020",
                    "--tube-radius", "2.5px", "--tube-radius", "1.5px", "--view", VIEW,
                    "--width", "1000", "--height", "760", "--out", png], check=True)
    print("wrote", png)


if __name__ == "__main__":
    main()
