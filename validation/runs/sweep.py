"""Resumable sweeps of independent work items on local processes or a Dask cluster.

Results go to a JSON-lines store, one line per finished item, appended and fsync'ed as
each item finishes: an interrupted sweep keeps every finished item, and a rerun computes
only the missing ones. Failed items are retried (``retries`` times) and, if they still
fail, recorded with their error and its type; :func:`raise_recorded` turns a recorded
divergence or bad input back into the exception the command line reports (exit 3 or 2).

Dask is used because it runs the same Python callables on one machine or many, with
retries and lost-worker handling; local processes are the default.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from flapwing.modal.definition.errors import ParameterError, SimulationDiverged

CONNECT_SECONDS = 10  # how long a Dask scheduler has to answer


@dataclass(frozen=True)
class WorkItem:
    """One independent computation of a sweep: ``function(*arguments, **keywords)``.

    Attributes
    ----------
    key : str
        Unique and stable: the resume key in the store.
    function : callable
        A picklable module-level function; its value must be JSON-serialisable.
    arguments : tuple
        Positional arguments (picklable).
    keywords : dict
        Keyword arguments (picklable; default none): name every argument whose meaning its
        position does not make plain.
    """

    key: str  # unique and stable: the resume key
    function: Callable
    arguments: tuple = ()
    keywords: dict = field(default_factory=dict)


class ResultStore:
    """The JSON-lines file of finished items.

    Parameters
    ----------
    path : str or Path
        The file (created, with its folders, on the first append).
    """

    def __init__(self, path):
        self.path = Path(path)

    def load(self) -> dict[str, dict]:
        """Every record in the file by key (a later line wins; a cut last line is skipped).

        Returns
        -------
        dict of str to dict
            Empty when the file does not exist.
        """
        if not self.path.exists():
            return {}
        results = {}
        for line in self.path.read_text().splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by a crash mid-write: the item is recomputed
            if isinstance(record, dict) and "key" in record:
                results[record["key"]] = record
        return results

    def append(self, record: dict) -> None:
        """Append one record as a line and fsync it.

        Parameters
        ----------
        record : dict
            With ``key`` and either ``value`` or ``error``; strict JSON (no NaN).
        """
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "a") as stream:
            stream.write(json.dumps(record, allow_nan=False) + "\n")
            stream.flush()
            os.fsync(stream.fileno())


def _call(item: WorkItem, retries: int) -> dict:
    error = None
    for attempt in range(retries + 1):
        try:
            return {
                "key": item.key,
                "value": item.function(*item.arguments, **item.keywords),
                "attempts": attempt + 1,
            }
        except Exception as exc:  # recorded per item: one bad point must not end a sweep
            error = exc
            if isinstance(exc, (ParameterError, SimulationDiverged)):
                break  # deterministic: a retry gives the same answer
    return {
        "key": item.key,
        "error": f"{type(error).__name__}: {error}",
        "error_type": type(error).__name__,
        "attempts": attempt + 1,
    }


def stored_value(results: dict, key: str):
    """The value stored under ``key``; a failed item raises its recorded error.

    Parameters
    ----------
    results : dict
        The sweep's records by key.
    key : str

    Returns
    -------
    object

    Raises
    ------
    SimulationDiverged, ParameterError or RuntimeError
        The recorded error of a failed item (:func:`raise_recorded`).
    KeyError
        If ``key`` is not in ``results``.
    """
    record = results[key]
    if "error" in record:
        raise_recorded(record)
    return record["value"]


def key_digest(decided_by: dict) -> str:
    """Ten hex digits of what decides a stored value, for its key (a changed input misses).

    Parameters
    ----------
    decided_by : dict
        JSON-serialisable, or with values that ``str`` describes; sorted by key.

    Returns
    -------
    str
    """
    text = json.dumps(decided_by, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:10]


def raise_recorded(record: dict) -> None:
    """Re-raise a failed item's error as the user-facing exception it was.

    Parameters
    ----------
    record : dict
        A failed item's record (``key``, ``error``, ``error_type``).

    Raises
    ------
    SimulationDiverged, ParameterError or RuntimeError
        Always: the first two for those recorded types, RuntimeError for any other.
    """
    kind, message = record.get("error_type"), f"{record['key']}: {record['error']}"
    if kind == "SimulationDiverged":
        raise SimulationDiverged(message)
    if kind == "ParameterError":
        raise ParameterError(record["key"], "(a chain value)", record["error"])
    raise RuntimeError(message)


def run_sweep(
    items: Iterable[WorkItem],
    store: ResultStore,
    scheduler: str | None = None,
    workers: int | None = None,
    retries: int = 2,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, dict]:
    """Run the items not yet in ``store``; return all results by key.

    Items recorded with an error are run again.

    Parameters
    ----------
    items : iterable of WorkItem
    store : ResultStore
        Finished items are read from it and every new record appended to it.
    scheduler : str, optional
        A Dask scheduler address (protocol://host:port); default local processes.
    workers : int, optional
        Local worker processes (default the CPU count).
    retries : int, optional
        Further attempts of a failing item, except for ``ParameterError`` and
        ``SimulationDiverged`` (default 2).
    progress : callable, optional
        ``progress(done, total)`` at the start and after every finished item.

    Returns
    -------
    dict of str to dict
        Every item's record by key, in the order of ``items``: ``value`` or ``error``.
    """
    items = list(items)
    done = store.load()
    todo = [item for item in items if item.key not in done or "error" in done[item.key]]
    finished = len(items) - len(todo)
    if progress:
        progress(finished, len(items))
    if scheduler:
        results = _run_dask(todo, scheduler, retries)
    else:
        results = _run_local(todo, workers or os.cpu_count() or 1, retries)
    for record in results:
        store.append(record)
        done[record["key"]] = record
        finished += 1
        if progress:
            progress(finished, len(items))
    return {item.key: done[item.key] for item in items}


def _single_threaded_worker():
    """One BLAS thread and one MuJoCo rollout thread per worker process.

    With the defaults each of 2 workers ran 2 OpenBLAS threads on 2 cores (numpy and scipy
    each bundle one OpenBLAS) and the demo's sweep took 108 s instead of 15 s: oversubscribed
    OpenBLAS threads spin. Dask's nanny limits the BLAS threads of its workers itself.
    """
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    os.environ["FLAPWING_ROLLOUT_THREADS"] = "1"


def _run_local(todo, workers, retries):
    if not todo:
        return
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_single_threaded_worker)
    try:
        futures = [pool.submit(_call, item, retries) for item in todo]
        for future in as_completed(futures):
            yield future.result()
    finally:  # interrupted: the items not yet started are dropped, the running ones finish
        pool.shutdown(wait=True, cancel_futures=True)


def check_scheduler(address: str) -> str:
    """A well-formed Dask scheduler address (protocol://host:port); not yet its reachability.

    Parameters
    ----------
    address : str
        E.g. ``tcp://host:8786``.

    Returns
    -------
    str
        ``address`` unchanged.

    Raises
    ------
    ParameterError
        If the address is malformed or a tcp/tls/ws/wss address has no port.
    """
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        protocol, location = parse_address(address, strict=True)
        if protocol in ("tcp", "tls", "ws", "wss"):
            parse_host_port(location)
            if location.rsplit(":", 1)[-1] in ("", location):
                raise ValueError("no port")
    except (ValueError, TypeError) as exc:
        raise ParameterError(
            "--scheduler",
            address,
            f"must be a Dask scheduler address such as tcp://host:8786 ({exc})",
        ) from None
    return address


def connect(address: str):
    """A Dask client for ``address``; a scheduler that does not answer is bad input.

    Parameters
    ----------
    address : str
        A Dask scheduler address.

    Returns
    -------
    distributed.Client

    Raises
    ------
    ParameterError
        If the address is malformed or no scheduler answers within 10 s.
    """
    from dask.distributed import Client

    check_scheduler(address)
    try:
        return Client(address, timeout=f"{CONNECT_SECONDS}s")
    except (OSError, TimeoutError) as exc:
        raise ParameterError(
            "--scheduler",
            address,
            f"no Dask scheduler answered within {CONNECT_SECONDS} s ({type(exc).__name__})",
        ) from None


def _run_dask(todo, scheduler, retries):
    from dask.distributed import as_completed as dask_completed

    if not todo:
        return
    with connect(scheduler) as client:
        # retries inside _call record the error; Dask's own retries cover lost workers
        futures = [
            client.submit(
                _call, item, retries, key=f"flapwing-{item.key}", pure=False, retries=retries
            )
            for item in todo
        ]
        for future in dask_completed(futures):
            yield future.result()
