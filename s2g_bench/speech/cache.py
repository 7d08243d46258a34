"""A content-hash cache of arrays on disk, written atomically.

Generated speech (TTS output, room impulse responses, babble) is costly to make and cheap to
store, so it is kept under ``s2g_bench.paths.cache_dir() / "speech"``, one ``.npy`` file per
entry, named by the SHA-256 of everything that determines its content (engine version, voice
parameters, text, seed). Writes go to a temporary file in the same folder and are moved into
place with :func:`os.replace`, so a reader never sees half a file and two processes that make
the same entry at once both end with a valid one.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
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
        """Returns the stored array, or None if absent or unreadable (a corrupt file is removed)."""
        path = self.path(key)
        if not path.exists():
            return None
        try:
            return np.load(path, allow_pickle=False)
        except (OSError, ValueError):
            path.unlink(missing_ok=True)
            return None

    def put(self, key: str, array: np.ndarray) -> None:
        """Stores ``array`` under ``key`` atomically."""
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".npy")
        try:
            with os.fdopen(fd, "wb") as handle:
                np.save(handle, np.ascontiguousarray(array), allow_pickle=False)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def get_or_make(self, key: str, make: Any) -> np.ndarray:
        """Returns the cached array for ``key``, calling ``make()`` and storing it on a miss."""
        array = self.get(key)
        if array is None:
            array = np.asarray(make())
            self.put(key, array)
        return array
