"""Resumable sweeps of independent work items on local processes or a Dask cluster.

Results go to a JSON-lines store, one line per finished item, appended and fsync'ed as
each item finishes: an interrupted sweep keeps every finished item, and a rerun computes
only the missing ones. Failed items are retried (``retries`` times) and, if they still
fail, recorded with their error instead of a value.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable


@dataclass(frozen=True)
class WorkItem:
    key: str          # unique and stable: the resume key
    function: Callable
    arguments: tuple


class ResultStore:
    def __init__(self, path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)

    def load(self) -> dict[str, dict]:
        if not self.path.exists():
            return {}
        results = {}
        for line in self.path.read_text().splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by a crash mid-write: the item is recomputed
            results[record["key"]] = record
        return results

    def append(self, record: dict) -> None:
        with open(self.path, "a") as stream:
            stream.write(json.dumps(record) + "\n")
            stream.flush()
            os.fsync(stream.fileno())


def _call(item: WorkItem, retries: int) -> dict:
    error = None
    for attempt in range(retries + 1):
        try:
            return {"key": item.key, "value": item.function(*item.arguments), "attempts": attempt + 1}
        except Exception as exc:  # recorded per item: one bad point must not end a sweep
            error = f"{type(exc).__name__}: {exc}"
    return {"key": item.key, "error": error, "attempts": retries + 1}


def run_sweep(items: Iterable[WorkItem], store: ResultStore, scheduler: str | None = None, workers: int | None = None,
              retries: int = 2, progress: Callable[[int, int], None] | None = None) -> dict[str, dict]:
    """Run the items not yet in ``store``; return all results by key."""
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
    with ProcessPoolExecutor(max_workers=workers, initializer=_single_threaded_worker) as pool:
        futures = [pool.submit(_call, item, retries) for item in todo]
        for future in as_completed(futures):
            yield future.result()


def _run_dask(todo, scheduler, retries):
    from dask.distributed import Client, as_completed as dask_completed

    with Client(scheduler) as client:
        # retries inside _call record the error; Dask's own retries cover lost workers
        futures = [client.submit(_call, item, retries, key=f"flapwing-{item.key}", pure=False, retries=retries)
                   for item in todo]
        for future in dask_completed(futures):
            yield future.result()
