"""A Paths batch as an npy folder, the layout of `geotrace trace --format npy`
(formats/include/geotrace/formats/npy_writer.h), and folders of it read back as one Paths.

The folder holds the program's files, with its dtypes (faces as uint32, termination codes as
uint8), its messages.jsonl and its meta.json, and three more that Paths has and the program does
not write: start_tangent.npy, start_normal.npy (the start frame) and lengths.npy (the arc length
asked for, per path). surface_points.npy is always written (Paths always has it; the program
leaves it out for straightest). numpy reads each folder alone, like the program's."""
import json
import os
import shutil

import numpy as np

from . import _geotrace
from ._geotrace import InputError
from ._paths import Paths

# meta.json's "format" and "version", those of the program's folders (npy_writer.cpp).
FORMAT = "geotrace npy"
VERSION = 1
MESSAGES = "messages.jsonl"

# name: (dtype, rows, meaning). The program's files with its dtypes and meanings, in its order
# (formats/src/npy_writer.cpp's table, through the extension), then the three of Paths only.
# rows: "point", "path" or "path+1".
ARRAYS = {name: (dtype, rows, meaning) for name, dtype, rows, meaning in _geotrace.npy_arrays()}
ARRAYS.update({
    "start_tangent": ("<f8", "path", "the direction it set off in (Paths.start_tangent)"),
    "start_normal": ("<f8", "path", "the unit surface normal at the start (Paths.start_normal)"),
    "lengths": ("<f8", "path", "the arc length asked for (Paths.lengths)"),
})
# Paths keeps its point and path ids as int64; the folder as the program writes them.
_AS_INT64 = ("faces", "end_surface_face")


def _termination_table(paths):
    """{name: code} of Paths' termination names (the library's Termination codes)."""
    return {str(name): code for code, name in enumerate(paths._termination_names)}


def _columns(paths):
    """The folder's arrays of `paths`, by file name, in their dtypes."""
    columns = {name: getattr(paths, name) for name in ARRAYS if name not in ("termination", "tangents")}
    columns["termination"] = paths._termination_code
    if paths.tangents is not None:
        columns["tangents"] = paths.tangents
    return {name: np.ascontiguousarray(values, dtype=ARRAYS[name][0]) for name, values in columns.items()}


def _meta(paths, columns, extra):
    meta = {"format": FORMAT, "version": VERSION, "mesh": paths.mesh, "method": paths.method,
            "length": None if isinstance(paths.length, np.ndarray) else paths.length,
            "step": paths.step, "paths": len(paths), "points": len(paths.points),
            "termination_codes": _termination_table(paths),
            "arrays": {name: {"dtype": ARRAYS[name][0], "shape": list(values.shape), "meaning": ARRAYS[name][2]}
                       for name, values in columns.items()},
            "messages": MESSAGES + ': one {"path": i, "message": text} line per path with a message'}
    if paths.tolerance is not None:
        meta["tolerance"] = paths.tolerance
    meta.update(extra)
    return meta


def write_folder(paths, folder, extra_meta=None):
    """Writes `paths` as an npy folder at `folder`, built under a temporary name beside it and
    renamed into place (a folder already there is replaced), so that no reader sees half of it.
    extra_meta: more keys of meta.json."""
    parent, name = os.path.split(os.path.abspath(folder))
    temp = os.path.join(parent, ".%s.tmp%d" % (name, os.getpid()))
    shutil.rmtree(temp, ignore_errors=True)  # a leftover of a killed process with the same id
    os.mkdir(temp)
    try:
        columns = _columns(paths)
        for file, values in columns.items():
            np.save(os.path.join(temp, file + ".npy"), values)
        with open(os.path.join(temp, MESSAGES), "w", encoding="utf-8") as f:
            for i, message in enumerate(paths.message):
                if message:  # as the program writes the line: keys sorted, compact, UTF-8
                    line = json.dumps({"message": message, "path": i}, separators=(",", ":"), ensure_ascii=False)
                    f.write(line + "\n")
        with open(os.path.join(temp, "meta.json"), "w") as f:
            f.write(json.dumps(_meta(paths, columns, extra_meta or {}), indent=2, sort_keys=True) + "\n")
        if os.path.exists(folder):
            old = temp + ".old"
            os.rename(folder, old)
            os.rename(temp, folder)
            shutil.rmtree(old)
        else:
            os.rename(temp, folder)
    except BaseException:
        shutil.rmtree(temp, ignore_errors=True)
        raise


def _read_meta(folder):
    try:
        with open(os.path.join(folder, "meta.json")) as f:
            meta = json.load(f)
    except (OSError, ValueError) as e:
        raise InputError("%s: no npy folder's meta.json (%s)" % (folder, e)) from None
    if meta.get("format") != FORMAT or meta.get("version") != VERSION:
        raise InputError("%s: not a geotrace npy folder of version %d" % (folder, VERSION))
    return meta


def _read_arrays(folder, meta):
    arrays = {}
    for name in ARRAYS:
        if name not in meta["arrays"]:
            continue
        values = np.load(os.path.join(folder, name + ".npy"))
        arrays[name] = values.astype(np.int64) if name in _AS_INT64 else values
    missing = [n for n in ARRAYS if n not in arrays and n != "tangents"]
    if missing:
        raise InputError("%s: no %s (a folder of `geotrace trace --format npy` lacks what Paths has beyond it: "
                         "read it with numpy)" % (folder, ", ".join(n + ".npy" for n in missing)))
    messages = [""] * meta["paths"]
    with open(os.path.join(folder, MESSAGES), encoding="utf-8") as f:
        for line in f:
            entry = json.loads(line)
            messages[entry["path"]] = entry["message"]
    return arrays, messages


# meta.json's keys every folder of one batch shares.
_BATCH_KEYS = ("mesh", "method", "length", "step", "tolerance", "termination_codes")


def read_folders(folders):
    """npy folders written by write_folder, in order, as one Paths: their rows one after the
    other, offsets and message numbers counted on across the folders. The folders must be of one
    batch (the same mesh, method, length, step, tolerance, and all with or without tangents);
    InputError names the first that is not."""
    metas = [_read_meta(f) for f in folders]
    if not metas:
        raise InputError("no npy folders to read")
    first = metas[0]
    for folder, meta in zip(folders, metas):
        differ = [k for k in _BATCH_KEYS if meta.get(k) != first.get(k)]
        if differ or ("tangents" in meta["arrays"]) != ("tangents" in first["arrays"]):
            raise InputError("%s: not of the batch of %s (%s differ)" % (
                folder, folders[0], ", ".join(differ or ["tangents"])))
    parts = [_read_arrays(f, m) for f, m in zip(folders, metas)]
    points = np.cumsum([0] + [m["points"] for m in metas])
    joined = {}
    for name in parts[0][0]:
        if name == "offsets":
            starts = [a["offsets"][:-1] + points[i] for i, (a, _) in enumerate(parts)]
            joined[name] = np.concatenate(starts + [np.array([points[-1]], dtype=np.int64)])
        else:
            joined[name] = np.concatenate([a[name] for a, _ in parts])
    codes = first["termination_codes"]
    arrays = {name: joined[name] for name in joined if name not in ("termination", "lengths")}
    arrays.update(termination_code=joined["termination"], path_length=joined["lengths"],
                  termination_names=sorted(codes, key=codes.get),
                  message=[m for _, messages in parts for m in messages],
                  mesh=first["mesh"], method=first["method"], length=first["length"], step=first["step"],
                  tolerance=first.get("tolerance"))
    return Paths(arrays)
