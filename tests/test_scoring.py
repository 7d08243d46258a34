"""One detection scoring for the teacher, the students and the benchmark: rows and S / U / H."""

import numpy as np
import pytest

from s2g_bench.data.scoring import score_detections
from s2g_bench.errors import ConfigError
from s2g_bench.grasp.metrics import harmonic_mean


class TinySplit:
    """What scoring reads of a :class:`~s2g_bench.data.dataset.GraspDataset`: two scenes, the
    first with a mug and a cup, the second with a spoon alone."""

    def __init__(self) -> None:
        mug = np.array([[50, 50, 0.0, 20, 10]], np.float32)
        cup = np.array([[150, 60, 0.5, 24, 12]], np.float32)
        spoon = np.array([[100, 150, -0.3, 16, 8], [110, 160, -0.3, 16, 8]], np.float32)
        self.object_rects = [[mug, cup], [spoon]]
        self.scene_objects = [["mug", "cup"], ["spoon"]]
        self.scene_seeds = [11, 12]
        self.samples = [
            self._sample(0, 0, "mug", "handle", "seen"),
            self._sample(0, 1, "cup", "", "unseen"),
            self._sample(1, 0, "spoon", "", "seen"),
        ]

    @staticmethod
    def _sample(scene: int, obj: int, target: str, part: str, split: str) -> dict:
        text = f"grasp the {target}"
        return {
            "scene": scene,
            "object": obj,
            "target": target,
            "target_part": part,
            "category_split": split,
            "instruction": text,
        }

    def __len__(self) -> int:
        return len(self.samples)

    def target_rects(self, i: int) -> np.ndarray:
        s = self.samples[i]
        return self.object_rects[s["scene"]][s["object"]]


def test_rows_and_figures():
    ds = TinySplit()
    preds = np.array(
        [
            [50.5, 50, 0.05, 20, 10],  # on the mug: success
            [50, 50, 0.0, 20, 10],  # the cup was asked for, this is the mug: wrong object
            [10, 10, 1.2, 16, 8],  # nowhere: missed
        ],
        np.float32,
    )
    result = score_detections(preds, ds)
    rows = result["per_item"]
    assert [r["success"] for r in rows] == [True, False, False]
    assert [r["failure_reason"] for r in rows] == ["", "wrong_object", "missed"]
    assert rows[0] == {
        "item": 0,
        "scene_seed": 11,
        "target": "mug",
        "target_part": "handle",
        "category_split": "seen",
        "instruction": "grasp the mug",
        "n_objects": 2,
        "rect": [50.5, 50.0, 0.05, 20.0, 10.0],
        "success": True,
        "failure_reason": "",
    }
    agg = result["aggregated"]
    assert (agg["S"], agg["U"], agg["n_seen"], agg["n_unseen"]) == (0.5, 0.0, 2, 1)
    assert agg["H"] == harmonic_mean(0.5, 0.0) == 0.0 and agg["success"] == pytest.approx(1 / 3)


def test_items_may_repeat_and_must_match_the_rectangles():
    ds = TinySplit()
    spoon = ds.object_rects[1][0][1]
    result = score_detections(np.stack([spoon, spoon]), ds, items=[2, 2])
    assert [r["item"] for r in result["per_item"]] == [2, 2]
    assert result["aggregated"]["S"] == 1.0 and result["aggregated"]["n_seen"] == 2
    with pytest.raises(ConfigError, match="2 rectangles for 3 items"):
        score_detections(np.stack([spoon, spoon]), ds)
    empty = score_detections(np.zeros((0, 5)), ds, items=[])["aggregated"]
    assert empty["n_seen"] == empty["n_unseen"] == 0 and np.isnan(empty["success"])
