"""Resumed runs store what uninterrupted ones do, and a corrupt newest checkpoint falls back."""

import shutil

import pytest
import torch

from s2g_bench.errors import CheckpointError
from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.train.checkpoint import latest_checkpoint, load_checkpoint, save_checkpoint

SMALL = TeacherConfig(widths=(4, 8, 8, 16))


def _teacher() -> Teacher:
    torch.manual_seed(0)
    teacher = Teacher(SMALL).eval()
    with torch.no_grad():  # non-trivial FiLM so the [CLS] matters
        for p in teacher.parameters():
            p.add_(0.01 * torch.randn_like(p))
    return teacher


def test_a_resumed_student_checkpoint_is_the_uninterrupted_ones_byte_for_byte(tmp_path):
    """Weights, optimizer state and the stored torch RNG state alike: the set-up's loaders
    (teacher tables, validation) no longer advance torch's global generator."""
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.student.train import StudentTrainConfig, train_student
    from s2g_bench.train.policy import export_teacher

    data = DataConfig(samples={"train": 8, "val": 2, "test": 2}, samples_per_shard=8)
    generate(tmp_path / "data", data, progress=False)
    export_teacher(_teacher(), tmp_path / "teacher", {"name": "teacher"})

    def cfg(out):
        return StudentTrainConfig(
            data=str(tmp_path / "data"),
            out=str(out),
            teacher=str(tmp_path / "teacher"),
            speech_samples=8,
            epochs=2,
            batch_size=4,
            threads=1,
            val_limit=2,
        )

    full = train_student(cfg(tmp_path / "a"), progress=False)
    (tmp_path / "b").mkdir()
    for name in ("ckpt-000.json", "ckpt-000.safetensors"):
        shutil.copy(tmp_path / "a" / name, tmp_path / "b" / name)
    resumed = train_student(cfg(tmp_path / "b"), progress=False)
    a, b = (p.with_suffix(".safetensors").read_bytes() for p in (full, resumed))
    assert a == b


def test_latest_checkpoint_falls_back_past_a_corrupt_newest(tmp_path):
    torch.manual_seed(0)
    model = Teacher(SMALL)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
    first = save_checkpoint(tmp_path, 0, model, opt, {"history": [0]})
    second = save_checkpoint(tmp_path, 1, model, opt, {"history": [0, 1]})
    assert latest_checkpoint(tmp_path) == second
    tensors = tmp_path / "ckpt-001.safetensors"
    tensors.write_bytes(tensors.read_bytes()[:-64])
    with pytest.warns(UserWarning, match="ckpt-001"):
        assert latest_checkpoint(tmp_path) == first
    assert load_checkpoint(first, Teacher(SMALL))["history"] == [0]
    second.write_text('{"epoch": 1, "tens')  # a torn record: the same fallback
    with pytest.warns(UserWarning, match="ckpt-001.json"):
        assert latest_checkpoint(tmp_path) == first
    (tmp_path / "ckpt-000.safetensors").unlink()
    with pytest.warns(UserWarning), pytest.raises(CheckpointError, match="no intact checkpoint"):
        latest_checkpoint(tmp_path)
    assert latest_checkpoint(tmp_path / "empty") is None
