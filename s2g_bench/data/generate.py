"""``s2g-bench generate``: a Grasp-Anything-style dataset rendered from the simulator.

Each *scene* is one reset of ``S2G-SingleObject-v0`` at 224x224 (its seed names it); every
object of the scene with a visible ground-truth grasp becomes one *sample*: the instruction
naming it (half of them with a part, when one is visible), every ground-truth rectangle of the
object and a speech reference (text, voice ``joe``, seed, condition ``clean``) that the speech
cache turns into audio later. Train and validation scenes hold seen categories only
(``object_split="seen"``); test scenes hold seen and unseen ones (``"all"``), and S and U are
taken over the target's category. Instructions use the grammar's ``train`` phrasings in every
split (the test split measures the grasp detector, not wording); each sample also carries a
``heldout`` phrasing of the same target for wording-generalisation studies.

Scene seeds: ``data_seed * 10**9 + split_id * 10**8 + shard * 10**4 + j`` (split ids train 0,
val 1, test 2), so the splits never share a scene and each shard can be remade alone. A shard is
``{split}-{index:04d}.npz``, written atomically (:mod:`s2g_bench.io`); rerunning skips
shards that exist and verify (by the manifest's sha256, or without a manifest by reading the
whole file back, see :func:`_shard_ok`) and remakes the others, so an interrupted run loses at
most the shard in flight and the manifest never records a corrupt file's hash.
``manifest.json`` (counts, config, per-shard sha256) is written once every shard exists;
:mod:`s2g_bench.data.verify` checks every read against it.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from s2g_bench.errors import ConfigError, DataError, S2GError
from s2g_bench.io import (
    json_array,
    npz_bytes,
    read_json_array,
    sha256,
    sha256_bytes,
    write_bytes,
    write_json,
    write_npz,
)

if TYPE_CHECKING:
    from s2g_bench.speech.commands import Phrasing

SPLITS = ("train", "val", "test")
_SPLIT_ID = {"train": 0, "val": 1, "test": 2}
_OBJECT_SPLIT = {"train": "seen", "val": "seen", "test": "all"}
VOICE, CONDITION = "joe", "clean"
FORMAT_VERSION = 1
# The members of every shard (see make_shard).
SHARD_ARRAYS = (
    "depth_mm",
    "mask",
    "meta",
    "rect_object",
    "rect_scene",
    "rects",
    "rgb",
    "scene_seed",
)


@dataclass(frozen=True)
class DataConfig:
    """What ``generate`` makes.

    Attributes:
        samples: Samples per split, ``{"train": .., "val": .., "test": ..}``.
        samples_per_shard: Samples a shard holds (the last of a split may hold fewer).
        seed: Data seed; scene, instruction and speech seeds derive from it.
        resolution: Image side, pixels (the env renders it; the teacher downsamples).
        num_objects: Inclusive range of objects a scene holds.
        part_share: Share of instructions that name a part (when one is visible).
    """

    samples: dict[str, int] = field(
        default_factory=lambda: {"train": 12000, "val": 1000, "test": 2000}
    )
    samples_per_shard: int = 500
    seed: int = 0
    resolution: int = 224
    num_objects: tuple[int, int] = (1, 6)
    part_share: float = 0.5

    def __post_init__(self) -> None:
        if set(self.samples) != set(SPLITS) or min(self.samples.values()) < 0:
            raise ConfigError(f"samples must give a count >= 0 for {SPLITS}, got {self.samples}")
        if not 1 <= self.samples_per_shard <= 10**4 - 1:
            raise ConfigError(f"samples_per_shard must be 1-9999, got {self.samples_per_shard}")
        if not 0 <= self.seed < 9000:
            raise ConfigError(f"seed must be 0-8999, got {self.seed}")

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["num_objects"] = list(self.num_objects)
        return {"format_version": FORMAT_VERSION, **d}


def sized_config(total: int = 15000, train: int | None = None, **kwargs: Any) -> DataConfig:
    """A config with ``total`` samples split 80 / 6.7 / 13.3 % into train / val / test.

    ``train`` overrides the train count alone. Shard seeds do not depend on the counts, so a
    larger train split keeps the val and test splits and the first train shards of the
    ``total``-sized dataset, file for file.
    """
    val, test = round(total / 15), round(2 * total / 15)
    train = total - val - test if train is None else train
    return DataConfig(samples={"train": train, "val": val, "test": test}, **kwargs)


def shard_names(cfg: DataConfig) -> list[tuple[str, int, int]]:
    """``(split, index, samples)`` of every shard, in generation order."""
    out = []
    for split in SPLITS:
        n, per = cfg.samples[split], cfg.samples_per_shard
        out += [(split, i, min(per, n - i * per)) for i in range(math.ceil(n / per))]
    return out


def scene_seed(cfg: DataConfig, split: str, shard: int, j: int) -> int:
    return cfg.seed * 10**9 + _SPLIT_ID[split] * 10**8 + shard * 10**4 + j


class _Phraser:
    """Instructions for a (category, part) from the speech grammar's templates."""

    def __init__(self) -> None:
        from s2g_bench.sim.catalog import load_categories
        from s2g_bench.speech.commands import TEMPLATES

        self.templates = TEMPLATES
        self.categories = {c.name: c for c in load_categories()}

    def __call__(
        self, category: str, part: str, phrasing: Phrasing, rng: np.random.Generator
    ) -> str:
        c = self.categories[category]
        kind = "part" if part else "object"
        options = self.templates[phrasing][kind]
        template = options[int(rng.integers(len(options)))]
        obj = c.phrases[int(rng.integers(len(c.phrases)))]
        return template.format(obj=obj, part=part.replace("_", " "))


def _scene_samples(env: Any, phraser: _Phraser, cfg: DataConfig, seed: int) -> dict[str, Any]:
    """Renders one scene and makes a sample of every object with a visible grasp."""
    from s2g_bench.sim.objects import category_info

    obs, _ = env.reset(seed=seed)
    u = env.unwrapped
    rng = np.random.default_rng([seed, 1])
    objects, samples = [], []
    for index, (category, gt) in enumerate(u.all_ground_truth()):
        objects.append({"category": category, "parts": list(gt.parts), "rects": gt.rects})
        if not gt.rects.shape[0]:
            continue
        visible = [p for p in phraser.categories[category].grasp_parts if p in gt.parts]
        part = ""
        if visible and rng.random() < cfg.part_share:
            part = visible[int(rng.integers(len(visible)))]
        text = phraser(category, part, "train", rng)
        speech_seed = int(rng.integers(2**31))
        samples.append(
            {
                "object": index,
                "target": category,
                "target_part": part,
                "category_split": category_info(category).split,
                "instruction": text,
                "instruction_heldout": phraser(category, part, "heldout", rng),
                "speech": {
                    "text": text,
                    "voice": VOICE,
                    "seed": speech_seed,
                    "condition": CONDITION,
                },
            }
        )
    depth_mm = np.clip(np.rint(obs["depth"] * 1000.0), 0, 65535).astype(np.uint16)
    mask = u.world.object_mask().astype(np.int8)
    return {
        "rgb": obs["rgb"],
        "depth_mm": depth_mm,
        "mask": mask,
        "objects": objects,
        "samples": samples,
    }


def make_shard(
    env: Any,
    phraser: _Phraser,
    cfg: DataConfig,
    split: str,
    index: int,
    n: int,
    progress: Any = None,
) -> dict[str, np.ndarray]:
    """The arrays of one shard: scenes drawn in seed order until ``n`` samples are made."""
    rgb, depth, mask, scene_objects = [], [], [], []
    seeds: list[int] = []
    samples: list[dict[str, Any]] = []
    rects, rect_scene, rect_object, rect_parts = [], [], [], []
    j = 0
    while len(samples) < n:
        seed = scene_seed(cfg, split, index, j)
        j += 1
        scene = _scene_samples(env, phraser, cfg, seed)
        take = scene["samples"][: n - len(samples)]
        if not take:
            continue
        s = len(seeds)
        seeds.append(seed)
        rgb.append(scene["rgb"])
        depth.append(scene["depth_mm"])
        mask.append(scene["mask"])
        scene_objects.append([o["category"] for o in scene["objects"]])
        for k, obj in enumerate(scene["objects"]):
            rects.append(obj["rects"].reshape(-1, 5))
            rect_scene += [s] * len(obj["parts"])
            rect_object += [k] * len(obj["parts"])
            rect_parts += obj["parts"]
        for sample in take:
            samples.append({"scene": s, **sample})
        if progress is not None:
            progress.update(len(take))
    meta = {
        "split": split,
        "shard": index,
        "scene_objects": scene_objects,
        "rect_parts": rect_parts,
        "samples": samples,
    }
    return {
        "rgb": np.stack(rgb),  # (S, H, W, 3) uint8
        "depth_mm": np.stack(depth),  # (S, H, W) uint16 millimetres
        "mask": np.stack(mask),  # (S, H, W) int8 object index, -1 elsewhere
        "scene_seed": np.asarray(seeds, np.int64),  # (S,)
        "rects": np.concatenate(rects).astype(np.float32),  # (M, 5) pixels, every object
        "rect_scene": np.asarray(rect_scene, np.int32),  # (M,)
        "rect_object": np.asarray(rect_object, np.int16),  # (M,) index in the scene's layout
        "meta": json_array(meta),
    }


def _recorded_hashes(out: Path, cfg: DataConfig) -> dict[str, str]:
    """The shards' sha256 that ``out``'s manifest records for ``cfg`` (empty if it is absent,
    unreadable or of another config)."""
    from s2g_bench.data.verify import read_manifest

    try:
        manifest = read_manifest(out)
    except S2GError:
        return {}
    if manifest.config != cfg:
        return {}
    return {name: row["sha256"] for name, row in manifest.rows.items()}


def _shard_ok(
    path: Path, cfg: DataConfig, split: str, index: int, n: int, digest: str | None
) -> bool:
    """Whether an existing shard is the one ``generate`` would write.

    With a recorded ``digest`` (the manifest's), the file's sha256 must be it. Without one (a
    run interrupted before its manifest), the file must read back whole as shard ``index`` of
    ``split`` with ``n`` samples of this config's scene seeds, and its arrays, written again,
    must give its bytes (:func:`~s2g_bench.io.npz_bytes` is a function of the arrays alone),
    so a file with a flipped byte anywhere is remade.
    """
    try:
        data = path.read_bytes()
    except OSError:
        return False
    if digest is not None:
        return sha256_bytes(data) == digest
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = read_json_array(arrays["meta"])
        seeds, first = arrays["scene_seed"], scene_seed(cfg, split, index, 0)
        ok = (
            tuple(sorted(arrays)) == SHARD_ARRAYS
            and (meta["split"], meta["shard"], len(meta["samples"])) == (split, index, n)
            and bool(np.all((seeds >= first) & (seeds < first + 10**4)))
            and arrays["rgb"].shape[1:] == (cfg.resolution, cfg.resolution, 3)
        )
    except Exception:  # a truncated or foreign file, whatever numpy makes of it: remake it
        return False
    return ok and npz_bytes(arrays) == data


def _split_env(cfg: DataConfig, split: str) -> Any:
    import gymnasium as gym

    return gym.make(
        "S2G-SingleObject-v0",
        resolution=cfg.resolution,
        object_split=_OBJECT_SPLIT[split],
        num_objects=list(cfg.num_objects),
        speech=False,  # the dataset stores a speech reference; audio is made later
    )


def _shard_bytes(cfg: DataConfig, split: str, index: int, n: int, progress: Any) -> bytes:
    """One shard's file, made alone in a fresh env (a Ray task of ``backend="ray"``)."""
    env = _split_env(cfg, split)
    try:
        return npz_bytes(make_shard(env, _Phraser(), cfg, split, index, n, progress))
    finally:
        env.close()


def generate(
    out: str | Path,
    cfg: DataConfig | None = None,
    progress: bool = True,
    backend: str = "local",
    ray_address: str | None = None,
) -> dict:
    """Generates (or completes) the dataset under ``out`` and returns its manifest.

    With ``backend="ray"`` the missing shards are Ray tasks (:mod:`s2g_bench.ray_runtime`;
    on the cluster at ``ray_address``, else a local Ray), each written here as it comes.

    Raises:
        ConfigError: ``out`` holds a dataset made with another config, or an unknown backend.
    """
    from tqdm import tqdm

    import s2g_bench  # noqa: F401  (registers the envs)

    cfg = cfg or DataConfig()
    if backend not in ("local", "ray") or (ray_address is not None and backend != "ray"):
        raise ConfigError(
            f"backend must be local or ray (a Ray address needs ray), got {backend!r}"
        )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config_path = out / "config.json"
    if config_path.exists():
        try:
            old = json.loads(config_path.read_bytes().decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as exc:
            raise DataError(
                f"{config_path}: corrupt ({exc}); it names the config that made {out}: "
                "restore it, or pick a new folder"
            ) from exc
        if old != cfg.to_json():
            raise ConfigError(
                f"{out} holds a dataset with another config: {old}; pick a new folder"
            )
    else:
        write_json(config_path, cfg.to_json())
    shards, recorded = shard_names(cfg), _recorded_hashes(out, cfg)
    todo = [
        (s, i, n)
        for s, i, n in shards
        if not _shard_ok(out / f"{s}-{i:04d}.npz", cfg, s, i, n, recorded.get(f"{s}-{i:04d}.npz"))
    ]
    bar = tqdm(
        total=sum(cfg.samples.values()), unit="sample", disable=not progress, desc="generate"
    )
    bar.update(sum(cfg.samples.values()) - sum(n for *_, n in todo))
    if backend == "ray":  # the shards as Ray tasks, each written here as it comes
        from s2g_bench.ray_runtime import run_tasks

        names, jobs = [f"{s}-{i:04d}.npz" for s, i, _ in todo], [(cfg, *t) for t in todo]
        run_tasks(
            _shard_bytes,
            jobs,
            [n for *_, n in todo],
            lambda k, data: write_bytes(out / names[k], data),
            bar.update,
            ray_address,
        )
        todo = []
    envs: dict[str, Any] = {}
    phraser = _Phraser()
    for split, index, n in todo:
        if split not in envs:
            envs[split] = _split_env(cfg, split)
        arrays = make_shard(envs[split], phraser, cfg, split, index, n, bar)
        write_npz(out / f"{split}-{index:04d}.npz", arrays)
    bar.close()
    for env in envs.values():
        env.close()
    manifest = build_manifest(out, cfg)
    write_json(out / "manifest.json", manifest)
    return manifest


def count_samples(shards: Iterable[tuple[str, dict[str, Any], int]]) -> dict[str, Any]:
    """The manifest's counts of ``(split, meta, scenes)`` shards: samples, scenes, seen, unseen."""
    counts = {s: {"samples": 0, "scenes": 0, "seen": 0, "unseen": 0} for s in SPLITS}
    for split, meta, scenes in shards:
        c = counts[split]
        c["samples"] += len(meta["samples"])
        c["scenes"] += scenes
        for s in meta["samples"]:
            c[s["category_split"]] = c.get(s["category_split"], 0) + 1  # "none", "extra"
    return counts


def build_manifest(out: Path, cfg: DataConfig) -> dict[str, Any]:
    """Counts, config and per-shard sha256 of a complete dataset folder."""
    rows, shards = [], []
    for split, index, _ in shard_names(cfg):
        path = out / f"{split}-{index:04d}.npz"
        with np.load(path) as z:
            meta = read_json_array(z["meta"])
            scenes = int(z["scene_seed"].shape[0])
        shards.append((split, meta, scenes))
        rows.append(
            {
                "file": path.name,
                "split": split,
                "index": index,
                "samples": len(meta["samples"]),
                "scenes": scenes,
                "sha256": sha256(path),
            }
        )
    return {"config": cfg.to_json(), "counts": count_samples(shards), "shards": rows}
