"""MuJoCo's warnings routed into Python: logging, and the divergence messages.

By default MuJoCo prints warnings and appends them to ``MUJOCO_LOG.TXT`` in the working
folder. :func:`install` (run when ``flapwing.mjcf`` is imported) turns both off and
installs a handler that counts each warning, keeps the last few for error messages and
logs it on the ``flapwing.mujoco`` logger (silent unless the application configures
logging, as ``flapwing --debug`` does). The handler is global, like MuJoCo's callbacks,
and is called from ``mujoco.rollout``'s threads too.
"""

from __future__ import annotations

import collections
import logging
import threading

import mujoco

LOGGER = logging.getLogger("flapwing.mujoco")
_lock = threading.Lock()
_state = {"count": 0}
_recent: collections.deque[str] = collections.deque(maxlen=8)
_installed = threading.Event()


def _handler(message: str) -> None:
    with _lock:
        _state["count"] += 1
        _recent.append(message.strip())
    LOGGER.warning("MuJoCo: %s", message.strip())


def install() -> None:
    """Route MuJoCo's warnings here and stop its console and file logging (idempotent)."""
    with _lock:
        if _installed.is_set():
            return
        config = mujoco.MjLogConfig.get()
        config.logto_console = False
        config.logto_file = False
        config.set()
        mujoco.set_mju_user_warning(_handler)
        _installed.set()


def warning_count() -> int:
    """How many MuJoCo warnings have arrived so far (a mark for :func:`warnings_since`).

    Returns
    -------
    int
        The count since :func:`install`, across all threads.
    """
    with _lock:
        return _state["count"]


def warnings_since(mark: int) -> list[str]:
    """The most recent warning texts if any arrived after ``mark``, else [].

    Parameters
    ----------
    mark : int
        A :func:`warning_count` taken before the work.

    Returns
    -------
    list of str
        Oldest first; at most the last 8 are kept.
    """
    with _lock:
        new = _state["count"] - mark
        return list(_recent)[-min(new, len(_recent)) :] if new > 0 else []
