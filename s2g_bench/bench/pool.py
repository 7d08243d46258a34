"""Running a suite's units in this process or in spawned worker processes.

Each worker builds one :class:`~s2g_bench.bench.runners.Worker` (policies loaded and warmed up
once) and runs the units it is handed. A spawned worker starts from a fresh interpreter, so the
policy folders added in this process (``evaluate --policy-dir``) are added again in each one
before its policies load; installed policies are found through their entry points anyway. Torch
and the ASR get one thread in every case, serial included: each worker then holds one core,
and a serial run computes the same floats as a parallel one.

Progress is counted per row (one item or episode of one policy under one condition), not per
unit: the worker counts the rows of the unit it is running as it makes them and sends the
running count (:class:`~s2g_bench.progress.Reporter`; through a queue from spawned workers),
and each finished unit's rows go to ``done(key, rows)`` in this process. The same worker set-up
serves the Ray backend (:mod:`~s2g_bench.bench.ray_backend`).
"""

from __future__ import annotations

import os
import queue
from collections.abc import Callable, Hashable, Sequence
from typing import Any

from s2g_bench.bench.runners import Unit, Worker
from s2g_bench.bench.suites import Condition, Suite
from s2g_bench.policies.base import GraspPolicy
from s2g_bench.progress import Reporter, Send

Done = Callable[[str, list[dict[str, Any]]], Any]  # a finished unit's key and rows
Keyed = Sequence[tuple[str, Unit]]  # units by key

_WORKER: CountingWorker | None = None
_INIT_ERROR: Exception | None = None  # raised again by each unit: a failing initializer
# would only break the pool, hiding the message
_SEND: Send | None = None


class CountingWorker(Worker):
    """A :class:`~s2g_bench.bench.runners.Worker` that counts the rows it makes.

    The runners start each per-episode row with :meth:`row`, once per (item, condition,
    policy), so counting its calls counts the unit's rows as they are made.
    """

    reporter: Reporter | None = None

    def row(self, kind: str, policy: GraspPolicy, cond: Condition, rerun: int) -> dict:
        if self.reporter is not None:
            self.reporter.update()
        return super().row(kind, policy, cond, rerun)

    def run_unit(self, key: str, unit: Unit, send: Send) -> list[dict[str, Any]]:
        """The rows of ``unit``, the running count sent to ``send`` under ``key``."""
        self.reporter = Reporter(key, send)
        try:
            return self.run(unit)
        finally:
            self.reporter = None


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


InitArgs = tuple[Suite, str | None, str, list, list[str]]  # make_worker's arguments


def worker_init_args(
    suite: Suite, dataset: str | None, out: str, specs: Sequence[tuple[str, dict]]
) -> InitArgs:
    """What a worker in another process needs to build its :class:`CountingWorker`."""
    from s2g_bench.policies.registry import added_policy_dirs

    return (suite, dataset, out, list(specs), [str(d) for d in added_policy_dirs()])


def make_worker(
    suite: Suite, dataset: str | None, out: str, specs: list, policy_dirs: list[str]
) -> CountingWorker:
    """A worker in a fresh process: one thread, the user voices and policy folders added."""
    from s2g_bench.policies.registry import add_policy_dir

    limit_threads()
    _register_user_voices(specs)
    for folder in policy_dirs:
        add_policy_dir(folder)
    return CountingWorker(suite, dataset, out)


def _init_worker(
    progress: Any, suite: Suite, dataset: str | None, out: str, specs: list, policy_dirs: list[str]
) -> None:
    global _WORKER, _INIT_ERROR, _SEND
    progress.cancel_join_thread()  # unsent counts never hold a worker's exit

    def send(key: Hashable, count: int) -> None:
        progress.put((key, count))

    _SEND = send
    try:
        _WORKER = make_worker(suite, dataset, out, specs, policy_dirs)
    except Exception as exc:
        _INIT_ERROR = exc


def _run_unit(key: str, unit: Unit) -> list[dict[str, Any]]:
    if _INIT_ERROR is not None:
        raise _INIT_ERROR
    assert _WORKER is not None and _SEND is not None, "_init_worker() first"
    return _WORKER.run_unit(key, unit, _SEND)


def run_serial(
    suite: Suite,
    dataset: str | None,
    out: str,
    units: Keyed,
    done: Done,
    tick: Callable[[Hashable, int], Any],
) -> None:
    """Every unit in this process, in order; restores the thread settings afterwards."""
    import torch

    threads, asr_threads = torch.get_num_threads(), os.environ.get("S2G_ASR_THREADS")
    limit_threads()
    worker = CountingWorker(suite, dataset, out)
    try:
        for key, unit in units:
            done(key, worker.run_unit(key, unit, tick))
    finally:
        worker.close()
        torch.set_num_threads(threads)
        if asr_threads is None:
            os.environ.pop("S2G_ASR_THREADS", None)
        else:
            os.environ["S2G_ASR_THREADS"] = asr_threads


def _drain(progress: Any, tick: Callable[[Hashable, int], Any]) -> None:
    while True:
        try:
            key, count = progress.get_nowait()
        except queue.Empty:
            return
        tick(key, count)


def run_pool(
    suite: Suite,
    dataset: str | None,
    out: str,
    units: Keyed,
    done: Done,
    tick: Callable[[Hashable, int], Any],
    workers: int,
    specs: Sequence[tuple[str, dict]] = (),
) -> None:
    """Every unit in ``workers`` spawned processes; ``done`` in completion order."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ctx = multiprocessing.get_context("spawn")  # fork would copy torch's and EGL's state
    progress = ctx.Queue()
    init = worker_init_args(suite, dataset, out, specs)
    with ProcessPoolExecutor(
        workers, ctx, initializer=_init_worker, initargs=(progress, *init)
    ) as pool:
        futures = {pool.submit(_run_unit, key, u): key for key, u in units}
        pending = set(futures)
        try:
            while pending:
                finished, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                _drain(progress, tick)
                for fut in finished:
                    done(futures[fut], fut.result())
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
