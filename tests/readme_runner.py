"""Running the README's command and Python blocks as written (issue 18; used by the
session fixture ``readme`` of ``conftest.py`` and checked by ``test_readme.py``).

In order, in one folder: only the counts (``--candidates``, ``--robust``, ``--grasps``,
``--trials``, ``--workers``; ``candidates=`` and ``robust=`` in Python) are made small, and
a local Dask scheduler stands in for ``tcp://HOST:8786``, as the README says. A block is
skipped only when an HTML comment ``<!-- readme-test: skip (why) -->`` precedes it (the two
install commands, which CI runs itself); output blocks (no language) are not commands."""

from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import shlex
import subprocess
import sys
import traceback
from dataclasses import dataclass, field
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"

#: The counts made small, and their small values.
SMALL = {"--candidates": 12, "--robust": 2, "--grasps": 4, "--trials": 1, "--workers": 2}
PY_SMALL = {"candidates": 12, "robust": 2}
HOST = "tcp://HOST:8786"


def readme_blocks() -> list[tuple[int, str, str]]:
    """``(line, language, text)`` of the README's bash and python blocks, in order, without
    those marked skip."""
    text = README.read_text(encoding="utf-8")
    pattern = r"(<!-- readme-test: skip[^>]*-->\n)?```(bash|python)\n(.*?)```"
    return [
        (text[: m.start()].count("\n") + 1 + bool(m.group(1)), m.group(2), m.group(3))
        for m in re.finditer(pattern, text, re.S)
        if not m.group(1)
    ]


def commands(block: str) -> list[str]:
    """The block's command lines, continuations joined."""
    return [ln.strip() for ln in block.replace("\\\n", " ").splitlines() if ln.strip()]


def small_argv(words: list[str], scheduler: str) -> list[str]:
    """The words with the counts made small, the scheduler put in and globs expanded."""
    out: list[str] = []
    for i, w in enumerate(words):
        if i and words[i - 1] in SMALL:
            w = str(min(int(w), SMALL[words[i - 1]]))
        w = w.replace(HOST, scheduler)
        out += sorted(glob.glob(w)) or [w] if "*" in w else [w]
    return out


@dataclass
class ReadmeRun:
    """What :func:`run_readme` did: its folder, each block's error (``None``: it ran) by
    its first line in the README, and each command line's standard output."""

    folder: Path
    errors: dict[int, str | None] = field(default_factory=dict)
    outputs: dict[str, str] = field(default_factory=dict)

    def output(self, start: str) -> str:
        """The output of the command line that starts with ``start``."""
        return next(v for k, v in self.outputs.items() if k.startswith(start))


def _run_command(command: str, scheduler: str, run: ReadmeRun) -> None:
    from wrenchspace import cli

    words = shlex.split(command, comments=True)
    target = None
    if ">" in words:
        target, words = words[words.index(">") + 1], words[: words.index(">")]
    if words[0] == "python":
        done = subprocess.run([sys.executable, *words[1:]], capture_output=True, text=True)
        if done.returncode:
            raise AssertionError(f"{command}\n{done.stderr}")
        return
    if words[0] != "wrenchspace":
        raise AssertionError(f"{command}: not a wrenchspace or python command")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(small_argv(words[1:], scheduler))
    if code != 0:
        raise AssertionError(f"{command}: exit {code}\n{err.getvalue()[-2000:]}")
    run.outputs[command] = out.getvalue()
    if target:
        Path(target).write_text(out.getvalue())


def _run_python(line: int, block: str, scheduler: str) -> None:
    code = re.sub(
        r"\b(candidates|robust)=(\d+)",
        lambda m: f"{m.group(1)}={min(int(m.group(2)), PY_SMALL[m.group(1)])}",
        block,
    ).replace(HOST, scheduler)
    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(code, f"README.md, block at line {line}", "exec"), {"__name__": "__main__"})


def run_readme(folder: Path) -> ReadmeRun:
    """Run every block in ``folder``; a block that fails is recorded and the next runs."""
    import distributed

    run = ReadmeRun(Path(folder))
    here = os.getcwd()
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
    try:
        os.chdir(folder)
        for line, lang, block in readme_blocks():
            try:
                if lang == "python":
                    _run_python(line, block, cluster.scheduler_address)
                else:
                    for command in commands(block):
                        _run_command(command, cluster.scheduler_address, run)
                run.errors[line] = None
            except Exception as exc:  # recorded; the block's test shows it
                run.errors[line] = "".join(traceback.format_exception(exc))[-3000:]
    finally:
        os.chdir(here)
        cluster.close()
    return run
