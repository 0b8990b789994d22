"""Where the chunks of a sweep run: this process, a local process pool, or Dask.

Every executor has ``run(task, config, chunks, record, max_attempts)``: it calls
``task(config, chunk)`` somewhere for every chunk and ``record(rows)`` *in this process* for
every finished chunk, so that each run index is recorded exactly once, either as the rows the
task returned or, when the worker running it died ``max_attempts`` times, as error rows
(:func:`~bipedlab.sweep.runner.error_rows`). A fall or any other simulator status is a
normal row: only a dead worker (SIGKILL, out of memory, a segfault) is retried.

Local pool
    ``concurrent.futures.ProcessPoolExecutor`` (spawned processes, one thread each). A dead
    worker breaks the whole pool (``BrokenProcessPool``): the pool is restarted and the runs
    not yet recorded are resubmitted one per task, each failed run's attempt count raised.
    A task that raises breaks nothing: its runs are tried again one per task in the same pool.
    A run's last attempt runs alone in the pool, so a run is declared crashed only when it
    killed a worker by itself, never because a neighbour did. A ``submit`` that finds the
    pool already broken puts its chunk back, uncounted, and restarts the pool the same way.
Dask
    ``distributed.Client`` on an existing scheduler or on a LocalCluster it starts; futures
    with ``retries`` and ``as_completed``. Dask reschedules the tasks of a lost worker
    itself and gives up on a task with ``KilledWorker`` after
    ``distributed.scheduler.allowed-failures`` losses; a failed chunk of several runs is
    split into single runs and resubmitted, so only the guilty run becomes an error row.
"""

from __future__ import annotations

import collections
import contextlib
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

__all__ = ["LocalPool", "DaskExecutor"]


def _crash_message(attempts: int, detail: str, crashed: bool = True) -> str:
    what = "worker crashed" if crashed else "task failed"
    return f"{what} {attempts} time(s) running this run: {detail}"


# One thread per worker process: the pool provides the parallelism.
_SINGLE_THREAD = {
    v: "1" for v in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
}


#: How often a pool worker checks that its parent (the sweep's driver) is alive (s).
WATCHDOG_PERIOD = 0.5


def _die_with_parent(parent: int) -> None:
    """Make this worker exit when the process that started it (pid ``parent``) dies, even by
    SIGKILL.

    A killed driver (``kill -9`` of its pid alone, not its process group) leaves its pool
    workers reparented and idle forever, and they hold the resource tracker's pipe open, so it
    lives on too. On Linux the kernel sends this process SIGKILL when its parent dies
    (``prctl(PR_SET_PDEATHSIG)``); everywhere, a daemon thread polls ``os.getppid()``, which
    changes when the parent is gone, and exits. The results already recorded are kept; a
    resumed sweep computes the rest.

    ``parent`` is the driver's pid as the driver read it, not ``os.getppid()`` read here: a
    spawned worker runs this only after its imports (~1.5 s), and a driver killed in that
    time would make ``getppid()`` return the new parent (init), which the checks would then
    take for the driver, and the worker would live on (D58: found when faster runs let the
    driver be killed while its second worker was still starting).
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl: the watchdog only
            pass
    if os.getppid() != parent:  # the driver died while this worker started: no signal will come
        os._exit(1)
    import threading
    import time

    def watch():
        while True:
            time.sleep(WATCHDOG_PERIOD)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="bipedlab-parent-watchdog", daemon=True).start()


@contextlib.contextmanager
def _sigint_ignored():
    """SIGINT ignored while the block starts processes (in the main thread; elsewhere nothing changes).

    An ignored signal stays ignored across fork and exec, and Python keeps it so at start: a terminal's
    Ctrl-C, which reaches the whole process group, then reaches the driver alone, as the pool's workers
    (:func:`_worker_init`), instead of printing every Dask worker's traceback before the driver's line
    (review15: 69 lines). The driver's Ctrl-C is ignored for the cluster's start (about a second)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextlib.contextmanager
def _sigint_held():
    """SIGINT blocked in this thread (held pending, not lost) while the block starts pool workers.

    A spawned worker inherits the signal mask through fork and exec and keeps it through its imports
    (~1.5 s), until :func:`_worker_init` ignores SIGINT and unblocks it (a pending one then discarded):
    a Ctrl-C in that time no longer raises KeyboardInterrupt in a worker that has not yet reached its
    initializer (review16). The driver's own Ctrl-C is not lost, as under :func:`_sigint_ignored`: the
    mask is this thread's, so a Ctrl-C to the process comes at once through another thread, or when the
    block ends. Nothing changes where ``pthread_sigmask`` is missing."""
    import signal

    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - Windows
        yield
        return
    # A spawn first makes sure of the resource tracker, and one (re)started then ends its start with
    # SIGINT unblocked in this thread (CPython's resource_tracker.ensure_running: SIG_UNBLOCK, not the
    # mask it found), so the worker spawned next started unheld: made sure of before the block (review19).
    from multiprocessing import resource_tracker

    resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _worker_init(parent: int) -> None:
    _die_with_parent(parent)
    # Ctrl-C reaches the terminal's whole process group: the driver alone acts on it (it cancels the
    # chunks not started and terminates the workers, D164), so a worker does not raise in its run. It
    # started with SIGINT blocked (_sigint_held): ignored first, then unblocked, so that one pending
    # from the worker's start is discarded, not delivered.
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    # Forced, not setdefault: a parent started with NUMBA_NUM_THREADS > 1 would otherwise
    # hand it to every worker, and N workers x M threads would oversubscribe the cores.
    for var, value in _SINGLE_THREAD.items():
        os.environ[var] = value
    # A spawned worker imports its __main__ (the parent's script) and this module before this
    # runs. bipedlab no longer imports numba there (bipedlab._jit), so numba, imported later,
    # reads the variables set above; but a __main__ that imports numba itself has had numba
    # read the parent's thread count already. Left so, the worker's threads start with the
    # old count, and its first compile after that reloads the config, sees the changed
    # variable and raises "Cannot set NUMBA_NUM_THREADS to a different value once the threads
    # have been launched" (what a cold cache did to every pooled run). So, numba imported:
    # reload the config now, before any thread starts; then use one thread (numba sized its
    # thread pool at import, so the count is set, not the pool).
    if "numba" in sys.modules:
        import numba
        from numba.core import config

        config.reload_config()
        numba.set_num_threads(1)


class LocalPool:
    """A local process pool of ``workers`` processes (0: run in this process)."""

    def __init__(self, workers: int | None = None):
        if workers is None:
            workers = os.cpu_count() or 1
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
            raise ValueError(f"workers must be a non-negative integer, got {workers!r}")
        self.workers = workers
        self.restarts = 0

    def parallelism(self) -> int:
        return max(1, self.workers)

    def describe(self) -> str:
        return f"local pool, {self.workers} worker(s)" if self.workers else "this process"

    def close(self) -> None:
        pass

    def run(self, task, config, chunks, record, *, max_attempts: int = 3) -> None:
        from .runner import error_rows

        if self.workers == 0:
            self._inline(task, config, chunks, record, max_attempts)
            return
        import multiprocessing

        ctx = multiprocessing.get_context("spawn")
        fresh = collections.deque(list(c) for c in chunks)
        retry: collections.deque = collections.deque()  # single runs that lost a worker
        attempts: collections.Counter = collections.Counter()

        def settle(chunk, detail, dead):
            """A chunk that failed: each of its runs tried again alone, or an error row."""
            for i in chunk:
                attempts[i] += 1
                if attempts[i] >= max_attempts:
                    why = _crash_message(attempts[i], detail, dead)
                    record(error_rows(config, [i], attempts[i], why))
                else:
                    retry.append([i])

        while fresh or retry:
            pool = ProcessPoolExecutor(
                self.workers, mp_context=ctx, initializer=_worker_init, initargs=(os.getpid(),)
            )
            inflight: dict = {}
            failed: list[tuple[list[int], str]] = []  # (runs, why) of a dead worker's pool
            alone = False  # a last-attempt run is in flight: submit nothing beside it
            broken = False  # submit found the pool broken
            stopped = False  # Ctrl-C: the workers terminated, the pool not waited for
            try:
                while (fresh or retry or inflight) and not (failed or broken):
                    while len(inflight) < 2 * self.workers and not alone:
                        if retry:
                            last = attempts[retry[0][0]] >= max_attempts - 1
                            if last and inflight:
                                break
                            queue = retry
                        elif fresh:
                            last, queue = False, fresh
                        else:
                            break
                        chunk = queue.popleft()
                        try:
                            with _sigint_held():  # a submit starts the workers it needs
                                fut = pool.submit(task, config, chunk)
                        except BrokenProcessPool:
                            # A worker died after the last result came back and before this
                            # submit: the chunk never ran, so it goes back unchanged, with
                            # no attempt counted; the futures in flight report the crash.
                            queue.appendleft(chunk)
                            broken = True
                            break
                        inflight[fut] = chunk
                        alone = last
                    if broken:
                        break
                    done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
                    for fut in done:
                        chunk = inflight.pop(fut)
                        try:
                            rows = fut.result()
                        except BrokenProcessPool as err:
                            failed.append((chunk, f"{type(err).__name__}: {err}"))
                        except Exception as err:  # noqa: BLE001 - e.g. a result that cannot be sent back
                            # The task raised; its worker lives and the pool stays: no restart
                            # (each cost a pool of fresh processes, ~1.5-3 s of CPU each: D58).
                            settle(chunk, f"{type(err).__name__}: {err}", False)
                        else:
                            record(_with_attempts(rows, attempts))
                        alone = alone and bool(inflight)
                # The pool broke: the other futures fail too, or finished just before.
                for fut, chunk in inflight.items():
                    try:
                        rows = fut.result()
                    except BrokenProcessPool as err:
                        failed.append((chunk, f"{type(err).__name__}: {err}"))
                    except Exception as err:  # noqa: BLE001
                        settle(chunk, f"{type(err).__name__}: {err}", False)
                    else:
                        record(_with_attempts(rows, attempts))
            except KeyboardInterrupt:
                stopped = True
                _stop(pool, inflight, lambda rows: record(_with_attempts(rows, attempts)))
                raise
            finally:
                if not stopped:
                    pool.shutdown(wait=True, cancel_futures=True)
            if failed or broken:
                self.restarts += 1
            for chunk, detail in failed:
                settle(chunk, detail, True)

    @staticmethod
    def _inline(task, config, chunks, record, max_attempts):
        """In this process: a task that raises is tried again, run by run, like a pool task."""
        from .runner import error_rows

        for chunk in chunks:
            try:
                record(task(config, chunk))
                continue
            except Exception:  # noqa: BLE001 - isolate the failing run below
                pass
            for i in chunk:
                for attempt in range(1, max_attempts + 1):
                    try:
                        rows = task(config, [i])
                    except Exception as err:  # noqa: BLE001
                        if attempt == max_attempts:
                            why = _crash_message(attempt, f"{type(err).__name__}: {err}", False)
                            record(error_rows(config, [i], attempt, why))
                    else:
                        for r in rows:
                            r["attempts"] = attempt
                        record(rows)
                        break


def _stop(pool, inflight: dict, record) -> None:
    """Ctrl-C in the driver (D164): the chunks not started cancelled, the workers terminated (SIGTERM)
    rather than waited for (a chunk of 25 runs took 12-46 s to finish, D159), then the chunks whose
    rows had come back already recorded, so that ``--resume`` reads them; the pool shut down without
    waiting. A chunk cut short is recorded by nobody: ``--resume`` computes it."""
    for fut in inflight:
        fut.cancel()
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
    else:
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            if proc.is_alive():
                proc.terminate()
    for fut in inflight:
        if fut.done() and not fut.cancelled() and fut.exception() is None:
            record(fut.result())
    pool.shutdown(wait=False, cancel_futures=True)


def _with_attempts(rows: list[dict], attempts) -> list[dict]:
    for r in rows:
        r["attempts"] = attempts[r["run_index"]] + 1
    return rows


class DaskExecutor:
    """Chunks as Dask futures on ``distributed.Client(address)`` or a new LocalCluster.

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` of a running scheduler; its workers need bipedlab importable.
    n_workers : int
        Without an address: start a LocalCluster of this many single-threaded processes.
    """

    def __init__(self, address: str | None = None, n_workers: int | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - the cluster extra brings it
            raise ValueError("Dask needs distributed (pip install 'bipedlab[cluster]')") from None
        if address is None:
            n = 1 if n_workers is None else n_workers
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise ValueError(f"dask_local must be a positive number of workers, got {n_workers!r}")
            with _sigint_ignored():  # inherited by the nannies and workers it spawns (review15)
                self.cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    env=dict(_SINGLE_THREAD),  # passed to each worker's nanny
                )
            self.client = Client(self.cluster)
        else:
            if not isinstance(address, str) or "://" not in address:
                raise ValueError(f"scheduler must be an address like tcp://HOST:PORT, got {address!r}")
            self.cluster = None
            self.client = Client(address)

    def parallelism(self) -> int:
        return max(1, sum(w["nthreads"] for w in self.client.scheduler_info()["workers"].values()))

    def describe(self) -> str:
        where = "local cluster" if self.cluster is not None else self.client.scheduler.address
        return f"dask ({where}, {self.parallelism()} thread(s))"

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def run(self, task, config, chunks, record, *, max_attempts: int = 3) -> None:
        import dask

        lives = int(dask.config.get("distributed.scheduler.allowed-failures")) + 1

        # The config travels once to the cluster, not once per task.
        [remote_config] = self.client.scatter([config], broadcast=True)

        def submit(chunk):
            return self.client.submit(task, remote_config, chunk, retries=max_attempts - 1, pure=False)

        pending = {}
        try:
            self._collect(submit, chunks, pending, record, config, lives, max_attempts)
        except KeyboardInterrupt:
            # Ctrl-C (D164): the tasks not finished cancelled on the cluster, not waited for; the chunks
            # recorded stay (close() then closes the client, and the LocalCluster it started)
            self.client.cancel(list(pending))
            raise

    @staticmethod
    def _collect(submit, chunks, pending: dict, record, config, lives: int, max_attempts: int) -> None:
        """Submit the chunks and record each as it completes (``pending``: the futures not recorded)."""
        from distributed import KilledWorker, as_completed

        from .runner import error_rows

        for chunk in chunks:
            pending[submit(chunk)] = chunk
        queue = as_completed(list(pending))
        for fut in queue:
            chunk = pending.pop(fut)
            try:
                rows = fut.result()
            except Exception as err:  # noqa: BLE001 - KilledWorker or a task that cannot run
                if len(chunk) > 1:
                    for i in chunk:  # isolate the guilty run
                        single = submit([i])
                        pending[single] = [i]
                        queue.add(single)
                else:
                    detail = f"{type(err).__name__}: {err}"
                    dead = isinstance(err, KilledWorker)
                    tries = lives if dead else max_attempts
                    record(error_rows(config, chunk, tries, _crash_message(tries, detail, dead)))
            else:
                record(rows)
            fut.release()
