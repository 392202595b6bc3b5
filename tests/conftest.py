"""Shared fixtures: the repository root and the built runtime."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SPECPOLY = REPO / ".venv" / "bin" / "specpoly"


@pytest.fixture(scope="session")
def rt():
    """The compiled runtime module (built by `make build`)."""
    from specpoly import runtime

    return runtime.load()


def run_cli(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    """Runs the installed `specpoly` command."""
    command = [str(SPECPOLY)] if SPECPOLY.exists() else [sys.executable, "-m", "specpoly"]
    return subprocess.run(
        command + list(args), input=stdin, capture_output=True, text=True, timeout=600
    )


class FloatRing:
    """The derivation's ring over plain floats, at one point (u, v)."""

    def __init__(self, values: dict, u: float, v: float) -> None:
        self.values, self.u, self.v = values, u, v

    def input(self, name: str) -> float:
        return self.values[name]


def physical(case, positions, law: float, plane: float, inside: float) -> tuple[bool, str]:
    """The independent physics check of a path for a planted case's query."""
    from specpoly.physics import check_case

    return check_case(case, positions, law, plane, inside)
