"""Every command and Python block of the README runs as written (issue 18): in order, in
one folder, after the example files are written by the README's own command, with the
counts made small (``readme_runner``, which says exactly what it changes)."""

from __future__ import annotations

import pytest

from readme_runner import commands, readme_blocks, small_argv

BLOCKS = readme_blocks()


def test_the_readme_has_blocks_to_run():
    assert len(BLOCKS) >= 15 and {lang for _, lang, _ in BLOCKS} == {"bash", "python"}
    # the example files are written before any command uses them
    assert commands(BLOCKS[0][2])[0].startswith("wrenchspace examples --write-files .")


@pytest.mark.parametrize("line", [line for line, _, _ in BLOCKS])
def test_readme_block_runs(line, readme):
    assert line in readme.errors, f"README block at line {line} did not run"
    assert readme.errors[line] is None, f"README block at line {line}:\n{readme.errors[line]}"


def test_only_the_counts_and_the_scheduler_change():
    argv = [
        "plan",
        "--object",
        "vase",
        "--candidates",
        "200",
        "--robust",
        "10",
        "--top",
        "3",
        "--workers",
        "8",
    ]
    assert small_argv(argv, "tcp://127.0.0.1:1") == [
        "plan", "--object", "vase", "--candidates", "12", "--robust", "2", "--top", "3",
        "--workers", "2",
    ]  # fmt: skip
    assert small_argv(["--scheduler", "tcp://HOST:8786"], "tcp://x:1") == [
        "--scheduler",
        "tcp://x:1",
    ]


def test_a_block_that_does_not_run_as_written_fails(tmp_path):
    """The runner reports a command that fails (a file that is not there), and goes on."""
    from readme_runner import ReadmeRun, _run_command

    with pytest.raises(AssertionError, match="exit 2"):
        _run_command(f"wrenchspace grasp {tmp_path / 'none.stl'} --center 0 0 0 --axis 1 0 0",
                     "tcp://x:1", ReadmeRun(tmp_path))  # fmt: skip
