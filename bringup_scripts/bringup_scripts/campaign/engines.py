"""Where cases run: a pool of local processes (one per core by default) or a Ray cluster.

Both run `cases.run_case` on each case and yield the rows as cases finish; the rows do
not depend on the engine, the worker count or the order (a case depends on its resolved
parameters only). `start()` returns the start-up time (workers up, modules imported), so
throughput can be measured without it. A worker process that dies (killed, out of memory)
fails its case on Ray, whose tasks are isolated, and ends a local run with `WorkerDied`
(a broken process pool cannot say which case killed it); finished rows are kept either way.
"""

import multiprocessing
import os
import socket
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from urllib.parse import urlsplit

from shipsim_common.errors import ConfigurationError

from bringup_scripts.campaign.cases import code_version, failed_row, run_case

WARM_UP_HOLD_S = 0.3  # each warm-up task holds its worker this long, so every worker gets one
ADDRESS_TIMEOUT_S = 5.0


class WorkerDied(RuntimeError):
    """A local worker process died mid-case; the rows yielded before it are kept."""


def every_core() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _warm_up(hold_s):
    """In a worker: the modules a case needs are imported (by this module's own import);
    the code version it runs, for the caller to check against its own."""
    time.sleep(hold_s)
    return code_version()


def _check_code(versions, where):
    mine = code_version()
    other = sorted(set(versions) - {mine})
    if other:
        raise ConfigurationError(
            f"{where} runs other code (version {other[0]}, here {mine}): install the same packages there"
        )


class LocalEngine:
    """`workers` processes on this machine (spawned: nothing inherited but the code)."""

    name = "local"

    def __init__(self, workers: int | None = None, task=run_case):
        self.workers = workers or every_core()
        self.task = task  # what a worker runs on each case (a module-level function)
        self.pool = None

    @property
    def running(self) -> bool:
        return self.pool is not None

    def start(self) -> float:
        started = time.perf_counter()
        self.pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"))
        warm = [self.pool.submit(_warm_up, WARM_UP_HOLD_S) for _ in range(self.workers)]
        _check_code([f.result() for f in warm], "a worker process")
        return time.perf_counter() - started

    def run(self, cases):
        """Yield the row of each of `cases` as it finishes."""
        pending = {self.pool.submit(self.task, case) for case in cases}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                broken = [f for f in done if isinstance(f.exception(), BrokenProcessPool)]
                for future in done:  # the rows that came with the break are kept too
                    if future not in broken:
                        yield future.result()
                if broken:
                    self.stop()
                    raise WorkerDied(
                        "a worker process died (killed, or out of memory?); the finished cases are "
                        "kept: run the command again to go on from there"
                    )
        finally:
            for future in pending:
                future.cancel()

    def stop(self):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None


def check_address(address: str) -> None:
    """ConfigurationError naming `address` unless something listens there (Ray's own
    connection attempt waits long before giving up)."""
    if address == "auto":
        return
    parts = urlsplit(address if "://" in address else f"ray://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if not host or not port:
        raise ConfigurationError(f"--address {address!r}: not HOST:PORT (or ray://HOST:PORT, or auto)")
    try:
        socket.create_connection((host, port), timeout=ADDRESS_TIMEOUT_S).close()
    except OSError as error:
        raise ConfigurationError(f"--address {address}: no Ray cluster answers there ({error})") from None


class RayEngine:
    """Ray tasks of one CPU each: on the cluster at `address`, or (None) on a local one of
    `workers` CPUs that starts here and stops with `stop()`. In a process already
    connected to Ray, that connection is used and left open. After `start()`, `workers`
    is the CPU count of the cluster the cases run on."""

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None, task=run_case):
        self.workers, self.address = workers or every_core(), address
        self.case_function = task  # what a task runs on each case
        self.started_here = False
        self.task = None

    @property
    def running(self) -> bool:
        return self.task is not None

    def start(self) -> float:
        import logging

        import ray

        started = time.perf_counter()
        if not ray.is_initialized():
            if self.address is not None:
                check_address(self.address)
                options = {"address": self.address}
            else:
                options = {"num_cpus": self.workers, "include_dashboard": False}
            try:
                ray.init(**options, logging_level=logging.ERROR, log_to_driver=False)
            except (ConnectionError, RuntimeError, ValueError) as error:
                where = f"--address {self.address}" if self.address else "a local Ray cluster"
                raise ConfigurationError(f"{where}: {str(error).splitlines()[0]}") from None
            self.started_here = True
        self.task = ray.remote(num_cpus=1, max_retries=0)(self.case_function)
        warm = ray.remote(num_cpus=1)(_warm_up)
        count = int(ray.cluster_resources().get("CPU", 1))
        self.workers = count  # a joined cluster has its own CPUs; a local one has `workers`
        where = f"the Ray cluster at {self.address}" if self.address else "a Ray worker"
        _check_code(ray.get([warm.remote(WARM_UP_HOLD_S) for _ in range(count)]), where)
        return time.perf_counter() - started

    def run(self, cases):
        import ray

        case_of = {self.task.remote(case): case for case in cases}
        pending = list(case_of)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                try:
                    row = ray.get(done[0])
                except (
                    ray.exceptions.WorkerCrashedError,
                    ray.exceptions.NodeDiedError,
                    ray.exceptions.OutOfMemoryError,
                ) as error:  # its worker or node died: the case failed, the others go on
                    row = failed_row(case_of[done[0]], f"worker died: {type(error).__name__}: {error}")
                yield row
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def stop(self):
        import ray

        if self.started_here and ray.is_initialized():
            ray.shutdown()
        self.started_here, self.task = False, None


def make_engine(name: str, workers: int | None = None, address: str | None = None):
    if name == "ray" and address is not None and workers is not None:
        raise ConfigurationError(
            f"--workers: the Ray cluster at {address} runs cases on all its CPUs; leave --workers out"
        )
    if name == "ray":
        return RayEngine(workers, address)
    if address is not None:
        raise ConfigurationError("--address: only for --engine ray")
    return LocalEngine(workers)
