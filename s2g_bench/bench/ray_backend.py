"""``evaluate --backend ray``: a suite's units on a pool of Ray actors.

Each actor is one worker of :mod:`~s2g_bench.bench.pool` in a Ray worker process (one CPU):
it loads and warms up the suite's policies once, then runs the units it is handed, making the
speech and the transcripts of each item where it is used, and sends its running row count to
the session's progress board (:mod:`s2g_bench.ray_runtime`). The driver (this process) keeps
one unit in flight per actor and writes each result as it comes back, so the rows, sorted as
the local run sorts them, are the serial run's.

A lost worker costs only its unit: when an actor's process or node dies, the unit it was
running goes back to the front of the queue for the next free actor, and a new actor is
started in its place (policies loaded again), up to :data:`ATTEMPTS` tries a unit. An actor
counts as free only once it has started, so a replacement that finds no free CPU (its node
gone) holds no unit back. An error the policies or the suite raise is raised here as it would
be in a local run, not retried.
"""

from __future__ import annotations

import os
from collections import Counter, deque
from collections.abc import Callable, Hashable, Sequence
from typing import Any

from s2g_bench.bench.pool import CountingWorker, Done, Keyed, make_worker, worker_init_args
from s2g_bench.bench.runners import Unit
from s2g_bench.bench.suites import Suite
from s2g_bench.ray_runtime import (
    POLL_S,
    WorkerLostError,
    board_sender,
    ray_session,
    require_ray,
    runtime_env,
)

ATTEMPTS = 3  # tries a unit gets before the run gives up on it


class EvalActor:
    """A Ray actor holding one loaded worker (wrapped by ``ray.remote`` in :func:`run_ray`).

    An error while loading is kept and raised by every :meth:`run`, so that it reaches the
    driver as the package's error rather than as a dead actor.
    """

    def __init__(self, board: str, *init: Any) -> None:
        self._send = board_sender(board)
        self._error: Exception | None = None
        self._worker: CountingWorker | None = None
        try:
            self._worker = make_worker(*init)
        except Exception as exc:
            self._error = exc

    def ready(self) -> int:
        """The actor's process id, once it has loaded."""
        return os.getpid()

    def run(self, key: str, unit: Unit) -> list[dict[str, Any]]:
        if self._error is not None:
            raise self._error
        assert self._worker is not None
        return self._worker.run_unit(key, unit, self._send)


def run_ray(
    suite: Suite,
    dataset: str | None,
    out: str,
    units: Keyed,
    done: Done,
    tick: Callable[[Hashable, int], Any],
    workers: int,
    specs: Sequence[tuple[str, dict]] = (),
    address: str | None = None,
) -> None:
    """Every unit on ``workers`` Ray actors; ``done`` in completion order.

    Args:
        address: A Ray cluster's address; None starts a local Ray of ``workers`` CPUs.

    Raises:
        MissingExtraError: Ray is not installed.
        WorkerLostError: a unit lost its worker :data:`ATTEMPTS` times.
    """
    ray = require_ray()
    from ray.exceptions import RayActorError, RayTaskError

    init = worker_init_args(suite, dataset, out, specs)
    todo = deque(units)
    lost: Counter[str] = Counter()
    with ray_session(address, workers) as session:
        actor_cls = ray.remote(EvalActor).options(
            num_cpus=1, max_restarts=0, max_task_retries=0, runtime_env=runtime_env()
        )
        starting: dict[Any, Any] = {}  # ready() ref -> actor
        busy: dict[Any, tuple[Any, str, Unit]] = {}  # run() ref -> (actor, key, unit)
        idle: list[Any] = []

        def start() -> None:
            actor = actor_cls.remote(session.board_name, *init)
            starting[actor.ready.remote()] = actor

        for _ in range(min(workers, len(todo))):
            start()
        try:
            while todo or busy:
                while idle and todo:
                    actor, (key, unit) = idle.pop(), todo.popleft()
                    busy[actor.run.remote(key, unit)] = (actor, key, unit)
                if not starting and not busy:  # every actor lost while starting
                    raise WorkerLostError("every Ray actor died before it could load")
                ready, _ = ray.wait([*starting, *busy], num_returns=1, timeout=POLL_S)
                for task, count in session.take().items():
                    tick(task, count)
                for ref in ready:
                    if ref in starting:
                        actor = starting.pop(ref)
                        try:
                            ray.get(ref)
                            idle.append(actor)
                        except RayActorError:  # died while loading (its node gone?)
                            lost["(loading)"] += 1
                            if lost["(loading)"] < ATTEMPTS * workers:
                                start()
                        continue
                    actor, key, unit = busy.pop(ref)
                    try:
                        rows = ray.get(ref)
                    except RayTaskError as exc:  # the suite's own error, as a local run raises
                        raise (exc.cause if isinstance(exc.cause, Exception) else exc) from None
                    except RayActorError as exc:  # its process or node died: retry the unit
                        lost[key] += 1
                        if lost[key] >= ATTEMPTS:
                            raise WorkerLostError(
                                f"unit {key} lost its Ray worker {ATTEMPTS} times; last: {exc}"
                            ) from exc
                        todo.appendleft((key, unit))
                        start()
                        continue
                    done(key, rows)
                    idle.append(actor)
        finally:
            for actor in [*idle, *starting.values(), *(a for a, _, _ in busy.values())]:
                ray.kill(actor)
