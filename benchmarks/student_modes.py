"""Online vs cached teacher for the student's training: time and peak memory, side by side.

Each mode trains the same student (same samples, seed and augmentation) for one epoch in its own
process, so peak resident memory is per mode. The cached mode pays for the teacher's [CLS] of
every sample once (``setup``) and then skips the teacher's encoder and fusion on every batch;
the online mode keeps the teacher in memory and runs it on each batch.

    python benchmarks/student_modes.py --samples 512 --threads 2
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = """
import json, sys, time
from s2g_bench.student.train import StudentTrainConfig, train_student, peak_rss_mb
cfg = StudentTrainConfig(**json.loads(sys.argv[1]))
t = time.time()
last = train_student(cfg, progress=False)
row = json.loads(open(last).read())["history"][-1]
print("RESULT " + json.dumps({"mode": cfg.teacher_mode, "epoch_s": row["seconds"],
      "setup_s": row["setup_seconds"], "peak_rss_mb": peak_rss_mb(), "total_s": time.time() - t}))
"""


def main() -> None:
    from s2g_bench.paths import default_dataset_dir

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=str(default_dataset_dir()))
    parser.add_argument("--teacher", default="teacher")
    parser.add_argument("--samples", type=int, default=512)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("online", "cached"):
            cfg = {
                "data": args.data,
                "out": str(Path(tmp) / mode),
                "teacher": args.teacher,
                "speech_samples": args.samples,
                "epochs": 1,
                "threads": args.threads,
                "val_limit": 32,
                "teacher_mode": mode,
            }
            out = subprocess.run(
                [sys.executable, "-c", CHILD, json.dumps(cfg)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout
            rows.append(json.loads(out.split("RESULT ", 1)[1]))
    print(f"student training, {args.samples} samples, 1 epoch, {args.threads} threads")
    print("| teacher | epoch s | setup s | peak RSS MB |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['mode']} | {r['epoch_s']:.1f} | {r['setup_s']:.1f} | {r['peak_rss_mb']:.0f} |")
    online, cached = rows
    print(f"cached / online epoch time: {cached['epoch_s'] / online['epoch_s']:.3f}")


if __name__ == "__main__":
    main()
