"""JSON parsing that remembers the line of every object member and array element.

The standard library's pure-Python scanner is reused with its object and array parsers wrapped:
each wrapper records where the values of its own container start, so errors about a field can
name its line. Objects come back as LocatedDict and arrays as LocatedList; duplicate keys are a
parse error (a silently overwritten key hides typos).
"""

from __future__ import annotations

import bisect
import json
import json.decoder
import json.scanner
from collections.abc import Callable
from typing import Any


class LocatedDict(dict):
    """A JSON object with ``line`` (its opening brace) and ``lines[key]`` (each value)."""

    line: int
    lines: dict[str, int]


class LocatedList(list):
    """A JSON array with ``line`` (its opening bracket) and ``lines[i]`` (each element)."""

    line: int
    lines: list[int]


class _Decoder(json.JSONDecoder):
    def __init__(self, text: str) -> None:
        super().__init__()
        newlines = [i for i, c in enumerate(text) if c == "\n"]

        def line_of(index: int) -> int:
            return bisect.bisect_left(newlines, index) + 1

        def recording(scan_once: Callable, starts: list[int]) -> Callable:
            def scan(string: str, index: int) -> tuple[Any, int]:
                starts.append(index)
                return scan_once(string, index)

            return scan

        def parse_object(
            s_and_end: tuple[str, int], strict: bool, scan_once: Callable, *_args: Any, **_kw: Any
        ) -> tuple[LocatedDict, int]:
            starts: list[int] = []
            pairs, end = json.decoder.JSONObject(
                s_and_end, strict, recording(scan_once, starts), None, lambda p: p
            )
            text, brace = s_and_end
            out = LocatedDict()
            out.line, out.lines = line_of(brace - 1), {}
            for (key, value), start in zip(pairs, starts):
                if key in out:
                    raise json.JSONDecodeError(f"duplicate key '{key}'", text, start)
                out[key] = value
                out.lines[key] = line_of(start)
            return out, end

        def parse_array(
            s_and_end: tuple[str, int], scan_once: Callable, *_args: Any, **_kw: Any
        ) -> tuple[LocatedList, int]:
            starts: list[int] = []
            values, end = json.decoder.JSONArray(s_and_end, recording(scan_once, starts))
            out = LocatedList(values)
            out.line, out.lines = line_of(s_and_end[1] - 1), [line_of(s) for s in starts]
            return out, end

        self.parse_object = parse_object
        self.parse_array = parse_array
        self.scan_once = json.scanner.py_make_scanner(self)


def loads(text: str) -> Any:
    """Parses JSON text into LocatedDict / LocatedList containers and plain scalars.

    NaN and Infinity are accepted here, as by ``json.loads``, so that the scene checks can
    report them with their field.

    Raises:
        json.JSONDecodeError: malformed JSON or a duplicate key (with ``lineno``).
    """
    return _Decoder(text).decode(text)
