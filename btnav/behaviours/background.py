"""Work that must not freeze the tick (a replan of many key points takes seconds on a Pi B+): py_trees'
action idiom, a :class:`Job` submitted in ``initialise`` and polled in ``update``.

Whether a job's answer may be taken on a tick is an input of the tree, like a sensor reading: the runner
decides it before the tick (:func:`answer_ready`) and writes it in the frame (``/planner/answered``), the
trace records it, and replay feeds it back. On a robot (a wall clock) the answer is ready once the worker
is done, so no tick waits for it; in a simulation the answer is ready when the job's modelled mission
time has passed, and the behaviour then waits for the worker: the same seed gives the same run whatever
the threads do. Replay waits for its own worker on the recorded tick, and rebuilds every command.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, Generic, TypeVar

__all__ = ["Job", "answer_ready"]

T = TypeVar("T")


class Job(Generic[T]):
    """``work()`` running in a worker thread, submitted at mission time ``submitted_s`` and expected to
    take ``modelled_s`` of it (what a simulated run charges for it)."""

    def __init__(self, work: Callable[[], T], submitted_s: float, modelled_s: float) -> None:
        self.submitted_s = submitted_s
        self.due_s = submitted_s + modelled_s
        self._finished = threading.Event()
        self._result: T | None = None
        self._error: BaseException | None = None
        threading.Thread(target=self._run, args=(work,), name="btnav-job", daemon=True).start()

    def _run(self, work: Callable[[], T]) -> None:
        try:
            self._result = work()
        except BaseException as exc:  # handed to whoever takes the answer
            self._error = exc
        finally:
            self._finished.set()

    def done(self) -> bool:
        """True once the worker has finished (whether it answered or raised)."""
        return self._finished.is_set()

    def result(self) -> T:
        """The answer, waiting for the worker if it is still at it; the worker's exception is raised here."""
        self._finished.wait()
        if self._error is not None:
            raise self._error
        return self._result  # type: ignore[return-value]


def answer_ready(job: Job[Any] | None, now_s: float, wall_clock: bool) -> bool:
    """Whether the tree may take ``job``'s answer on the tick at mission time ``now_s``: once the worker is
    done on a wall clock, once the modelled time has passed on a simulated one."""
    if job is None:
        return False
    return job.done() if wall_clock else now_s >= job.due_s
