"""The teacher: shapes, gradients, the token API, checkpoints, training and its commands."""

import json
from pathlib import Path

import pytest
import torch

from s2g_bench.errors import CheckpointError, ConfigError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.train.checkpoint import (
    KERNEL_ENV,
    latest_checkpoint,
    load_checkpoint,
    machine_record,
    save_checkpoint,
)
from s2g_bench.train.teacher import TrainConfig, map_loss, mask_loss, train_teacher

SMALL = TeacherConfig(widths=(4, 8, 8, 16))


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
    # Models without the head have no mask output.
    plain = Teacher(TeacherConfig(widths=(4, 8, 8, 16), mask_head=False))
    assert "mask" not in plain(_images(1), tokens, mask)


def test_checkpoint_round_trip_resume_and_corruption(tmp_path):
    torch.manual_seed(0)
    model = Teacher(SMALL)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
    tokens, mask = torch.randn(1, 3, 384), torch.ones(1, 3, dtype=torch.bool)
    map_loss(model(_images(1), tokens, mask)["maps"], torch.zeros(1, 4, 80, 112)).backward()
    opt.step()
    path = save_checkpoint(tmp_path, 0, model, opt, {"history": [1]})
    assert latest_checkpoint(tmp_path) == path
    model2 = Teacher(SMALL)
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


def test_camera_noise_evaluation_is_seeded(tmp_path):
    """Noisy-image scoring is repeatable and differs from the clean images' maps."""
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.train.evaluate import predict_split

    data = tmp_path / "data"
    generate(data, DataConfig(samples={"train": 0, "val": 0, "test": 3}), progress=False)
    torch.manual_seed(0)
    model = Teacher(SMALL)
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


def _run(data: Path, out: Path, **fields) -> TrainConfig:
    """A 2-epoch mirrored run of a tiny masked teacher."""
    defaults = dict(model=SMALL, epochs=2, batch_size=4, threads=1, val_limit=2, hflip=True)
    return TrainConfig(data=str(data), out=str(out), **{**defaults, **fields})


def test_training_resumes_where_it_stopped(tmp_path):
    """A run killed after its first epoch, rerun, ends with the uninterrupted run's weights
    (the mirror draws repeat too); another config in the same folder is refused."""
    import dataclasses
    import shutil

    from safetensors.torch import load_file

    from s2g_bench.train.policy import load_teacher

    data = _tiny_data(tmp_path / "data", train=6)
    full = train_teacher(_run(data, tmp_path / "a"), progress=False)
    (tmp_path / "b").mkdir()
    for name in ("ckpt-000.json", "ckpt-000.safetensors"):
        shutil.copy(tmp_path / "a" / name, tmp_path / "b" / name)
    resumed = train_teacher(_run(data, tmp_path / "b"), progress=False)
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
    loaded = load_teacher(full)
    assert loaded.cfg == SMALL and not loaded.training
    for key, value in loaded.state_dict().items():
        torch.testing.assert_close(value, a[f"model.{key}"])
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(CheckpointError, match="not a teacher checkpoint"):
        load_teacher(tmp_path / "bad.json")
    # Another architecture in the same folder is refused by its config, before any weights load.
    flipped = dataclasses.replace(SMALL, mask_head=False)
    with pytest.raises(ConfigError, match="another config"):
        train_teacher(_run(data, tmp_path / "b", model=flipped), progress=False)


@pytest.mark.parametrize(
    "field,bad",
    [("epochs", 0), ("batch_size", -1), ("lr", float("nan")), ("lr", 0.0), ("threads", 1.5)],
)
def test_training_config_refuses_bad_values(field, bad):
    with pytest.raises(ConfigError, match=field):
        TrainConfig(data="unused", out="unused", **{field: bad})


def test_configs_refuse_fields_of_experiments_that_left_the_code():
    """A card of an experiment that is no longer in the code is named, not half-loaded."""
    with pytest.raises(ConfigError, match="two_stream"):
        TeacherConfig.from_json({"widths": [4, 8, 8, 16], "two_stream": True})
    with pytest.raises(ConfigError, match="vflip"):
        TrainConfig.from_json({"data": "d", "out": "o", "vflip": True})
    cfg = TrainConfig(data="d", out="o", model=SMALL)
    assert TrainConfig.from_json(json.loads(json.dumps(cfg.to_json()))) == cfg


def test_train_and_eval_commands_from_a_recipe_with_overrides(tmp_path, capsys):
    """``train-teacher --recipe teacher-nolang`` with flag and ``--set`` overrides, then
    ``eval-teacher`` of its checkpoint: the commands' own argument handling, end to end."""
    from s2g_bench.cli import main

    data = str(_tiny_data(tmp_path / "data", train=4, test=0))
    run = tmp_path / "nolang"
    args = ["train-teacher", "--recipe", "teacher-nolang", "--data", data, "--out", str(run)]
    tiny = ["--epochs", "1", "--threads", "1", "--set", "model.widths=[8, 16, 24, 48]"]
    assert main([*args, *tiny, "--set", "val_limit=2", "--quiet"]) == 0
    point = run / "ckpt-000.json"
    stored = json.loads(point.read_text())["train_config"]
    assert stored["model"]["widths"] == [8, 16, 24, 48] and stored["epochs"] == 1
    assert stored["model"]["use_language"] is False and stored["hflip"] is True
    capsys.readouterr()
    evaluate = ["eval-teacher", "--policy", str(point), "--data", data, "--split", "val"]
    assert main([*evaluate, "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["n_seen"] == 2
    # Bad overrides are one line naming the field, exit 2, no traceback.
    for bad in (["--set", "model.widths=[8, 16]"], ["--set", "vflip=true"], ["--set", "x"]):
        assert main([*args, "--out", str(tmp_path / "bad"), *bad]) == 2
        assert "error:" in capsys.readouterr().err
    assert main([*args, "--recipe", "speech2grasp"]) == 2  # a student's recipe
    assert "kind is 'student'" in capsys.readouterr().err
