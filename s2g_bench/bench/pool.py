"""Running a suite's units in this process or in spawned worker processes.

Each worker builds one :class:`~s2g_bench.bench.runners.Worker` (policies loaded and warmed up
once) and runs the units it is handed. A spawned worker starts from a fresh interpreter, so the
policy folders added in this process (``evaluate --policy-dir``) are added again in each one
before its policies load; installed policies are found through their entry points anyway. Torch and the ASR get one thread in every case, serial
included: each worker then holds one core, and a serial run computes the same floats as a
parallel one.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

from s2g_bench.bench.runners import Unit, Worker
from s2g_bench.bench.suites import Suite

Progress = Callable[[int], Any]  # called with the number of rows each finished unit gave

_WORKER: Worker | None = None
_INIT_ERROR: Exception | None = None  # raised again by each unit: a failing initializer
# would only break the pool, hiding the message


def limit_threads() -> None:
    """One thread for torch and for Whisper (read when the ASR loads)."""
    import torch

    torch.set_num_threads(1)
    os.environ["S2G_ASR_THREADS"] = "1"


def user_voice_specs(names: Sequence[str]) -> list[tuple[str, dict]]:
    """(name, spec) of the user voices among ``names``, to register them again in a worker
    (voices from ``$S2G_USER_VOICES`` reach workers through the environment anyway)."""
    from s2g_bench.speech.voices import get_voice

    return [(n, dict(v.spec)) for n in names if (v := get_voice(n)).split == "user" and v.spec]


def _register_user_voices(specs: Sequence[tuple[str, dict]]) -> None:
    from s2g_bench.speech import user_voices

    for name, spec in specs:
        if "template" in spec:
            user_voices.add_command_voice(name, spec["template"], replace=True)
        elif "folder" in spec:
            user_voices.add_folder_voice(name, spec["folder"], replace=True)


def _init_worker(
    suite: Suite, dataset: str | None, out: str, specs: list, policy_dirs: list[str]
) -> None:
    global _WORKER, _INIT_ERROR
    try:
        from s2g_bench.policies.registry import add_policy_dir

        limit_threads()
        _register_user_voices(specs)
        for folder in policy_dirs:
            add_policy_dir(folder)
        _WORKER = Worker(suite, dataset, out)
    except Exception as exc:
        _INIT_ERROR = exc


def _run_unit(unit: Unit) -> list[dict[str, Any]]:
    if _INIT_ERROR is not None:
        raise _INIT_ERROR
    assert _WORKER is not None, "_init_worker() first"
    return _WORKER.run(unit)


def run_serial(
    suite: Suite, dataset: str | None, out: str, units: Sequence[Unit], progress: Progress
) -> list[dict[str, Any]]:
    """Every unit in this process, in order; restores the thread settings afterwards."""
    import torch

    threads, asr_threads = torch.get_num_threads(), os.environ.get("S2G_ASR_THREADS")
    limit_threads()
    worker = Worker(suite, dataset, out)
    rows: list[dict[str, Any]] = []
    try:
        for unit in units:
            got = worker.run(unit)
            rows += got
            progress(len(got))
    finally:
        worker.close()
        torch.set_num_threads(threads)
        if asr_threads is None:
            os.environ.pop("S2G_ASR_THREADS", None)
        else:
            os.environ["S2G_ASR_THREADS"] = asr_threads
    return rows


def run_pool(
    suite: Suite,
    dataset: str | None,
    out: str,
    units: Sequence[Unit],
    progress: Progress,
    workers: int,
    specs: Sequence[tuple[str, dict]] = (),
) -> list[dict[str, Any]]:
    """Every unit in ``workers`` spawned processes; rows in completion order."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from s2g_bench.policies.registry import added_policy_dirs

    rows: list[dict[str, Any]] = []
    ctx = multiprocessing.get_context("spawn")  # fork would copy torch's and EGL's state
    init = (suite, dataset, out, list(specs), [str(d) for d in added_policy_dirs()])
    with ProcessPoolExecutor(workers, ctx, initializer=_init_worker, initargs=init) as pool:
        futures = [pool.submit(_run_unit, u) for u in units]
        try:
            for fut in as_completed(futures):
                got = fut.result()
                rows += got
                progress(len(got))
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return rows
