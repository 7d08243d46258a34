"""Whether asking the teacher for its target in every phrasing of the grammar helps it.

    python benchmarks/prompt_ensemble.py --policy teacher --split test --threads 2

CLIP (Radford et al., 2021) scores a zero-shot class by the mean over several prompts of the
class name ("a photo of a {}", ...). Here a command of the training grammar (parsed with its
templates, as ``novel_names.py`` does) is re-said in every training template of its kind, with
the same object phrase and part: 4 for a part command, 3 for an object command, the command
itself among them. The teacher's maps for those commands (quality already gated by its target
mask) are averaged and decoded to the top-1 grasp: ``prompt_maps``, the figure this script was
written for (fixed before it was first run). ``prompt_cls`` decodes once from the mean of their
[CLS] instead, as CLIP averages its text embeddings. Only the command's own words are used: no
category list, no synonym table. Commands the grammar does not parse keep their own maps. Not
used by any policy: it multiplies the text path's cost by 3 or 4. Prints JSON.
"""

from __future__ import annotations

import json

import numpy as np
import torch
from novel_names import parse
from teacher_args import split_for, teacher_parser, top1_metrics

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.speech.commands import TEMPLATES
from s2g_bench.train.policy import load_teacher


def phrasings(text: str) -> list[str]:
    """``text`` in every training template of its kind (itself first), or just ``text``."""
    parsed = parse(text)
    if parsed is None:
        return [text]
    template, phrase, part = parsed
    kind = "object" if part is None else "part"
    others = [t for t in TEMPLATES["train"][kind] if t != template]
    return [text] + [t.format(obj=phrase, part=part) for t in others]


def group_mean(x: torch.Tensor, owner: torch.Tensor, groups: int) -> torch.Tensor:
    """(groups, ...) the mean of the rows of ``x`` (N, ...) that each group owns."""
    total = torch.zeros(groups, *x.shape[1:]).index_add_(0, owner, x)
    count = torch.bincount(owner, minlength=groups).clamp(min=1).to(x.dtype)
    return total / count.view(-1, *([1] * (x.dim() - 1)))


@torch.no_grad()
def score(model, ds: GraspDataset) -> dict:
    """S, U and H of the teacher's own top-1 grasps, of the mean maps and of the mean [CLS]."""
    rects = {
        k: np.zeros((len(ds), 5), np.float32) for k in ("teacher", "prompt_maps", "prompt_cls")
    }
    for batch in make_loader(ds, 32, seed=None):
        idx = batch["index"].numpy()
        said = [phrasings(t) for t in batch["instructions"]]
        flat = [t for texts in said for t in texts]
        owner = torch.tensor([j for j, texts in enumerate(said) for _ in texts])
        image_index = batch["image_index"][owner]
        tokens, mask = model.text_tokens(flat)
        out = model(batch["images"], tokens, mask, image_index=image_index)
        first = torch.tensor(np.cumsum([0] + [len(t) for t in said[:-1]]))

        rects["teacher"][idx] = maps_to_image_rects(out["maps"][first].numpy(), model.cfg)
        rects["prompt_maps"][idx] = maps_to_image_rects(
            group_mean(out["maps"], owner, len(said)).numpy(), model.cfg
        )
        maps = model(
            batch["images"],
            cls=group_mean(out["cls"], owner, len(said)),
            image_index=batch["image_index"],
        )["maps"]
        rects["prompt_cls"][idx] = maps_to_image_rects(maps.numpy(), model.cfg)
    result = {key: top1_metrics(ds, r) for key, r in rects.items()}
    parsed = [parse(s["instruction"]) is not None for s in ds.samples]
    result["parsed_share"] = float(np.mean(parsed))
    return result


def main() -> None:
    ap = teacher_parser(__doc__, several=False)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy)
    ds = split_for(model, args)
    result = {"policy": args.policy, "split": args.split}
    result.update(score(model, ds))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
