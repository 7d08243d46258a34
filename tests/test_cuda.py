"""The CUDA path (issue 52, part 2): networks, policies, detection, evaluation and training on a
GPU against the same on the CPU. Skipped on a machine where torch sees no CUDA device.

TF32 is turned off for the float comparisons (cuDNN uses it for convolutions by default, which
moves maps by ~1e-3); the policies' rectangles are compared with it left as it is.
"""

import json

import numpy as np
import pytest
import torch

from s2g_bench.models.teacher import Teacher, TeacherConfig
from s2g_bench.paths import policies_dir
from s2g_bench.student.model import Student, StudentConfig

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here")
SMALL = TeacherConfig(widths=(4, 8, 8, 16))
CUDA = torch.device("cuda")


@pytest.fixture
def exact_floats():
    """cuDNN and cuBLAS in full float32 (no TF32) for the test."""
    saved = torch.backends.cudnn.allow_tf32, torch.backends.cuda.matmul.allow_tf32
    torch.backends.cudnn.allow_tf32 = torch.backends.cuda.matmul.allow_tf32 = False
    yield
    torch.backends.cudnn.allow_tf32, torch.backends.cuda.matmul.allow_tf32 = saved


def _teacher() -> Teacher:
    torch.manual_seed(0)
    teacher = Teacher(SMALL).eval()
    with torch.no_grad():  # non-trivial FiLM so the [CLS] matters
        for p in teacher.parameters():
            p.add_(0.01 * torch.randn_like(p))
    return teacher


def _images(n: int = 3) -> torch.Tensor:
    g = torch.Generator().manual_seed(1)
    return torch.randint(0, 256, (n, 3, 224, 224), generator=g, dtype=torch.uint8)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """A 12-sample test split with its spoken commands."""
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.data.generate import DataConfig, generate
    from s2g_bench.speech.speak import speak_command

    root = tmp_path_factory.mktemp("cuda") / "data"
    generate(root, DataConfig(samples={"train": 4, "val": 2, "test": 12}), progress=False)
    ds = GraspDataset(root, "test")
    clips = [
        speak_command(s["instruction"], "joe", "clean", seed=i)[0] for i, s in enumerate(ds.samples)
    ]
    return ds, clips


def test_teacher_and_student_forward_match_the_cpu(exact_floats):
    teacher = _teacher()
    images = _images()
    tokens, mask = torch.randn(3, 6, 384), torch.ones(3, 6, dtype=torch.bool)
    mask[1, 4:] = False
    with torch.no_grad():
        cpu = teacher(images, tokens, mask)
        gpu = teacher.to(CUDA)(images, tokens, mask)  # inputs left on the CPU: moved inside
        assert gpu["maps"].device.type == "cuda"
        for key in ("maps", "cls", "mask"):
            torch.testing.assert_close(gpu[key].cpu(), cpu[key], atol=1e-4, rtol=1e-4)
        student = Student.from_teacher(_teacher(), StudentConfig())
        speech = torch.randn(3, 9, 384)
        cpu = student.forward_speech(images, speech)
        gpu = student.to(CUDA).forward_speech(images, speech, image_index=torch.tensor([0, 1, 2]))
        for key in ("maps", "cls"):
            torch.testing.assert_close(gpu[key].cpu(), cpu[key], atol=1e-4, rtol=1e-4)


def test_fusion_memory_path_matches_on_cuda(exact_floats):
    teacher = _teacher().to(CUDA)
    images = _images()
    tokens, mask = (
        torch.randn(3, 6, 384, device=CUDA),
        torch.ones(3, 6, dtype=torch.bool, device=CUDA),
    )
    with torch.no_grad():
        feats = teacher.encode_image(images)
        a = teacher.encode_cls(feats, tokens, mask)
        b = teacher.cls_from_memory(tokens, mask, teacher.image_memory(feats))
    torch.testing.assert_close(a, b, atol=1e-5, rtol=1e-5)


def test_whisper_tokens_on_cuda_match_the_cpu(data, exact_floats):
    from s2g_bench.student.model import speech_tokens

    _, clips = data
    cpu = speech_tokens(clips[:3])
    gpu = speech_tokens(clips[:3], device="cuda")
    assert gpu.device.type == "cuda"
    torch.testing.assert_close(gpu.cpu(), cpu, atol=1e-3, rtol=1e-3)


def _policy_names() -> list[str]:
    names = ["text-oracle"]
    return names + [
        n
        for n in ("speech2grasp", "speech2grasp-nodwt")
        if (policies_dir() / n / "model.safetensors").exists()
    ]


def test_policies_on_cuda_give_the_cpu_rectangles(data):
    """act and act_batch on the GPU against act on the CPU: maps within 2e-3, and rectangles
    within 0.05 px (angle 1e-3 rad) on at least 90% of the items (a near tie between two peaks
    may go either way)."""
    from s2g_bench.policies import PolicyInput, load_policy

    ds, clips = data
    inputs = [
        PolicyInput(ds.rgb[s["scene"]], s["instruction"], clips[i], seed=i)
        for i, s in enumerate(ds.samples)
    ]
    for name in _policy_names():
        policy = load_policy(name)
        seen = [inp.visible_to(policy.modality) for inp in inputs]
        cpu = [policy.act(inp) for inp in seen]
        policy.to(CUDA)
        try:
            single = [policy.act(inp) for inp in seen]
            batched = policy.act_batch(seen)
        finally:
            policy.to("cpu")
        for outs in (single, batched):
            maps = np.stack([o.maps for o in outs])
            np.testing.assert_allclose(
                maps, np.stack([o.maps for o in cpu]), atol=2e-3, err_msg=name
            )
            diff = np.abs(np.stack([o.rect for o in outs]) - np.stack([o.rect for o in cpu]))
            close = (diff[:, [0, 1, 3, 4]].max(1) < 0.05) & (diff[:, 2] < 1e-3)
            assert close.mean() >= 0.9, (name, diff)


def test_detection_and_evaluation_on_cuda(data, tmp_path):
    """A suite's detection with ``device = "cuda"`` scores within one item of the CPU's, and
    eval-teacher / eval-student run on the GPU."""
    from s2g_bench.bench.aggregate import aggregate
    from s2g_bench.bench.detection import run_detection
    from s2g_bench.bench.runners import Unit, Worker
    from s2g_bench.bench.suites import parse_suite
    from s2g_bench.data.dataset import GraspDataset
    from s2g_bench.data.scoring import score_detections
    from s2g_bench.train.evaluate import predict_split
    from s2g_bench.train.policy import load_teacher

    ds, _ = data
    suite = {
        "name": "cuda",
        "policies": ["gt-oracle", *_policy_names()],
        "conditions": [{"voice": "joe", "acoustic": "clean", "camera": "mild"}],
        "detection": {"items": len(ds), "dataset": str(ds.root), "batch_size": 4},
    }
    runs = {}
    for device in ("cpu", "cuda"):
        worker = Worker(parse_suite({**suite, "device": device}), str(ds.root), str(tmp_path))
        assert worker.device.type == device
        runs[device] = aggregate(run_detection(worker, Unit("detection", 0, tuple(range(len(ds))))))
        worker.close()
        for p in worker.policies:
            p.to("cpu")  # the teacher is shared between the text policies
    for a, b in zip(runs["cpu"], runs["cuda"], strict=True):
        assert abs(a["success"] - b["success"]) <= 1 / len(ds) + 1e-9, a["policy"]
    teacher = load_teacher("teacher")
    split = GraspDataset(ds.root, "test", teacher.cfg.crop, teacher.cfg.map_scale)
    cpu = score_detections(predict_split(teacher, split), split)["aggregated"]
    gpu = score_detections(predict_split(teacher.to(CUDA), split), split)["aggregated"]
    assert abs(cpu["success"] - gpu["success"]) <= 1 / len(ds) + 1e-9


def test_training_on_cuda(data, tmp_path):
    """A tiny teacher and student train on the GPU; their checkpoints load on the CPU and
    their records name the device."""
    from s2g_bench.student.train import StudentTrainConfig, train_student
    from s2g_bench.train.checkpoint import load_checkpoint
    from s2g_bench.train.policy import export_teacher
    from s2g_bench.train.teacher import TrainConfig, train_teacher

    ds, _ = data
    cfg = TrainConfig(
        data=str(ds.root),
        out=str(tmp_path / "t"),
        model=SMALL,
        epochs=1,
        batch_size=4,
        threads=1,
        val_limit=2,
    )
    last = train_teacher(cfg, progress=False, device="cuda")
    record = load_checkpoint(last, Teacher(SMALL))
    assert record["history"][-1]["device"].startswith("cuda")
    assert np.isfinite(record["history"][-1]["train_loss"])
    export_teacher(_teacher(), tmp_path / "teacher", {"name": "teacher"})
    scfg = StudentTrainConfig(
        data=str(ds.root),
        out=str(tmp_path / "s"),
        teacher=str(tmp_path / "teacher"),
        speech_samples=4,
        epochs=1,
        batch_size=4,
        threads=1,
        val_limit=2,
    )
    last = train_student(scfg, progress=False, device="cuda")
    history = json.loads(last.read_text())["history"]
    assert history[-1]["device"].startswith("cuda") and np.isfinite(history[-1]["kd_loss"])
