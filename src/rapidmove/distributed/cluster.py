"""Dask clients for the commands: a local cluster started and closed by the command, or a
running scheduler.

dask.distributed is an optional dependency (``pip install "rapidmove[distributed]"``),
imported only here and only when a cluster is asked for.
"""

import contextlib
import logging
import os
import re
from collections.abc import Iterator
from types import ModuleType
from typing import TYPE_CHECKING, Any

from ..errors import ParameterError

if TYPE_CHECKING:
    import distributed

__all__ = ["import_distributed", "parse_cluster", "open_client", "worker_jobs",
           "usable_cores", "INSTALL", "MAX_LOCAL_WORKERS"]

INSTALL = 'pip install "rapidmove[distributed]"'
#: Most worker processes of ``local:N``.
MAX_LOCAL_WORKERS = 256
#: Seconds to wait for a scheduler (or a local cluster) to answer before giving up.
CONNECT_TIMEOUT = 30


def import_distributed(name: str = "--cluster") -> ModuleType:
    """The ``distributed`` module, or a ParameterError naming ``name`` and the install line."""
    try:
        import distributed
    except ImportError:
        raise ParameterError(f"{name}: needs dask.distributed, which is not installed; "
                             f"{INSTALL}") from None
    return distributed


def parse_cluster(text: str, name: str = "--cluster") -> int:
    """The N of ``local:N`` (1 to :data:`MAX_LOCAL_WORKERS` worker processes).

    Parameters
    ----------
    text : str
        ``local:N``.
    name : str
        How an error names it.

    Returns
    -------
    int
        N.

    Raises
    ------
    ParameterError
        Not ``local:N`` with N from 1 to :data:`MAX_LOCAL_WORKERS`.

    Examples
    --------
    >>> parse_cluster("local:2")
    2
    """
    match = re.fullmatch(r"local:(\d+)", str(text).strip())
    n = int(match[1]) if match else 0
    if not 1 <= n <= MAX_LOCAL_WORKERS:
        raise ParameterError(f"{name}: got {text!r}; expected local:N, N worker processes from 1 "
                             f"to {MAX_LOCAL_WORKERS} (e.g. local:2); for a running scheduler "
                             f"give --scheduler tcp://HOST:8786")
    return n


def usable_cores() -> int:
    """Cores this process may run on (a batch job's share of its node, not the node's)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        return os.cpu_count() or 1


def worker_jobs(client: "distributed.Client") -> int | None:
    """Kernel threads per task on ``client``'s workers: each host's cores shared out among its
    task threads (the fewest over the hosts); None when no worker has joined yet (then each
    task takes its worker's cores)."""
    cores = client.run(usable_cores)  # {worker address: cores it may use}
    if not cores:
        return None
    info = client.scheduler_info(n_workers=-1)["workers"]
    slots: dict[str, int] = {}
    host_cores: dict[str, int] = {}
    for address, n in cores.items():
        host = info.get(address, {}).get("host", address)
        slots[host] = slots.get(host, 0) + info.get(address, {}).get("nthreads", 1)
        host_cores[host] = n or 1
    return max(1, min(host_cores[h] // slots[h] for h in slots))


@contextlib.contextmanager
def open_client(cluster: str | None = None, scheduler: str | None = None, *,
                quiet: bool = True) -> "Iterator[distributed.Client | None]":
    """Yield a ``distributed.Client`` (None when neither is given), closed on the way out.

    Parameters
    ----------
    cluster : str, optional
        ``local:N``: a ``LocalCluster`` of N worker processes of one task thread each (the
        kernel runs its own threads inside, :func:`worker_jobs`), started here and closed
        at the end.
    scheduler : str, optional
        Address of a running scheduler, e.g. ``tcp://host:8786``.
    quiet : bool
        Keep the cluster's log messages off stderr (the job's errors are raised, one line
        each).

    Yields
    ------
    distributed.Client or None
        The client, or None when neither ``cluster`` nor ``scheduler`` is given.
    """
    if cluster is not None and scheduler is not None:
        raise ParameterError("--cluster: not with --scheduler; give one of them")
    if cluster is None and scheduler is None:
        yield None
        return
    distributed = import_distributed("--cluster" if cluster is not None else "--scheduler")
    with contextlib.ExitStack() as stack:
        if quiet:
            # A lost scheduler or a restarted worker is logged with a traceback; the job's own
            # error (rapidmove.distributed.run.ClusterError) says it in one line instead.
            stack.enter_context(_silenced("distributed"))
        if cluster is not None:
            n = parse_cluster(cluster)
            local = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                silence_logs=logging.CRITICAL if quiet else logging.WARNING)
            stack.enter_context(local)
            client = stack.enter_context(distributed.Client(local, timeout=CONNECT_TIMEOUT))
        else:
            try:
                client = distributed.Client(str(scheduler), timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ParameterError(f"--scheduler: got {scheduler!r}; cannot connect "
                                     f"({type(exc).__name__}: {_first_line(exc)}); expected the "
                                     f"address of a running scheduler, e.g. "
                                     f"tcp://host:8786") from None
            stack.callback(_close_quietly, client)
        yield client


@contextlib.contextmanager
def _silenced(prefix: str) -> Iterator[None]:
    """Loggers ``prefix`` and ``prefix.*`` at CRITICAL for the block (dask sets the levels of
    some of its loggers itself, so the parent's level alone is not enough)."""
    import dask  # noqa: F401  (dask's logging configuration runs on import, before ours)

    names = [prefix, *(n for n in logging.root.manager.loggerDict if n.startswith(prefix + "."))]
    loggers = [logging.getLogger(n) for n in names]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _close_quietly(client: Any) -> None:
    with contextlib.suppress(Exception):
        client.close(timeout=5)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else ""
