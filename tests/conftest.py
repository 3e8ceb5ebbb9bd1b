"""Shared builders for the tests: small grasps whose answers are known in closed form."""

from __future__ import annotations

import os
import shutil
import subprocess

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


def browser_path() -> str | None:
    """A headless-capable Chromium on this machine, or ``None``."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(browser: str, page, png, tmp_path, size=(1200, 1400)) -> np.ndarray:
    """The page rendered by headless Chromium, ``(height, width, 3)`` RGB in 0-255."""
    import matplotlib.image as mpimg

    subprocess.run(
        [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            f"--user-data-dir={tmp_path / 'profile'}",
            f"--window-size={size[0]},{size[1]}",
            "--virtual-time-budget=5000",
            f"--screenshot={png}",
            page.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    return np.round(mpimg.imread(png)[..., :3] * 255).astype(int)


def count_pixels(img: np.ndarray, colour: tuple[int, int, int], tol: int) -> int:
    return int(np.sum(np.max(np.abs(img - np.array(colour)), axis=2) <= tol))


def require_browser() -> str:
    """Chromium's path; skips the test without one, unless ``WRENCHSPACE_REQUIRE_BROWSER``
    is set (CI installs it), where a missing browser fails."""
    browser = browser_path()
    if browser is None:
        if os.environ.get("WRENCHSPACE_REQUIRE_BROWSER"):
            pytest.fail("WRENCHSPACE_REQUIRE_BROWSER is set but no Chromium was found")
        pytest.skip("no Chromium (the CI script installs Debian's chromium)")
    return browser


@pytest.fixture(scope="session")
def readme(tmp_path_factory):
    """The README's blocks, all run once (:mod:`test_readme`): the folder they ran in, each
    block's error (``None`` when it ran), and each command line's output."""
    from readme_runner import run_readme

    return run_readme(tmp_path_factory.mktemp("readme"))
