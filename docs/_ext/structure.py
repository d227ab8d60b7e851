"""The package structure, drawn from the imports (a Sphinx directive, and the layering test's
rules).

Each part of flapwing (``modal``, ``mjcf`` and the subpackages of ``validation``) sits in a
layer and may import only parts in the layers below it. :func:`import_graph` reads every
module's imports with :mod:`ast` (nothing is imported); ``tests/test_layering.py`` checks the
graph against :data:`LAYERS`, and the ``structure-diagram`` directive draws it as an SVG, one box
per part, one arrow per imported part.
"""

from __future__ import annotations

import ast
import io
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# bottom to top; a part may import parts of lower layers only
LAYERS = (
    ("modal.definition",),
    ("modal.beam",),
    ("modal.wingfile", "modal.solvers"),
    ("modal.air",),
    ("modal",),
    ("mjcf.chain",),
    ("mjcf.linear",),
    ("mjcf.air",),
    ("mjcf.amplitude", "mjcf.diagrams"),
    ("mjcf",),
    ("runs", "recording", "plotting", "text"),
    ("crosscheck", "benchmark"),
    ("paper",),
    ("cli",),
)
LAYER = {part: level for level, parts in enumerate(LAYERS) for part in parts}
FOLDERS = ("modal", "mjcf", "validation")


def part_of(path: Path) -> str:
    """``modal``, a subpackage of ``mjcf`` (``mjcf.chain``, ...) or ``mjcf`` (its index and
    top-level modules), a validation subpackage, ``plotting``, ``text``, or ``validation`` (its
    index)."""
    parts = path.relative_to(ROOT).parts
    if parts[0] != "validation":
        return f"{parts[0]}.{parts[1]}" if len(parts) > 2 else parts[0]
    if len(parts) == 2:
        return "validation" if parts[1] == "__init__.py" else Path(parts[1]).stem
    return parts[1]


def imported_parts(path: Path) -> set[str]:
    """The parts of flapwing that one module imports (its own part included if it does)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.ImportFrom):
            continue
        if node.level:  # relative: within its own folder, or above it
            base = path.parents[node.level - 1]
            if node.module:
                base = base / node.module.split(".")[0]
                base = base if base.is_dir() else base.with_suffix(".py")
            found.add(part_of(base / "__init__.py" if base.is_dir() else base))
        elif (node.module or "").startswith("flapwing."):
            names = node.module.split(".")[1:]
            if names[0] != "validation":
                subpackage = ROOT.joinpath(*names[:2])
                found.add(".".join(names[:2]) if subpackage.is_dir() else names[0])
            elif len(names) > 1:
                found.add(names[1])
            else:
                found |= {alias.name for alias in node.names}
    return found


def modules() -> list[Path]:
    """Every module of the three folders."""
    return sorted(p for folder in FOLDERS for p in (ROOT / folder).rglob("*.py"))


def import_graph() -> dict[str, set[str]]:
    """Part to the other parts it imports."""
    graph: dict[str, set[str]] = {part: set() for part in LAYER}
    for path in modules():
        part = part_of(path)
        if part in graph:
            graph[part] |= imported_parts(path) - {part}
    return graph


def diagram_svg() -> str:
    """The structure as an SVG: a row of boxes per layer, an arrow per import."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    graph = import_graph()
    figure, axes = plt.subplots(figsize=(7.5, 0.75 * len(LAYERS) + 0.7))
    axes.set_axis_off()
    centre = {}
    for level, parts in enumerate(LAYERS):
        y = len(LAYERS) - 1 - level
        for index, part in enumerate(parts):
            x = (index + 1) / (len(parts) + 1)
            centre[part] = (x, y)
            axes.text(
                x,
                y,
                part,
                ha="center",
                va="center",
                fontsize=11,
                family="monospace",
                bbox={"boxstyle": "round,pad=0.5", "fc": "#eef3fb", "ec": "#33507a"},
            )
    for source, targets in graph.items():
        for target in targets & set(centre):
            axes.add_patch(
                FancyArrowPatch(
                    centre[source],
                    centre[target],
                    arrowstyle="-|>",
                    mutation_scale=12,
                    shrinkA=16,
                    shrinkB=16,
                    color="#6b7f99",
                    lw=0.9,
                    connectionstyle="arc3,rad=0.08",
                )
            )
    axes.set_xlim(0, 1)
    axes.set_ylim(-0.6, len(LAYERS) - 0.4)
    stream = io.StringIO()
    figure.savefig(stream, format="svg", bbox_inches="tight")
    plt.close(figure)
    svg = stream.getvalue()
    return svg[svg.index("<svg") :]


def setup(app):
    """Register the ``structure-diagram`` directive."""
    from docutils import nodes
    from sphinx.util.docutils import SphinxDirective

    class StructureDiagram(SphinxDirective):
        """The package structure drawn from the imports, inline as SVG."""

        def run(self):
            for path in modules():
                self.env.note_dependency(str(path))
            return [nodes.raw("", diagram_svg(), format="html")]

    app.add_directive("structure-diagram", StructureDiagram)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
