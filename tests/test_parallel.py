"""derive.parallel: jobs side by side, and followers started on the results they need."""

from __future__ import annotations

import functools
import multiprocessing
from pathlib import Path

import pytest

from derive import parallel


def _numbers(*values: int) -> list[int]:
    return list(values)


def _sum_of(done: list[parallel.Done]) -> parallel.Job:
    total = sum(v for d in done for v in d.functions)
    return parallel.Job("sum", functools.partial(_numbers, total, len(done)))


@pytest.mark.parametrize("processes", ["1", "2"])
def test_followers_get_the_results_they_need(
    processes: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(parallel.JOBS_VARIABLE, processes)
    jobs = [
        parallel.Job(name, functools.partial(_numbers, v))
        for name, v in (("a", 1), ("b", 20), ("c", 300))
    ]
    follower = parallel.Follower(frozenset({"a", "c"}), _sum_of)
    done = parallel.run(jobs, [follower])
    assert [d.name for d in done] == ["a", "b", "c", "sum"]
    assert done[-1].functions == [301, 2]


# set by the follower of test_a_ready_follower_starts_before_the_jobs_still_queued; the
# forked workers inherit it, so a job can wait until the follower has run
_FOLLOWER_RAN = multiprocessing.Event()


def _logged(log: str, name: str, wait_for_follower: bool = False) -> list[int]:
    with open(log, "a", encoding="utf-8") as file:
        file.write(name + "\n")
    if wait_for_follower and not _FOLLOWER_RAN.wait(timeout=60):
        raise TimeoutError("the follower never ran")
    return []


def _logged_follower(log: str, done: list[parallel.Done]) -> parallel.Job:
    return parallel.Job("follower", functools.partial(_follower_body, log))


def _follower_body(log: str) -> list[int]:
    _logged(log, "follower")
    _FOLLOWER_RAN.set()
    return []


def test_a_ready_follower_starts_before_the_jobs_still_queued(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # "slow" holds one process until the follower has run: with every job queued at once the
    # follower would start after "late"
    monkeypatch.setenv(parallel.JOBS_VARIABLE, "2")
    log = str(tmp_path / "started")
    _FOLLOWER_RAN.clear()
    jobs = [
        parallel.Job("first", functools.partial(_logged, log, "first")),
        parallel.Job("slow", functools.partial(_logged, log, "slow", True)),
        parallel.Job("next", functools.partial(_logged, log, "next")),
        parallel.Job("late", functools.partial(_logged, log, "late")),
    ]
    follower = parallel.Follower(frozenset({"first"}), functools.partial(_logged_follower, log))
    done = parallel.run(jobs, [follower])
    assert [d.name for d in done] == ["first", "slow", "next", "late", "follower"]
    started = Path(log).read_text(encoding="utf-8").split()
    assert started.index("follower") < started.index("late")
