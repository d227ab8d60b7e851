"""The exceptions a user can cause: bad input, and a simulation that diverged.

Both carry a one-line message. The command line turns :class:`ParameterError` into exit
status 2 and :class:`SimulationDiverged` into exit status 3 (validation/cli/main.py).
"""

from __future__ import annotations

_VALUE_WIDTH = 80  # a value shown in a message is cut to this many characters


def _short(value: object) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= _VALUE_WIDTH else text[: _VALUE_WIDTH - 3] + "..."


class ParameterError(ValueError):
    """An input outside the model's range, or one that cannot be computed as asked.

    The message names the field, the value given and what is allowed, on one line:
    ``wing.mass_gyration2 = 0.005: k_m^2/c^2 must be >= (e/c)^2 = 0.01 ...``.

    Parameters
    ----------
    field : str
        The input, as the user named it (an option, a TOML key or an argument).
    value : object
        The value given.
    allowed : str
        What is allowed, or why the value is refused.

    Attributes
    ----------
    field, value : str, object
        As given.
    allowed : str
        As given, with runs of whitespace collapsed to single spaces (one line).
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = " ".join(str(allowed).split())
        super().__init__(f"{field} = {_short(value)}: {self.allowed}")


class SimulationDiverged(RuntimeError):
    """A simulation diverged: no result is returned. The message says where and why.

    Raised with one argument, the message (mjcf/chain/rollouts.py names N, h, the time and the
    cause).
    """
