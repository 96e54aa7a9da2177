"""Job and answer_ready: work in a worker thread, its answer (or its exception), and when the tree may take it."""

from __future__ import annotations

import threading

import pytest

from btnav.behaviours.background import Job, answer_ready
from btnav.behaviours.obstacles import modelled_replan_s


def test_a_job_answers_in_a_worker():
    """result() waits for the worker and gives its answer."""
    job = Job(lambda: threading.current_thread().name, submitted_s=2.0, modelled_s=0.5)
    assert job.result() == "btnav-job" and job.done() and job.due_s == 2.5


def test_a_jobs_exception_comes_out_of_result():
    """What the worker raised is raised where the answer is taken."""

    def fail() -> None:
        raise ValueError("no route")

    job = Job(fail, 0.0, 0.0)
    with pytest.raises(ValueError, match="no route"):
        job.result()


def test_on_a_simulated_clock_the_answer_is_due_at_the_modelled_time():
    """Simulated: ready once the modelled time has passed, whether the worker has finished or not."""
    release = threading.Event()
    job = Job(release.wait, submitted_s=1.0, modelled_s=0.2)
    assert not answer_ready(job, 1.15, wall_clock=False) and answer_ready(job, 1.2, wall_clock=False)
    assert not answer_ready(job, 100.0, wall_clock=True)  # a wall clock waits for the worker itself
    release.set()
    job.result()
    assert answer_ready(job, 0.0, wall_clock=True) and not answer_ready(None, 5.0, wall_clock=False)


def test_the_modelled_replan_time_grows_with_the_key_points():
    """A few key points answer within a tick (50 ms); a hundred take a few tenths of a second, as measured."""
    assert modelled_replan_s(5, 400) < 0.05
    assert 0.2 < modelled_replan_s(100, 3600) < 1.0
