"""One progress bar over the futures of the whole cluster, advanced as each one finishes."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from distributed import Future, as_completed
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

# Called with (finished, total) after each future.
ProgressHook = Callable[[int, int], None]


def completed(
    futures: Sequence[Future],
    console: Console | None,
    description: str,
    on_progress: ProgressHook | None = None,
) -> Iterator[tuple[Future, Any]]:
    """Yields (future, result) in the order the futures finish, with a bar on ``console``.

    A future whose worker died is rerun by the scheduler and comes later; it is counted once.

    Args:
        futures: the submitted tasks.
        console: where the bar goes (None: no bar).
        description: the bar's label.
        on_progress: also told of every finished future.

    Raises:
        Exception: the first task's error, as raised on the worker.
    """
    columns = [
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
    ]
    with Progress(*columns, console=console, disable=console is None, transient=True) as bar:
        task = bar.add_task(description, total=len(futures))
        for done, (future, result) in enumerate(as_completed(futures, with_results=True), 1):
            bar.advance(task)
            if on_progress is not None:
                on_progress(done, len(futures))
            yield future, result
