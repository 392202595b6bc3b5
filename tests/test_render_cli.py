"""`specpoly render` and `specpoly generate --scene` from the command line."""

import json
import subprocess
import sys

import pytest


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "specpoly", *args], capture_output=True, text=True, cwd=cwd
    )


def test_render_writes_exr_png_and_the_stats_contract(tmp_path):
    done = run("render", "pool", "-o", str(tmp_path / "p"), "--width", "48", "--height", "40")
    assert done.returncode == 0, done.stderr
    assert "chain types T" in done.stderr
    stats = json.loads((tmp_path / "p.json").read_text())
    for key in ("seconds", "chains", "tuples_tested", "tuples_solved", "paths_valid"):
        assert key in stats
    assert stats["chains"] == ["T"] and stats["width"] == 48 and stats["height"] == 40
    assert 0 < stats["tuples_solved"] < stats["tuples_all"]
    assert stats["paths_valid"] > 0
    from specpoly.image_io import read_exr

    image = read_exr(tmp_path / "p.exr")
    assert image.shape == (40, 48, 3) and image.max() > 0
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, message",
    [
        (["render", "nowhere"], "nowhere"),
        (["render", "pool", "--width", "0"], "--width/--height"),
        (["render", "pool", "--threads", "0"], "--threads"),
    ],
)
def test_render_rejects_bad_arguments_in_one_line(tmp_path, args, message):
    done = run(*args[:2], "-o", str(tmp_path / "x"), *args[2:])
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr


def test_a_chain_without_kernels_says_how_to_generate_it(tmp_path):
    scene = {
        "camera": {"origin": [0, -3, 2], "target": [0, 0, 0], "width": 8, "height": 8},
        "lights": [{"type": "point", "position": [0, 0, 3], "intensity": 5}],
        "materials": {
            "glass": {"type": "dielectric", "int_ior": 1.5},
            "floor": {"type": "diffuse"},
        },
        "shapes": [
            {"type": "sphere", "material": "glass"},
            {"type": "rectangle", "material": "floor", "transform": [{"translate": [0, 0, -1]}]},
        ],
        "integrator": {"max_chain_length": 3, "chains": ["TTT"]},
    }
    path = tmp_path / "s.json"
    path.write_text(json.dumps(scene))
    done = run("render", str(path), "-o", str(tmp_path / "x"))
    assert done.returncode == 2
    assert "TTT" in done.stderr and f"specpoly generate --scene {path}" in done.stderr


def test_generate_for_a_mirror_scene_emits_only_reflection_kernels(tmp_path):
    done = run("generate", "--scene", "ring", "--out", str(tmp_path), "--no-build")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.glob("chain_*.hpp")) == ["chain_R.hpp", "chain_RR.hpp"]
    registry = (tmp_path / "registry.hpp").read_text()
    assert "chain_RR.hpp" in registry and "chain_T" not in registry
