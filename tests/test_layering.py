"""The layers (docs/_ext/structure.py): modal/ at the bottom, mjcf/ above it, validation/'s
subpackages above both, each importing only parts of lower layers; and the numerical core stays
pure (modal/ imports no mujoco, rerun or matplotlib; mjcf/ neither of the last two)."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

_SPEC = importlib.util.spec_from_file_location(
    "structure", Path(__file__).resolve().parents[1] / "docs" / "_ext" / "structure.py"
)
structure = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(structure)


@pytest.mark.parametrize(
    "path", structure.modules(), ids=lambda p: str(p.relative_to(structure.ROOT))
)
def test_imports_point_only_downward(path):
    part = structure.part_of(path)
    imported = structure.imported_parts(path) - {part}
    if part == "validation":  # the package index imports nothing
        assert not imported
        return
    assert part in structure.LAYER, f"{path}: {part} is in no layer"
    upward = {p for p in imported if structure.LAYER.get(p, 99) >= structure.LAYER[part]}
    assert not upward, f"{part} (layer {structure.LAYER[part]}) imports {sorted(upward)}"


def test_every_folder_has_at_most_thirteen_modules():
    # a flat folder of many modules stands in for the parts it should be split into; every
    # subpackage stays under about a dozen
    folders = {p.parent for p in structure.modules()}
    for folder in folders:
        assert len(list(folder.glob("*.py"))) <= 13, folder


@pytest.mark.parametrize(
    "package, forbidden",
    [
        ("flapwing.modal", ("mujoco", "rerun", "matplotlib")),
        ("flapwing.mjcf", ("rerun", "matplotlib")),
    ],
)
def test_core_packages_do_not_import_presentation_libraries(package, forbidden):
    # a fresh interpreter: import the package and every module in it, then list what got loaded
    code = (
        f"import importlib, pkgutil, sys, {package} as p\n"
        f"[importlib.import_module(m.name) for m in pkgutil.iter_modules(p.__path__, p.__name__ + '.')]\n"
        f"print(' '.join(sorted({{n.split('.')[0] for n in sys.modules}})))"
    )
    loaded = set(
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout.split()
    )
    assert not loaded & set(forbidden)
