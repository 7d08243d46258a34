"""An example s2g-bench policy from outside the repository (see ``policy.py``).

The package's entry point, in the group ``s2g_bench.policies``, names :func:`policy_dir`: the
benchmark calls it to find this folder's ``card.json``, then loads the policy as it loads a
folder under ``policies/``.
"""

from pathlib import Path


def policy_dir() -> Path:
    """The folder holding this policy's ``card.json``."""
    return Path(__file__).resolve().parent
