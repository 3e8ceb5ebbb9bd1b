"""Reading a JSON file for any of the formats, with one line for every way it can fail."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError

__all__ = ["read_json"]


def read_json(path: str | Path, field: str) -> Any:
    """The decoded JSON of ``path``, a file of the format ``field`` names (``"gripper"``,
    ``"layout"`` ...): a missing, unreadable (a folder, binary, not UTF-8) or invalid file,
    or one nested too deeply to decode, is an :class:`~wrenchspace.errors.InvalidInputError`
    that names the field and the file."""
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidInputError(f"{field}: no such file: {str(path)!r}") from None
    except json.JSONDecodeError as exc:
        raise InvalidInputError(
            f"{field}: {str(path)!r} is not valid JSON (invalid JSON at line {exc.lineno} "
            f"column {exc.colno}: {exc.msg})"
        ) from None
    except RecursionError:
        raise InvalidInputError(f"{field}: {str(path)!r} nests too deeply to read") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"{field}: cannot read {str(path)!r} ({exc})") from None
