"""The teacher: shapes, gradients, the token API, checkpoints and the shipped weights' outputs."""

import json
from pathlib import Path

import pytest
import torch

from s2g_bench.errors import CheckpointError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.paths import policies_dir
from s2g_bench.train.checkpoint import (
    KERNEL_ENV,
    latest_checkpoint,
    load_checkpoint,
    machine_record,
    save_checkpoint,
)
from s2g_bench.train.teacher import map_loss, mask_loss

GOLDEN = Path(__file__).parent / "golden" / "teacher_outputs.safetensors"


def _tiny_data(folder: Path, train: int, val: int = 2, test: int = 2) -> Path:
    """A generated dataset of a few samples, each split one shard."""
    from s2g_bench.data.generate import DataConfig, generate

    samples = {"train": train, "val": val, "test": test}
    generate(folder, DataConfig(samples=samples, samples_per_shard=max(train, 1)), progress=False)
    return folder


def _images(n: int = 2, seed: int = 0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.randint(0, 256, (n, 3, 224, 224), generator=g, dtype=torch.uint8)


def test_forward_backward_and_token_api():
    torch.manual_seed(0)
    model = Teacher(TeacherConfig())
    tokens, mask = model.text_tokens(["grasp the mug by its handle", "pick up the banana"])
    assert tokens.shape[0] == 2 and tokens.shape[2] == 384 and mask.dtype == torch.bool
    out = model(_images(1), tokens, mask, image_index=torch.tensor([0, 0]))
    assert out["maps"].shape == (2, 4, 80, 112) and out["cls"].shape == (2, 384)
    map_loss(out["maps"], torch.zeros_like(out["maps"])).backward()
    assert model.encoder.stages[0][0].weight.grad is not None
    assert model.fusion.image_proj.weight.grad is not None  # the [CLS] reaches the maps
    # Any 384-wide sequence with a mask can stand in for text (the speech student's tokens),
    # and a given [CLS] bypasses the fusion.
    other = torch.randn(2, 5, 384)
    out2 = model(_images(2), other, torch.ones(2, 5, dtype=torch.bool))
    out3 = model(_images(2), cls=out2["cls"])
    torch.testing.assert_close(out2["maps"], out3["maps"])


def test_mask_head_gates_the_quality_map():
    """With ``mask_head`` the quality map is ``quality * sigmoid(mask logit)``; the rest is not."""
    torch.manual_seed(0)
    model = Teacher(TeacherConfig(widths=(4, 8, 8, 16), mask_head=True)).eval()
    tokens, mask = model.text_tokens(["grasp the mug by its handle"])
    outs = []
    for bias in (30.0, -30.0):
        with torch.no_grad():
            model.head.out.bias[4] = bias
        outs.append(model(_images(1), tokens, mask))
    opened, closed = outs
    assert opened["mask"].shape == (1, 80, 112) and opened["maps"].shape == (1, 4, 80, 112)
    assert opened["maps"][:, 0].abs().max() > 1e-3 and closed["maps"][:, 0].abs().max() < 1e-9
    torch.testing.assert_close(opened["maps"][:, 1:], closed["maps"][:, 1:])
    # The mask loss: right logits beat inverted ones; quality positives count as the object.
    obj = torch.zeros(1, 80, 112, dtype=torch.bool)
    obj[:, 30:40, 50:60] = True
    maps = torch.zeros(1, 4, 80, 112)
    maps[:, 0, 35:45, 55:58] = 1.0  # overhangs the object's outline by 5 rows
    target = obj | (maps[:, 0] > 0)
    logits = torch.where(target, 8.0, -8.0)
    assert mask_loss(logits, obj, maps) < 0.01 < mask_loss(-logits, obj, maps)
    loss = mask_loss(opened["mask"], obj, maps)
    loss.backward()
    assert model.head.out.weight.grad[4].abs().sum() > 0
    # Models without the head are unchanged, and old cards load as such.
    assert "mask" not in Teacher(TeacherConfig(widths=(4, 8, 8, 16)))(_images(1), tokens, mask)
    assert TeacherConfig.from_json({"widths": [4, 8, 8, 16]}).mask_head is False


def test_depth_input_reads_the_relief_above_the_table():
    """RGB-D teachers read a fourth channel, each row's depth minus its median; the wrong
    number of channels, or uint8 RGB-D, is refused with a clear error."""
    from s2g_bench.errors import ConfigError
    from s2g_bench.models.teacher import DEPTH_SCALE, depth_relief

    rows = torch.linspace(0.5, 1.5, 224)[:, None].expand(224, 224).clone()  # a tilted table
    rows[100:110, 50:60] -= 0.04  # a box 4 cm tall
    relief = depth_relief(rows[None, None])[0, 0]
    assert relief[:100].abs().max() < 1e-6 and relief[120:].abs().max() < 1e-6
    torch.testing.assert_close(relief[100:110, 50:60], torch.full((10, 10), -0.04 / DEPTH_SCALE))
    model = Teacher(TeacherConfig(widths=(4, 8, 8, 16), depth=True)).eval()
    assert model.encoder.stages[0][0].weight.shape[1] == 4
    tokens, mask = model.text_tokens(["grasp the mug by its handle"])
    rgbd = torch.cat([_images(1).float() / 255.0, rows[None, None]], dim=1)
    assert model(rgbd, tokens, mask)["maps"].shape == (1, 4, 80, 112)
    with pytest.raises(ConfigError, match="reads"):
        model(_images(1), tokens, mask)
    with pytest.raises(ConfigError, match="must be float"):
        model((rgbd * 255).to(torch.uint8), tokens, mask)
    with pytest.raises(ConfigError, match=r"\(RGB\)"):
        Teacher(TeacherConfig(widths=(4, 8, 8, 16)))(rgbd, tokens, mask)
    assert TeacherConfig.from_json({"widths": [4, 8, 8, 16]}).depth is False
    # Neither the students nor the camera-noise model take depth (yet): both say so.
    from s2g_bench.sim.camera_noise import noisy_images
    from s2g_bench.student.model import Student

    with pytest.raises(ConfigError, match="RGB-D teacher"):
        Student(TeacherConfig(widths=(4, 8, 8, 16), depth=True))
    with pytest.raises(ConfigError, match="no noise model"):
        noisy_images(rgbd, "mild", [0])


def test_two_stream_teacher_averages_an_rgb_and_an_rgbd_path():
    """``two_stream``: one [CLS] over both bottlenecks, each path its own maps (the RGB one blind
    to depth), the teacher's maps their mean, and the loss the mean of the paths' losses."""
    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import teacher_loss

    assert TeacherConfig.from_json({"widths": [4, 8, 8, 16], "depth": True}).two_stream is False
    torch.manual_seed(0)
    cfg = TeacherConfig(widths=(4, 8, 8, 16), mask_head=True, depth=True, two_stream=True)
    model = Teacher(cfg)
    assert model.fusion.image_proj.in_features == 2 * 16  # both bottlenecks' channels
    assert model.rgb_path.encoder.stages[0][0].weight.shape[1] == 3
    tokens, mask = model.text_tokens(["grasp the mug by its handle", "pick up the banana"])
    depth = torch.linspace(0.5, 1.5, 224)[:, None].expand(1, 1, 224, 224).clone()
    rgbd = torch.cat([_images(1).float() / 255.0, depth], dim=1)
    out = model(rgbd, tokens, mask, image_index=torch.tensor([0, 0]))
    assert len(out["path_maps"]) == len(out["path_masks"]) == 2
    torch.testing.assert_close(out["maps"], (out["path_maps"][0] + out["path_maps"][1]) / 2)
    torch.testing.assert_close(out["mask"], (out["path_masks"][0] + out["path_masks"][1]) / 2)
    target = torch.zeros(2, 4, 80, 112)
    target[:, 0, 30:40, 50:60] = 1.0
    obj = target[:, 0] > 0
    loss = teacher_loss(out, target, obj, 0.5)
    per_path = [
        map_loss(m, target) + 0.5 * mask_loss(k, obj, target)
        for m, k in zip(out["path_maps"], out["path_masks"], strict=True)
    ]
    torch.testing.assert_close(loss, (per_path[0] + per_path[1]) / 2)
    loss.backward()
    for weight in (model.encoder.stages[0][0].weight, model.rgb_path.encoder.stages[0][0].weight):
        assert weight.grad is not None and weight.grad.abs().sum() > 0
    assert model.fusion.image_proj.weight.grad is not None  # zero at first: FiLMs start at 1
    # With the [CLS] fixed, new depth moves the RGB-D path's maps and not the RGB path's.
    model.eval()
    with torch.no_grad():
        cls = model(rgbd, tokens[:1], mask[:1])["cls"]
        bumped = rgbd.clone()
        bumped[:, 3, 100:140, 80:120] -= 0.05
        a, b = model(rgbd, cls=cls), model(bumped, cls=cls)
    torch.testing.assert_close(a["path_maps"][1], b["path_maps"][1])
    assert (a["path_maps"][0] - b["path_maps"][0]).abs().max() > 1e-4
    with pytest.raises(ConfigError, match="RGB-D teacher"):
        from s2g_bench.student.model import Student

        Student(cfg)


def test_fusion_per_path_gives_each_path_its_own_half_of_the_cls():
    """``fusion_per_path`` (here two RGB paths): two fusions, the [CLS] (B, 768) theirs side by
    side, each path's maps set by its own half alone, its loss reaching only its own weights."""
    from s2g_bench.errors import ConfigError
    from s2g_bench.models.fusion import Fusion

    with pytest.raises(ConfigError, match="needs two_stream"):
        TeacherConfig(fusion_per_path=True)
    assert TeacherConfig.from_json({"depth": True, "two_stream": True}).fusion_per_path is False
    torch.manual_seed(0)
    cfg = TeacherConfig(widths=(4, 8, 8, 16), mask_head=True, two_stream=True, fusion_per_path=True)
    model = Teacher(cfg)
    assert cfg.cls_dim == 768 and TeacherConfig().cls_dim == 384
    stems = [path.encoder.stages[0][0].weight for path in model.paths]
    assert stems[0].shape == stems[1].shape == (4, 3, 3, 3) and not torch.equal(*stems)
    assert isinstance(model.rgb_path.fusion, Fusion)
    assert model.fusion.image_proj.in_features == model.rgb_path.fusion.image_proj.in_features == 16
    for film in (model.film, model.rgb_path.film):  # FiLMs start at 0: make the [CLS] matter
        torch.nn.init.normal_(film.weight, std=0.1)
    tokens, mask = model.text_tokens(["grasp the mug by its handle"])
    rgb = _images(1)
    model.eval()
    with torch.no_grad():
        out = model(rgb, tokens, mask)
        assert out["cls"].shape == (1, 768)
        feats = model.encode_image(rgb)
        torch.testing.assert_close(out["cls"][:, :384], model.fusion(tokens, mask, feats[3]))
        torch.testing.assert_close(
            out["cls"][:, 384:], model.rgb_path.fusion(tokens, mask, feats[7])
        )
        other = out["cls"].clone()
        other[:, 384:] = torch.randn(1, 384)
        moved = model(rgb, cls=other)
    torch.testing.assert_close(moved["path_maps"][0], out["path_maps"][0])
    assert (moved["path_maps"][1] - out["path_maps"][1]).abs().max() > 1e-4
    model.train()
    out = model(rgb, tokens, mask)
    out["path_maps"][0].square().mean().backward()
    assert all(p.grad is None or not p.grad.any() for p in model.rgb_path.parameters())
    assert model.fusion.image_proj.weight.grad.abs().sum() > 0


def _small_teacher_with_added_weights(added: str | tuple[str, ...], **options) -> Teacher:
    """A small mask-head teacher with ``options``, built from seed 0: asserts that its weights
    are the plain teacher's from the same seed plus some whose names start with ``added``."""
    small = {"widths": (4, 8, 8, 16), "mask_head": True}
    torch.manual_seed(0)
    plain = Teacher(TeacherConfig(**small)).state_dict()
    torch.manual_seed(0)
    model = Teacher(TeacherConfig(**small, **options))
    state = model.state_dict()
    extra = {k for k in state if k.startswith(added)}
    assert extra and set(state) - extra == set(plain)
    assert all(torch.equal(plain[k], state[k]) for k in plain)
    return model


def test_fusion_ensemble_averages_independent_fusions_into_one_cls():
    """``fusion_ensemble`` K: K fusions from their own initial weights, the one [CLS] (B, 384)
    and the image-free query their means; every other weight starts as without them."""
    from s2g_bench.errors import ConfigError

    for bad in ({"fusion_ensemble": 0}, {"fusion_ensemble": 2, "two_stream": True}):
        with pytest.raises(ConfigError, match="fusion_ensemble"):
            TeacherConfig(**bad)
    assert TeacherConfig.from_json({"mask_head": True}).fusion_ensemble == 1
    model = _small_teacher_with_added_weights("more_fusions.", fusion_ensemble=3)
    a, b, c = model.fusions
    assert not torch.equal(a.image_proj.weight, b.image_proj.weight)
    tokens, mask = model.text_tokens(["grasp the mug by its handle", "grasp the pear"])
    rgb = _images(2)
    model.eval()
    with torch.no_grad():
        out = model(rgb, tokens, mask)
        bottleneck = model.encode_image(rgb)[3]
        each = [f(tokens, mask, bottleneck) for f in (a, b, c)]
        torch.testing.assert_close(out["cls"], torch.stack(each).mean(0))
        assert out["cls"].shape == (2, 384)
        query = model.text_query(tokens, mask)
        torch.testing.assert_close(
            query, torch.stack([f.query(tokens, mask) for f in (a, b, c)]).mean(0)
        )
    torch.nn.init.normal_(model.film.weight, std=0.1)  # FiLMs start at 0: make the [CLS] matter
    model.train()
    model(rgb, tokens, mask)["maps"].square().mean().backward()
    assert all(f.image_proj.weight.grad.abs().sum() > 0 for f in (a, b, c))


def test_deeper_fusion_adds_layers_after_every_other_weight():
    """``fusion_layers`` N: the fusion runs N layers, the added ones created last so every
    other weight starts as the one-layer teacher's; each added layer changes the [CLS] and
    trains."""
    from s2g_bench.errors import ConfigError

    with pytest.raises(ConfigError, match="fusion_layers"):
        TeacherConfig(fusion_layers=0)
    model = _small_teacher_with_added_weights(
        ("fusion.layers.1.", "fusion.layers.2."), fusion_layers=3
    )
    assert len(model.fusion.layers) == 3
    tokens, mask = model.text_tokens(["grasp the mug by its handle", "grasp the pear"])
    rgb = _images(2)
    model.eval()
    with torch.no_grad():
        cls = model(rgb, tokens, mask)["cls"]
        last = model.fusion.layers.pop(2)  # the same network without its last layer
        assert not torch.allclose(model(rgb, tokens, mask)["cls"], cls)
        model.fusion.layers.append(last)
    torch.nn.init.normal_(model.film.weight, std=0.1)  # FiLMs start at 0: make the [CLS] matter
    model.train()
    model(rgb, tokens, mask)["maps"].square().mean().backward()
    assert model.fusion.layers[2].cross_attn.in_proj_weight.grad.abs().sum() > 0


def test_mask_similarity_scores_text_free_pixels_against_the_cls():
    """``mask_similarity``: the mask logits are ``scale * cosine + bias`` between pixel
    embeddings the [CLS] never touches and the [CLS]'s projection; it needs a mask head."""
    from s2g_bench.errors import ConfigError

    with pytest.raises(ConfigError, match="mask_similarity"):
        TeacherConfig(mask_similarity=True)
    with pytest.raises(ConfigError, match="mask_similarity"):
        TeacherConfig(mask_head=True, mask_similarity=True, two_stream=True)
    assert TeacherConfig.from_json({"mask_head": True}).mask_similarity is False
    torch.manual_seed(0)
    cfg = TeacherConfig(widths=(4, 8, 8, 16), mask_head=True, mask_similarity=True)
    teacher = Teacher(cfg).eval()
    assert teacher.head.out.out_channels == 4  # the mask comes from the similarity instead
    images = torch.randint(0, 256, (1, 3, 224, 224), dtype=torch.uint8)
    cls = torch.randn(3, 384)
    with torch.no_grad():
        out = teacher(images.expand(3, -1, -1, -1), cls=cls)
        sim = teacher.similarity
        bound = float(sim.log_scale.exp() + sim.bias.abs())
        assert out["mask"].shape == (3, 80, 112) and out["mask"].abs().max() <= bound + 1e-5
        # The same text direction at another length gives the same mask: a cosine.
        sim.text.bias.zero_()
        a = teacher(images, cls=cls[:1])["mask"]
        b = teacher(images, cls=4.0 * cls[:1])["mask"]
        torch.testing.assert_close(a, b)
        assert not torch.allclose(out["mask"][0], out["mask"][1])  # and the text moves it


@pytest.mark.parametrize("similarity", [False, True], ids=["mask-head", "mask-similarity"])
def test_decode_at_half_predicts_at_the_maps_own_resolution(similarity):
    """``decode_at_half``: a third decoder stage takes the stem's skip, and its FiLM and the
    grasp head run at half the crop, the maps' own size; by default the head runs at a quarter
    and its maps are upsampled. Older cards read False."""
    assert TeacherConfig.from_json({"mask_head": True}).decode_at_half is False
    torch.manual_seed(0)
    images = _images(1)
    for half in (False, True):
        cfg = TeacherConfig(
            widths=(4, 8, 8, 16), mask_head=True, mask_similarity=similarity, decode_at_half=half
        )
        teacher = Teacher(cfg).eval()
        assert len(teacher.decoder.smooth) == len(teacher.decoder_film) == (3 if half else 2)
        assert teacher.head.body[0].in_channels == (4 if half else 8)
        seen = []
        teacher.head.register_forward_hook(lambda m, i, o, s=seen: s.append(tuple(o.shape[-2:])))
        out = teacher(images, cls=torch.randn(1, 384))
        assert seen == [(80, 112) if half else (40, 56)]
        assert out["maps"].shape == (1, 4, 80, 112) and out["mask"].shape == (1, 80, 112)
        if half:  # the text reaches the new stage through its FiLM
            out["maps"].square().mean().backward()
            assert teacher.decoder_film[-1].weight.grad.abs().sum() > 0


def test_sentence_query_starts_from_minilms_sentence_embedding():
    """``sentence_query``: the first token is the mean of the text's real tokens (padding
    excluded), the rest unchanged; older cards read False."""
    from s2g_bench.models.text_encoder import shared_text_encoder

    texts = ["grasp the mug by its handle", "pick up the banana"]
    raw, raw_mask = shared_text_encoder().tokens(texts)
    tokens, mask = Teacher(TeacherConfig(widths=(4, 8, 8, 16), sentence_query=True)).text_tokens(
        texts
    )
    assert torch.equal(mask, raw_mask) and torch.equal(tokens[:, 1:], raw[:, 1:])
    for i, text in enumerate(texts):
        alone = shared_text_encoder().tokens([text])[0][0]  # no padding
        torch.testing.assert_close(tokens[i, 0], alone.mean(0))
    assert not torch.allclose(tokens[:, 0], raw[:, 0])
    assert TeacherConfig.from_json({"widths": [4, 8, 8, 16]}).sentence_query is False


def test_checkpoint_round_trip_resume_and_corruption(tmp_path):
    torch.manual_seed(0)
    model = Teacher(TeacherConfig(widths=(4, 8, 8, 16)))
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
    tokens, mask = torch.randn(1, 3, 384), torch.ones(1, 3, dtype=torch.bool)
    map_loss(model(_images(1), tokens, mask)["maps"], torch.zeros(1, 4, 80, 112)).backward()
    opt.step()
    path = save_checkpoint(tmp_path, 0, model, opt, {"history": [1]})
    assert latest_checkpoint(tmp_path) == path
    model2 = Teacher(TeacherConfig(widths=(4, 8, 8, 16)))
    opt2 = torch.optim.AdamW(model2.parameters(), lr=1e-3)
    record = load_checkpoint(path, model2, opt2)
    assert record["epoch"] == 0 and record["history"] == [1]
    for a, b in zip(model.state_dict().values(), model2.state_dict().values(), strict=True):
        torch.testing.assert_close(a, b)
    s1, s2 = opt.state_dict()["state"][0], opt2.state_dict()["state"][0]
    torch.testing.assert_close(s1["exp_avg"], s2["exp_avg"])
    assert float(s1["step"]) == float(s2["step"])
    # A checkpoint whose tensors were altered or cut short fails loudly.
    st = tmp_path / "ckpt-000.safetensors"
    st.write_bytes(st.read_bytes()[:-100])
    with pytest.raises(CheckpointError):
        load_checkpoint(path, model2)
    with pytest.raises(CheckpointError):
        load_checkpoint(tmp_path / "missing.json", model2)


@pytest.mark.parametrize("name", ["teacher", "teacher-nolang"])
def test_shipped_teacher_golden_outputs(name):
    """The shipped weights give the stored maps on a fixed input.

    Regenerate after retraining with ``python tests/golden/make_teacher_golden.py``.
    """
    from safetensors.torch import load_file

    from s2g_bench.train.policy import load_teacher

    if not (policies_dir() / name / "model.safetensors").exists():
        pytest.skip(f"policies/{name} is not shipped")
    torch.set_num_threads(2)
    model = load_teacher(name)
    golden = load_file(str(GOLDEN))
    texts = ["grasp the mug by its handle", "pick up the banana"]
    tokens, mask = model.text_tokens(texts)
    with torch.no_grad():
        out = model(_images(1, seed=123), tokens, mask, image_index=torch.tensor([0, 0]))
    torch.testing.assert_close(out["maps"], golden[f"{name}.maps"], atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(out["cls"], golden[f"{name}.cls"], atol=1e-4, rtol=1e-4)


@pytest.mark.parametrize("mask_head,two_stream", [(False, False), (True, True)])
def test_training_resumes_where_it_stopped(tmp_path, mask_head, two_stream):
    """A run killed after its first epoch, rerun, ends with the uninterrupted run's weights
    (RGB, and the two-stream RGB + RGB-D teacher with the mask head, on completed labels)."""
    import shutil

    from safetensors.torch import load_file

    from s2g_bench.train.teacher import TrainConfig, train_teacher

    data = _tiny_data(tmp_path / "data", train=6)
    small = TeacherConfig(
        widths=(4, 8, 8, 16), mask_head=mask_head, depth=two_stream, two_stream=two_stream
    )

    def cfg(out):
        return TrainConfig(
            data=str(data),
            out=str(out),
            model=small,
            epochs=2,
            batch_size=4,
            threads=1,
            val_limit=2,
            hflip=True,  # their draws, too, must repeat on resume
            vflip=True,
            affine_degrees=15.0,
            affine_zoom=1.15,
            group_commands=0.5,
            unnamed_categories=12,
            text_noise=0.5,
            completed_labels=two_stream,
            text_weight_decay=0.2 if two_stream else None,  # two optimizer groups resume too
        )

    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.train.unnamed_categories import unnamed_categories, unnamed_instructions

    samples = GraspDataset(data, "train").samples
    assert any(unnamed_instructions(samples, unnamed_categories(12, 0), 0))  # some renamed
    full = train_teacher(cfg(tmp_path / "a"), progress=False)
    (tmp_path / "b").mkdir()
    for name in ("ckpt-000.json", "ckpt-000.safetensors"):
        shutil.copy(tmp_path / "a" / name, tmp_path / "b" / name)
    resumed = train_teacher(cfg(tmp_path / "b"), progress=False)
    assert resumed.name == full.name == "ckpt-001.json"
    a = load_file(str(tmp_path / "a" / "ckpt-001.safetensors"))
    b = load_file(str(tmp_path / "b" / "ckpt-001.safetensors"))
    for key in a:
        if key.startswith("model."):
            torch.testing.assert_close(a[key], b[key])
    # Each epoch records the machine it ran on (float kernels differ between CPU types).
    machine = json.loads(full.read_text())["history"][-1]["machine"]
    assert machine["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert machine["torch"] == torch.__version__ and machine["threads"] == 1
    assert machine["cpu_id"].count("/") == 2  # family/model/stepping
    # A checkpoint's JSON loads as a teacher (to score runs that were not exported).
    from s2g_bench.train.policy import load_teacher

    loaded = load_teacher(full)
    assert loaded.cfg == small and not loaded.training
    for key, value in loaded.state_dict().items():
        torch.testing.assert_close(value, a[f"model.{key}"])
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(CheckpointError, match="not a teacher checkpoint"):
        load_teacher(tmp_path / "bad.json")
    # Another architecture in the same folder is refused by its config, before any weights load.
    import dataclasses

    from s2g_bench.errors import ConfigError

    flipped = dataclasses.replace(small, mask_head=not mask_head)
    other = dataclasses.replace(cfg(tmp_path / "b"), model=flipped)
    with pytest.raises(ConfigError, match="another config"):
        train_teacher(other, progress=False)
    # So are the other labels.
    relabelled = dataclasses.replace(cfg(tmp_path / "b"), completed_labels=not two_stream)
    with pytest.raises(ConfigError, match="another config"):
        train_teacher(relabelled, progress=False)


@pytest.mark.parametrize("fusion_per_path", [False, True])
def test_text_weight_decay_acts_on_the_text_side_alone(fusion_per_path):
    """--text-weight-decay puts every fusion's and FiLM's weight matrices, and nothing else, in
    a group of their own: with no gradient, one AdamW step shrinks them by lr * decay."""
    import dataclasses

    from s2g_bench.train.teacher import TrainConfig, _optimizer, text_side_weights

    torch.manual_seed(0)
    paths = {"two_stream": True, "fusion_per_path": True} if fusion_per_path else {}
    model = Teacher(TeacherConfig(widths=(4, 8, 8, 16), **paths))
    text = text_side_weights(model)
    names = {id(p): n for n, p in model.named_parameters()}
    chosen = sorted(names[id(p)] for p in text)
    assert len(set(map(id, text))) == len(text)
    fusions = ("fusion.", "rgb_path.fusion.") if fusion_per_path else ("fusion.",)
    expected = sorted(
        n
        for n, p in model.named_parameters()
        if p.ndim == 2 and (n.startswith(fusions) or "film" in n)
    )
    assert chosen == expected
    assert any("self_attn.in_proj_weight" in n for n in chosen)
    assert any(n.startswith("decoder_film.") for n in chosen)
    assert not any("image_pos" in n or n.endswith("bias") or ".n1." in n for n in chosen)
    cfg = TrainConfig(data="-", out="-", lr=0.01, text_weight_decay=0.5)
    assert (
        len(_optimizer(model, dataclasses.replace(cfg, text_weight_decay=None)).param_groups) == 1
    )
    optimizer = _optimizer(model, cfg)
    assert [g["weight_decay"] for g in optimizer.param_groups] == [1e-4, 0.5]
    before = {n: p.detach().clone() for n, p in model.named_parameters()}
    for p in model.parameters():
        p.grad = torch.zeros_like(p)
    optimizer.step()
    for n, p in model.named_parameters():
        factor = 1 - 0.01 * (0.5 if n in expected else 1e-4)
        torch.testing.assert_close(p.detach(), before[n] * factor)
    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import train_teacher

    for bad in (-0.1, float("nan")):
        with pytest.raises(ConfigError, match="text_weight_decay"):
            train_teacher(dataclasses.replace(cfg, text_weight_decay=bad), progress=False)


def test_text_noise_is_shaped_like_the_token_features():
    """``token_noise_factor``'s noise has the features' covariance; a bad level is refused."""
    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import TrainConfig, token_noise_factor, train_teacher

    g = torch.Generator().manual_seed(0)
    features = torch.randn(4000, 6, generator=g) * torch.tensor([3.0, 1.0, 0.5, 0.1, 0.0, 2.0])
    features[:, 1] += 0.8 * features[:, 0]  # correlated, so a diagonal would be wrong
    factor = token_noise_factor(features)
    cov = torch.cov(features.T)
    torch.testing.assert_close(factor @ factor.T, cov, atol=1e-4, rtol=1e-4)
    draws = torch.randn(200_000, 6, generator=g) @ factor.T
    torch.testing.assert_close(torch.cov(draws.T), cov, atol=0.05, rtol=0.05)
    for bad in (-0.1, float("nan")):
        with pytest.raises(ConfigError, match="text_noise"):
            train_teacher(TrainConfig(data="unused", out="unused", text_noise=bad), progress=False)


@pytest.mark.parametrize(
    "field, bad", [("affine_degrees", -5.0), ("affine_degrees", float("nan")), ("affine_zoom", 0.9)]
)
def test_affine_bounds_are_checked(field, bad):
    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    with pytest.raises(ConfigError, match=field):
        train_teacher(TrainConfig(data="unused", out="unused", **{field: bad}), progress=False)


def test_camera_noise_evaluation_is_seeded(tmp_path):
    """Noisy-image scoring is repeatable and differs from the clean images' maps."""
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.train.evaluate import predict_split

    data = tmp_path / "data"
    generate(data, DataConfig(samples={"train": 0, "val": 0, "test": 3}), progress=False)
    torch.manual_seed(0)
    model = Teacher(TeacherConfig(widths=(4, 8, 8, 16)))
    ds = GraspDataset(data, "test", model.cfg.crop, model.cfg.map_scale)
    clean = predict_split(model, ds)
    severe = predict_split(model, ds, camera_noise="severe")
    assert (predict_split(model, ds, camera_noise="severe") == severe).all()
    assert not (clean == severe).all()


def test_machine_record_names_kernel_pins(monkeypatch):
    for name in KERNEL_ENV:
        monkeypatch.delenv(name, raising=False)
    assert machine_record()["kernel_env"] == {}
    monkeypatch.setenv("ONEDNN_MAX_CPU_ISA", "AVX2")
    assert machine_record()["kernel_env"] == {"ONEDNN_MAX_CPU_ISA": "AVX2"}


def _small_plain_run(tmp_path: Path, epochs: int, batch_size: int):
    """A plain mirrored run of a tiny masked teacher on 8 tiny train samples, out ``plain``."""
    from s2g_bench.train.teacher import TrainConfig

    return TrainConfig(
        data=str(_tiny_data(tmp_path / "data", train=8, test=0)),
        out=str(tmp_path / "plain"),
        model=TeacherConfig(widths=(4, 8, 8, 16), mask_head=True),
        epochs=epochs,
        batch_size=batch_size,
        threads=1,
        val_limit=2,
        hflip=True,
    )


def _assert_same_weights(got: dict[str, torch.Tensor], want: dict[str, torch.Tensor]) -> None:
    assert got.keys() == want.keys()
    for key in want:
        torch.testing.assert_close(got[key], want[key], rtol=0, atol=0)


def _model_weights(json_path: Path) -> dict[str, torch.Tensor]:
    """A checkpoint's model tensors."""
    from safetensors.torch import load_file

    tensors = load_file(str(json_path.with_suffix(".safetensors")))
    return {k: v for k, v in tensors.items() if k.startswith("model.")}


def test_reseeded_branch_shares_the_trunk_then_draws_its_own_batches(tmp_path):
    """A run reseeded from epoch 1 is the plain run through epoch 0, then another; a branch
    from the plain run's epoch-0 checkpoint equals it from scratch, weight for weight."""
    import dataclasses

    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import train_teacher

    plain = _small_plain_run(tmp_path, epochs=2, batch_size=2)
    reseeded = dataclasses.replace(plain, out=str(tmp_path / "reseeded"), reseed_from=1, reseed=7)
    assert [reseeded.epoch_seed(e) for e in (0, 1)] == [0, 7]
    plain_last = train_teacher(plain, progress=False)
    full = train_teacher(reseeded, progress=False)
    trunk = tmp_path / "plain" / "ckpt-000.json"
    _assert_same_weights(
        _model_weights(tmp_path / "reseeded" / "ckpt-000.json"), _model_weights(trunk)
    )
    branch = dataclasses.replace(reseeded, out=str(tmp_path / "branch"))
    branched = train_teacher(branch, progress=False, branch_from=trunk)
    assert json.loads(branched.read_text())["branched_from"]["epoch"] == 0
    want = _model_weights(full)
    _assert_same_weights(_model_weights(branched), want)
    assert any(not torch.equal(want[k], v) for k, v in _model_weights(plain_last).items())
    with pytest.raises(ConfigError, match="after reseeding starts"):
        late = dataclasses.replace(reseeded, out=str(tmp_path / "late"))
        train_teacher(late, progress=False, branch_from=tmp_path / "reseeded" / "ckpt-001.json")
    with pytest.raises(ConfigError, match="reseed_from"):
        train_teacher(dataclasses.replace(reseeded, reseed_from=2), progress=False)


def test_weight_average_is_the_mean_and_survives_a_checkpoint():
    from s2g_bench.train.swa import WeightAverage, average_weights

    torch.manual_seed(0)
    models = [Teacher(TeacherConfig(widths=(4, 8, 8, 16))) for _ in range(3)]
    average = WeightAverage()
    average.add(models[0])
    restored = WeightAverage()
    restored.load_state_dict(average.state_dict())  # as a resumed run would
    for model in models[1:]:
        restored.add(model)
    want = average_weights([m.state_dict() for m in models])
    got = restored.weights(models[0])
    assert restored.count == 3 and got.keys() == want.keys()
    for key, value in want.items():
        torch.testing.assert_close(got[key], value)


def test_swa_run_branches_and_resumes_step_for_step(tmp_path):
    """An SWA run holds its learning rate, ends with the average, resumes mid-average to the
    same weights, and equals a run branched from a plain run's checkpoint before SWA began."""
    import dataclasses
    import shutil

    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import train_teacher

    plain = _small_plain_run(tmp_path, epochs=3, batch_size=4)
    swa = dataclasses.replace(plain, out=str(tmp_path / "swa"), swa_start=1, swa_every=1)

    full = train_teacher(swa, progress=False)
    record = json.loads(full.read_text())
    groups = [json.loads((tmp_path / "swa" / f"ckpt-00{e}.json").read_text()) for e in (1, 2)]
    lrs = [g["optimizer_param_groups"][0]["lr"] for g in groups]
    assert lrs[0] == lrs[1] > 0  # held from epoch 1 on (a plain run decays it towards 0)
    last = record["history"][-1]
    assert last["swa_snapshots"] >= 2 and "val_last_iterate" in last and "val" in last
    plain_last = train_teacher(plain, progress=False)
    plain_lr = json.loads(plain_last.read_text())["optimizer_param_groups"][0]["lr"]
    assert plain_lr < lrs[0]
    # Resumed in the middle of the average.
    (tmp_path / "resumed").mkdir()
    for name in ("ckpt-000", "ckpt-001"):
        for ext in (".json", ".safetensors"):
            shutil.copy(tmp_path / "swa" / f"{name}{ext}", tmp_path / "resumed" / f"{name}{ext}")
    resumed = train_teacher(dataclasses.replace(swa, out=str(tmp_path / "resumed")), progress=False)
    # Branched from the plain run's first epoch.
    point = tmp_path / "plain" / "ckpt-000.json"
    branch = dataclasses.replace(swa, out=str(tmp_path / "branch"))
    branched = train_teacher(branch, progress=False, branch_from=point)
    assert json.loads(branched.read_text())["branched_from"]["epoch"] == 0
    want = _model_weights(full)
    for other in (resumed, branched):
        _assert_same_weights(_model_weights(other), want)
    assert any(not torch.equal(want[k], v) for k, v in _model_weights(plain_last).items())
    # A branch point inside SWA, or another run's config, is refused.
    with pytest.raises(ConfigError, match="after SWA starts"):
        late = dataclasses.replace(swa, out=str(tmp_path / "late"))
        train_teacher(late, progress=False, branch_from=tmp_path / "swa" / "ckpt-001.json")
    with pytest.raises(ConfigError, match="another config"):
        other = dataclasses.replace(swa, out=str(tmp_path / "other"), lr=1e-3)
        train_teacher(other, progress=False, branch_from=point)
    with pytest.raises(ConfigError, match="swa_start"):
        train_teacher(dataclasses.replace(swa, swa_start=3), progress=False)


def test_run_starts_from_a_trained_no_language_network(tmp_path):
    """``init_from`` starts a language run from the ablation's weights (its missing decoder
    FiLMs at the identity), records their hash, keeps it on resume and refuses another net."""
    import dataclasses

    from s2g_bench.errors import ConfigError
    from s2g_bench.train.teacher import init_from_trained, train_teacher

    plain = _small_plain_run(tmp_path, epochs=1, batch_size=4)
    ablation_model = dataclasses.replace(plain.model, use_language=False, decoder_film=False)
    ablation = dataclasses.replace(plain, out=str(tmp_path / "nolang"), model=ablation_model)
    point = train_teacher(ablation, progress=False)
    want = _model_weights(point)

    torch.manual_seed(1)
    model = Teacher(plain.model)
    loaded = init_from_trained(model, point)
    own = model.state_dict()
    assert loaded["kept"] and all(k.startswith("decoder_film.") for k in loaded["kept"])
    assert all(not own[k].any() for k in loaded["kept"])  # the identity FiLM
    _assert_same_weights({f"model.{k}": v for k, v in own.items() if k not in loaded["kept"]}, want)

    run = dataclasses.replace(plain, out=str(tmp_path / "words"), epochs=2, init_from=str(point))
    full = train_teacher(run, progress=False)
    assert json.loads(full.read_text())["initialised_from"]["sha256"] == loaded["sha256"]
    (tmp_path / "resumed").mkdir()
    for ext in (".json", ".safetensors"):
        name = f"ckpt-000{ext}"
        (tmp_path / "resumed" / name).write_bytes((tmp_path / "words" / name).read_bytes())
    resumed = train_teacher(dataclasses.replace(run, out=str(tmp_path / "resumed")), progress=False)
    assert json.loads(resumed.read_text())["initialised_from"] == loaded
    _assert_same_weights(_model_weights(resumed), _model_weights(full))
    wide = dataclasses.replace(plain.model, widths=(8, 8, 8, 16))
    with pytest.raises(ConfigError, match="another architecture"):
        init_from_trained(Teacher(wide), point)
    with pytest.raises(ConfigError, match="lacks"):  # the language run's decoder FiLMs
        init_from_trained(Teacher(ablation_model), full)


def test_train_and_eval_commands_run_from_the_ablation(tmp_path, capsys):
    """``train-teacher --init-from`` on a ``--no-language`` run's checkpoint, then
    ``eval-teacher`` of the result: the commands' own argument handling, end to end."""
    from s2g_bench.cli import main

    data = str(_tiny_data(tmp_path / "data", train=4, test=0))
    common = ["train-teacher", "--data", data, "--epochs", "1", "--threads", "1", "--quiet"]
    assert main([*common, "--out", str(tmp_path / "nolang"), "--no-language", "--mask-head"]) == 0
    point = tmp_path / "nolang" / "ckpt-000.json"
    run = tmp_path / "words"
    assert main([*common, "--out", str(run), "--mask-head", "--init-from", str(point)]) == 0
    record = json.loads((run / "ckpt-000.json").read_text())
    assert record["train_config"]["init_from"] == str(point)
    assert record["initialised_from"]["kept"]
    capsys.readouterr()
    policy = str(run / "ckpt-000.json")
    assert (
        main(["eval-teacher", "--policy", policy, "--data", data, "--split", "val", "--quiet"]) == 0
    )
    scores = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert scores["n_seen"] == 2 and 0 <= scores["S"] <= 1


def test_widths_flag_builds_and_evaluates_a_wider_network(tmp_path, capsys):
    """``train-teacher --widths`` sets the U-net's stage widths; the checkpoint records them and
    ``eval-teacher`` rebuilds the same network from it."""
    from s2g_bench.cli import main

    data = str(_tiny_data(tmp_path / "data", train=4, test=0))
    run = tmp_path / "wide"
    args = ["train-teacher", "--data", data, "--out", str(run), "--epochs", "1", "--threads", "1"]
    assert main([*args, "--quiet", "--mask-head", "--widths", "8", "16", "24", "48"]) == 0
    point = run / "ckpt-000.json"
    assert json.loads(point.read_text())["train_config"]["model"]["widths"] == [8, 16, 24, 48]
    capsys.readouterr()
    evaluate = ["eval-teacher", "--policy", str(point), "--data", data, "--split", "val"]
    assert main([*evaluate, "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["n_seen"] == 2
    with pytest.raises(SystemExit):  # four stages, no fewer
        main([*args, "--out", str(tmp_path / "bad"), "--widths", "8", "16", "24"])
