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
        The installed file.

    Raises
    ------
    FileNotFoundError
        If ``name`` is not one of the example files (they are listed).
    """
    folder = files("flapwing.examples")
    path = Path(str(folder.joinpath(name)))
    if not path.is_file():
        shipped = sorted(p.name for p in folder.iterdir() if p.name.endswith(".toml"))
        raise FileNotFoundError(f"no example wing file {name!r}; the examples: {shipped}")
    return path
