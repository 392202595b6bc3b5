"""A cursor over parsed JSON that checks types and names file, line and field path on error."""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from typing import Any

from .errors import SceneError, located
from .located_json import LocatedDict, LocatedList


def _type_name(value: object) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return "null"


class Field:
    """One value of the scene file with its path (``shapes[2].transform[0]``) and line.

    Attributes:
        value: the parsed value.
        path: the field path from the root ("" for the root).
        file: the file name for messages.
        line: the line of the value, or None when unknown.
    """

    def __init__(self, value: Any, path: str, file: str, line: int | None) -> None:
        self.value, self.path, self.file, self.line = value, path, file, line

    @classmethod
    def root(cls, value: Any, file: str) -> Field:
        """The whole document."""
        return cls(value, "", file, getattr(value, "line", None))

    def error(self, message: str) -> SceneError:
        """The SceneError for a problem with this field (to raise)."""
        return located(self.file, self.line, self.path, message)

    @property
    def where(self) -> str:
        """The location prefix without a message, for helpers that build their own errors."""
        return str(located(self.file, self.line, self.path, "")).removesuffix(": ")

    # Containers.

    def _child_path(self, key: str | int) -> str:
        if isinstance(key, int):
            return f"{self.path}[{key}]"
        return f"{self.path}.{key}" if self.path else key

    def object(self, allowed: Iterable[str] | None = None, required: Iterable[str] = ()) -> Field:
        """Checks that this is an object that has every ``required`` key.

        With ``allowed`` given, keys outside ``allowed`` and ``required`` are errors (typos).
        """
        if not isinstance(self.value, dict):
            raise self.error(f"expected an object, got {_type_name(self.value)}")
        required = list(required)
        if allowed is not None:
            known = set(allowed) | set(required)
            for key in self.value:
                if key not in known:
                    choices = ", ".join(sorted(known))
                    raise self[key].error(f"unknown key (expected one of {choices})")
        for key in required:
            if key not in self.value:
                raise self.error(f"missing required key '{key}'")
        return self

    def __contains__(self, key: str) -> bool:
        return isinstance(self.value, dict) and key in self.value

    def __getitem__(self, key: str | int) -> Field:
        if isinstance(key, int):
            lines = self.value.lines if isinstance(self.value, LocatedList) else None
            line = lines[key] if lines else self.line
            return Field(self.value[key], self._child_path(key), self.file, line)
        if not isinstance(self.value, dict) or key not in self.value:
            raise self.error(f"missing required key '{key}'")
        lines = self.value.lines if isinstance(self.value, LocatedDict) else {}
        return Field(self.value[key], self._child_path(key), self.file, lines.get(key, self.line))

    def get(self, key: str) -> Field | None:
        """The member, or None when absent."""
        return self[key] if key in self else None

    def keys(self) -> list[str]:
        """The object's keys in file order."""
        return list(self.value)

    def items(self, min_length: int = 0) -> Iterator[Field]:
        """The elements of an array."""
        if not isinstance(self.value, list):
            raise self.error(f"expected an array, got {_type_name(self.value)}")
        if len(self.value) < min_length:
            raise self.error(f"expected at least {min_length} element(s)")
        return (self[i] for i in range(len(self.value)))

    # Scalars.

    def number(
        self, low: float | None = None, high: float | None = None, open_low: bool = False
    ) -> float:
        """A finite number, optionally in [low, high] (or (low, high] with ``open_low``)."""
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(f"expected a number, got {_type_name(v)}")
        if not math.isfinite(v):
            raise self.error(f"must be finite, got {v}")
        if low is not None and (v <= low if open_low else v < low):
            raise self.error(f"must be {'>' if open_low else '>='} {low:g}, got {v:g}")
        if high is not None and v > high:
            raise self.error(f"must be <= {high:g}, got {v:g}")
        return float(v)

    def integer(self, low: int | None = None) -> int:
        """An integer (no fraction), optionally >= low."""
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)) or int(v) != v:
            raise self.error(f"expected an integer, got {v!r}")
        if low is not None and v < low:
            raise self.error(f"must be >= {low}, got {int(v)}")
        return int(v)

    def boolean(self) -> bool:
        """A JSON boolean."""
        if not isinstance(self.value, bool):
            raise self.error(f"expected true or false, got {_type_name(self.value)}")
        return self.value

    def string(self) -> str:
        """A string."""
        if not isinstance(self.value, str):
            raise self.error(f"expected a string, got {_type_name(self.value)}")
        return self.value

    def choice(self, options: Iterable[str]) -> str:
        """A string out of ``options``."""
        options = list(options)
        s = self.string()
        if s not in options:
            raise self.error(f"unknown value '{s}' (expected one of {', '.join(options)})")
        return s

    def vector(self, n: int = 3) -> tuple[float, ...]:
        """An array of ``n`` finite numbers."""
        if not isinstance(self.value, list) or len(self.value) != n:
            got = _type_name(self.value)
            if isinstance(self.value, list):
                got += f" of length {len(self.value)}"
            raise self.error(f"expected an array of {n} numbers, got {got}")
        return tuple(self[i].number() for i in range(n))

    def rgb(self, low: float | None = 0.0) -> tuple[float, float, float]:
        """An RGB triple or one number for all three channels, each >= low."""
        if isinstance(self.value, list):
            values = self.vector(3)
            for i, v in enumerate(values):
                if low is not None and v < low:
                    raise self[i].error(f"must be >= {low:g}, got {v:g}")
            return values  # type: ignore[return-value]
        v = self.number(low=low)
        return (v, v, v)
