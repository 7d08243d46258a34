"""Reading a name the teacher never learnt through the seen names MiniLM finds closest (ConSE).

    python benchmarks/novel_names.py --policy teacher --split test

ConSE (Norouzi et al., 2014) embeds an unseen class as the convex combination of the seen
classes' embeddings, weighted by their similarity. Here a command whose object phrase is outside
the training vocabulary (every seen category's display name and synonyms; the command parsed with
the training grammar's templates) gets the [CLS] ``(1 - mix) * cls(command) + mix * sum_k w_k
cls(command_k)``, where ``command_k`` is the command with the k-th closest seen category's display
name in its place (same template, same part), the ``--top`` closest by the cosine of MiniLM's
mean-pooled sentence embeddings (the best over a category's phrases), and ``w_k`` those cosines
normalised. Commands in the vocabulary keep their own [CLS], so seen samples do not change. The
maps are decoded from that [CLS] as from the teacher's own. Prints S, U and H with and without.
"""

from __future__ import annotations

import json
import re

import numpy as np
import torch
import torch.nn.functional as F
from teacher_args import split_for, teacher_parser, top1_metrics

from s2g_bench.data.dataset import GraspDataset, make_loader
from s2g_bench.grasp.maps import maps_to_image_rects
from s2g_bench.models.text_encoder import mean_pool, shared_text_encoder
from s2g_bench.sim.objects.library import categories, category_info
from s2g_bench.speech.commands import TEMPLATES
from s2g_bench.train.policy import load_teacher


def _pattern(template: str) -> re.Pattern:
    body = (
        re.escape(template).replace(r"\{obj\}", "(?P<obj>.+?)").replace(r"\{part\}", "(?P<part>.+)")
    )
    return re.compile(body)


PATTERNS = [(t, _pattern(t)) for kind in ("part", "object") for t in TEMPLATES["train"][kind]]


def parse(text: str) -> tuple[str, str, str | None] | None:
    """(template, object phrase, part or None) of a single-target training-grammar command."""
    for template, pattern in PATTERNS:
        m = pattern.fullmatch(text)
        if m:
            return template, m["obj"], m.groupdict().get("part")
    return None


def sentence_embeddings(texts: list[str]) -> torch.Tensor:
    """(N, 384) unit-norm mean-pooled MiniLM embeddings."""
    return F.normalize(mean_pool(*shared_text_encoder().tokens(texts)), dim=1)


class SeenNames:
    """The training vocabulary and, for a phrase outside it, the closest seen categories."""

    def __init__(self) -> None:
        self.cats = [category_info(c) for c in categories("seen")]
        self.phrases = [(i, p) for i, c in enumerate(self.cats) for p in c.spoken_names]
        self.vocabulary = {p for _, p in self.phrases}
        self.emb = sentence_embeddings([p for _, p in self.phrases])
        self.owner = torch.tensor([i for i, _ in self.phrases])

    def closest(self, phrase: str, top: int) -> list[tuple[str, float]]:
        """The ``top`` seen categories' display names by cosine, with normalised weights."""
        cos = (self.emb @ sentence_embeddings([phrase])[0]).clamp(min=0.0)
        best = torch.full((len(self.cats),), -1.0).scatter_reduce(0, self.owner, cos, "amax")
        values, idx = best.topk(top)
        w = values / values.sum().clamp(min=1e-9)
        return [(self.cats[int(i)].display_name, float(x)) for i, x in zip(idx, w, strict=True)]


@torch.no_grad()
def score(model, ds: GraspDataset, mix: float, top: int) -> dict:
    """S, U and H of the teacher's own top-1 grasps and of the ConSE [CLS]'s, and the share of
    each category split whose commands fall outside the vocabulary."""
    names = SeenNames()
    plain = np.zeros((len(ds), 5), np.float32)
    conse = plain.copy()
    novel = np.zeros(len(ds), bool)
    for batch in make_loader(ds, 32, seed=None):
        idx, texts = batch["index"].numpy(), batch["instructions"]
        tokens, mask = model.text_tokens(texts)
        out = model(batch["images"], tokens, mask, image_index=batch["image_index"])
        plain[idx] = maps_to_image_rects(out["maps"].numpy(), model.cfg)
        cls = out["cls"].clone()
        for j, text in enumerate(texts):
            parsed = parse(text)
            if parsed is None or parsed[1] in names.vocabulary:
                continue
            template, phrase, part = parsed
            near = names.closest(phrase, top)
            alt = [template.format(obj=n, part=part) for n, _ in near]
            t2, m2 = model.text_tokens(alt)
            image = batch["images"][batch["image_index"][j : j + 1]].expand(len(alt), -1, -1, -1)
            alt_cls = model(image, t2, m2)["cls"]
            w = torch.tensor([x for _, x in near])[:, None]
            cls[j] = (1 - mix) * cls[j] + mix * (w * alt_cls).sum(0)
            novel[idx[j]] = True
        maps = model(batch["images"], cls=cls, image_index=batch["image_index"])["maps"]
        conse[idx] = maps_to_image_rects(maps.numpy(), model.cfg)
    splits = np.array([s["category_split"] for s in ds.samples])
    result = {
        f"novel_share_{split}": float(novel[splits == split].mean()) for split in ("seen", "unseen")
    }
    result["teacher"], result["conse"] = top1_metrics(ds, plain), top1_metrics(ds, conse)
    return result


def main() -> None:
    ap = teacher_parser(__doc__, several=False)
    ap.add_argument("--mix", type=float, default=0.5, help="weight of the seen names' [CLS]")
    ap.add_argument("--top", type=int, default=3, help="closest seen categories")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model = load_teacher(args.policy)
    ds = split_for(model, args)
    result = {"policy": args.policy, "split": args.split, "mix": args.mix, "top": args.top}
    result.update(score(model, ds, args.mix, args.top))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
