"""`--dask` on the command line: local clusters, frames, JSONL answers, unreachable schedulers."""

from __future__ import annotations

import json
import socket
import time

import numpy as np
import pytest

from conftest import jsonl, planted, run_cli, without_timing
from specpoly import runtime
from specpoly.image_io import read_exr
from specpoly.query import load_jsonl
from specpoly.render import render
from specpoly.scene import load_scene

ANIMATED = {
    "camera": {
        "width": 20,
        "height": 16,
        "path": [
            {"frame": 0, "origin": [0, -3, 2], "target": [0, 0, 0]},
            {"frame": 4, "origin": [1, -3, 2], "target": [0, 0, 0.2]},
        ],
    },
    "lights": [{"position": [0.3, 0.2, 3], "intensity": 15}],
    "materials": {
        "floor": {"type": "diffuse", "albedo": 0.8},
        "water": {"type": "dielectric", "int_ior": "water"},
    },
    "shapes": [
        {
            "type": "heightfield",
            "material": "water",
            "resolution": 8,
            "waves": [{"amplitude": 0.02, "wavelength": 0.6}],
        },
        {"type": "rectangle", "material": "floor", "transform": [{"translate": [0, 0, -0.8]}]},
    ],
}


def closed_port() -> int:
    """A local port that nothing listens on."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_render_frames_on_a_local_cluster_equal_one_process(tmp_path):
    path = tmp_path / "animated.json"
    path.write_text(json.dumps(ANIMATED))
    prefix = tmp_path / "out" / "anim"
    done = run_cli(
        "render", str(path), "-o", str(prefix), "--frames", "1:2",
        "--dask", "local:2", "--tile-size", "8",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    scene = load_scene(str(path))
    for frame in (1, 2):
        name = f"anim_{frame:04d}"
        stats = json.loads((prefix.parent / f"{name}.json").read_text())
        assert stats["frame"] == frame and stats["distributed"]["tiles"] == 6
        whole = render(scene.at_frame(frame), str(path), threads=1)
        assert np.array_equal(read_exr(prefix.parent / f"{name}.exr"), whole.image)
        assert stats["paths_valid"] == whole.stats["paths_valid"] > 0
    assert not (prefix.parent / "anim_0000.exr").exists()
    # Without --dask or --frames, an animated scene renders every frame of its path here.
    here = run_cli("render", str(path), "-o", str(tmp_path / "here"), "--quiet")
    assert here.returncode == 0, here.stderr
    assert sorted(p.name for p in tmp_path.glob("here_*.exr")) == [
        f"here_{k:04d}.exr" for k in range(5)
    ]
    assert np.array_equal(
        read_exr(tmp_path / "here_0002.exr"), read_exr(prefix.parent / "anim_0002.exr")
    )


def test_solve_jsonl_on_a_local_cluster_equals_one_process(tmp_path):
    data = planted("R", 12, 11) + planted("RR", 8, 12)
    source = tmp_path / "q.jsonl"
    source.write_text(jsonl(data))
    out = tmp_path / "answers.jsonl"
    done = run_cli(
        "solve", str(source), "-o", str(out), "--dask", "local:2", "--partition-size", "3"
    )
    assert done.returncode == 0, done.stderr
    queries, _ = load_jsonl(source.read_text(), "q", runtime.load().generated_chains())
    from specpoly.solve import solve

    answers = [json.loads(line) for line in out.read_text().splitlines()]
    assert [without_timing(a) for a in answers] == [without_timing(solve(q)) for q in queries]


@pytest.mark.parametrize("command", ["render", "solve"])
def test_an_unreachable_scheduler_is_one_line_within_the_timeout(tmp_path, command):
    address = f"tcp://127.0.0.1:{closed_port()}"
    query = tmp_path / "q.jsonl"
    query.write_text(jsonl(planted("R", 1, 1)))
    args = ["pool", "-o", str(tmp_path / "x")] if command == "render" else [str(query)]
    begin = time.perf_counter()
    done = run_cli(command, *args, "--dask", address, "--dask-timeout", "1")
    seconds = time.perf_counter() - begin
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert lines[-1].startswith(
        f"specpoly: error: --dask {address}: cannot reach the scheduler within 1 s"
    ), done.stderr
    assert len([line for line in lines if "error" in line]) == 1
    assert seconds < 15


@pytest.mark.parametrize(
    "args, message",
    [
        (["--dask", "local:0"], "--dask local:0: local:N needs a positive number of workers"),
        (["--dask", "local:x"], "--dask local:x: local:N needs a positive number of workers"),
        (["--dask", "local:1", "--dask-timeout", "0"], "--dask-timeout: must be positive"),
        (["--tile-size", "16"], "--tile-size: must be positive, and is only for --dask"),
        (["--frames", "3:1"], "--frames: the range 3:1 is empty"),
        (["--frames", "a"], "--frames: expected A:B or A"),
        (["--frames", "0:10000"], "--frames: frame numbers go up to 9999"),
        (
            ["--dask", "tcp://127.0.0.1:1", "--threads", "2"],
            "--threads: only with --dask local:N",
        ),
    ],
)
def test_bad_distributed_arguments_are_one_line(tmp_path, capsys, args, message):
    from specpoly.cli import main

    assert main(["render", "pool", "-o", str(tmp_path / "x"), "--width", "8", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"specpoly: error: {message}"), err


def test_a_running_scheduler_is_used_once_it_has_a_worker(tmp_path):
    from distributed import LocalCluster

    source = tmp_path / "q.jsonl"
    source.write_text(jsonl(planted("R", 4, 21)))
    with LocalCluster(n_workers=0, processes=True, dashboard_address=":0") as cluster:
        address = cluster.scheduler_address
        empty = run_cli("solve", str(source), "--dask", address, "--dask-timeout", "1")
        assert empty.returncode == 2
        assert empty.stderr.strip().splitlines()[-1] == (
            f"specpoly: error: --dask {address}: the scheduler has no workers after 1 s"
        )
        cluster.scale(1)
        done = run_cli("solve", str(source), "--dask", address)
        assert done.returncode == 0, done.stderr
        assert len(done.stdout.splitlines()) == 4
