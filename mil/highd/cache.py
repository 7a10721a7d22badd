"""Parsed-recording cache for :func:`mil.highd.read_recording`.

Parsing the 45 MB tracks file of a full highD recording is most of the reader's time
(pandas' C parser, ~0.23 s here), so after a successful read + validation + normalisation
the :class:`~mil.highd.Recording` is stored as one uncompressed ``.npz`` (its column arrays
plus a JSON header). A later read of the *unchanged* files loads it instead, skipping
parsing and validation (both already passed for exactly these bytes).

Safety rules:

- one entry per recording, named by a hash of the three files' absolute paths and
  :data:`FORMAT_VERSION`; the header holds each file's size, mtime_ns and inode, and an
  entry whose stamps differ from the files' current ones is stale: ignored, then replaced
  by the fresh read;
- a file that changes while it is being read is not stored (stamps taken before and after);
- an unreadable or inconsistent entry (truncated, corrupted, foreign) is ignored and
  rewritten, never an error; ``allow_pickle=False``, so an entry cannot run code;
- the header holds a SHA-256 of the stored arrays (dtype, shape and bytes of each): an
  entry whose arrays do not match it (edited, bit rot) is rebuilt from the recording with
  a warning on stderr, so an edit that keeps the stamps cannot change what is read;
- writes go to a temporary file in the cache folder, then ``os.replace`` (atomic);
- entries live in ``$MIL_CACHE_DIR/highd`` (default ``~/.cache/mil/highd``), never next to
  the data; after each store, entries whose recording files are gone are removed, then
  the least recently used ones beyond ``$MIL_CACHE_MAX_GB`` (4 GiB);
- recordings with a tracks file under :data:`MIN_TRACKS_BYTES` are not cached (they parse
  in milliseconds), ``MIL_CACHE=0`` or ``read_recording(..., cache=False)`` turns it off.

Known limit: the stamps cannot see a rewrite *of the recording* that keeps a file's size,
inode and mtime (an in-place edit within the file system's timestamp resolution, or a tool
that restores mtime). Use ``cache=False`` / ``mil extract --no-cache`` (or delete the
folder) then.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd

from mil.user_cache import cache_root

#: Bump whenever the reader's validation or normalisation (the content of a Recording) or
#: this file layout changes: entries of another version are never used.
FORMAT_VERSION = "mil-highd-cache-2"
#: Smaller tracks files are read directly (parsing them costs less than a cache entry).
MIN_TRACKS_BYTES = 8_000_000  # ~70,000 rows, ~50 ms of parsing
_DEFAULT_MAX_GB = 4.0
_HEADER = "__header__"


def enabled_by_env() -> bool:
    """False when ``MIL_CACHE`` is set to 0/off/false/no."""
    return os.environ.get("MIL_CACHE", "1").strip().lower() not in ("0", "off", "false", "no")


def cache_dir() -> Path:
    """Folder of the highD entries: ``$MIL_CACHE_DIR/highd``, default ``~/.cache/mil/highd``."""
    return cache_root() / "highd"


def file_stamps(files: dict[str, Path]) -> dict[str, list] | None:
    """{kind: [absolute path, size, mtime_ns, inode]}; None when a file is missing."""
    stamps = {}
    for kind in sorted(files):
        try:
            st = os.stat(files[kind])
        except OSError:
            return None
        stamps[kind] = [str(Path(files[kind]).resolve()), st.st_size, st.st_mtime_ns, st.st_ino]
    return stamps


def wants_cache(stamps: dict[str, list] | None) -> bool:
    return stamps is not None and stamps["tracks"][1] >= MIN_TRACKS_BYTES


def entry_path(stamps: dict[str, list]) -> Path:
    key = json.dumps([FORMAT_VERSION, [stamps[k][0] for k in sorted(stamps)]])
    return cache_dir() / f"{hashlib.sha256(key.encode()).hexdigest()[:32]}.npz"


# ------------------------------------------------------------------------ columns


def _pack(df: pd.DataFrame, prefix: str, arrays: dict[str, np.ndarray]) -> list[list[str]]:
    """Store df's columns as arrays (integers narrowed to int32 when they fit)."""
    columns = []
    for i, col in enumerate(df.columns):
        s = df[col]
        if s.dtype.kind in "iu":
            a = s.to_numpy()
            if len(a) == 0 or (a.min() >= np.iinfo(np.int32).min and a.max() <= np.iinfo(np.int32).max):
                a = a.astype(np.int32)
        elif s.dtype.kind in "fb":
            a = s.to_numpy()
        else:  # text (vehicle class): fixed-width unicode, loads without pickle
            a = s.to_numpy().astype(str)
        arrays[f"{prefix}{i}"] = a
        columns.append([str(col), str(s.dtype)])
    return columns


def _content_sha256(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 over every stored array (name, dtype, shape, bytes), in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.data if a.dtype.kind != "U" else a.tobytes())
    return h.hexdigest()


def _warn(message: str) -> None:
    print(f"mil: warning: {message}", file=sys.stderr)


def _unpack(arrays: dict, prefix: str, columns: list[list[str]], n: int) -> dict[str, object]:
    out: dict[str, object] = {}
    for i, (col, dtype) in enumerate(columns):
        a = arrays[f"{prefix}{i}"]
        if a.shape != (n,):
            raise ValueError(f"column {col}: shape {a.shape}, expected ({n},)")
        if a.dtype.kind in "iufb":
            out[col] = a.astype(np.dtype(dtype), copy=False)
        else:
            out[col] = pd.array(a, dtype=dtype) if dtype != "object" else a.astype(object)
    return out


# ------------------------------------------------------------------------ load/store


def load(stamps: dict[str, list]) -> dict | None:
    """The cached fields of the Recording for these file stamps, or None (miss/stale/bad)."""
    path = entry_path(stamps)
    try:
        with np.load(path, allow_pickle=False) as npz:
            header = json.loads(bytes(npz[_HEADER]).decode())
            if header.get("format") != FORMAT_VERSION or header.get("stamps") != stamps:
                return None
            arrays = {k: npz[k] for k in npz.files if k != _HEADER}
            if _content_sha256(arrays) != header.get("content_sha256"):
                _warn(f"parsed-recording cache entry {path} does not match its content hash "
                      "(edited or corrupted): rebuilding it from the recording")
                return None
            n_t, n_v = int(header["n_tracks"]), int(header["n_vehicles"])
            tracks = pd.DataFrame(_unpack(arrays, "t", header["tracks_columns"], n_t), copy=False)
            veh_cols = _unpack(arrays, "v", header["vehicles_columns"], n_v)
            index = _unpack(arrays, "i", [header["vehicles_index"]], n_v)
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):
        return None
    (index_name, index_values), = index.items()
    vehicles = pd.DataFrame(veh_cols, index=pd.Index(index_values, name=index_name))
    meta = header["meta"]
    for key in ("upper_lane_markings", "lower_lane_markings"):
        meta[key] = tuple(meta[key])
    try:
        os.utime(path)  # recently used: pruning removes the oldest entries first
    except OSError:
        pass
    return {
        "recording_id": int(header["recording_id"]),
        "frame_rate_hz": float(header["frame_rate_hz"]),
        "meta": meta,
        "vehicles": vehicles,
        "tracks": tracks,
        "upper_lane_markings_m": tuple(header["upper_lane_markings_m"]),
        "lower_lane_markings_m": tuple(header["lower_lane_markings_m"]),
        "x_extent_m": float(header["x_extent_m"]),
    }


def store(rec, stamps: dict[str, list]) -> bool:
    """Write ``rec`` (a validated :class:`~mil.highd.Recording`) as the entry for
    ``stamps``; False (and nothing left behind) when the cache folder is not writable."""
    folder = cache_dir()
    arrays: dict[str, np.ndarray] = {}
    veh_index = pd.DataFrame({rec.vehicles.index.name or "id": rec.vehicles.index.to_numpy()})
    header = {
        "format": FORMAT_VERSION,
        "stamps": stamps,
        "recording_id": rec.recording_id,
        "frame_rate_hz": rec.frame_rate_hz,
        "meta": rec.meta,
        "upper_lane_markings_m": list(rec.upper_lane_markings_m),
        "lower_lane_markings_m": list(rec.lower_lane_markings_m),
        "x_extent_m": rec.x_extent_m,
        "n_tracks": len(rec.tracks),
        "n_vehicles": len(rec.vehicles),
        "tracks_columns": _pack(rec.tracks, "t", arrays),
        "vehicles_columns": _pack(rec.vehicles, "v", arrays),
        "vehicles_index": _pack(veh_index, "i", arrays)[0],
    }
    header["content_sha256"] = _content_sha256(arrays)
    tmp = None
    try:
        arrays[_HEADER] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".tmp-", suffix=".npz",
                                         delete=False) as f:
            tmp = Path(f.name)
            np.savez(f, **arrays)
        os.replace(tmp, entry_path(stamps))
        tmp = None
    except (OSError, TypeError, ValueError):
        return False
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)
    _prune(folder, entry_path(stamps))
    return True


def _source_gone(path: Path) -> bool:
    """True when the entry's recording files no longer exist (or the entry is unreadable)."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            stamps = json.loads(bytes(npz[_HEADER]).decode())["stamps"]
        return not all(Path(stamp[0]).exists() for stamp in stamps.values())
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):
        return True


def _prune(folder: Path, keep: Path) -> None:
    """Remove entries of recordings that no longer exist (e.g. temporary folders), then
    the least recently used ones beyond ``$MIL_CACHE_MAX_GB`` (default 4). Runs after each
    store, i.e. only on a cache miss; other processes' temporary files are left alone."""
    try:
        limit = float(os.environ.get("MIL_CACHE_MAX_GB", _DEFAULT_MAX_GB)) * 2**30
    except ValueError:
        limit = _DEFAULT_MAX_GB * 2**30
    try:
        entries = []
        for p in folder.glob("*.npz"):
            if p.name.startswith(".tmp-") or p == keep:
                continue
            st = p.stat()
            if _source_gone(p):
                p.unlink(missing_ok=True)
            else:
                entries.append((st.st_mtime_ns, st.st_size, p))
        total = sum(size for _, size, _ in entries) + keep.stat().st_size
        for _, size, p in sorted(entries):
            if total <= limit:
                break
            p.unlink(missing_ok=True)
            total -= size
    except OSError:
        pass
