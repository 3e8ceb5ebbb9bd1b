"""What the commands share: the parser class, shared options, progress bars, inputs."""

from __future__ import annotations

import argparse
import re
from typing import Any, NoReturn

import numpy as np

from ..errors import InvalidInputError

#: A negative number, scientific notation included (argparse's own pattern takes "-1e-06"
#: for an option).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (and exit status 2), and which reads
    ``-1e-06`` as a number."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_closing_args(p: argparse.ArgumentParser) -> None:
    """``--settle`` and ``--lift-accel``, for every command that judges parallel jaws."""
    p.add_argument(
        "--settle",
        choices=("quasi-static", "none"),
        default="quasi-static",
        help="quasi-static (default): the jaws close on the free object, which turns and "
        "slides into the pads before the grasp is judged; none: judge the commanded pose "
        "with the object held fixed (the 6DFC paper's assumption)",
    )
    p.add_argument(
        "--lift-accel",
        type=float,
        default=0.0,
        metavar="A",
        help="acceleration of the lift, m/s^2, added to gravity in the load (default 0)",
    )


def add_score_arg(p: argparse.ArgumentParser) -> None:
    """``--score``: what a grasp's prediction is (for ranking: AP, ROC, Spearman)."""
    p.add_argument(
        "--score",
        choices=("reliability", "margin"),
        default="reliability",
        help="reliability (default): the fraction of samples that hold, a grasp predicted "
        "to hold at >= --threshold; margin: the mean load margin over the samples (how "
        "many times the load the grasp holds, capped at 10), predicted to hold at >= 1",
    )


def parse_models(text: str) -> list[str]:
    from ..contacts.area import AREA_MODELS

    names = [m.strip() for m in text.split(",") if m.strip()]
    bad = [m for m in names if m not in AREA_MODELS]
    if not names or bad:
        raise InvalidInputError(
            f"--model: expected names from {', '.join(AREA_MODELS)} separated by commas, "
            f"got {text!r}"
        )
    return names


def check_counts(args: argparse.Namespace, *names: str) -> None:
    """Counts must be >= 1; checked before any work starts, with the option's name."""
    from .. import _validate

    for name in names:
        _validate.integer(f"--{name.replace('_', '-')}", getattr(args, name), minimum=1)


def progress_bar(description: str, total: int, quiet: bool, unit: str = "it"):
    """A rich progress bar on stderr (nothing with ``quiet``): count, mean rate in ``unit``
    per second since the bar started (work done before it, e.g. resumed, is not counted),
    elapsed time and the ETA at that rate."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TimeElapsedColumn,
    )
    from rich.text import Text

    def rate(task: Any) -> float | None:
        done = task.completed - task.fields.get("initial", 0)
        return done / task.elapsed if task.elapsed and done > 0 else None

    class Rate(ProgressColumn):
        def render(self, task: Any) -> Text:
            r = rate(task)
            return Text(f"{r:.1f} {unit}/s" if r else f"- {unit}/s", style="cyan")

    class Eta(ProgressColumn):
        def render(self, task: Any) -> Text:
            r = rate(task)
            if task.total is None or not r:
                return Text("eta -:--:--", style="cyan")
            left = int(max(task.total - task.completed, 0) / r)
            return Text(f"eta {left // 3600}:{left // 60 % 60:02d}:{left % 60:02d}", style="cyan")

    bar = Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        Rate(),
        TimeElapsedColumn(),
        Eta(),
        console=Console(stderr=True),
        disable=quiet,
        transient=False,
    )
    task = bar.add_task(description, total=total, initial=0)
    return bar, task


class LazyBar:
    """A progress bar (:func:`progress_bar`) that appears at the first update, so that errors
    found before any work are not printed under an empty bar."""

    def __init__(self, description: str, quiet: bool, unit: str) -> None:
        self.args = (description, 1, quiet, unit)
        self.bar: Any = None  # the rich Progress, once shown
        self.task: Any = None

    def update(self, done: int, total: int) -> None:
        if self.bar is None:
            self.bar, self.task = progress_bar(*self.args)
            self.bar.update(self.task, completed=done, total=total, initial=done)
            self.bar.start()
        self.bar.update(self.task, completed=done, total=total)

    def __enter__(self) -> LazyBar:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.stop()


def parse_floats(name: str, text: str | None) -> list[float]:
    if not text:
        return []
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(
            f"{name}: expected numbers separated by commas, got {text!r}"
        ) from None
    if not values or not all(np.isfinite(values)) or min(values) <= 0:
        raise InvalidInputError(f"{name}: expected positive numbers, got {text!r}")
    return values


def load_mesh_object(args: argparse.Namespace) -> Any:
    from ..bundled import bundled
    from ..objects import DEFAULT_MU, load_object

    if bool(getattr(args, "mesh", None)) == bool(getattr(args, "object", None)):
        raise InvalidInputError("MESH/--object: give a mesh file or --object NAME, not both")
    if args.object:  # a bundled object, with the mass and friction asked for
        obj = bundled(args.object)
        mass, mu = getattr(args, "mass", None), getattr(args, "mu", None)
        return obj.replaced(mass=mass, mu=mu) if mass is not None or mu is not None else obj
    return load_object(
        args.mesh, scale=args.scale, mass=args.mass, mu=DEFAULT_MU if args.mu is None else args.mu
    )


def warn_sizes(obj: Any, opening: float, pad: float, max_force: float | None = None) -> None:
    """Print :func:`~wrenchspace.objects.size_warnings` on stderr, in the command line's
    terms (``--scale``, ``--mass``)."""
    import sys

    from ..objects import size_warnings

    flags = {"scale": "--scale", "mass": "--mass"}
    for w in size_warnings(obj, opening, pad, max_force):
        field, _, rest = w.partition(": ")
        print(f"wrenchspace: warning: {flags.get(field, field)}: {rest}", file=sys.stderr)


def unit_vector(v: Any) -> np.ndarray:
    g = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(g)) or not np.linalg.norm(g) > 0:
        raise InvalidInputError(f"--gravity-dir: must be a non-zero direction, got {g.tolist()}")
    return g / np.linalg.norm(g)


def add_engine_options(parser: argparse.ArgumentParser, when: str = "") -> None:
    """--engine, --workers, --scheduler and --quiet of the commands run by the engine."""
    parser.add_argument(
        "--engine",
        choices=("local", "dask"),
        default="local",
        help=f"local process pool, or Dask distributed (extra 'distributed'){when} (local)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes, local or LocalCluster (all cores)",
    )
    parser.add_argument(
        "--scheduler", metavar="ADDR", help="an existing Dask scheduler, e.g. tcp://HOST:8786"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def seed_arg(text: str) -> int:
    """``--seed``: an integer >= 0 (numpy's seeds are)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {value}")
    return value


def add_sigma_rot(parser: argparse.ArgumentParser) -> None:
    """``--sigma-rot``: the grasp's rotation noise, apart from ``--sigma-r``."""
    parser.add_argument(
        "--sigma-rot",
        type=float,
        metavar="RAD",
        help="grasp rotation uncertainty per axis (rotation vector), radians (default "
        "10 rad/m times --sigma-r: 0.03 at 3 mm)",
    )


def uncertainty_of(args: argparse.Namespace) -> Any:
    """The :class:`~wrenchspace.uncertainty.Uncertainty` of ``--sigma-r`` and
    ``--sigma-rot``."""
    from ..uncertainty import Uncertainty

    return Uncertainty(sigma_r=args.sigma_r, sigma_rotation=args.sigma_rot)


def add_load_mass(parser: argparse.ArgumentParser) -> None:
    """``--load-mass``: the mass every grasp holds, in place of the dataset's."""
    parser.add_argument(
        "--load-mass",
        type=float,
        metavar="KG",
        help="the mass every grasp must hold, kg, in place of the rows' and the objects' "
        "(the Dex-Net 3.0 supplement scores RWR on 1 kg for every object)",
    )


def add_json(parser: argparse.ArgumentParser, what: str = "object") -> None:
    """``--json``: print the result as one JSON ``what``."""
    parser.add_argument("--json", action="store_true", help=f"print one JSON {what}")


def add_seed(parser: argparse.ArgumentParser, what: str = "seed") -> None:
    """``--seed N`` (default 0): the run's seed, an integer >= 0; ``what`` says what it seeds."""
    parser.add_argument(
        "--seed", type=seed_arg, default=0, metavar="N", help=f"{what} (default 0)"
    )


def add_plot(parser: argparse.ArgumentParser, what: str) -> None:
    """``--plot FILE``: save a figure of ``what``."""
    parser.add_argument("--plot", metavar="FILE", help=what)


def add_view(parser: argparse.ArgumentParser, what: str) -> None:
    """``--view FILE.html``: write an interactive 3D page of ``what`` (:mod:`wrenchspace.view`)."""
    parser.add_argument(
        "--view",
        metavar="FILE.html",
        help=f"write {what} as an interactive 3D page (rotate, zoom, layers; works offline)",
    )


def add_criterion(parser: argparse.ArgumentParser) -> None:
    """``--criterion NAME``: the success criterion (:mod:`wrenchspace.criteria`)."""
    from ..criteria import CRITERIA

    parser.add_argument(
        "--criterion",
        default="resists",
        metavar="NAME",
        help="what counts as holding in each sample: "
        + "; ".join(f"{k}: {v.description}" for k, v in CRITERIA.items())
        + " (default resists)",
    )


def _strict(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists, paths as
    strings, and every non-finite float as ``None`` (JSON ``null``); any other type that
    JSON does not know is a programming error, and ``json`` raises on it."""
    import math
    import os

    import numpy as np

    if isinstance(value, dict):
        return {str(k): _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    if isinstance(value, np.ndarray):
        return _strict(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


def print_json(value: Any) -> None:
    """Print ``value`` as strict JSON (RFC 8259: no bare NaN or Infinity; an undefined
    number, such as the AUC of a single-class dataset, is ``null``)."""
    import json

    print(json.dumps(_strict(value), allow_nan=False))
