"""Whole ``flapwing`` processes timed by the benchmarks: wall and CPU time, peak RSS, load."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

from flapwing.modal.definition.errors import SimulationDiverged
from flapwing.validation.benchmark.records import ProcessTiming


def load_average() -> list[float]:
    """The machine's 1-, 5- and 15-minute load averages (what else was running)."""
    return [round(value, 2) for value in os.getloadavg()]


def run_process(arguments: list[str], environment: dict | None = None) -> ProcessTiming:
    """Wall time, CPU time and peak RSS of one whole ``flapwing`` process.

    Parameters
    ----------
    arguments : list of str
        The command's arguments after ``flapwing``.
    environment : dict, optional
        Its environment (default this process's).

    Returns
    -------
    ProcessTiming

    Raises
    ------
    SimulationDiverged
        If the process exits 3; RuntimeError for any other failure, with its last line.
    """
    load_before = load_average()
    with tempfile.TemporaryFile() as errors:
        started = time.perf_counter()
        child = subprocess.Popen(
            [sys.executable, "-m", "flapwing.validation.cli", *arguments],
            env=os.environ if environment is None else environment,
            stdout=subprocess.DEVNULL,
            stderr=errors,
        )
        # wait4, not getrusage(RUSAGE_CHILDREN): the latter is the maximum over every child
        # waited for so far, this is the peak of this process (and its own children)
        _, status, usage = os.wait4(child.pid, 0)
        seconds = time.perf_counter() - started
        child.returncode = os.waitstatus_to_exitcode(status)
        errors.seek(0)
        lines = errors.read().decode(errors="replace").strip().splitlines()
    if child.returncode != 0:
        message = (
            f"the timed process `flapwing {' '.join(arguments)}` exited with status "
            f"{child.returncode}: {(lines or ['(no message)'])[-1]}"
        )
        raise SimulationDiverged(message) if child.returncode == 3 else RuntimeError(message)
    return ProcessTiming(
        seconds=seconds,
        cpu_seconds=usage.ru_utime + usage.ru_stime,
        peak_rss_mb=usage.ru_maxrss / 1024.0,  # KiB on Linux
        load_before=load_before,
        load_after=load_average(),
    )
