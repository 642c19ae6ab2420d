"""Run one function over many independent items — trials of a campaign, points of a
parameter study — serially, on a local Dask cluster over this machine's cores, or on an
existing Dask cluster (``scheduler="tcp://HOST:PORT"``).

The caller gets one :class:`Outcome` per item, in the items' order, whichever way the work
ran: a value, or the one-line error of an item whose data were bad (``bad_data`` exceptions,
by default every :class:`~hsi_acquisition.errors.HsiError` and ``ValueError``). The other
items still finish. Any other exception is a bug and is raised in the caller, naming the item.

A worker process that dies mid-task (killed, out of memory) loses nothing: the scheduler
runs its tasks again on the remaining workers, and each item's outcome is kept once.
``retries`` re-runs a task that raised an unexpected exception (a transient file-system
error on a shared path, say) before it counts as failed.

``fn`` and the items travel to the workers by pickle, so ``fn`` must be a module-level
function of an installed package (the workers import it) and the items small (a bag's path,
not its data): the workers read the data themselves from a path they share with the caller.

Dask is imported only when work goes to a cluster, so the serial path (and every command
that does not fan out) starts without it. Local clusters bind 127.0.0.1 only and run no
dashboard.
"""
from __future__ import annotations

import logging
import os
import uuid
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from hsi_acquisition.errors import HsiError
from hsi_acquisition.progress import Progress

#: Exceptions that mean "this item's data are bad": reported in its Outcome, not raised.
BAD_DATA: tuple[type[BaseException], ...] = (HsiError, ValueError)
SCHEDULER_SCHEMES = ("tcp://", "tls://")
#: How long a campaign waits for the first worker of an existing cluster, s.
WORKER_WAIT_S = 60.0


class ClusterError(HsiError):
    """The Dask cluster cannot be reached or started; the message names the address."""


@dataclass(frozen=True)
class Outcome:
    """What one item gave: ``value`` when ``error`` is None, else the error's text.

    ``index`` is the item's position in the input, ``key`` its name (given, or ``str(item)``).
    """

    index: int
    key: str
    value: Any = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


def _guarded(fn: Callable, item, bad_data: tuple[type[BaseException], ...]):
    """Runs on a worker: bad data become ("error", text) so the task itself succeeds and
    Dask does not retry what would fail again."""
    try:
        return "ok", fn(item)
    except bad_data as exc:
        return "error", f"{type(exc).__name__}: {exc}"


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def fan_out(fn: Callable, items: Sequence, *, scheduler: str | None = None,
            n_workers: int | None = None, progress: bool = True, label: str = "",
            retries: int = 2, keys: Sequence[str] | None = None,
            bad_data: tuple[type[BaseException], ...] = BAD_DATA) -> list[Outcome]:
    """``fn(item)`` for every item; one Outcome per item, in input order.

    Parameters
    ----------
    fn : module-level callable of one item (pickled to the workers).
    items : the work, small picklable values (paths, parameter sets).
    scheduler : "tcp://HOST:PORT" of a running Dask scheduler; None = this machine.
    n_workers : local worker processes (default: this machine's cores, at most one per
        item); 1 runs serially in this process, without Dask. Ignored with ``scheduler``.
    progress : a progress line on stderr.
    label : name of the work on the progress line and in task keys.
    retries : extra attempts of a task that raised an unexpected exception.
    keys : a name per item for the outcomes (default ``str(item)``).
    bad_data : exceptions reported per item instead of raised.
    """
    items = list(items)
    names = [str(k) for k in keys] if keys is not None else [str(item) for item in items]
    if len(names) != len(items):
        raise ValueError(f"fan_out keys: {len(names)} keys for {len(items)} items; give one "
                         "key per item or none")
    if retries < 0:
        raise ValueError(f"fan_out retries: {retries}; use 0 or more")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    elif n_workers is not None and n_workers < 1:
        raise ValueError(f"fan_out n_workers: {n_workers}; use 1 (serial) or more")
    if not items:
        return []
    bar = Progress(label or "fan-out", len(items), enabled=progress)
    if scheduler is None:
        n = min(n_workers or default_workers(), len(items))
        if n == 1:
            outcomes = _serial(fn, items, names, bad_data, bar)
            bar.finish(len(items))
            return outcomes
    outcomes = _on_cluster(fn, items, names, bad_data, bar, scheduler,
                           None if scheduler else n, retries, label)
    bar.finish(len(items))
    return outcomes


def check_scheduler_address(scheduler: str) -> str:
    if not isinstance(scheduler, str) or not scheduler.startswith(SCHEDULER_SCHEMES) \
            or ":" not in scheduler.split("://", 1)[1]:
        raise ClusterError(f"scheduler {scheduler!r}: give the Dask scheduler's address as "
                           "tcp://HOST:PORT (printed by `dask scheduler` when it starts)")
    return scheduler


def _serial(fn, items, names, bad_data, bar) -> list[Outcome]:
    outcomes = []
    for i, item in enumerate(items):
        try:
            status, payload = _guarded(fn, item, bad_data)
        except Exception as exc:
            exc.add_note(f"fan_out: raised by item {names[i]}")
            raise
        outcomes.append(_outcome(i, names[i], status, payload))
        bar.update(i + 1)
    return outcomes


def _outcome(index: int, key: str, status: str, payload) -> Outcome:
    if status == "ok":
        return Outcome(index, key, value=payload)
    return Outcome(index, key, error=payload)


def _on_cluster(fn, items, names, bad_data, bar, scheduler, n_local, retries, label
                ) -> list[Outcome]:
    from distributed import Client, as_completed
    from distributed.scheduler import KilledWorker

    cluster = None
    try:
        if scheduler is None:
            cluster = local_cluster(n_local)
            client = Client(cluster, set_as_default=False)
        else:
            try:
                client = Client(scheduler, timeout="10s", set_as_default=False)
            except (OSError, TimeoutError) as exc:
                raise ClusterError(f"scheduler {scheduler}: cannot connect ({exc}); start one "
                                   "with `dask scheduler` and its workers with `dask worker "
                                   f"{scheduler}`, or leave out --scheduler") from None
            try:  # a cluster without workers would wait for ever, silently
                client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                client.close()
                raise ClusterError(f"scheduler {scheduler}: no worker joined within "
                                   f"{WORKER_WAIT_S:.0f} s; start some with `dask worker "
                                   f"{scheduler}`") from None
        with client:
            run = uuid.uuid4().hex[:8]
            prefix = "".join(c if c.isalnum() else "-" for c in (label or "item"))
            futures = [client.submit(_guarded, fn, item, bad_data, key=f"{prefix}-{run}-{i}",
                                     retries=retries, pure=False)
                       for i, item in enumerate(items)]
            index = {f.key: i for i, f in enumerate(futures)}
            outcomes: list[Outcome | None] = [None] * len(items)
            done = 0
            for future in as_completed(futures, loop=client.loop):
                i = index[future.key]
                try:
                    status, payload = future.result()
                except KilledWorker as exc:
                    # the item itself takes its workers down (memory, a crash in C code):
                    # report it like bad data rather than lose the rest of the campaign
                    status, payload = "error", f"worker died running it ({exc})"
                except Exception as exc:
                    client.cancel(futures)
                    exc.add_note(f"fan_out: raised by item {names[i]}")
                    raise
                if outcomes[i] is None:
                    outcomes[i] = _outcome(i, names[i], status, payload)
                    done += 1
                    bar.update(done)
            return outcomes  # type: ignore[return-value]
    finally:
        if cluster is not None:
            cluster.close()


def _worker_environ() -> dict:
    """The nannies' environment for the local workers: dask's, without its
    MALLOC_TRIM_THRESHOLD_. Setting that variable turns off glibc's adaptive mmap threshold,
    so every large array of a trial (the Monte Carlo's work arrays, the bag's sample
    blocks) was mapped and faulted in afresh: ten times the page faults and 0.04 CPU s more
    per trial than the same analysis in one process. A campaign's workers live for one
    campaign, so the memory glibc keeps for reuse is not a leak to guard against."""
    import dask
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    return environ


def local_cluster(n_workers: int):
    """The local Dask cluster ``fan_out`` runs on: ``n_workers`` single-threaded worker
    processes on 127.0.0.1, no dashboard, no profiler, ``_worker_environ``."""
    import warnings

    import dask
    from distributed import LocalCluster
    try:
        with warnings.catch_warnings():
            # the scheduler's small HTTP server (health checks; the dashboard is off) takes
            # a free port on 127.0.0.1 when 8787 is busy: nothing for the user to act on
            warnings.filterwarnings("ignore", message="Port .* is already in use")
            # no statistical profiler in the workers (it samples their stacks every 10 ms
            # for a dashboard this cluster does not serve); the nannies pass the config on
            with dask.config.set({"distributed.worker.profile.enabled": False,
                                  "distributed.nanny.pre-spawn-environ": _worker_environ()}):
                return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", scheduler_port=0, dashboard_address=None,
                                    worker_dashboard_address=None,
                                    silence_logs=logging.CRITICAL)
    except OSError as exc:
        raise ClusterError(f"local Dask cluster of {n_workers} workers: cannot start ({exc}); "
                           "run with 1 worker (serial) or free the machine's ports") from None


__all__ = ["BAD_DATA", "ClusterError", "Outcome", "check_scheduler_address", "default_workers",
           "fan_out", "local_cluster"]
