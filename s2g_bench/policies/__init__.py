"""Benchmarked policies behind one interface (:mod:`~s2g_bench.policies.base`), by name.

Typical use::

    from s2g_bench.policies import load_policy, PolicyInput
    policy = load_policy("whisper-cascade")          # reads policies/whisper-cascade/card.json
    out = policy.act(PolicyInput(image, speech=wave, sample_rate=16000))
    out.rect, out.transcript, out.cls_ms, out.grasp_ms

The names, cards and loaders are listed in :mod:`~s2g_bench.policies.registry`, which also finds
policies outside ``policies/``: installed packages' entry points (group ``s2g_bench.policies``)
and folders added with :func:`add_policy_dir` (``evaluate --policy-dir``).
"""

from s2g_bench.policies.base import MODALITIES, GraspPolicy, PolicyInput, PolicyOutput
from s2g_bench.policies.registry import (
    PolicyNameClashError,
    PolicyUnavailableError,
    add_policy_dir,
    check_available,
    known_policies,
    load_policy,
    policy_origin,
    read_card,
)

__all__ = [
    "MODALITIES",
    "GraspPolicy",
    "PolicyInput",
    "PolicyNameClashError",
    "PolicyOutput",
    "PolicyUnavailableError",
    "add_policy_dir",
    "check_available",
    "known_policies",
    "load_policy",
    "policy_origin",
    "read_card",
]
