"""How much of a trained teacher's weights is still the initial draw of its seed.

    python benchmarks/initial_weights.py --policy teacher .cache/runs/RUN/ckpt-019.json

AdamW's decoupled decay multiplies every weight by ``1 - lr * decay`` each step, so over a run
an undriven initial value shrinks by ``exp(-decay * sum(lr))``; with the teacher's schedule the
sum is about 7.9 (20 epochs, peak 2e-3, warm-up and cosine), so the default 1e-4 keeps it all and
``--text-weight-decay 0.2`` keeps about a fifth. This script rebuilds each network's initial
weights (``torch.manual_seed(seed)`` then the network, as ``train_teacher`` does) and prints, for
the text side (:func:`~s2g_bench.train.teacher.text_side_weights`) and for every other weight
with two or more dimensions (the image side: convolutions and linears; biases, norms and the
fusion's positions left out), the norms of the trained and initial weights, their cosine, and the
trained weights' component along the initial ones (``<W, W0> / |W0|``, in units of ``|W0|``):
1 when the initial draw is kept whole beside what training added, 0 when it is gone.
A run started from another network's weights (``--init-from``) has no seed's draw and is refused.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from s2g_bench.models.teacher import Teacher
from s2g_bench.train.policy import load_teacher, policy_path
from s2g_bench.train.teacher import text_side_weights


def train_config(spec: str) -> dict:
    """The training config of a checkpoint JSON or a policy's card."""
    if spec.endswith(".json"):
        return json.loads(Path(spec).read_text())["train_config"]
    return json.loads((policy_path(spec) / "card.json").read_text())["train"]


def initial_share(spec: str) -> dict[str, dict[str, float]]:
    """Per side, the trained and initial weights' norms, cosine and the kept share."""
    cfg = train_config(spec)
    if cfg.get("init_from"):
        raise SystemExit(f"{spec}: started from {cfg['init_from']}, not from a seed's draw")
    trained = load_teacher(spec)
    torch.manual_seed(cfg["seed"])
    initial = dict(Teacher(trained.cfg).named_parameters())
    text = {id(p) for p in text_side_weights(trained)}
    sides: dict[str, list[tuple[torch.Tensor, torch.Tensor]]] = {"text": [], "image": []}
    for name, p in trained.named_parameters():
        if p.ndim >= 2 and "image_pos" not in name:
            side = "text" if id(p) in text else "image"
            sides[side].append((p.detach().flatten(), initial[name].detach().flatten()))
    out = {}
    for side, pairs in sides.items():
        w = torch.cat([a for a, _ in pairs]).double()
        w0 = torch.cat([b for _, b in pairs]).double()
        out[side] = {
            "norm": float(w.norm()),
            "initial_norm": float(w0.norm()),
            "cosine": float(w @ w0 / (w.norm() * w0.norm())),
            "kept": float(w @ w0 / w0.norm() ** 2),
        }
    return {"seed": cfg["seed"], **out}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--policy", nargs="+", required=True, help="policy names or checkpoint JSONs")
    args = p.parse_args()
    torch.set_num_threads(1)
    print(json.dumps({spec: initial_share(spec) for spec in args.policy}, indent=1))


if __name__ == "__main__":
    main()
