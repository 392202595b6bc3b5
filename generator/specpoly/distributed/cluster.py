"""Where distributed work runs: a Dask scheduler's address, or a local cluster for one command."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from distributed import Client, LocalCluster

from . import DEFAULT_TIMEOUT

LOCAL = "local"


class ClusterError(Exception):
    """A cluster that cannot be used: a bad address, no scheduler, no workers; names the address."""


class WorkersLost(ClusterError):
    """A task given up because its workers kept dying (the scheduler's allowed failures)."""


@dataclass(frozen=True)
class ClusterAddress:
    """A parsed ``--dask`` value.

    Attributes:
        text: the value as given.
        local_workers: for ``local:N`` (or ``local``, one worker per core), N; None for the
            address of a running scheduler such as ``tcp://host:8786``.
    """

    text: str
    local_workers: int | None = None

    @classmethod
    def parse(cls, text: str) -> ClusterAddress:
        """Reads ``local``, ``local:N`` or a scheduler address.

        Raises:
            ClusterError: for an empty value or a bad worker count.
        """
        text = text.strip()
        if not text:
            raise ClusterError("expected a scheduler address or local:N")
        if text == LOCAL:
            return cls(text, os.cpu_count() or 1)
        if text.startswith(LOCAL + ":"):
            count = text.removeprefix(LOCAL + ":")
            if not count.isdigit() or int(count) < 1:
                raise ClusterError(f"{text}: local:N needs a positive number of workers N")
            return cls(text, int(count))
        return cls(text)

    @property
    def is_local(self) -> bool:
        """Whether the command starts its own cluster."""
        return self.local_workers is not None


@contextmanager
def connect(
    address: ClusterAddress, timeout: float = DEFAULT_TIMEOUT, threads_per_worker: int = 1
) -> Iterator[Client]:
    """A client of the cluster, closed (with the local cluster, if any) on exit.

    Args:
        address: where to run.
        timeout: seconds to reach the scheduler and to see its first worker.
        threads_per_worker: for a local cluster; each worker is its own process.

    Raises:
        ClusterError: naming the address when the scheduler cannot be reached in time or has no
            workers.
    """
    if address.is_local:
        # Processes, not threads: a worker that dies takes only its own tasks with it, and the
        # tests kill one to show that its tiles are run again.
        with (
            LocalCluster(
                n_workers=address.local_workers,
                threads_per_worker=threads_per_worker,
                processes=True,
                # Any free port: two commands at once must not fight over the usual 8787.
                dashboard_address=":0",
            ) as cluster,
            Client(cluster, timeout=timeout) as client,
        ):
            yield client
        return
    try:
        client = Client(address.text, timeout=timeout)
    except (OSError, TimeoutError):
        # Dask retries a refused connection until the timeout, so the cause is always a timeout.
        raise ClusterError(
            f"{address.text}: cannot reach the scheduler within {timeout:g} s"
        ) from None
    except ValueError as error:
        raise ClusterError(f"{address.text}: not a scheduler address ({error})") from None
    with client:
        try:
            client.wait_for_workers(1, timeout=timeout)
        except TimeoutError:
            raise ClusterError(
                f"{address.text}: the scheduler has no workers after {timeout:g} s"
            ) from None
        yield client


def worker_threads(client: Client) -> tuple[int, int]:
    """The cluster's workers and their threads (task slots) in all, right now."""
    threads = client.nthreads()
    return len(threads), sum(threads.values())
