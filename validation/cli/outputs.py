"""Where results may be written: checks before a run, and no empty folders after a failed one.

A command checks its ``--out`` before it computes anything (:func:`check_folder`,
:func:`check_file`), so a typo costs nothing, and creates its output folder only inside
:func:`output_folder`, which removes the folders it created if the run fails before
writing into them.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from flapwing.modal.definition.errors import ParameterError


def _nearest_existing(path: Path) -> Path:
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path(".")


def _check_writable(field: str, path: Path) -> None:
    existing = _nearest_existing(path)
    if not existing.is_dir():
        raise ParameterError(field, str(path), f"cannot be created: {existing} is a file")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ParameterError(field, str(path), f"cannot be written: no permission in {existing}")


def check_folder(path, field: str = "--out") -> Path:
    """A folder that exists or can be created, and can be written into.

    Parameters
    ----------
    path : str or Path
    field : str, optional
        The option named in the message (default ``--out``).

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        If ``path`` is a file, or its nearest existing folder cannot be written.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParameterError(field, str(path), "is an existing file; give a folder")
    _check_writable(field, path)
    return path


def check_file(path, suffixes: tuple[str, ...], field: str = "--out") -> Path:
    """A file path with one of ``suffixes`` whose folder exists or can be created.

    Parameters
    ----------
    path : str or Path
    suffixes : tuple of str
        Allowed suffixes, e.g. ``(".rrd",)``; empty: any.
    field : str, optional
        The option named in the message (default ``--out``).

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        If ``path`` is a folder, has another suffix, or cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise ParameterError(field, str(path), "is a folder; give a file name")
    if suffixes and path.suffix not in suffixes:
        raise ParameterError(field, str(path), f"must end in {' or '.join(suffixes)}")
    _check_writable(field, path.parent if str(path.parent) else Path("."))
    return path


@contextlib.contextmanager
def output_folder(path):
    """Create ``path`` (and missing parents); remove the ones created if the run fails empty.

    Parameters
    ----------
    path : str or Path

    Yields
    ------
    Path
        The folder, for the ``with`` block.

    Raises
    ------
    ParameterError
        If the folder cannot be created.
    """
    path = Path(path)
    created = [p for p in (path, *path.parents) if not p.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError("--out", str(path), f"cannot be created: {exc.strerror}") from None
    try:
        yield path
    except BaseException:
        for folder in created:  # innermost first
            with contextlib.suppress(OSError):
                folder.rmdir()  # only succeeds when empty
        raise
