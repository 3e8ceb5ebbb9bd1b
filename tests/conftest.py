"""Shared builders for the tests: small grasps whose answers are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

import wrenchspace as ws


def antipodal(model, r: float = 0.02, axis: int = 2, tangent=(1.0, 0.0, 0.0)) -> ws.ContactGrasp:
    """Two contacts at -r and +r along ``axis``, normals pointing at the centre (the COM)."""
    e = np.eye(3)[axis]
    t = np.asarray(tangent, dtype=float)
    return ws.ContactGrasp(
        (ws.Contact.at(model, -r * e, e, t), ws.Contact.at(model, r * e, -e, t))
    )


def run_readme_block(first: str, folder, capsys) -> dict[str, str]:
    """Run the README's command block that starts with the line ``first``, as written, in
    ``folder`` (the current directory): globs expanded, ``> FILE`` written as a shell
    would, comments dropped. Returns each line's output; fails on a non-zero exit."""
    import shlex
    from pathlib import Path

    from wrenchspace import cli

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    block = readme[readme.index(first) :]
    lines = [ln.split("#")[0].strip() for ln in block[: block.index("```")].splitlines()]
    outputs = {}
    for line in [ln for ln in lines if ln]:
        words = shlex.split(line)[1:]
        target = words[words.index(">") + 1] if ">" in words else None
        words = words[: words.index(">")] if target else words
        argv = [str(p) for w in words for p in (sorted(Path(folder).glob(w)) if "*" in w else [w])]
        assert cli.main(argv) == 0, line
        outputs[line] = capsys.readouterr().out
        if target:
            Path(target).write_text(outputs[line])
    return outputs


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)


#: Rows ``(case, min ratio, max ratio, rms)`` of fitted-ellipsoid support functions against
#: the exact ``h(d)``, appended by the limit-surface tests and printed after the run.
ELLIPSOID_ERRORS: list[tuple[str, float, float, float]] = []


def pytest_terminal_summary(terminalreporter) -> None:
    if not ELLIPSOID_ERRORS:
        return
    terminalreporter.section("fitted friction ellipsoids vs the exact support function h(d)")
    terminalreporter.write_line(f"{'case':<44} {'min':>7} {'max':>7} {'rms':>7}")
    for case, lo, hi, rms in ELLIPSOID_ERRORS:
        terminalreporter.write_line(f"{case:<44} {lo:7.3f} {hi:7.3f} {rms:7.3f}")


def nested_close(x, y) -> bool:
    """Nested dicts and lists equal but for rounding (a grasp's axes are renormalised)."""
    if isinstance(x, dict):
        return (
            isinstance(y, dict)
            and x.keys() == y.keys()
            and all(nested_close(x[k], y[k]) for k in x)
        )
    if isinstance(x, list):
        return isinstance(y, list) and len(x) == len(y) and all(map(nested_close, x, y))
    if isinstance(x, float) and isinstance(y, float):
        return bool(np.isclose(x, y, rtol=1e-12, atol=1e-15, equal_nan=True))
    return x == y
