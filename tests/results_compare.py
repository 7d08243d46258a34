"""Comparing two runs' results: everything but the timings must be equal."""

from typing import Any


def without_latencies(x: Any) -> Any:
    """``x`` (a results tree of dicts and lists) with every key naming a latency dropped."""
    if isinstance(x, dict):
        return {k: without_latencies(v) for k, v in x.items() if "latency" not in k}
    if isinstance(x, list):
        return [without_latencies(v) for v in x]
    return x
