"""One place that turns ``--scheduler`` / ``--workers`` into an executor (issue 14: Dask as the engine).

The library takes a plain ``map``-like executor, ``executor.map(func, items)`` yielding ``func(item)`` in the
order of ``items``; only this module knows about Dask, and it imports Dask only when a Dask scheduler is
asked for, so a small run never loads it.

- no option, or ``--scheduler threads``: in-process, the builtin ``map``; no Dask, no cluster (the compiled
  kernels still use their own threads);
- ``--workers N``: a ``dask.distributed.LocalCluster`` of N worker processes, one thread each (N at most
  :data:`WORKERS_PER_CORE` = 4 times ``os.cpu_count()``: more would only oversubscribe the cores);
- ``--scheduler processes``: the same, N = ``--workers`` or the number of cores;
- ``--scheduler threads --workers N``: a LocalCluster of N workers inside this process (``processes=False``);
- ``--scheduler tcp://HOST:PORT``: a running cluster (``dask scheduler`` and ``dask worker``), whose workers
  must be able to import this package.

Each Dask task is given ``task_threads = 1`` compiled-kernel threads (the workers share the cores, not
the threads inside one task); in-process runs keep the kernels' default (all cores).
"""

import os
import re
import sys

from orbits.base.errors import InputError

SCHEDULERS = ("threads", "processes", "tcp://HOST:PORT")
#: Local workers allowed per core (issue 19): a LocalCluster of more than this many times ``os.cpu_count()``
#: workers only oversubscribes the cores (each worker is a process of ~0.2-0.6 GB with its own files open);
#: ``--workers 10000`` would start thousands of processes. A running cluster (tcp://) has its own workers.
WORKERS_PER_CORE = 4
#: Longest --scheduler text (a host name is at most 253 characters, plus scheme and port).
MAX_SCHEDULER_CHARS = 300


def max_workers():
    """The largest --workers of a local cluster: :data:`WORKERS_PER_CORE` x the cores of this machine."""
    return WORKERS_PER_CORE * (os.cpu_count() or 1)
_ADDRESS = re.compile(r"^tcp://[A-Za-z0-9_.\-\[\]:]+:(\d{1,5})$")


def add_arguments(parser):
    """Add ``--scheduler`` and ``--workers`` to a command's parser."""
    parser.add_argument("--scheduler", default=None, metavar="threads|processes|tcp://HOST:PORT",
                        help="threads (default: in-process, no Dask), processes (Dask LocalCluster of worker "
                             "processes) or the address of a running Dask scheduler")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="start a Dask LocalCluster of N workers (processes unless --scheduler threads), "
                             f"1..{WORKERS_PER_CORE} x the cores ({max_workers()} here); the output is byte-identical "
                             "to one process. On any measurement file, this toolkit's or a full-measurement one "
                             "(LISA Instrument's layout: the workers read their own windows of it, memory "
                             "independent of its length)")


class InProcess:
    """The default: ``map`` in this process; nothing to start or stop."""

    name = "in-process"
    n_workers = 1
    task_threads = None

    def map(self, func, items):
        return map(func, items)

    def share(self, obj):
        """Large read-only inputs of many tasks: in-process they are simply shared."""
        return obj

    def describe(self):
        return {"scheduler": self.name, "workers": 1}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class DaskExecutor:
    """A ``dask.distributed.Client`` (on a LocalCluster it started, or on a running scheduler) as a map."""

    task_threads = 1

    def __init__(self, name, address=None, n_workers=None, processes=True, timeout=10.0):
        self.name = name
        self.timeout = timeout
        self.address = address
        self.n_workers = n_workers
        self.processes = processes
        self.client = None
        self.cluster = None

    def __enter__(self):
        try:
            import logging

            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError(f"--scheduler {self.name} needs dask.distributed (pip install distributed)") from None
        try:
            if self.address is None:
                if self.processes:
                    _quiet_resource_tracker()
                self.cluster = LocalCluster(n_workers=self.n_workers, threads_per_worker=1, processes=self.processes,
                                            dashboard_address=":0",  # any free port: clusters side by side
                                            silence_logs=logging.CRITICAL)  # a worker losing its scheduler at Ctrl-C logs ERRORs
                self.client = Client(self.cluster)
            else:
                self.client = Client(self.address, timeout=f"{self.timeout}s")
                self.n_workers = len(self.client.scheduler_info().get("workers", {}))
        except (OSError, TimeoutError) as exc:
            self.__exit__(None, None, None)
            raise InputError(f"--scheduler {self.address or self.name}: cannot start or reach the Dask "
                             f"scheduler: {exc}") from None
        return self

    def map(self, func, items):
        """Yield ``func(item)`` for every item, in the order of the items, computed on the cluster.

        At most ``in_flight`` tasks (3 per worker, at least 4) are submitted or held at a time: a new one is
        submitted as the oldest result is taken, so the workers stay busy while the results waiting for
        the client (e.g. chunks of a time series to be written in order) stay bounded in memory.
        """
        from collections import deque

        in_flight = max(4, 3 * (self.n_workers or 1))
        pending = deque()
        items = iter(items)
        try:
            for item in items:
                pending.append(self.client.submit(func, item, pure=False))
                if len(pending) >= in_flight:
                    yield _take(pending)
            while pending:
                yield _take(pending)
        finally:
            for future in pending:
                future.cancel()

    def share(self, obj):
        """Send a large read-only object (e.g. a light-time provider) to every worker once; the returned
        future stands for it inside the items of :meth:`map` (Dask resolves it on the worker)."""
        return self.client.scatter(obj, broadcast=True, hash=False)

    def describe(self):
        return {"scheduler": self.address or self.name, "workers": self.n_workers}

    def __exit__(self, *exc):
        import gc
        import logging

        interrupted = bool(exc) and exc[0] is not None and not issubclass(exc[0], Exception)
        if interrupted:
            # Ctrl-C or SIGTERM: the cluster is torn down mid-task, and the complaints of its scheduler and of
            # asyncio about the tasks it loses would add lines to the one line the front door prints
            logging.disable(logging.CRITICAL)
        try:
            if self.client is not None:
                self.client.close()
                self.client = None
            if self.cluster is not None:
                self.cluster.close()
                self.cluster = None
            if interrupted:
                gc.collect()  # asyncio reports its unretrieved task errors when the tasks are collected
        finally:
            if interrupted:
                logging.disable(logging.NOTSET)
        return False


def _quiet_resource_tracker():
    """Start multiprocessing's resource tracker (the process that unlinks the semaphores of worker processes that
    died without doing it) with its stderr on /dev/null, before a LocalCluster of processes starts it with ours.

    Ctrl-C while the cluster is still starting (its worker processes spawned, their semaphores not yet handed
    over) leaves semaphores for the tracker to clean up, which it does, with a ``UserWarning: resource_tracker:
    There appear to be 1 leaked semaphore objects`` on its stderr after ``tqtdi: interrupted``: a second line
    where the front door promises one (seen under load, when the cluster takes longer than usual to start).
    The tracker still cleans up; only its message goes. A tracker already running is left as it is."""
    from multiprocessing import resource_tracker

    tracker = resource_tracker._resource_tracker
    if getattr(tracker, "_fd", None) is not None:
        return
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 2)
            resource_tracker.ensure_running()
        finally:
            os.dup2(saved, 2)
            os.close(null)
    finally:
        os.close(saved)


def _take(pending):
    future = pending.popleft()
    result = future.result()
    future.release()
    return result


def open_executor(scheduler=None, workers=None, timeout=10.0):
    """The executor for ``--scheduler`` / ``--workers`` (module docstring); use it as a context manager.

    timeout [s]: how long to wait for a running scheduler (tcp://) to answer.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"--workers {workers!r}: must be a positive integer")
    if workers is not None and workers > max_workers():
        raise InputError(f"--workers {workers}; allowed: 1 to {max_workers()} ({WORKERS_PER_CORE} x the "
                         f"{os.cpu_count() or 1} cores of this machine); for more, start a Dask cluster and give "
                         "--scheduler tcp://HOST:PORT")
    if scheduler is not None and (not isinstance(scheduler, str) or len(scheduler) > MAX_SCHEDULER_CHARS):
        shown = repr(scheduler[:40]) + "..." if isinstance(scheduler, str) else repr(scheduler)
        raise InputError(f"--scheduler {shown} ({len(scheduler) if isinstance(scheduler, str) else '?'} characters); "
                         f"allowed: {', '.join(SCHEDULERS)}, at most {MAX_SCHEDULER_CHARS} characters")
    if scheduler is None or scheduler == "threads":
        if workers is None:
            return InProcess()
        name = "processes" if scheduler is None else "threads"
        return DaskExecutor(f"LocalCluster({workers} {name})", n_workers=workers, processes=scheduler is None)
    if scheduler == "processes":
        n = workers or os.cpu_count() or 1
        return DaskExecutor(f"LocalCluster({n} processes)", n_workers=n, processes=True)
    if isinstance(scheduler, str) and scheduler.startswith("tcp://"):
        m = _ADDRESS.match(scheduler)
        if not m or not 0 < int(m.group(1)) < 65536:
            raise InputError(f"--scheduler {scheduler!r}: expected tcp://HOST:PORT with a port 1..65535")
        if workers is not None:
            raise InputError("--workers starts a local cluster; it cannot be combined with --scheduler tcp://...")
        return DaskExecutor(scheduler, address=scheduler, timeout=timeout)
    raise InputError(f"--scheduler {scheduler!r}; allowed: {', '.join(SCHEDULERS)}")
