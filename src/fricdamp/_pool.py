"""The process pool of sweeps and studies (internal): one that stops its workers when the
caller is interrupted.

``concurrent.futures.ProcessPoolExecutor`` used as a context manager waits, on any
exception, for every submitted task to finish (``shutdown(wait=True)``). Where only the
main process receives the interrupt (a Jupyter kernel's "interrupt", ``kill -INT``) a
parameter study then ran all its remaining sweeps before the KeyboardInterrupt arrived.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager


@contextmanager
def process_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A ProcessPoolExecutor of ``workers`` processes; on normal exit it shuts down as the
    executor does, on an exception (KeyboardInterrupt included) it cancels what has not
    started and terminates the workers before the exception goes on."""
    pool = ProcessPoolExecutor(max_workers=workers)
    try:
        yield pool
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)


#: seconds to wait for each terminated worker to exit
STOP_TIMEOUT = 10.0


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel the pool's pending tasks and terminate its workers (the executor has no public
    way to stop running tasks before Python 3.14's terminate_workers)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=STOP_TIMEOUT)
