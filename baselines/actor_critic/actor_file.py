"""The actor file (``actor.npz`` and each snapshot): a NumPy ``.npz`` archive whose float32
weights are stored as their four byte planes, LZMA-compressed. Lossless: the weights read back
bit for bit, so nothing an actor does changes.

Why: within a layer a float32 weight's high byte (sign and exponent) takes few values, but
interleaved with its three mantissa bytes, which hardly compress, it is lost to the compressor.
Stored apart, all first bytes, then all second bytes and so on, and compressed by LZMA instead
of ``np.savez_compressed``'s deflate, the 27 actors of ``results/policies`` take 11.73 MB
instead of 12.81 MB (measured; 8.4 % less). That is the room the repository's 15 MB budget
(``tests/test_harness.py``) needs for issue 30's end-to-end runs.

An entry ``byte_planes`` names the arrays stored so; an archive without it (an actor written
before this format, or any ``.npz`` of float32 arrays) reads as it is. ``np.load`` opens either.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import numpy as np

from benchmark.core.atomic import write_atomic

PLANES = "byte_planes"  # the entry naming the arrays stored as byte planes
FLOAT = np.dtype("<f4")  # the planes' byte order, whatever the machine's


def write_actor_file(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` to ``path`` (float32 ones as byte planes). The archive's bytes depend on
    the arrays only (every entry has the zip format's fixed default date), so one training
    writes the same file twice."""
    if PLANES in arrays:
        raise ValueError(f"{PLANES!r} is this format's own entry, not an array name")
    planar = sorted(k for k, v in arrays.items() if np.asarray(v).dtype == np.float32)
    entries = {
        k: _planes(np.asarray(v)) if k in planar else np.asarray(v) for k, v in arrays.items()
    }
    entries[PLANES] = np.array(planar, dtype=str)
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_LZMA) as archive:
        for name, value in entries.items():
            npy = io.BytesIO()
            np.lib.format.write_array(npy, value, allow_pickle=False)
            archive.writestr(zipfile.ZipInfo(f"{name}.npy"), npy.getvalue(), zipfile.ZIP_LZMA)


def read_actor_file(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of an actor file, of this format or an older one. ``np.load``'s errors
    (ValueError, OSError, EOFError, zipfile.BadZipFile) pass through for the caller to word."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    planar = {str(k) for k in arrays.pop(PLANES, np.array([], dtype=str)).tolist()}
    for name in planar:
        arrays[name] = _unplanes(arrays[name])
    return arrays


def average_weights(arrays: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The element-wise mean of several snapshots' float32 weights (summed in float64, stored
    as float32), every other entry taken from the last snapshot: one run's weights averaged
    along its path, as stochastic weight averaging does (Izmailov et al. 2018; Nikishin et
    al. 2018 for RL). ValueError where the snapshots' arrays differ in name or shape."""
    if not arrays:
        raise ValueError("no snapshots to average")
    last = arrays[-1]
    for other in arrays:
        if other.keys() != last.keys() or any(other[k].shape != last[k].shape for k in last):
            raise ValueError("the snapshots to average differ in their arrays")
    return {
        name: np.mean([a[name].astype(np.float64) for a in arrays], axis=0).astype(np.float32)
        if value.dtype == np.float32
        else value
        for name, value in last.items()
    }


def is_packed(path: str | Path) -> bool:
    """Whether an actor file stores its weights as byte planes (this module's format)."""
    with np.load(path, allow_pickle=False) as data:
        return PLANES in data.files


def repack_actor_file(path: str | Path) -> bool:
    """Rewrite an actor file of the older format in this one, in place and atomically, after
    checking that it reads back bit for bit; False if it already was. For runs trained before
    the format (shipping copies a run's bytes as they are)."""
    if is_packed(path):
        return False
    arrays = read_actor_file(path)

    def write_checked(tmp: str) -> None:
        write_actor_file(tmp, arrays)
        again = read_actor_file(tmp)
        if again.keys() != arrays.keys() or not all(_same(again[k], arrays[k]) for k in arrays):
            raise AssertionError(f"{path}: the repacked arrays differ from the original's")

    write_atomic(path, write_checked)
    return True


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal dtype, shape and bytes (NaN payloads and the sign of zero included)."""
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def _planes(value: np.ndarray) -> np.ndarray:
    """A float32 array as uint8 of shape (4, *shape): plane b holds every element's byte b."""
    raw = np.ascontiguousarray(value, dtype=FLOAT).view(np.uint8).reshape(*value.shape, 4)
    return np.ascontiguousarray(np.moveaxis(raw, -1, 0))


def _unplanes(planes: np.ndarray) -> np.ndarray:
    if planes.dtype != np.uint8 or planes.ndim < 1 or planes.shape[0] != FLOAT.itemsize:
        raise ValueError(f"byte planes must be uint8 of shape (4, ...), got {planes.shape}")
    raw = np.ascontiguousarray(np.moveaxis(planes, 0, -1))
    return raw.view(FLOAT).reshape(planes.shape[1:]).astype(np.float32)
