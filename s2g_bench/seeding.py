"""Seeds derived from names and numbers, equal in every run and process.

Python's ``hash()`` of a string changes between processes (``PYTHONHASHSEED``), so every seed
the benchmark derives (a room's impulse responses, a suite item's speech, a student's
augmentation draws) comes from :func:`stable_seed`: a SHA-256 of the parts' JSON.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any


def stable_seed(*parts: Any) -> int:
    """A 63-bit integer seed derived from ``parts`` (unlike ``hash()``, equal across runs)."""
    payload = json.dumps(parts, sort_keys=True, separators=(",", ":"))
    return int.from_bytes(hashlib.sha256(payload.encode("utf-8")).digest()[:8], "little") >> 1
