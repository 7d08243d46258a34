"""Progress counted in items, from tasks that report how far they have got.

A long task (an evaluation unit of many items, a dataset shard of many samples) runs in
another process or on another machine. While it runs it sends its *running* count, the items
it has finished so far (:class:`Reporter`, at most every ``interval`` seconds); when it ends,
its true total is known. :class:`Counts` turns both into increments of one progress bar, so a
100-item run moves item by item instead of sitting at 0% and jumping by a whole unit. Counts
are keyed by task: a task that is retried after its worker was lost starts again from 0 and
is not counted twice, and a report that arrives after the task's result is ignored.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable
from typing import Any

Update = Callable[[int], Any]  # a tqdm bar's update
Send = Callable[[Hashable, int], Any]  # (task key, running count)


class Counts:
    """Running counts per task, shown as one total through ``update``.

    Args:
        update: Called with each increment (may be negative once, if a task reported more
            items than its result holds).
    """

    def __init__(self, update: Update) -> None:
        self._update = update
        self._shown: dict[Hashable, int] = {}
        self._finished: set[Hashable] = set()

    def report(self, key: Hashable, count: int) -> None:
        """Task ``key`` has finished ``count`` items so far (a retry restarts from 0)."""
        if key in self._finished:
            return
        shown = self._shown.get(key, 0)
        if count > shown:
            self._shown[key] = count
            self._update(count - shown)

    def finish(self, key: Hashable, total: int) -> None:
        """Task ``key`` ended with ``total`` items; its later reports are ignored."""
        if key in self._finished:
            return
        self._finished.add(key)
        shown = self._shown.pop(key, 0)
        if total != shown:
            self._update(total - shown)


class Reporter:
    """The task side: counts items and sends the running count, at most every ``interval`` s.

    It has a tqdm-like :meth:`update`, so it can stand in for a bar (``make_shard``'s).

    Args:
        key: The task's key.
        send: Where the running count goes (a queue's put, a Ray actor's method).
        interval: Seconds between two sends; the last count is sent by :meth:`flush`.
    """

    def __init__(self, key: Hashable, send: Send, interval: float = 0.2) -> None:
        self.key, self._send, self._interval = key, send, interval
        self.count, self._sent, self._last = 0, 0, time.monotonic()

    def update(self, n: int = 1) -> None:
        """``n`` more items done."""
        self.count += n
        if time.monotonic() - self._last >= self._interval:
            self.flush()

    def flush(self) -> None:
        """Sends the running count if it changed since the last send."""
        if self.count != self._sent:
            self._send(self.key, self.count)
            self._sent, self._last = self.count, time.monotonic()
