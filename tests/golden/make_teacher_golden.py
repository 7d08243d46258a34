"""Regenerates ``teacher_outputs.safetensors``: the shipped teachers' maps and [CLS] on a fixed input.

Run ``python tests/golden/make_teacher_golden.py`` after retraining a shipped teacher.
"""

from pathlib import Path

import torch
from safetensors.torch import save_file

from s2g_bench.paths import policies_dir
from s2g_bench.train.policy import load_teacher


def main() -> None:
    torch.set_num_threads(2)
    g = torch.Generator().manual_seed(123)
    images = torch.randint(0, 256, (1, 3, 224, 224), generator=g, dtype=torch.uint8)
    texts = ["grasp the mug by its handle", "pick up the banana"]
    out = {}
    for name in ("teacher", "teacher-nolang"):
        if not (policies_dir() / name / "model.safetensors").exists():
            continue
        model = load_teacher(name)
        tokens, mask = model.text_tokens(texts)
        with torch.no_grad():
            res = model(images, tokens, mask, image_index=torch.tensor([0, 0]))
        out[f"{name}.maps"] = res["maps"].contiguous()
        out[f"{name}.cls"] = res["cls"].contiguous()
    save_file(out, str(Path(__file__).with_name("teacher_outputs.safetensors")))


if __name__ == "__main__":
    main()
