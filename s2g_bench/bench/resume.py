"""Runs that survive a kill: each finished unit on disk, under the run's fingerprint.

While ``evaluate`` runs, ``OUT/units/`` holds

* ``run.json``: the run's fingerprint (:func:`fingerprint`): the suite as resolved, each
  policy's source, card sha256 and weights sha256 (with those of the networks its card names,
  e.g. the teacher a cascade grasps with), the detection dataset's manifest sha256, the
  package version and the sha256 of the ``s2g_bench`` source files;
* ``<kind>-r<rerun>-<first>-<last>.json``, one per finished unit: the unit, its rows, and the
  fingerprint's sha256, each written to a temporary file and renamed into place, so a file
  is there whole or not at all.

Rerunning the command (or ``evaluate --resume OUT``) reads the finished units back, runs only
the items none of them holds and ends with the ``results.json`` of an uninterrupted run (the
rows go through the same JSON in both cases), latencies aside. A folder whose unfinished run
has another fingerprint is refused (:class:`RunMismatchError`, naming what differs) rather
than mixed in. Once ``results.json`` and the report are written, ``units/`` is removed: a
finished folder is run again from the start, as before.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from s2g_bench.bench.aggregate import json_safe
from s2g_bench.bench.runners import Unit
from s2g_bench.bench.suites import Suite, parse_suite
from s2g_bench.errors import ConfigError
from s2g_bench.io import sha256, write_bytes

UNITS = "units"
_DEPENDS = ("detector", "teacher")  # card keys naming another network folder of policies/


class RunMismatchError(ConfigError):
    """An output folder holds an unfinished run with another fingerprint."""


def unit_key(unit: Unit) -> str:
    """The unit's file name stem, e.g. ``detection-r001-00040-00059``."""
    return f"{unit.kind}-r{unit.rerun:03d}-{unit.items[0]:05d}-{unit.items[-1]:05d}"


def source_sha256() -> str:
    """The sha256 of the package's ``.py`` and ``.json`` files (names and bytes)."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".json")):
        if "__pycache__" not in path.parts:
            h.update(f"{path.relative_to(root).as_posix()}\0{sha256(path)}\0".encode())
    return h.hexdigest()


def _folder_hashes(folder: Path) -> dict[str, str]:
    return {
        p.name: sha256(p) for p in [folder / "card.json", *sorted(folder.glob("*.safetensors"))]
    }


def _policy(name: str) -> dict[str, Any]:
    from s2g_bench.paths import policies_dir
    from s2g_bench.policies import registry

    folder = registry._folder(name)  # shipped, installed (entry point) or added
    entry: dict[str, Any] = {"source": registry.policy_origin(name), **_folder_hashes(folder)}
    card = registry.read_card(name)
    for key in _DEPENDS:
        dep = card.get(key)
        if isinstance(dep, str) and (policies_dir() / dep / "card.json").is_file():
            entry[key] = {"name": dep, **_folder_hashes(policies_dir() / dep)}
    return entry


def fingerprint(suite: Suite, dataset: str | None) -> dict[str, Any]:
    """What a run's results depend on (see the module docstring)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        package_version = version("s2g-bench")
    except PackageNotFoundError:
        package_version = "unknown"
    data = None
    if dataset is not None:
        manifest = Path(dataset) / "manifest.json"
        data = {
            "folder": Path(dataset).name,
            "manifest_sha256": sha256(manifest) if manifest.is_file() else None,
        }
    return json_safe(
        {
            "suite": suite.to_json(),
            "policies": {name: _policy(name) for name in suite.policies},
            "dataset": data,
            "package": {"version": package_version, "source_sha256": source_sha256()},
        }
    )


def differences(old: Any, new: Any, path: str = "") -> list[str]:
    """``path: old -> new`` for every leaf that differs (hashes cut to 12 characters)."""

    def show(x: Any) -> str:
        text = json.dumps(x)
        return text[:13] + '.."' if isinstance(x, str) and len(x) == 64 else text

    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in [*old, *(k for k in new if k not in old)]:
            sub = f"{path}.{key}" if path else str(key)
            if key not in new:
                out.append(f"{sub}: {show(old[key])} -> (none)")
            elif key not in old:
                out.append(f"{sub}: (none) -> {show(new[key])}")
            else:
                out += differences(old[key], new[key], sub)
        return out
    return [] if old == new else [f"{path}: {show(old)} -> {show(new)}"]


def _digest(fp: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(fp, sort_keys=True).encode()).hexdigest()


class RunFolder:
    """``OUT/units/``: the fingerprint and the finished units of one run."""

    def __init__(self, out: Path, fp: dict[str, Any]) -> None:
        self.dir, self.fp, self.digest = Path(out) / UNITS, fp, _digest(fp)

    def open(self) -> dict[str, tuple[Unit, list[dict[str, Any]]]]:
        """The finished units by key (none for a new run), after checking the fingerprint.

        Raises:
            RunMismatchError: the folder's unfinished run has another fingerprint.
        """
        path = self.dir / "run.json"
        if path.is_file():
            try:
                old = json.loads(path.read_text())
            except ValueError:
                old = {}
            diff = differences(old, self.fp)
            if diff:
                out = self.dir.parent
                shown = "; ".join(diff[:6]) + (
                    f"; and {len(diff) - 6} more" if len(diff) > 6 else ""
                )
                raise RunMismatchError(
                    f"{out} holds an unfinished run that differs from this one ({shown}); "
                    "its finished units would be mixed into these results, so nothing was run. "
                    f"Rerun the command that started it (or s2g-bench evaluate --resume {out}) "
                    f"to finish it, delete {self.dir} to start over, or pick another --out"
                )
        self.dir.mkdir(parents=True, exist_ok=True)
        write_bytes(path, (json.dumps(self.fp, indent=1) + "\n").encode())
        finished = {}
        for file in sorted(self.dir.glob("*.json")):
            try:
                got = json.loads(file.read_text())
                if file.name != "run.json" and got["fingerprint"] == self.digest:
                    u = got["unit"]
                    unit = Unit(u["kind"], u["rerun"], tuple(u["items"]), tuple(u["record"]))
                    finished[file.stem] = (unit, got["rows"])
            except (ValueError, KeyError, TypeError):  # not a unit of this run: made again
                continue
        return finished

    def save(self, key: str, unit: Unit, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Writes a finished unit; returns its rows as read back (what a resumed run reads)."""
        payload = {"fingerprint": self.digest, "unit": asdict(unit), "rows": json_safe(rows)}
        text = json.dumps(payload, allow_nan=False)
        write_bytes(self.dir / f"{key}.json", text.encode())
        return json.loads(text)["rows"]

    def close(self) -> None:
        """The run is written: its units go."""
        shutil.rmtree(self.dir, ignore_errors=True)


# evaluate's options that change the suite, which --resume takes from the folder instead
SUITE_FLAGS = (
    *("out", "reruns", "policies", "voices", "conditions", "camera_noise", "seed", "items"),
    "episodes",
)


def resumed_suite(out: str | Path, given: Sequence[str] = ()) -> Suite:
    """The suite of the unfinished run in ``out`` (``evaluate --resume OUT``), its
    ``--policy-dir`` folders added again.

    Args:
        out: The run's folder.
        given: Options of :data:`SUITE_FLAGS` given beside ``--resume`` (refused).

    Raises:
        ConfigError: ``out`` holds no unfinished run, or ``given`` is not empty.
    """
    from s2g_bench.policies.registry import add_policy_dir, known_policies

    if given:
        flags = ", ".join("--" + f.replace("_", "-") for f in given)
        raise ConfigError(
            f"--resume {out} runs the suite the run was started with; leave out {flags}"
        )
    path = Path(out) / UNITS / "run.json"
    try:
        fp = json.loads(path.read_text())
        data = dict(fp["suite"])
        sources = {n: p["source"] for n, p in fp["policies"].items()}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ConfigError(
            f"{out} holds no unfinished run to resume ({path}: {exc}); "
            "a finished run's folder keeps no units"
        ) from exc
    known = known_policies()
    for name, source in sources.items():
        if name not in known and source.startswith("folder "):
            add_policy_dir(source.removeprefix("folder "))
    data["conditions"] = [{k: v for k, v in c.items() if k != "name"} for c in data["conditions"]]
    return parse_suite(data, where=str(path))
