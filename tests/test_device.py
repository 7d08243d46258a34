"""``--device auto|cpu|cuda`` (issue 52, part 2) on a machine with or without a GPU: names,
resolution, the commands' flags, and CPU runs unchanged by the device plumbing (the CUDA path
itself is in ``tests/test_cuda.py``)."""

import json

import pytest
import torch

from s2g_bench import device as dev
from s2g_bench.cli import main
from s2g_bench.errors import ConfigError

COMMANDS = ("train-teacher", "train-student", "eval-teacher", "eval-student", "diagnose")


def test_names_and_resolution(monkeypatch):
    for name in ("auto", "cpu", "cuda", "cuda:1"):
        assert dev.check_device_name(name) == name
    for bad in ("gpu", "cuda:x", "CPU", ""):
        with pytest.raises(ConfigError, match="auto, cpu, cuda"):
            dev.check_device_name(bad)
    assert dev.resolve_device("cpu") == torch.device("cpu")
    assert dev.resolve_device(torch.device("cpu")) == torch.device("cpu")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert dev.resolve_device("auto") == torch.device("cpu")
    with pytest.raises(ConfigError, match="no CUDA device"):
        dev.resolve_device("cuda")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert dev.resolve_device("auto") == torch.device("cuda")
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 1)
    with pytest.raises(ConfigError, match="1 CUDA device"):
        dev.resolve_device("cuda:3")


@pytest.mark.parametrize("command", [*COMMANDS, "evaluate"])
def test_every_command_takes_a_device(command, capsys):
    try:
        rc = main([command, "--device", "tpu"])
    except SystemExit as exc:  # the parser's own exit
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err
    assert "--device" in err and "'tpu'" in err


def test_the_default_device_is_the_cpu():
    import argparse

    from s2g_bench.bench.cli import add_subcommands as bench
    from s2g_bench.student.cli import add_subcommands as student
    from s2g_bench.train.cli import add_subcommands as train

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    for add in (train, student, bench):
        add(sub)
    for command in COMMANDS:
        assert parser.parse_args([command]).device == "cpu"
    assert parser.parse_args(["evaluate"]).device is None  # the suite's own (cpu)
    assert parser.parse_args(["evaluate", "--device", "auto"]).device == "auto"


def test_models_move_inputs_to_their_device():
    """On the CPU the device plumbing is the identity: the same tensors, the same floats."""
    from s2g_bench.models.teacher import Teacher, TeacherConfig

    torch.manual_seed(0)
    model = Teacher(TeacherConfig(widths=(4, 8, 8, 16))).eval()
    assert model.device == torch.device("cpu") and model.to("cpu") is model
    images = torch.randint(0, 256, (2, 3, 224, 224), dtype=torch.uint8)
    tokens, mask = torch.randn(2, 5, 384), torch.ones(2, 5, dtype=torch.bool)
    with torch.no_grad():
        a = model(images, tokens, mask)["maps"]
        b = model(images, tokens.to("cpu"), mask, image_index=torch.tensor([0, 1]))["maps"]
    torch.testing.assert_close(a, b, atol=0, rtol=0)


def test_cpu_training_is_unchanged_by_the_device_argument(tmp_path):
    from safetensors.torch import load_file

    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.models.teacher import TeacherConfig
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    data = tmp_path / "data"
    generate(data, DataConfig(samples={"train": 4, "val": 2, "test": 0}), progress=False)

    def run(out, **kw):
        cfg = TrainConfig(
            data=str(data),
            out=str(tmp_path / out),
            model=TeacherConfig(widths=(4, 8, 8, 16)),
            epochs=1,
            batch_size=4,
            threads=1,
            val_limit=2,
        )
        return train_teacher(cfg, progress=False, **kw)

    a, b = run("a"), run("b", device="cpu")
    ta, tb = (load_file(str(p.with_suffix(".safetensors"))) for p in (a, b))
    for key in ta:
        if key.startswith("model."):
            torch.testing.assert_close(ta[key], tb[key], atol=0, rtol=0)
    history = json.loads(b.read_text())["history"]
    assert "device" not in history[-1]  # a CPU run's record is as before
