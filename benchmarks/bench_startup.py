"""Start-up cost of the command line (issue 19): CPU seconds (user + system, the child
processes' own) of ``python -m wrenchspace --help``, ``--version``, ``python -c "import
wrenchspace"`` and one ``grasp`` on a 40 mm cube, median over ``--repeat`` runs, next to a
bare Python.

Run:  python benchmarks/bench_startup.py  [--repeat N]
      PYTHONPATH=OTHER/src python benchmarks/bench_startup.py   # another checkout

Prints a Markdown table (recorded in benchmarks/README.md). The figures are CPU time, so a
busy machine inflates them less than wall clock; compare them only on one machine.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def cpu_seconds(argv: list[str], cwd: str) -> float:
    """CPU seconds of one run of ``argv`` (its user and system time)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, cwd=cwd, check=True, capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    py = sys.executable
    exe = [py, "-m", "wrenchspace"]  # the package on sys.path (PYTHONPATH picks a checkout)
    with tempfile.TemporaryDirectory() as tmp:
        cube = Path(tmp) / "cube.stl"
        subprocess.run(
            [py, "-c", f"import trimesh; trimesh.creation.box([0.04] * 3).export({str(cube)!r})"],
            check=True,
        )
        cases = {
            "python -c pass": [py, "-c", "pass"],
            'python -c "import wrenchspace"': [py, "-c", "import wrenchspace"],
            "wrenchspace --help": [*exe, "--help"],
            "wrenchspace --version": [*exe, "--version"],
            "wrenchspace grasp cube.stl (one 6DFC grasp)": [
                *exe,
                "grasp",
                str(cube),
                "--center",
                "0",
                "0",
                "0",
                "--axis",
                "1",
                "0",
                "0",
            ],
        }
        print(f"Python {sys.version.split()[0]}, {os.cpu_count()} cores, median of {args.repeat}")
        print("\n| command | CPU s |\n|---|---|")
        for name, argv in cases.items():
            times = [cpu_seconds(argv, tmp) for _ in range(args.repeat)]
            print(f"| `{name}` | {statistics.median(times):.2f} |")


if __name__ == "__main__":
    main()
