"""Distilling trained teachers into a new one: the targets, the loss, the checks, a run."""

import dataclasses
import json

import pytest
import torch

from s2g_bench.errors import ConfigError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.models.vocabulary import benchmark_words, novel_words
from s2g_bench.train.distill import (
    check_members,
    distill_loss,
    ensemble_targets,
    novel_instructions,
)

SMALL = TeacherConfig(widths=(4, 8, 8, 16), mask_head=True)


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory):
    from s2g_bench.data.generate import DataConfig, generate

    data = tmp_path_factory.mktemp("distill") / "data"
    generate(
        data,
        DataConfig(samples={"train": 6, "val": 2, "test": 2}, samples_per_shard=6),
        progress=False,
    )
    return data


def _member(seed: int, **fields) -> Teacher:
    torch.manual_seed(seed)
    return Teacher(dataclasses.replace(SMALL, **fields)).eval()


def test_ensemble_targets_are_the_members_mean_in_sample_order(tiny_data):
    from s2g_bench.data.dataset import GraspDataset

    a, b = _member(0), _member(1, depth=True)  # an RGB and an RGB-D member
    both = ensemble_targets([a, b], str(tiny_data), "train")
    ds = GraspDataset(tiny_data, "train", SMALL.crop, SMALL.map_scale)
    assert both.shape == (len(ds), 5, 80, 112) and both.dtype == torch.float16
    expected = []
    for member in (a, b):
        member_ds = GraspDataset(
            tiny_data, "train", SMALL.crop, SMALL.map_scale, depth=member.cfg.depth
        )
        rows = []
        for i in range(len(member_ds)):
            item = member_ds[i]
            tokens, mask = member.text_tokens([item["instruction"]])
            with torch.no_grad():
                out = member(item["image"][None], tokens, mask)
            rows.append(torch.cat([out["maps"], torch.sigmoid(out["mask"])[:, None]], 1))
        expected.append(torch.cat(rows))
    mean = (expected[0] + expected[1]) / 2
    torch.testing.assert_close(both.float(), mean, atol=2e-3, rtol=2e-3)  # float16's step
    alone = ensemble_targets([a, a], str(tiny_data), "train", limit=3)
    torch.testing.assert_close(alone.float(), expected[0][:3], atol=2e-3, rtol=2e-3)
    # Asked other texts, the members answer those.
    texts = ["grasp the lantern"] * 3
    asked = ensemble_targets([a], str(tiny_data), "train", limit=3, instructions=texts)
    item = ds[1]
    tokens, mask = a.text_tokens(texts[:1])
    with torch.no_grad():
        out = a(item["image"][None], tokens, mask)
    torch.testing.assert_close(asked[1, :4].float(), out["maps"][0], atol=2e-3, rtol=2e-3)
    with pytest.raises(ConfigError, match="2 instructions for 3 samples"):
        ensemble_targets([a], str(tiny_data), "train", limit=3, instructions=texts[:2])


def test_novel_words_name_nothing_in_the_benchmark():
    from s2g_bench.sim.objects.library import categories, category_info

    excluded = benchmark_words(["grasp the mug by its handle"])
    unseen = category_info(categories("unseen")[0])
    for word in ("grasp", "handle", *unseen.display_name.split(), *unseen.synonyms[:1]):
        assert word.split()[0] in excluded
    words = novel_words(excluded)
    assert len(words) > 10_000 and len(set(words)) == len(words)
    assert not {w for w in words if w in excluded or w.rstrip("s") in excluded}
    assert all(w.isalpha() and w.islower() and 4 <= len(w) <= 12 for w in words)
    texts = novel_instructions(50, words, seed=3)
    assert texts == novel_instructions(50, words, seed=3) != novel_instructions(50, words, 4)
    assert all(t.startswith("grasp the ") and t[10:] in words for t in texts)
    with pytest.raises(ConfigError, match="no novel words"):
        novel_instructions(1, [], seed=0)


def test_distill_loss_is_least_at_the_targets():
    g = torch.Generator().manual_seed(0)
    targets = torch.rand(2, 5, 8, 8, generator=g)
    targets[:, 1:3] = targets[:, 1:3] * 2 - 1
    maps = torch.zeros(2, 4, 8, 8)
    maps[:, 0, 3, 3] = 1.0

    def loss(pred_maps, logits):
        out = {"maps": pred_maps.requires_grad_(), "mask": logits.requires_grad_()}
        value = distill_loss(out, targets.half(), maps)
        value.backward()
        return value, out

    exact, out = loss(targets[:, :4].half().float(), torch.logit(targets[:, 4].half().float()))
    for tensor in out.values():  # a minimum: no gradient anywhere
        assert tensor.grad.abs().max() < 1e-5
    off, _ = loss(targets[:, :4] + 0.1, torch.logit(targets[:, 4]) + 0.5)
    assert off > exact
    # Without a mask head only the maps are matched.
    plain = distill_loss({"maps": targets[:, :4].half().float()}, targets.half(), maps)
    assert plain.abs() < 1e-6


def test_targets_mirror_with_the_scene():
    from s2g_bench.train.teacher import _mirror_targets

    targets = torch.rand(3, 5, 4, 6, generator=torch.Generator().manual_seed(0))
    image_index, flip = torch.tensor([0, 1, 1]), [False, True]
    for vertical in (False, True):
        mirrored = _mirror_targets(targets, image_index, flip, vertical=vertical)
        torch.testing.assert_close(mirrored[0], targets[0])
        axis = -2 if vertical else -1
        expected = targets[1:].flip(axis)
        expected[:, 2] = -expected[:, 2]  # sin 2theta only
        torch.testing.assert_close(mirrored[1:], expected)
        torch.testing.assert_close(_mirror_targets(mirrored, image_index, flip, vertical), targets)


def test_members_must_fit_the_student():
    student = _member(0)
    check_members(student, [_member(1), _member(2, depth=True)])
    with pytest.raises(ConfigError, match="at least one"):
        check_members(student, [])
    with pytest.raises(ConfigError, match="no-language"):
        check_members(_member(0, use_language=False, decoder_film=False), [_member(1)])
    with pytest.raises(ConfigError, match="crop"):
        check_members(student, [_member(1, crop=(0, 0, 224, 224))])
    with pytest.raises(ConfigError, match="no language path"):
        check_members(student, [_member(1, use_language=False, decoder_film=False)])
    with pytest.raises(ConfigError, match="mask head"):
        check_members(student, [_member(1, mask_head=False)])


@pytest.mark.parametrize("novel", [0.0, 0.5])
def test_training_distils_a_checkpoint_and_resumes(tiny_data, tmp_path, novel):
    """A run distilling a trained checkpoint (asking about novel words, or not) trains, records
    its teachers in the config, and a run killed after its first epoch ends with the
    uninterrupted run's weights."""
    import shutil

    from safetensors.torch import load_file

    from s2g_bench.train.teacher import TrainConfig, train_teacher

    def cfg(out, **fields):
        return TrainConfig(
            data=str(tiny_data),
            out=str(out),
            model=SMALL,
            epochs=1,
            batch_size=4,
            threads=1,
            val_limit=2,
            hflip=True,
            vflip=True,  # the targets are mirrored with the scene both ways
            **fields,
        )

    member = train_teacher(cfg(tmp_path / "member"), progress=False)
    student = dataclasses.replace(
        cfg(tmp_path / "a"), epochs=2, distill_from=(str(member),), distill_novel=novel
    )
    full = train_teacher(student, progress=False)
    record = json.loads(full.read_text())
    assert record["train_config"]["distill_from"] == [str(member)]
    assert all(torch.isfinite(torch.tensor(h["train_loss"])) for h in record["history"])
    (tmp_path / "b").mkdir()
    for name in ("ckpt-000.json", "ckpt-000.safetensors"):
        shutil.copy(tmp_path / "a" / name, tmp_path / "b" / name)
    resumed = train_teacher(dataclasses.replace(student, out=str(tmp_path / "b")), progress=False)
    a, b = (load_file(str(p.with_suffix(".safetensors"))) for p in (full, resumed))
    for key in a:
        if key.startswith("model."):
            torch.testing.assert_close(a[key], b[key])
    # Distilling changes what is learnt, and a bad weight or a no-language student is refused.
    plain = train_teacher(
        dataclasses.replace(student, out=str(tmp_path / "c"), distill_from=(), distill_novel=0.0),
        progress=False,
    )
    c = load_file(str(plain.with_suffix(".safetensors")))
    assert any(not torch.equal(a[k], c[k]) for k in a if k.startswith("model."))
    with pytest.raises(ConfigError, match="distill_weight"):
        train_teacher(dataclasses.replace(student, distill_weight=-1.0), progress=False)
    with pytest.raises(ConfigError, match="distill_novel must be"):
        train_teacher(dataclasses.replace(student, distill_novel=1.5), progress=False)
    with pytest.raises(ConfigError, match="needs teachers"):
        train_teacher(
            dataclasses.replace(student, distill_from=(), distill_novel=0.5), progress=False
        )
    ablation = dataclasses.replace(SMALL, use_language=False, decoder_film=False)
    with pytest.raises(ConfigError, match="no-language"):
        train_teacher(
            dataclasses.replace(student, out=str(tmp_path / "d"), model=ablation), progress=False
        )
