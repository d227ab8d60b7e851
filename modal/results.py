"""Atomic writing of result files: a finished file is complete and valid, or absent.

Every file is written to a temporary file beside its target, flushed to disk and renamed
over it, so an interrupted run never leaves half a file. JSON is strict: NaN and infinity
are refused (``ValueError``), since no JSON reader is obliged to accept them; a value that
is not available is written as null by the caller. Files get the ordinary mode
(0666 minus the umask), not the 0600 of a temporary file.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import numpy as np


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def write_atomic(path, write: Callable[[BinaryIO], None]) -> Path:
    """Write ``path`` through ``write(stream)`` atomically (module docstring).

    Parameters
    ----------
    path : str or Path
        The target; missing parent folders are created.
    write : callable
        ``write(stream)`` writes the whole content to a binary stream.

    Returns
    -------
    Path
        ``path``. If ``write`` raises, the temporary file is removed and the target is left
        as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, _FILE_MODE)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def _json_default(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def to_json(data) -> str:
    """Strict JSON text (NaN and infinity raise ValueError).

    Parameters
    ----------
    data : object
        JSON-like data; numpy arrays and scalars and ``Path`` objects are converted.

    Returns
    -------
    str
        Indented by 2.

    Raises
    ------
    ValueError
        On NaN or infinity.
    TypeError
        On a value that cannot be serialised.
    """
    return json.dumps(data, indent=2, default=_json_default, allow_nan=False)


def write_json_atomic(path, data) -> Path:
    """Write ``data`` as strict JSON (:func:`to_json`) atomically.

    Parameters
    ----------
    path : str or Path
    data : object
        Serialised before the file is opened, so a refused value writes nothing.

    Returns
    -------
    Path
    """
    text = to_json(data).encode()  # serialise first: a refused value writes nothing
    return write_atomic(path, lambda stream: stream.write(text))


def write_npz_atomic(path, **arrays) -> Path:
    """Write ``arrays`` as a compressed ``.npz`` atomically.

    Parameters
    ----------
    path : str or Path
        Written as given (numpy adds no suffix to a stream).
    **arrays : array_like
        The arrays, by name.

    Returns
    -------
    Path
    """
    return write_atomic(path, lambda stream: np.savez_compressed(stream, **arrays))


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` as UTF-8 atomically.

    Parameters
    ----------
    path : str or Path
    text : str

    Returns
    -------
    Path
    """
    return write_atomic(path, lambda stream: stream.write(text.encode()))
