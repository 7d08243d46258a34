"""Where the networks run: ``--device auto|cpu|cuda`` read into a :class:`torch.device`.

Every command that runs a network (``train-teacher``, ``train-student``, ``eval-teacher``,
``eval-student``, ``diagnose``, ``evaluate``) takes ``--device``; the default is ``cpu``, so a
command gives on any machine the figures its card or ``docs/results.md`` records, and a GPU is
used only when asked for. ``auto`` picks the GPU when :func:`torch.cuda.is_available`, else the
CPU; ``cuda`` (or ``cuda:N``) refuses to start without one.

Models are built (and, for training, seeded and initialised) on the CPU and then moved, so a
CPU run computes exactly the floats it computed before devices existed; the frozen text
encoder and its per-text cache stay on the CPU, their features are moved with each batch.

Importing this module does not import torch (the parsers use :func:`device_type`).

Typical use::

    device = resolve_device(args.device)     # torch.device("cpu") or torch.device("cuda")
    model = load_teacher("teacher").to(device)
"""

from __future__ import annotations

import argparse
import re
from typing import TYPE_CHECKING

from s2g_bench.errors import ConfigError

if TYPE_CHECKING:
    import torch

DEVICE_CHOICES = ("auto", "cpu", "cuda")
_CUDA = re.compile(r"cuda(:\d+)?")


def check_device_name(name: str) -> str:
    """``name`` if it is ``auto``, ``cpu``, ``cuda`` or ``cuda:N``; ConfigError otherwise."""
    if name in ("auto", "cpu") or _CUDA.fullmatch(name):
        return name
    raise ConfigError(f"device must be one of auto, cpu, cuda or cuda:N, got {name!r}")


def resolve_device(name: str | torch.device = "cpu") -> torch.device:
    """The :class:`torch.device` of ``name``: ``auto`` is ``cuda`` when a GPU is available,
    else ``cpu``.

    Raises:
        ConfigError: an unknown name, or ``cuda`` on a machine without a usable GPU.
    """
    import torch

    if isinstance(name, torch.device):
        name = str(name)
    name = check_device_name(name)
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda"):
        if not torch.cuda.is_available():
            raise ConfigError(
                f"device {name!r} asked for, but torch sees no CUDA device "
                "(torch.cuda.is_available() is False); use --device cpu or auto"
            )
        index = torch.device(name).index
        if index is not None and index >= torch.cuda.device_count():
            raise ConfigError(
                f"device {name!r}: torch sees {torch.cuda.device_count()} CUDA device(s)"
            )
    return torch.device(name)


def add_device_argument(parser: argparse.ArgumentParser) -> None:
    """Adds ``--device`` (default ``cpu``) to a command's parser."""
    parser.add_argument(
        "--device",
        type=device_type,
        default="cpu",
        metavar="{auto,cpu,cuda}",
        help="where the networks run: cpu (default), cuda, or auto (cuda when available)",
    )


def device_type(text: str) -> str:
    """The argparse type of ``--device``: the checked name (resolved later)."""
    try:
        return check_device_name(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc
