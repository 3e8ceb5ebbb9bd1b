"""``wrenchspace objects``: the bundled test objects."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError
from .common import add_json, print_json


def _cmd_objects(args: argparse.Namespace) -> int:

    from ..bundled import bundled, bundled_names

    rows = []
    for name in bundled_names():
        obj = bundled(name)
        row = {
            "name": name,
            "faces": len(obj.mesh.faces),
            "mass": obj.mass,
            "mu": obj.mu,
            "size": obj.mesh.extents.tolist(),
        }
        if args.export:
            path = Path(args.export)
            try:
                path.mkdir(parents=True, exist_ok=True)
                obj.mesh.export(path / f"{name}.stl")
            except OSError as exc:
                raise InvalidInputError(
                    f"--export: cannot write to {str(path)!r} ({exc})"
                ) from None
            row["file"] = str(path / f"{name}.stl")
        rows.append(row)
    if args.json:
        print_json(rows)
    else:
        for r in rows:
            size = " x ".join(f"{1e3 * v:.0f}" for v in r["size"])
            extra = f"  -> {r['file']}" if "file" in r else ""
            print(
                f"{r['name']:<8} {size} mm, {1e3 * r['mass']:.0f} g, mu {r['mu']}, "
                f"{r['faces']} faces{extra}"
            )
    return 0


def add_parser(sub: Any) -> None:
    """Declare ``wrenchspace objects``."""

    o = sub.add_parser(
        "objects",
        help="the bundled test objects",
        description="List the bundled objects; --export writes them as STL.",
    )
    o.add_argument("--export", metavar="DIR", help="write each object as DIR/NAME.stl")
    add_json(o, "list")
    o.set_defaults(func=_cmd_objects)
