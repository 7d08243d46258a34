"""The report's per-tier summary of a voices x rooms grid (the robustness suite's)."""

from s2g_bench.bench.report import _tier_table


def _row(policy: str, voice: str, acoustic: str, h: float) -> dict:
    return {"metric": "detection", "policy": policy, "voice": voice, "acoustic": acoustic, "H": h}


def test_tier_table_averages_each_tiers_voices():
    rows = [
        _row("s2g", "joe", "clean", 0.5),
        _row("s2g", "joe", "babble", 0.3),
        _row("s2g", "joe_deep", "clean", 0.4),
        _row("s2g", "espeak_us_m3", "clean", 0.2),
        _row("s2g", "pico_us", "clean", 0.1),
        _row("s2g", "mbrola_us2", "clean", float("nan")),  # H undefined: left out
        _row("s2g", "mbrola_us3", "babble", 0.0),
    ]
    lines = _tier_table(rows, "detection", ["s2g"], "H")
    assert lines[3] == "| policy | training | near | far |"
    assert lines[5] == "| s2g | 0.500 / 0.400 | 0.300 / 0.300 | 0.100 / 0.050 |"
    assert _tier_table(rows[:2], "detection", ["s2g"], "H") == []  # one tier: no table
