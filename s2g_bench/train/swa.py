"""Stochastic weight averaging (Izmailov et al., 2018): the mean of a run's late weights.

SWA holds the learning rate constant for the last epochs of a run, averages the weights seen
along that stretch, and recomputes the BatchNorm statistics for the averaged weights (the
running statistics of no single iterate fit their mean). :class:`WeightAverage` keeps the mean
as training goes; :func:`recompute_batchnorm` does what ``torch.optim.swa_utils.update_bn``
does, for a model that reads text beside the image.
"""

from __future__ import annotations

import torch

from s2g_bench.data.dataset import GraspDataset, make_loader


def average_weights(states: list[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
    """The mean of the states' floating-point tensors; integer ones (BatchNorm's batch counts)
    from the last."""
    mean = {}
    for name, last in states[-1].items():
        if last.is_floating_point():
            mean[name] = torch.stack([s[name] for s in states]).mean(0)
        else:
            mean[name] = last
    return mean


class WeightAverage:
    """The running mean of a model's floating-point weights (parameters and buffers).

    ``state_dict()`` and ``load_state_dict()`` carry the mean and its count through a
    checkpoint, so a resumed run averages exactly what an uninterrupted one does.
    """

    def __init__(self) -> None:
        self.count = 0
        self.mean: dict[str, torch.Tensor] = {}

    @torch.no_grad()
    def add(self, model: torch.nn.Module) -> None:
        """Folds the model's current weights into the mean."""
        self.count += 1
        for name, value in model.state_dict().items():
            if not value.is_floating_point():
                continue
            if name not in self.mean:
                self.mean[name] = value.detach().clone()
            else:
                self.mean[name] += (value.detach() - self.mean[name]) / self.count

    def weights(self, model: torch.nn.Module) -> dict[str, torch.Tensor]:
        """A state dict for ``model``: the mean, and its integer buffers as they are."""
        if self.count == 0:
            raise ValueError("no weights averaged yet")
        state = model.state_dict()
        return {k: self.mean.get(k, v) for k, v in state.items()}

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The mean's tensors and the count, as tensors (for a safetensors checkpoint)."""
        return {**{f"mean.{k}": v for k, v in self.mean.items()}, "count": torch.tensor(self.count)}

    def load_state_dict(self, tensors: dict[str, torch.Tensor]) -> None:
        self.count = int(tensors["count"])
        self.mean = {k[5:]: v.clone() for k, v in tensors.items() if k.startswith("mean.")}


@torch.no_grad()
def recompute_batchnorm(model: torch.nn.Module, train: GraspDataset, batch_size: int) -> None:
    """Replaces every BatchNorm's running mean and variance by their cumulative means over one
    pass of ``train`` (the images as stored, each sample's own instruction), then leaves the
    model in eval mode."""
    norms = [m for m in model.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    momenta = [m.momentum for m in norms]
    for m in norms:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    model.train()
    for batch in make_loader(train, batch_size, seed=None):
        tokens, mask = model.text_tokens(batch["instructions"])
        model(batch["images"], tokens, mask, image_index=batch["image_index"])
    for m, momentum in zip(norms, momenta, strict=True):
        m.momentum = momentum
    model.eval()
