"""A content-hash cache of arrays on disk, written atomically.

Generated speech (TTS output, room impulse responses, babble) is costly to make and cheap to
store, so it is kept under ``s2g_bench.paths.cache_dir() / "speech"``, one ``.npy`` file per
entry, named by the SHA-256 of everything that determines its content (engine version, voice
parameters, text, seed), with the SHA-256 of its bytes beside it (``{key}.sha256``), checked on
every read: a corrupt or replaced entry is made again, never used. Writes go to a temporary file in the same folder and are moved into
place with :func:`os.replace`, so a reader never sees half a file and two processes that make
the same entry at once both end with a valid one.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from s2g_bench.paths import cache_dir

# Bump when a change anywhere in the speech pipeline changes what a key's content would be.
CACHE_VERSION = 2


def content_key(**parts: Any) -> str:
    """Returns a stable hex digest of JSON-serializable keyword parts.

    Args:
        **parts: values that fully determine the cached content; floats are written with
            ``repr`` precision by :mod:`json`, dict keys are sorted.

    Returns:
        A 64-character SHA-256 hex digest.
    """
    payload = json.dumps({"v": CACHE_VERSION, **parts}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


def _plausible(array: np.ndarray) -> bool:
    """Whether an array holds something: not empty, finite, not all zero."""
    if array.size == 0 or not np.issubdtype(array.dtype, np.number):
        return False
    return bool(np.all(np.isfinite(array)) and np.any(array != 0))


class ArrayCache:
    """Numpy arrays on disk keyed by content hash.

    Args:
        namespace: subfolder under the speech cache (``"tts"``, ``"rir"``...).
        root: overrides the folder (defaults to ``cache_dir() / "speech"``).
    """

    def __init__(self, namespace: str, root: Path | None = None) -> None:
        base = Path(root) if root is not None else cache_dir() / "speech"
        self.folder = base / namespace
        self.folder.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.npy"

    def get(self, key: str) -> np.ndarray | None:
        """Returns the stored array, or None if absent or unusable.

        The entry's bytes are checked against the sha256 stored beside it (``{key}.sha256``):
        an entry that was altered, cut short or replaced (by zeros, say) is removed with a
        warning, so :meth:`get_or_make` makes it again. An entry from before digests were kept
        is used if it holds finite, non-zero numbers (and its digest is recorded then).
        """
        path = self.path(key)
        try:
            data = path.read_bytes()
        except OSError:  # absent (or unreadable): a miss
            return None
        digest_path = path.with_suffix(".sha256")
        try:
            recorded: str | None = digest_path.read_text().strip()
        except FileNotFoundError:
            recorded = None
        except (OSError, UnicodeDecodeError):
            recorded = ""
        if recorded is not None and hashlib.sha256(data).hexdigest() != recorded:
            return self._drop(key, "does not match its recorded sha256")
        try:
            array = np.load(io.BytesIO(data), allow_pickle=False)
        except (OSError, ValueError, EOFError):
            return self._drop(key, "is not a readable .npy file")
        if recorded is None:
            if not isinstance(array, np.ndarray) or not _plausible(array):
                return self._drop(key, "holds no usable numbers (all zero, NaN or empty)")
            self._write(digest_path, hashlib.sha256(data).hexdigest().encode())
        return array

    def _drop(self, key: str, why: str) -> np.ndarray | None:
        """Removes a bad entry (and its digest) with a warning; returns None, a miss."""
        path = self.path(key)
        warnings.warn(f"speech cache entry {path} {why}; it is made again", stacklevel=3)
        path.unlink(missing_ok=True)
        path.with_suffix(".sha256").unlink(missing_ok=True)
        return None

    @staticmethod
    def _write(path: Path, data: bytes) -> None:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def put(self, key: str, array: np.ndarray) -> None:
        """Stores ``array`` under ``key`` atomically, its sha256 first (a reader that sees
        the entry sees its digest)."""
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        np.save(buf, np.ascontiguousarray(array), allow_pickle=False)
        data = buf.getvalue()
        self._write(path.with_suffix(".sha256"), hashlib.sha256(data).hexdigest().encode())
        self._write(path, data)

    def get_or_make(self, key: str, make: Any) -> np.ndarray:
        """Returns the cached array for ``key``, calling ``make()`` and storing it on a miss."""
        array = self.get(key)
        if array is None:
            array = np.asarray(make())
            self.put(key, array)
        return array
