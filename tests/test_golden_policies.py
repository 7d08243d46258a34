"""The shipped trained policies give their stored outputs on fixed inputs.

After retraining a shipped policy, regenerate the golden files with
``python tests/golden/make_teacher_golden.py`` (teachers) and
``python tests/golden/make_student_golden.py`` (students), and say so in the commit.
"""

from pathlib import Path

import pytest
import torch
from safetensors.torch import load_file

from s2g_bench.paths import policies_dir
from tests.golden.make_student_golden import STUDENTS, outputs

GOLDEN = Path(__file__).parent / "golden"


@pytest.mark.parametrize("name", STUDENTS)
def test_shipped_student_golden_outputs(name):
    if not (policies_dir() / name / "model.safetensors").exists():
        pytest.skip(f"policies/{name} is not shipped")
    torch.set_num_threads(2)
    golden = load_file(str(GOLDEN / "student_outputs.safetensors"))
    out = outputs(name)
    torch.testing.assert_close(out["maps"], golden[f"{name}.maps"], atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(out["cls"], golden[f"{name}.cls"], atol=1e-4, rtol=1e-4)


@pytest.mark.parametrize("name", ["teacher", "teacher-nolang"])
def test_shipped_teacher_golden_outputs(name):
    from s2g_bench.train.policy import load_teacher

    if not (policies_dir() / name / "model.safetensors").exists():
        pytest.skip(f"policies/{name} is not shipped")
    torch.set_num_threads(2)
    model = load_teacher(name)
    golden = load_file(str(GOLDEN / "teacher_outputs.safetensors"))
    g = torch.Generator().manual_seed(123)  # as make_teacher_golden.py draws it
    images = torch.randint(0, 256, (1, 3, 224, 224), generator=g, dtype=torch.uint8)
    tokens, mask = model.text_tokens(["grasp the mug by its handle", "pick up the banana"])
    with torch.no_grad():
        out = model(images, tokens, mask, image_index=torch.tensor([0, 0]))
    torch.testing.assert_close(out["maps"], golden[f"{name}.maps"], atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(out["cls"], golden[f"{name}.cls"], atol=1e-4, rtol=1e-4)
