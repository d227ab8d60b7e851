"""What a regular (non-editable) install contains: every subpackage, and the example wing files
that the air study and the paper check read. An editable install maps the folders, so a
package or a data file forgotten in pyproject.toml shows only in a wheel."""

import shutil
import subprocess
import sys
import tomllib
import zipfile
from fnmatch import fnmatch
from pathlib import Path

import pytest
from flapwing.modal.wingfile.examples import example_wing_file

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
FOLDERS = CONFIG["package-dir"]  # {"flapwing.modal": "modal", ...}
EXAMPLE_FILES = sorted(p.name for p in (ROOT / "examples").glob("*.toml"))


def _packages_on_disk() -> set[str]:
    found = set()
    for name, folder in FOLDERS.items():
        for init in (ROOT / folder).rglob("__init__.py"):
            relative = init.parent.relative_to(ROOT / folder).parts
            found.add(".".join((name, *relative)))
    return found


def test_every_subpackage_is_declared():
    assert set(CONFIG["packages"]) == _packages_on_disk()


def test_every_example_wing_file_is_package_data():
    patterns = CONFIG["package-data"]["flapwing.examples"]
    assert EXAMPLE_FILES  # the examples the README and docs name
    for name in EXAMPLE_FILES:
        assert any(fnmatch(name, pattern) for pattern in patterns), name
        assert example_wing_file(name).is_file()


@pytest.mark.slow  # builds a wheel (setuptools from the package index): about 10 s
def test_the_wheel_holds_the_packages_and_the_examples(tmp_path):
    # from a copy: setuptools builds in the source tree, and the checkout gets no build/
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, source / name)
    for folder in {*FOLDERS.values()}:
        shutil.copytree(
            ROOT / folder, source / folder, ignore=shutil.ignore_patterns("__pycache__")
        )
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(wheels), str(source)],
        check=True,
    )
    (wheel,) = wheels.glob("*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for package in _packages_on_disk():
        assert package.replace(".", "/") + "/__init__.py" in names, package
    for name in EXAMPLE_FILES:
        assert f"flapwing/examples/{name}" in names
