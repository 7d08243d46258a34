"""Benchmarked policies behind one interface (:mod:`~s2g_bench.policies.base`), by name.

Typical use::

    from s2g_bench.policies import load_policy, PolicyInput
    policy = load_policy("whisper-cascade")          # reads policies/whisper-cascade/card.json
    out = policy.act(PolicyInput(image, speech=wave, sample_rate=16000))
    out.rect, out.transcript, out.cls_ms, out.grasp_ms

The names, cards and loaders are listed in :mod:`~s2g_bench.policies.registry`.
"""

from s2g_bench.policies.base import MODALITIES, GraspPolicy, PolicyInput, PolicyOutput
from s2g_bench.policies.registry import (
    PolicyUnavailableError,
    check_available,
    known_policies,
    load_policy,
    read_card,
)

__all__ = [
    "MODALITIES",
    "GraspPolicy",
    "PolicyInput",
    "PolicyOutput",
    "PolicyUnavailableError",
    "check_available",
    "known_policies",
    "load_policy",
    "read_card",
]
