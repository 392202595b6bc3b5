"""Batch solving on a cluster: partitions of a query file as tasks, answers in input order.

Each partition travels inside its task rather than as scattered data, so a partition whose
worker dies can be sent again and solved elsewhere; solving is deterministic, so the rerun
gives the same paths.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import Any

from distributed import Client, KilledWorker
from rich.console import Console

from .. import runtime
from ..query import Query, QueryError
from ..solve import solve_many
from .cluster import WorkersLost, worker_threads
from .progress import ProgressHook, completed

# Partitions per worker thread: enough to balance uneven queries and to lose little work when
# a worker dies, few enough that the per-task overhead (about a millisecond) stays small.
PARTITIONS_PER_THREAD = 4


def solve_partition(queries: Sequence[Query], labels: Sequence[str]) -> list[dict[str, Any]]:
    """Solves one partition on a worker; the answers in the partition's order.

    Raises:
        QueryError: the worker's runtime rejects a query, named by its ``FILE:LINE``.
    """
    rt = runtime.load()
    try:
        return solve_many(list(queries))
    except rt.QueryError:
        pass
    # Which query the runtime rejects, for the message (its exception type exists only where
    # the extension is loaded).
    for query, label in zip(queries, labels, strict=True):
        try:
            solve_many([query])
        except rt.QueryError as error:
            raise QueryError(f"{label}: {error}") from None
    raise AssertionError("a partition failed but none of its queries does")


def partitions(count: int, size: int) -> list[range]:
    """Consecutive index ranges of at most ``size`` that cover ``range(count)``."""
    if size <= 0:
        raise ValueError(f"partition size: must be positive, got {size}")
    return [range(start, min(start + size, count)) for start in range(0, count, size)]


def default_partition_size(count: int, threads: int) -> int:
    """Queries per partition for ``count`` queries on ``threads`` worker threads."""
    return max(1, math.ceil(count / (PARTITIONS_PER_THREAD * max(1, threads))))


def solve_queries(
    client: Client,
    queries: Sequence[Query],
    labels: Sequence[str],
    partition_size: int | None = None,
    console: Console | None = None,
    on_progress: ProgressHook | None = None,
) -> Iterator[dict[str, Any]]:
    """Solves queries on the cluster; yields the answers in input order as they become ready.

    An answer is yielded once its partition and every earlier one have come back, so a caller
    can write them out while later partitions are still running.

    Args:
        client: a client of the cluster.
        queries: validated queries.
        labels: where each query came from (``FILE:LINE``), for messages.
        partition_size: queries per task (default: PARTITIONS_PER_THREAD tasks per thread).
        console: where the progress bar goes (None: none).
        on_progress: told (partitions finished, partitions in all) after each partition.

    Raises:
        QueryError: a worker's runtime rejects a query.
        WorkersLost: a partition's workers kept dying (the scheduler's allowed failures).
    """
    _, threads = worker_threads(client)
    size = partition_size or default_partition_size(len(queries), threads)
    parts = partitions(len(queries), size)
    # pure=False: the answers carry timings, and hashing thousands of queries buys nothing.
    futures = [
        client.submit(
            solve_partition,
            list(queries[p.start : p.stop]),
            list(labels[p.start : p.stop]),
            pure=False,
        )
        for p in parts
    ]
    index = {future.key: i for i, future in enumerate(futures)}
    ready: dict[int, list[dict[str, Any]]] = {}
    following = 0
    description = f"solve {len(queries)} queries in {len(parts)} partitions"
    try:
        for future, answers in completed(futures, console, description, on_progress):
            ready[index[future.key]] = answers
            while following in ready:
                yield from ready.pop(following)
                following += 1
    except KilledWorker as error:
        raise WorkersLost(f"workers kept dying while solving ({error})") from None
    finally:
        client.cancel(futures)
