"""Checkpoints and shipped weights: safetensors for tensors, JSON for everything else.

A training checkpoint is ``ckpt-{epoch:03d}.safetensors`` (model weights under ``model.``, the
optimizer's tensors under ``optim.``, torch's RNG state) beside ``ckpt-{epoch:03d}.json`` (the
configs, epoch, optimizer scalars, numpy RNG state, history and the safetensors file's sha256).
Both are written to temporary files and renamed; the JSON goes last and names the hash, so a
checkpoint whose tensors were cut short or altered fails to load with :class:`CheckpointError`,
and :func:`latest_checkpoint` resumes from the newest intact one.
"""

from __future__ import annotations

import json
import os
import platform
import warnings
from pathlib import Path
from typing import Any

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from s2g_bench.errors import CheckpointError
from s2g_bench.io import sha256, write_json


def _save_tensors(
    path: Path, tensors: dict[str, torch.Tensor], metadata: dict[str, str] | None = None
) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    save_file({k: v.detach().contiguous().cpu() for k, v in tensors.items()}, str(tmp), metadata)
    os.chmod(tmp, 0o644)  # safetensors creates 0600 files
    os.replace(tmp, path)


# Environment variables that pin the kernels torch, oneDNN and MKL dispatch to.
KERNEL_ENV = (
    "ATEN_CPU_CAPABILITY",
    "ONEDNN_MAX_CPU_ISA",
    "DNNL_MAX_CPU_ISA",
    "MKL_CBWR",
    "MKL_ENABLE_INSTRUCTIONS",
)


def machine_record() -> dict[str, Any]:
    """Where an epoch ran, for its history entry: float kernels differ between CPU types (the
    instruction set torch and oneDNN dispatch to, and the cache sizes their blocking follows),
    so a run is bit-identical only on the machine type that made it. A virtual machine's model
    name can be as vague as "AMD EPYC", so the CPU's family, model number, stepping and cache
    are kept too, with any kernel-pinning variables that were set."""
    cpuinfo: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, sep, value = line.partition(":")
            if not sep:
                break  # the first processor's block ends at a blank line
            cpuinfo.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    return {
        "cpu": cpuinfo.get("model name", platform.processor()),
        "cpu_id": "/".join(cpuinfo.get(k, "?") for k in ("cpu family", "model", "stepping")),
        "cpu_cache": cpuinfo.get("cache size", "?"),
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "kernel_env": {k: os.environ[k] for k in KERNEL_ENV if k in os.environ},
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
    }


def load_tensors(path: Path, expected_sha256: str | None = None) -> dict[str, torch.Tensor]:
    """Reads a safetensors file, raising :class:`CheckpointError` if missing or corrupt."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint file not found: {path}")
    if expected_sha256 is not None and sha256(path) != expected_sha256:
        raise CheckpointError(f"{path}: sha256 does not match its record; the file is corrupt")
    try:
        return load_file(str(path))
    except (SafetensorError, OSError, ValueError) as exc:
        raise CheckpointError(f"{path}: not a readable safetensors file ({exc})") from exc


def save_checkpoint(
    folder: Path,
    epoch: int,
    model: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    state: dict[str, Any],
    extra: dict[str, torch.Tensor] | None = None,
) -> Path:
    """Writes the checkpoint of a finished ``epoch``; returns its JSON path.

    ``extra`` tensors (a run's other state, such as a weight average) are stored under their
    own names, which must not start with ``model.``, ``optim.`` or ``rng.``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    extra = extra or {}
    clash = [k for k in extra if k.split(".", 1)[0] in ("model", "optim", "rng")]
    if clash:
        raise ValueError(f"extra checkpoint tensors use reserved names: {clash}")
    tensors = {**extra, **{f"model.{k}": v for k, v in model.state_dict().items()}}
    opt = optimizer.state_dict()
    scalars: dict[str, dict[str, Any]] = {}
    for pid, pstate in opt["state"].items():
        for name, value in pstate.items():
            if torch.is_tensor(value):
                tensors[f"optim.{pid}.{name}"] = value
            else:
                scalars.setdefault(str(pid), {})[name] = value
    tensors["rng.torch"] = torch.get_rng_state()
    st_path = folder / f"ckpt-{epoch:03d}.safetensors"
    _save_tensors(st_path, tensors)
    record = {
        **state,
        "epoch": epoch,
        "optimizer_param_groups": opt["param_groups"],
        "optimizer_scalars": scalars,
        "tensors": st_path.name,
        "sha256": sha256(st_path),
    }
    json_path = folder / f"ckpt-{epoch:03d}.json"
    write_json(json_path, record)
    return json_path


def checkpoint_problem(json_path: Path) -> str | None:
    """What is wrong with a checkpoint (its record unreadable, its tensors missing or not of
    the recorded sha256), or None when it is intact."""
    try:
        record = json.loads(Path(json_path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        return f"unreadable record ({exc})"
    if not isinstance(record, dict) or not all(
        isinstance(record.get(k), str) for k in ("tensors", "sha256")
    ):
        return "its record names no tensors file and sha256"
    tensors = Path(json_path).parent / record["tensors"]
    try:
        digest = sha256(tensors)
    except OSError as exc:
        return f"{tensors}: {exc.strerror}"
    return None if digest == record["sha256"] else f"{tensors} does not match its sha256"


def latest_checkpoint(folder: Path) -> Path | None:
    """The JSON of the newest intact checkpoint in ``folder``, or None when there is none.

    A newer checkpoint that is corrupt (:func:`checkpoint_problem`) is passed over with a
    warning that names it, so a run resumes from the previous intact one.

    Raises:
        CheckpointError: ``folder`` holds checkpoints and none of them is intact.
    """
    found = sorted(Path(folder).glob("ckpt-*.json"))
    problems = []
    for path in reversed(found):
        problem = checkpoint_problem(path)
        if problem is None:
            return path
        problems.append(f"{path}: {problem}")
        warnings.warn(
            f"checkpoint {path} is corrupt ({problem}); using the previous one", stacklevel=1
        )
    if problems:
        raise CheckpointError(f"no intact checkpoint in {folder}: {'; '.join(problems)}")
    return None


def read_checkpoint(json_path: Path) -> tuple[dict[str, Any], dict[str, torch.Tensor]]:
    """A checkpoint's JSON record and its tensors, hash-checked.

    Raises:
        CheckpointError: the JSON or tensors are missing or corrupt.
    """
    json_path = Path(json_path)
    try:
        record = json.loads(json_path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{json_path}: unreadable checkpoint record ({exc})") from exc
    return record, load_tensors(json_path.parent / record["tensors"], record["sha256"])


def model_weights(tensors: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The model's state dict within a checkpoint's tensors (``model.`` stripped)."""
    return {k[6:]: v for k, v in tensors.items() if k.startswith("model.")}


def load_checkpoint(
    json_path: Path, model: torch.nn.Module, optimizer: torch.optim.Optimizer | None = None
) -> dict[str, Any]:
    """Restores model (and optimizer, torch RNG) from a checkpoint; returns its JSON record.

    Raises:
        CheckpointError: the JSON or tensors are missing, corrupt or do not fit the model.
    """
    json_path = Path(json_path)
    record, tensors = read_checkpoint(json_path)
    weights = model_weights(tensors)
    try:
        model.load_state_dict(weights)
    except RuntimeError as exc:
        raise CheckpointError(f"{json_path}: weights do not fit the model ({exc})") from exc
    if optimizer is not None:
        state: dict[int, dict[str, Any]] = {}
        for k, v in tensors.items():
            if k.startswith("optim."):
                _, pid, name = k.split(".", 2)
                state.setdefault(int(pid), {})[name] = v
        for pid, extra in record["optimizer_scalars"].items():
            state.setdefault(int(pid), {}).update(extra)
        optimizer.load_state_dict(
            {"state": state, "param_groups": record["optimizer_param_groups"]}
        )
    if "rng.torch" in tensors:
        torch.set_rng_state(tensors["rng.torch"])
    return record


def save_tensor_file(
    path: Path, tensors: dict[str, torch.Tensor], metadata: dict[str, str] | None = None
) -> str:
    """Writes tensors to a safetensors file atomically; returns its sha256."""
    _save_tensors(Path(path), tensors, metadata)
    return sha256(path)


def save_weights(path: Path, model: torch.nn.Module, metadata: dict[str, str] | None = None) -> str:
    """Writes a shipped model's weights (safetensors); returns their sha256."""
    return save_tensor_file(path, model.state_dict(), metadata)
