"""Reading the files of every format, with one line for every way they can fail.

One layer for all readers: the file must exist and be a file (not a folder), JSON files are
at most :data:`MAX_JSON_BYTES` and nested at most as deep as Python's decoder allows, text is
UTF-8 with or without a byte-order mark (anything else is an error naming the file and the
byte offset), and a CSV's header has no repeated column, every row as many values as the
header, and no field longer than :data:`MAX_CSV_FIELD` characters. Each failure is an
:class:`~wrenchspace.errors.InvalidInputError` that names the field (the kind of file: the
command line translates it to its option) and the file.
"""

from __future__ import annotations

import codecs
import csv
import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import InvalidInputError

__all__ = ["MAX_CSV_FIELD", "MAX_JSON_BYTES", "csv_records", "read_json"]

#: The largest JSON file any format reads (a gripper, a layout, a snapshot ... is kilobytes).
MAX_JSON_BYTES = 64 * 2**20

#: The longest CSV field, characters (the csv module's own default limit).
MAX_CSV_FIELD = 131_072


def _a_file(path: Path, field: str) -> None:
    if not path.exists():
        raise InvalidInputError(f"{field}: no such file: {str(path)!r}")
    if not path.is_file():
        raise InvalidInputError(f"{field}: {str(path)!r} is not a file")


def _undecodable(path: Path, field: str) -> InvalidInputError:
    """The error for a file that is not UTF-8, with the offset of its first bad byte (found
    again from the start: a decoding error only knows its place in the current chunk)."""
    decoder = codecs.getincrementaldecoder("utf-8")()
    offset, where = 0, "?"
    with path.open("rb") as f:
        while chunk := f.read(2**20):
            try:
                decoder.decode(chunk)
            except UnicodeDecodeError as exc:
                where = f"0x{chunk[exc.start]:02x} at byte {offset + exc.start}"
                break
            offset += len(chunk)
    return InvalidInputError(
        f"{field}: {str(path)!r} is not UTF-8 text ({where}); save it as UTF-8"
    )


def read_json(path: str | Path, field: str) -> Any:
    """The decoded JSON of ``path``, a file of the format ``field`` names (``"gripper"``,
    ``"layout"`` ...): a missing, unreadable (a folder, binary, not UTF-8), oversized or
    invalid file, or one nested too deeply to decode, is an
    :class:`~wrenchspace.errors.InvalidInputError` that names the field and the file."""
    path = Path(path)
    _a_file(path, field)
    size = path.stat().st_size
    if size > MAX_JSON_BYTES:
        raise InvalidInputError(
            f"{field}: {str(path)!r} is {size / 2**20:.0f} MiB; at most "
            f"{MAX_JSON_BYTES // 2**20} MiB is read"
        )
    try:
        raw = path.read_bytes()
        return json.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise _undecodable(path, field) from None
    except json.JSONDecodeError as exc:
        raise InvalidInputError(
            f"{field}: {str(path)!r} is not valid JSON (invalid JSON at line {exc.lineno} "
            f"column {exc.colno}: {exc.msg})"
        ) from None
    except RecursionError:
        raise InvalidInputError(f"{field}: {str(path)!r} nests too deeply to read") from None
    except OSError as exc:
        raise InvalidInputError(f"{field}: cannot read {str(path)!r} ({exc})") from None


@contextmanager
def csv_records(
    path: str | Path, field: str
) -> Iterator[tuple[list[str], Iterator[tuple[int, list[str]]]]]:
    """The header (stripped) of the CSV file ``path`` and an iterator of its rows ``(number,
    values)``, numbered from 1 after the header, read as they are consumed; blank lines are
    skipped. A repeated column, a row with more or fewer values than the header, an
    oversized field or text that is not UTF-8 is an error naming the file (and the row)."""
    path = Path(path)
    _a_file(path, field)
    try:
        f = path.open(newline="", encoding="utf-8-sig")
    except OSError as exc:
        raise InvalidInputError(f"{field}: cannot read {str(path)!r} ({exc})") from None
    with f:
        reader = csv.reader(f)
        where = str(path)

        def decoded(part: str) -> list[str] | None:
            try:
                return next(reader)
            except StopIteration:
                return None
            except UnicodeDecodeError:
                raise _undecodable(path, field) from None
            except csv.Error as exc:
                raise InvalidInputError(f"{field}: {where} {part}: {exc}") from None

        header = [h.strip() for h in (decoded("header") or [])]
        repeated = sorted({h for h in header if header.count(h) > 1})
        if repeated:
            raise InvalidInputError(
                f"{field}: {where}: column(s) given twice: {', '.join(repeated)}"
            )

        def rows() -> Iterator[tuple[int, list[str]]]:
            number = 0
            while True:
                values = decoded(f"row {number + 1}")
                if values is None:
                    return
                if not values or all(not v.strip() for v in values):
                    continue
                number += 1
                if len(values) != len(header):
                    raise InvalidInputError(
                        f"{field}: {where} row {number}: {len(values)} values for "
                        f"{len(header)} columns"
                    )
                yield number, values

        yield header, rows()
