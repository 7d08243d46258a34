"""Reads the variables of a CTranslate2 ``model.bin`` into numpy, without CTranslate2.

The format (``ctranslate2/specs/model_spec.py``, ``_serialize``), little-endian:
``u32 version, str spec_name, u32 revision, u32 n_variables``, then per variable
``str name, u8 rank, u32 dims[rank], u8 dtype, u32 n_bytes, bytes data``, then
``u32 n_aliases`` and ``str alias, str target`` pairs. A ``str`` is ``u16 length`` (counting a
trailing NUL) followed by the UTF-8 bytes and the NUL. dtype ids follow CTranslate2's
``DataType``: float32, int8, int16, int32, float16, bfloat16. Quantized weights come with a
``<name>_scale`` variable; :func:`dequantize` undoes it.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from s2g_bench.errors import AssetError

_DTYPES = (np.float32, np.int8, np.int16, np.int32, np.float16, None)  # None: bfloat16
SUPPORTED_VERSIONS = (5, 6)


def read_variables(path: str | Path, prefix: str = "") -> dict[str, np.ndarray]:
    """Returns ``{name: array}`` for the variables whose name starts with ``prefix``.

    Args:
        path: the ``model.bin`` file.
        prefix: e.g. ``"encoder/"`` to read only the encoder (others are skipped unread).

    Raises:
        AssetError: if the file is not a CTranslate2 model of a known binary version.
    """
    buf = memoryview(Path(path).read_bytes())
    offset = 0

    def take(fmt: str) -> int:
        nonlocal offset
        (value,) = struct.unpack_from("<" + fmt, buf, offset)
        offset += struct.calcsize("<" + fmt)
        return int(value)

    def string() -> str:
        nonlocal offset
        n = take("H")
        text = bytes(buf[offset : offset + n - 1]).decode("utf-8")
        offset += n
        return text

    try:
        version = take("I")
        if version not in SUPPORTED_VERSIONS:
            raise AssetError(
                f"{path}: CTranslate2 binary version {version} not in {SUPPORTED_VERSIONS}"
            )
        string()  # spec name, e.g. WhisperSpec
        take("I")  # spec revision
        out: dict[str, np.ndarray] = {}
        for _ in range(take("I")):
            name = string()
            dims = [take("I") for _ in range(take("B"))]
            dtype_id, n_bytes = take("B"), take("I")
            if name.startswith(prefix):
                if dtype_id >= len(_DTYPES) or _DTYPES[dtype_id] is None:
                    raise AssetError(f"{path}: variable {name} has unsupported dtype id {dtype_id}")
                data = np.frombuffer(buf[offset : offset + n_bytes], dtype=_DTYPES[dtype_id])
                out[name] = data.reshape(dims).copy()
            offset += n_bytes
        for _ in range(take("I")):
            alias, target = string(), string()
            if alias.startswith(prefix) and target in out:
                out[alias] = out[target]
    except struct.error as exc:
        raise AssetError(f"{path}: truncated or not a CTranslate2 model ({exc})") from exc
    return out


def dequantize(variables: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Float32 copies of every weight, dividing quantized ones by their ``_scale``."""
    out = {}
    for name, value in variables.items():
        if name.endswith("_scale"):
            continue
        scale = variables.get(name + "_scale")
        value = value.astype(np.float32)
        if scale is not None:
            scale = scale.astype(np.float32)
            value = value / (scale.reshape(-1, *([1] * (value.ndim - 1))) if scale.ndim else scale)
        out[name] = value
    return out
