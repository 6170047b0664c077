"""The conformance matrix on dask.distributed (``eulerlab matrix --scheduler``; the dask extra).

:class:`DaskPool` runs the matrix's jobs (one per (adapter, convention) cell) as tasks on a cluster,
the longest first (task priorities). A worker that dies, as when an adapter's process takes it down,
loses only its running tasks: the scheduler reruns them elsewhere, and a cell whose task has killed
``distributed.scheduler.allowed-failures`` workers (default 3) is reported as failed, the rest of the
run going on; a cluster left with no worker at all fails the cells still waiting after a minute
rather than hang. While it runs, a cluster object in this process (``--scheduler local``) does not
close the nanny of a worker that is slow to come back (see :data:`LOST_WORKER_TIMEOUT`).
:class:`BuildAdapters` builds the native adapters the run needs once on each worker as
it starts (a no-op where they are built already, as on one machine).
"""

from __future__ import annotations

import math
import time
import uuid
from collections.abc import Callable
from typing import Any

import dask
from distributed import Client, KilledWorker, LocalCluster, as_completed
from distributed.diagnostics.plugin import WorkerPlugin

from .. import adapters
from .._dask import scheduler_client
from ..targets import describe
from ._cells import CellFailure

__all__ = ["LOST_WORKER_TIMEOUT", "BuildAdapters", "DaskPool", "connect"]

#: How long a ``LocalCluster`` waits for a lost worker to re-register before it closes that worker's
#: nanny, while the matrix runs. Dask's default, 15 s, is shorter than a restart on a loaded machine
#: (measured 2026-12-24, 2 cores at load 4: a worker killed by its cell registered again after 15 s,
#: and the cluster closed its nanny just then, leaving one worker for the rest of the run); the
#: nannies' restarts are what keeps a matrix going when a cell kills its worker.
LOST_WORKER_TIMEOUT = "10 minutes"


class BuildAdapters(WorkerPlugin):
    """Builds the native adapters ``names`` on each worker when it starts (and on workers that join
    later). An adapter whose toolchain a worker lacks stays unbuilt; its cells report why."""

    name = "eulerlab-build-adapters"

    def __init__(self, names: list[str]):
        self.names = names

    def setup(self, worker: Any) -> None:
        for name in self.names:
            try:
                adapters.build(name)
            except Exception:  # noqa: BLE001 - a missing toolchain: the cell says so when it runs
                pass


def connect(address: str | None, workers: int | None) -> tuple[Client, LocalCluster | None]:
    """A client of the scheduler at ``address``, or (``"local"`` or None) of a new ``LocalCluster`` of
    ``workers`` single-threaded processes: (client, the cluster to close or None)."""
    if address is None or address == "local":
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        return Client(cluster), cluster
    return scheduler_client(address, default=True), None


class DaskPool:
    """The matrix's job runner on a dask.distributed ``client`` (the interface of ``matrix._Pool``).

    A cluster left with no worker for ``no_workers_for`` seconds while cells wait (every worker
    gone, none restarted) fails the cells not done, naming why, instead of waiting for ever."""

    def __init__(self, client: Client, native: list[str], *, no_workers_for: float = 60.0):
        self.client = client
        self.no_workers_for = no_workers_for
        if native:
            client.register_plugin(BuildAdapters(native))

    def close(self) -> None:
        """Nothing to stop: the client belongs to the caller."""

    def run(self, jobs: list[Any], done: Callable[[Any, Any], None]) -> None:
        """Submit every job (the first with the highest priority) and hand each result, or a cell
        failure naming the exception, to ``done`` as it finishes."""
        run = uuid.uuid4().hex[:8]
        futures = {self.client.submit(job.fn, *job.args, key=f"eulerlab-{run}-{i}-{'-'.join(job.key)}",
                                      priority=len(jobs) - i, pure=False): job for i, job in enumerate(jobs)}
        waiting = as_completed(futures)
        alone = _Alone(self.client, self.no_workers_for)
        with dask.config.set({"distributed.deploy.lost-worker-timeout": LOST_WORKER_TIMEOUT}):
            try:
                while not waiting.is_empty():
                    ready = waiting.next_batch(block=False)
                    for future in ready:
                        done(futures.pop(future), _result(future))
                    if ready:
                        continue
                    if alone.given_up():
                        self.client.cancel(list(futures))
                        for job in futures.values():
                            done(job, CellFailure(reason=alone.reason))
                        return
                    time.sleep(0.1)
            except BaseException:
                self.client.cancel(list(futures))
                raise


def _result(future: Any) -> Any:
    """A finished task's result, or the cell failure that names what went wrong."""
    try:
        return future.result()
    except KilledWorker as exc:
        return CellFailure(reason=f"its task killed the workers it ran on ({exc})")
    except Exception as exc:  # noqa: BLE001 - the job's own error: that cell fails, not the run
        return CellFailure(reason=f"the job raised {describe(exc)}")


class _Alone:
    """Whether a cluster has had no worker for ``limit`` seconds (the scheduler asked at most once a
    second)."""

    def __init__(self, client: Client, limit: float):
        self.client, self.limit = client, limit
        self.since: float | None = None  # when the workers were last seen gone
        self.asked = -math.inf
        self.reason = f"the cluster had no worker left for {limit:g} s (every worker gone and none restarted)"

    def given_up(self) -> bool:
        now = time.monotonic()
        if now - self.asked < 1.0:
            return False
        self.asked = now
        if self.client.scheduler_info().get("workers"):
            self.since = None
        elif self.since is None:
            self.since = now
        return self.since is not None and now - self.since > self.limit
