"""derive.parallel: jobs side by side, and followers started on the results they need."""

from __future__ import annotations

import functools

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
