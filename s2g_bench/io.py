"""Files written atomically and byte-for-byte reproducibly, and their hashes.

The data's shards and the checkpoints' and policy cards' JSON go through here.
``np.savez_compressed`` stamps each member with the current time, so two runs give different
bytes; :func:`write_npz` writes the same members through :mod:`zipfile` with a fixed date, a
fixed order and a fixed compression level, to a temporary file renamed into place, so a file
either exists whole or not at all. The result reads back with ``np.load``; :func:`json_array`
stores JSON metadata as an array member of such a file.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

_DATE = (1980, 1, 1, 0, 0, 0)


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """The bytes :func:`write_npz` writes for ``arrays`` (a function of the arrays alone)."""
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for name in sorted(arrays):
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(arrays[name]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getvalue(), compresslevel=6)
    return out.getvalue()


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Writes ``arrays`` to ``path`` atomically and byte-for-byte reproducibly."""
    write_bytes(path, npz_bytes(arrays))


def write_bytes(path: Path, data: bytes) -> None:
    """Writes ``data`` to a temporary file beside ``path``, then renames it into place."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_json(path: Path, obj: Any) -> None:
    """Writes JSON atomically (sorted keys, so equal content gives equal bytes)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)


def json_array(obj: Any) -> np.ndarray:
    """JSON metadata as a uint8 array, to sit in an ``.npz`` beside the numeric arrays."""
    return np.frombuffer(json.dumps(obj, sort_keys=True).encode(), np.uint8)


def read_json_array(arr: np.ndarray) -> Any:
    """The JSON that :func:`json_array` stored."""
    return json.loads(bytes(np.asarray(arr, np.uint8)).decode())


def sha256_bytes(data: bytes) -> str:
    """The SHA-256 hex digest of ``data``."""
    return hashlib.sha256(data).hexdigest()


def sha256(path: Path) -> str:
    """The SHA-256 hex digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
