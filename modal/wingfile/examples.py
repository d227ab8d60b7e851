"""The example wing files shipped with flapwing (the repository's ``examples/`` folder).

pyproject.toml installs them as the data package ``flapwing.examples``, so a regular
(non-editable) install finds them as an editable one does; the commands and studies that
use a named example (Table 2 at its physical size, Manduca, the hawkmoth) read it here.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def example_wing_file(name: str) -> Path:
    """The path of the example wing file ``name`` (for example ``"manduca_sexta.toml"``).

    Parameters
    ----------
    name : str
        A file name in ``examples/``.

    Returns
    -------
    Path
        The installed file (it exists whenever flapwing is installed).
    """
    return Path(str(files("flapwing.examples").joinpath(name)))
