"""The one exception type for bad input, with the field, the value and what is allowed."""

from __future__ import annotations


class ParameterError(ValueError):
    """Raised when an input is outside the model's range.

    The message always names the field, the value given and the allowed range, so a
    user sees ``wing.mass_gyration2 = 0.005: must be >= cg_offset**2 = 0.01`` rather
    than a traceback from deep inside numpy.
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")
