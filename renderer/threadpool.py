"""The render threads: a pool kept from one render to the next, and when to use it.

A render makes a dozen fork-join steps (the vertex pass, classifying, emitting, binning,
the raster bands, ...). With a ThreadPoolExecutor made per render, each step was a
submission per share and a wait, and the threads were started anew each frame: on a
small scene the waiting cost more than the work. So:

- :func:`pool` gives the kept :class:`Pool` for a number of threads (the calling
  thread does the first share itself, instead of sleeping until the others are done,
  and threads - 1 workers the others), made on first use and kept until :func:`shutdown` or the end
  of the process (idle workers end with the interpreter, as any executor's do); a
  forked child starts without one.
- :data:`MIN_SHARE` is the smallest share of per-vertex or per-face work worth handing
  to another thread; :func:`parts` splits less work into fewer shares (one, in this
  thread, for a small scene). Every kernel run in shares writes only its own rows, so
  the result does not depend on the number of shares.
"""
import os
import threading
from concurrent.futures import ThreadPoolExecutor, wait

#: Vertices or faces below which another thread's share does not pay for its
#: round trip (a submission, a wake-up, a wait: tens of microseconds on a loaded
#: machine, while the vertex pass takes well under 0.1 us per vertex).
MIN_SHARE = 16384


def parts(threads, n, min_share=None):
    """How many shares ``n`` items of work are split into on ``threads`` threads: at
    most one per ``min_share`` items (default MIN_SHARE), at least one."""
    if min_share is None:
        min_share = MIN_SHARE
    return max(1, min(threads, n // max(1, min_share)))


class Pool:
    """Fork-join over kept worker threads: ``map(work, items)`` runs ``work(items[0])``
    in the calling thread and the others in the workers, and returns their results in
    order once every one is done."""

    def __init__(self, threads):
        self.threads = threads
        # Up to ``threads`` workers, started as needed: threads - 1 while the caller
        # takes a share, all of them for map(here=False).
        self._executor = ThreadPoolExecutor(threads, thread_name_prefix="scanline-render")

    def map(self, work, items, stop=None, here=True):
        """[work(item) for item in items], the first in this thread (unless ``here`` is
        False), the rest in the workers. If any raises (an interrupt included),
        ``stop()`` is called when given (the raster threads' signal to end early), the
        shares not started are cancelled and those running are waited for, so that
        nothing of this step still runs (or writes into its arrays) when the exception
        leaves.

        here=False is for long steps that an interrupt must stop promptly (the raster
        bands): this thread then only waits, and a signal's handler runs at once instead
        of after this thread's current piece of work."""
        items = list(items)
        if here and len(items) <= 1:
            return [work(item) for item in items]
        futures = [self._executor.submit(work, item) for item in items[here:]]
        try:
            first = [work(items[0])] if here else []
            return first + [f.result() for f in futures]
        except BaseException:
            if stop is not None:
                stop()
            for f in futures:
                f.cancel()
            wait(futures)
            raise

    def shutdown(self):
        self._executor.shutdown(wait=True)


_pools = {}
_lock = threading.Lock()


def pool(threads):
    """The kept Pool of ``threads`` threads (the caller and threads - 1 workers), or
    None for one thread."""
    if threads <= 1:
        return None
    with _lock:
        found = _pools.get(threads)
        if found is None:
            found = _pools[threads] = Pool(threads)
        return found


def shutdown():
    """End every kept pool's workers (the next render makes a new pool)."""
    with _lock:
        pools = list(_pools.values())
        _pools.clear()
    for p in pools:
        p.shutdown()


def _forget_in_child():
    """A forked child has none of its parent's threads: it makes its own pools."""
    global _lock
    _pools.clear()
    _lock = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_in_child)
