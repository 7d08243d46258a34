"""Ray, the optional backend of ``evaluate`` and ``generate`` (``pip install -e '.[ray]'``).

Ray is imported only here and only when a run asks for it (:func:`require_ray`), so the
default set-up does not need it; without it the error names the extra to install.
:func:`ray_session` connects for the length of one run: to the cluster the caller is
already connected to, to ``address``, or to a local instance it starts and stops. Each
session holds a progress board, a small actor (no CPU) that tasks send their running item
counts to (:class:`~s2g_bench.progress.Reporter`); the driver takes them every quarter of a
second. :func:`run_tasks` runs stateless jobs (``generate``'s shards) as Ray tasks, retried
where their worker was lost; ``evaluate``'s units run on actors that hold loaded policies
(:mod:`s2g_bench.bench.ray_backend`).

Workers get the driver's ``S2G_*``, ``MUJOCO_GL`` and OpenMP thread count
(:func:`runtime_env`), so a cluster sees the same project folders and rendering backend and
computes the floats a local run computes; every node must see the paths the run names (the
dataset, ``S2G_ROOT``), as on a shared file system.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable, Hashable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from s2g_bench.errors import S2GError
from s2g_bench.progress import Counts, Reporter, Send

EXTRA = "ray"
POLL_S = 0.25  # how often the driver takes the board's counts


class MissingExtraError(S2GError, ImportError):
    """An optional part was asked for and its extra is not installed."""


class WorkerLostError(S2GError, RuntimeError):
    """A task lost its worker (process or node) more times than it is retried."""


def require_ray() -> Any:
    """The ``ray`` module, or :class:`MissingExtraError` naming the extra that installs it."""
    try:
        import ray
    except ImportError as exc:
        raise MissingExtraError(
            f"the Ray backend needs the optional extra {EXTRA!r}, which is not installed: "
            f"pip install -e '.[{EXTRA}]' (or leave out --backend ray)"
        ) from exc
    return ray


def omp_threads() -> str:
    """``OMP_NUM_THREADS`` as a process of this machine sees it: the variable, or OpenMP's
    default when it is unset (the CPUs this process may run on)."""
    return os.environ.get("OMP_NUM_THREADS") or str(len(os.sched_getaffinity(0)))


def runtime_env() -> dict[str, Any]:
    """The driver's ``S2G_*`` and ``MUJOCO_GL`` variables and its OpenMP thread count, for
    every worker. Ray starts workers with ``OMP_NUM_THREADS=1``, and Whisper's decoding
    (CTranslate2) depends on it even at one ASR thread, so without the driver's count a
    cascade's transcripts could differ from a local run's."""
    keep = {k: v for k, v in os.environ.items() if k.startswith("S2G_") or k == "MUJOCO_GL"}
    return {"env_vars": {**keep, "OMP_NUM_THREADS": omp_threads()}}


class _Board:
    """The progress board actor: the highest running count reported per task key."""

    def __init__(self) -> None:
        self.counts: dict[Hashable, int] = {}

    def tick(self, key: Hashable, count: int) -> None:
        self.counts[key] = max(count, self.counts.get(key, 0))

    def take(self) -> dict[Hashable, int]:
        counts, self.counts = self.counts, {}
        return counts


_BOARDS: dict[str, Any] = {}  # board name -> actor handle, in each worker


def board_sender(name: str) -> Send:
    """In a worker: a :data:`~s2g_bench.progress.Send` to the session's board (fire and
    forget: a lost message only delays the bar, the task's result sets it right)."""

    def send(key: Hashable, count: int) -> None:
        ray = require_ray()
        if name not in _BOARDS:
            _BOARDS[name] = ray.get_actor(name)
        _BOARDS[name].tick.remote(key, count)

    return send


class RaySession:
    """A connected Ray with its progress board (made by :func:`ray_session`)."""

    def __init__(self, ray: Any) -> None:
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        self.ray = ray
        self.board_name = f"s2g-progress-{uuid.uuid4().hex[:12]}"
        here = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=False)
        self._board = (
            ray.remote(num_cpus=0)(_Board)
            .options(name=self.board_name, scheduling_strategy=here)  # lives as long as we do
            .remote()
        )

    def take(self) -> dict[Hashable, int]:
        """The running counts reported since the last call (none if the board is lost)."""
        try:
            return self.ray.get(self._board.take.remote())
        except self.ray.exceptions.RayError:
            return {}

    def close(self) -> None:
        self.ray.kill(self._board)


@contextmanager
def ray_session(address: str | None, num_cpus: int) -> Iterator[RaySession]:
    """Ray for one run.

    Args:
        address: A cluster's address (``ray start --head`` prints it; ``"auto"`` finds a
            local one); None starts a local instance, stopped at the end.
        num_cpus: CPUs of a local instance.

    Raises:
        MissingExtraError: Ray is not installed.
    """
    ray = require_ray()
    ours = not ray.is_initialized()
    if ours:
        kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": "WARNING"}
        if address is None:
            kwargs["num_cpus"] = num_cpus
        ray.init(address=address, **kwargs)
    session = RaySession(ray)
    try:
        yield session
    finally:
        session.close()
        if ours:
            ray.shutdown()


def _task(fn: Callable[..., Any], board: str, key: Hashable, args: tuple) -> Any:
    reporter = Reporter(key, board_sender(board))
    result = fn(*args, reporter)
    reporter.flush()
    return result


def run_tasks(
    fn: Callable[..., Any],
    jobs: Sequence[tuple],
    totals: Sequence[int],
    done: Callable[[int, Any], Any],
    update: Callable[[int], Any],
    address: str | None = None,
    num_cpus: int | None = None,
    retries: int = 3,
) -> None:
    """``fn(*job, reporter)`` for every job as a Ray task of one CPU, results handed to
    ``done(index, result)`` in this process as they come.

    ``reporter`` has a tqdm-like ``update(n)``; the items it counts go to ``update`` as they
    are reported, and each job counts ``totals[index]`` items once it is done. A job whose
    worker is lost is retried ``retries`` times (Ray's task retries) and counted once.

    Raises:
        WorkerLostError: a job lost its worker more than ``retries`` times.
    """
    ray = require_ray()
    from ray.exceptions import RayError, RayTaskError

    remote = ray.remote(_task).options(
        num_cpus=1, max_retries=retries, retry_exceptions=False, runtime_env=runtime_env()
    )
    counts = Counts(update)
    with ray_session(address, num_cpus or os.cpu_count() or 1) as session:
        refs = {remote.remote(fn, session.board_name, i, job): i for i, job in enumerate(jobs)}
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1, timeout=POLL_S)
            for key, count in session.take().items():
                counts.report(key, count)
            for ref in ready:
                i = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except RayTaskError as exc:  # the job's own error, as the local run raises it
                    raise (exc.cause if isinstance(exc.cause, Exception) else exc) from None
                except RayError as exc:  # its worker or node lost more than `retries` times
                    raise WorkerLostError(f"job {i} lost its Ray worker: {exc}") from exc
                done(i, result)
                counts.finish(i, totals[i])
