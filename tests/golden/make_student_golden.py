"""Regenerates ``student_outputs.safetensors``: the shipped students' maps and [CLS] on a fixed input.

Run ``python tests/golden/make_student_golden.py`` after retraining a shipped student (or its
teacher). The input is a fixed random image and fixed random Whisper tokens, so the golden
outputs test the weights and the network, not the speech front end.
"""

from pathlib import Path

import torch
from safetensors.torch import save_file

from s2g_bench.paths import policies_dir
from s2g_bench.student.policy import load_student

STUDENTS = (
    "speech2grasp",
    "speech2grasp-nodwt",
    "speech2grasp-75",
    "speech2grasp-50",
    "speech2grasp-voices",
)


def fixed_inputs(k_utter: int) -> tuple[torch.Tensor, torch.Tensor]:
    """A (1, 3, 224, 224) uint8 image and (2, k_utter + 1, 384) float tokens, both seeded."""
    g = torch.Generator().manual_seed(321)
    images = torch.randint(0, 256, (1, 3, 224, 224), generator=g, dtype=torch.uint8)
    speech = torch.randn(2, k_utter + 1, 384, generator=g)
    return images, speech


def outputs(name: str) -> dict[str, torch.Tensor]:
    """The student's maps (2, 4, h, w) and [CLS] (2, cls_dim) on :func:`fixed_inputs`."""
    student = load_student(name)
    images, speech = fixed_inputs(student.student_cfg.k_utter)
    with torch.no_grad():
        res = student.forward_speech(images, speech, image_index=torch.tensor([0, 0]))
    return {"maps": res["maps"].contiguous(), "cls": res["cls"].contiguous()}


def main() -> None:
    torch.set_num_threads(2)
    out = {}
    for name in STUDENTS:
        if not (policies_dir() / name / "model.safetensors").exists():
            continue
        for key, value in outputs(name).items():
            out[f"{name}.{key}"] = value
    save_file(out, str(Path(__file__).with_name("student_outputs.safetensors")))


if __name__ == "__main__":
    main()
