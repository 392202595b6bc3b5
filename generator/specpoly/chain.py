"""Chain specifications: the law at each specular vertex, from the start to the end point."""

from __future__ import annotations

from dataclasses import dataclass

LAWS = {"R": "reflection", "T": "refraction"}


class ChainError(ValueError):
    """A chain string that names no valid chain."""


@dataclass(frozen=True)
class Chain:
    """A chain such as ``R`` or ``TT``: one law letter per specular vertex."""

    letters: str

    @staticmethod
    def parse(text: str) -> Chain:
        """Validates a chain string.

        Args:
            text: Letters over {R, T}, ordered from the start point to the end point.

        Returns:
            The chain.

        Raises:
            ChainError: when the string is empty or has a letter other than R or T.
        """
        if not isinstance(text, str) or not text:
            raise ChainError("chain: must be a non-empty string of R and T letters")
        for position, letter in enumerate(text):
            if letter not in LAWS:
                raise ChainError(
                    f"chain: unknown letter {letter!r} at position {position} in {text!r}"
                    " (expected R or T)"
                )
        return Chain(text)

    def __len__(self) -> int:
        return len(self.letters)

    def __str__(self) -> str:
        return self.letters
