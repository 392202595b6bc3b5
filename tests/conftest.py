"""Shared fixtures: the repository root, the built runtime and a local Dask cluster."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SPECPOLY = REPO / ".venv" / "bin" / "specpoly"


@pytest.fixture(scope="module")
def client():
    """A local Dask cluster of two one-thread worker processes, per test module."""
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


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


def grid(z: float, half: float, cells: int, up: bool, material: str):
    """A flat square mesh in the plane z, normals up or down, for closed-form render checks."""
    from specpoly.scene.model import Mesh

    xs = np.linspace(-half, half, cells + 1)
    x, y = np.meshgrid(xs, xs)
    positions = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], axis=1)
    normals = np.tile([0.0, 0.0, 1.0 if up else -1.0], (len(positions), 1))
    triangles = []
    for j in range(cells):
        for i in range(cells):
            a = j * (cells + 1) + i
            b, c, d = a + 1, a + cells + 1, a + cells + 2
            triangles += [[a, b, d], [a, d, c]] if up else [[a, d, b], [a, c, d]]
    return Mesh(positions, normals, np.array(triangles, np.int32), material)


def planted(chain: str, count: int, seed: int) -> list[dict]:
    """Query objects with a planted path each."""
    from specpoly.forward import plant_chain

    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        case = plant_chain(rng, chain)
        out.append(
            {
                "chain": chain,
                "start": case.start.tolist(),
                "end": case.end.tolist(),
                "triangles": [{"p": t[0].tolist(), "n": t[1].tolist()} for t in case.triangles],
                "eta": case.eta.tolist(),
            }
        )
    return out


def without_timing(answer: dict) -> dict:
    """An answer without its one measured field, stats.seconds."""
    return {**answer, "stats": {k: v for k, v in answer["stats"].items() if k != "seconds"}}


def jsonl(queries: list[dict]) -> str:
    """Query objects as JSONL text, one per line."""
    return "".join(json.dumps(q) + "\n" for q in queries)
