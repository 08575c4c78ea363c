"""Independent runs on a pool of worker processes (``spawn``: each worker imports the package
afresh, whatever threads the caller has started). One pool per process, kept for its later
calls, so that ``reproduce all`` pays the workers' start once rather than per chapter."""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

_POOL: tuple[int, ProcessPoolExecutor] | None = None


def _pool(workers: int) -> ProcessPoolExecutor:
    global _POOL
    if _POOL is None or _POOL[0] != workers:
        if _POOL is not None:
            _POOL[1].shutdown()
        _POOL = (
            workers,
            ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")),
        )
    return _POOL[1]


def map_completed(fn: Callable[[T], R], items: Sequence[T], workers: int) -> Iterator[tuple[T, R]]:
    """(item, fn(item)) for every item, in the order they finish; in this process when
    ``workers`` < 2 or there is one item. ``fn`` and the items must pickle; an exception
    raised by ``fn`` is raised here."""
    if workers < 2 or len(items) < 2:
        for item in items:
            yield item, fn(item)
        return
    futures = {_pool(workers).submit(fn, item): item for item in items}
    for future in as_completed(futures):
        yield futures[future], future.result()
