"""Atomic writing of result files: a finished file is either complete or absent."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np


def _replace_atomically(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def _json_default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def to_json(data) -> str:
    return json.dumps(data, indent=2, default=_json_default, allow_nan=True)


def write_json_atomic(path, data) -> None:
    _replace_atomically(Path(path), lambda stream: stream.write(to_json(data).encode()))


def write_npz_atomic(path, **arrays) -> None:
    _replace_atomically(Path(path), lambda stream: np.savez_compressed(stream, **arrays))


def write_text_atomic(path, text: str) -> None:
    _replace_atomically(Path(path), lambda stream: stream.write(text.encode()))
