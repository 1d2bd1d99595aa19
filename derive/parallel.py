"""Independent derivation jobs run side by side on forked worker processes (the symbolic
work is pure Python, so threads would not overlap). Each job is deterministic, so the
functions are the same as from one process; the results come back in job order."""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass

from derive.optimise.cse import OptimizedFunction, Stopwatch

JOBS_VARIABLE = "DHGEN_JOBS"  # worker processes; 1 derives in this process


@dataclass(frozen=True)
class Job:
    """A named piece of derivation: `build()` returns its functions."""

    name: str
    build: Callable[[], list[OptimizedFunction]]


@dataclass(frozen=True)
class Done:
    """A job's functions, its wall time and the time its CSE and op counting took."""

    name: str
    functions: list[OptimizedFunction]
    seconds: float
    optimising: float


def workers() -> int:
    """DHGEN_JOBS when set, else the number of processors (at most 2 help: see run)."""
    text = os.environ.get(JOBS_VARIABLE)
    if text is not None:
        try:
            return max(1, int(text))
        except ValueError as exc:
            raise ValueError(f"{JOBS_VARIABLE}: expected a whole number, got {text!r}") from exc
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1


@dataclass(frozen=True)
class Follower:
    """A job made from the results of the jobs it needs (by name), started as soon as they
    are done; its build must pickle (a module-level function and picklable arguments)."""

    needs: frozenset[str]
    make: Callable[[list[Done]], Job]


def run(jobs: Sequence[Job], followers: Sequence[Follower] = ()) -> list[Done]:
    """Every job's result, then every follower's, in order; the jobs run on workers() forked
    processes, one job per free process: a follower whose needs are done first, else the
    next job in the order given (list the longest first). Here when workers() is 1."""
    count = min(workers(), len(jobs))
    if count <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        done = [timed(job) for job in jobs]
        return done + [timed(f.make([d for d in done if d.name in f.needs])) for f in followers]
    _PENDING[:] = jobs
    try:
        context = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(max_workers=count, mp_context=context) as pool:
            return _scheduled(pool, len(jobs), followers, count)
    finally:
        _PENDING.clear()


def _scheduled(
    pool: ProcessPoolExecutor, jobs: int, followers: Sequence[Follower], count: int
) -> list[Done]:
    """run's results from `pool`, with one job more submitted than processes (so that a free
    process never waits for this loop) and no more: the pool runs its queue in order, so a
    follower queued behind every job would start last."""
    queue = list(range(jobs))
    waiting = dict(enumerate(followers, start=jobs))
    ready: list[tuple[int, Job]] = []  # followers whose needs are done
    futures: dict[Future[Done], int] = {}
    results: dict[int, Done] = {}
    while queue or ready or futures:
        while len(futures) <= count and (ready or queue):
            if ready:
                index, job = ready.pop(0)
                futures[pool.submit(timed, job)] = index
            else:
                index = queue.pop(0)
                futures[pool.submit(_run_pending, index)] = index
        finished, _ = wait(futures, return_when=FIRST_COMPLETED)
        for future in finished:
            results[futures.pop(future)] = future.result()
        names = {d.name for d in results.values()}
        for index, follower in list(waiting.items()):
            if follower.needs <= names:
                needed = [d for _, d in sorted(results.items()) if d.name in follower.needs]
                ready.append((index, follower.make(needed)))
                del waiting[index]
    if waiting:
        raise ValueError("a follower needs a job that is not run")
    return [results[i] for i in sorted(results)]


# the jobs of the current run, inherited by the forked workers (closures do not pickle)
_PENDING: list[Job] = []


def _run_pending(index: int) -> Done:
    return timed(_PENDING[index])


def timed(job: Job) -> Done:
    """The job run here, with its wall time and CSE time."""
    start = time.perf_counter()
    before = Stopwatch.seconds
    functions = job.build()
    return Done(job.name, functions, time.perf_counter() - start, Stopwatch.seconds - before)
