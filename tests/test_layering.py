"""The import picture stays one-directional (checked on the source, statically): the
library never imports the command line, and the metrics import no patches, plotting,
files or workflows."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src" / "wrenchspace"

WORKFLOWS = {
    "patch", "plotting", "io", "robust", "planning", "evaluation", "engine", "closing",
    "jaws", "sim", "report", "showcase", "suction", "tactile", "prehension", "icr", "cli",
    "grasp_models", "uncertainty", "view",
}  # fmt: skip
METRICS = ("quality", "wrench", "criteria", "solvers", "contacts/base", "contacts/point",
           "contacts/soft_point")  # fmt: skip


def imports(path: Path) -> set[str]:
    """The wrenchspace top-level modules (or subpackages) that a file imports."""
    package = list(path.relative_to(SRC).parts[:-1])  # the file's package, below wrenchspace
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[: len(package) - (node.level - 1)]
            if node.module:
                target = [*base, *node.module.split(".")]
                out.add(target[0])
            else:  # from . import a, b
                out.update(base[:1] or [a.name for a in node.names])
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("wrenchspace."):
            out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            out.update(
                a.name.split(".")[1] for a in node.names if a.name.startswith("wrenchspace.")
            )
    return out


def test_the_library_never_imports_the_cli():
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC)
        if rel.parts[0] == "cli" or rel.name == "__main__.py":
            continue
        assert "cli" not in imports(path), rel


def test_metrics_import_no_workflows():
    for name in METRICS:
        files = (
            sorted((SRC / name).rglob("*.py")) if (SRC / name).is_dir() else [SRC / f"{name}.py"]
        )
        for path in files:
            found = imports(path) & WORKFLOWS
            assert not found, (path.relative_to(SRC), found)


def test_the_checker_sees_imports():
    # the checker itself must see what is there: the CLI imports the engine, jaws imports
    # the closing, and quality imports wrench
    assert "engine" in imports(SRC / "cli" / "label.py")
    assert "closing" in imports(SRC / "jaws.py")
    assert "wrench" in imports(SRC / "quality" / "hull.py")


def test_the_benchmarks_imports_resolve():
    # The benchmark scripts run by hand, not in the suite: the names they import from the
    # package must exist (a rename or a move would otherwise break them silently).
    import importlib

    root = SRC.parent.parent
    for path in [*sorted((root / "benchmarks").glob("*.py")), root / "docs" / "make_figures.py"]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("wrenchspace"):
                module = importlib.import_module(node.module)
                for alias in node.names:
                    assert hasattr(module, alias.name), (path.name, node.module, alias.name)


def test_the_command_line_starts_without_the_heavy_libraries():
    """Issue 19: ``import wrenchspace`` and the command line's ``--help`` import no scipy,
    trimesh, solver, plotting or dataset library (they cost most of a second of start-up);
    the names are imported on first use, and still resolve."""
    import subprocess
    import sys

    code = (
        "import contextlib, io, sys\n"
        "import wrenchspace as ws\n"
        "from wrenchspace import cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        "        cli.main(['--help'])\n"
        "    except SystemExit:\n"
        "        pass\n"
        "heavy = ('scipy', 'trimesh', 'qpsolvers', 'daqp', 'matplotlib', 'sklearn', 'rich',\n"
        "         'manifold3d', 'mujoco', 'dask', 'importlib.metadata')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
        "print(ws.SoftPoint.__name__, ws.YUMI.name, ws.__version__ != '',\n"
        "      'scipy' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    first, second = done.stdout.splitlines()
    assert first == "[]", first
    assert second == "SoftPoint yumi True True"  # resolved on first use, scipy with them
