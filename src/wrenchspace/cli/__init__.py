"""The ``wrenchspace`` command line: one module per command, each declaring its options
(``add_parser``) and running it; what they share is in :mod:`wrenchspace.cli.common`.

Commands (``wrenchspace COMMAND --help`` for each): ``quality`` (one metric of a grasp given
as contacts), ``grasp`` (whether a parallel-jaw grasp on a mesh holds), ``examples``,
``plan`` (the most reliable grasps per stable pose), ``demo`` (the README's main job),
``suction``, ``tactile``, ``prehension``, ``icr``, ``label`` (a dataset at scale),
``export``, ``report``, ``evaluate`` (models against labels), ``simulate`` (MuJoCo labels)
and ``objects`` (the bundled objects).

User errors print one line and exit with status 2; a solver failure prints one line and
exits with status 1. Nothing here is imported by the library.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import SolverError, WrenchSpaceError
from . import (
    demo,
    evaluate,
    examples,
    export,
    grasp,
    icr,
    label,
    objects,
    plan,
    prehension,
    quality,
    report,
    simulate,
    suction,
    tactile,
)
from .common import Parser
from .quality import METRICS

__all__ = ["METRICS", "build_parser", "main"]

#: The commands, in the order ``--help`` lists them.
_COMMANDS = (
    quality,
    grasp,
    examples,
    plan,
    demo,
    suction,
    tactile,
    prehension,
    icr,
    label,
    export,
    report,
    evaluate,
    simulate,
    objects,
)


class _Version(argparse.Action):
    """``--version``: the installed version, looked up only when asked for (the package
    metadata costs a tenth of the start-up otherwise)."""

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        from .. import __version__

        print(f"wrenchspace {__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``wrenchspace`` command."""
    parser = Parser(
        prog="wrenchspace",
        description="Analytic grasp analysis with soft and area contacts: contact wrench "
        "sets, grasp wrench spaces and quality metrics.",
    )
    parser.add_argument("--version", action=_Version, nargs=0, help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for command in _COMMANDS:
        command.add_parser(sub)
    return parser


#: The command-line names of the library's file and folder fields, for its error messages
#: (the library names its own fields: ``mesh: no such file ...``; a command whose flag for
#: a field differs sets ``fields`` in its parser's defaults).
_FIELDS = {
    "mesh": "MESH",
    "dataset": "DATASET",
    "results": "RESULTS",
    "trials": "TRIALS.csv",
    "snapshot": "SNAPSHOT.json",
    "layout": "--layout",
    "threshold": "--threshold",
    "mu": "--mu",
    "force": "--force",
    "mass": "--mass",
    "gripper": "--gripper",
    "cup": "--cup",
    "contacts": "CONTACTS.json",
    "figure": "--plot",
    "predictions": "--predictions",
    "scheduler": "--scheduler",
    "report": "--out",
    "sigma_r": "--sigma-r",
    "sigma_rotation": "--sigma-rot",
}


def _in_cli_terms(message: str, fields: dict[str, str]) -> str:
    """``message`` with its leading library field named as the command line names it."""
    field, sep, rest = message.partition(": ")
    names = {**_FIELDS, **fields}
    return f"{names[field]}: {rest}" if sep and field in names else message


#: Each command's output options (argparse names), checked before any work starts.
_OUTPUTS = {
    "out": "--out",
    "plot": "--plot",
    "view": "--view",
    "predictions": "--predictions",
    "write_example": "--write-example",
    "write_examples": "--write-examples",
    "write_files": "--write-files",
    "export": "--export",
    "ply": "--ply",
}


def _check_outputs(args: Any) -> None:
    """Every output path must be writable where it would go: its first existing ancestor a
    folder that may be written (not a file), so that a run does not fail at its end."""
    from ..errors import InvalidInputError

    for name, flag in _OUTPUTS.items():
        value = getattr(args, name, None)
        if not isinstance(value, str) or not value:
            continue
        ancestor = Path(value).parent
        while not ancestor.exists() and ancestor != ancestor.parent:
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise InvalidInputError(
                f"{flag}: cannot write {value!r}: {str(ancestor)!r} is not a folder"
            )
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise InvalidInputError(
                f"{flag}: cannot write {value!r}: {str(ancestor)!r} is not writable"
            )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``wrenchspace`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    fields = getattr(args, "fields", {})
    try:
        _check_outputs(args)
        return args.func(args)
    except SolverError as exc:
        print(f"wrenchspace: solver error: {_in_cli_terms(str(exc), fields)}", file=sys.stderr)
        return 1
    except WrenchSpaceError as exc:
        print(f"wrenchspace: error: {_in_cli_terms(str(exc), fields)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (``| head``): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the exit's flush does not fail
        return 141
    except KeyboardInterrupt:  # Ctrl-C: one line (a run's store keeps its finished chunks)
        print("wrenchspace: interrupted", file=sys.stderr)
        return 130
