"""Lint and format checks: ruff for Python, clang-format for the hand-written C++."""

import shutil
import subprocess

from conftest import REPO


def test_ruff_clean():
    ruff = REPO / ".venv" / "bin" / "ruff"
    for args in (["check"], ["format", "--check"]):
        result = subprocess.run(
            [str(ruff), *args, "generator", "tests"], cwd=REPO, capture_output=True, text=True
        )
        assert result.returncode == 0, result.stdout + result.stderr


def test_clang_format_clean():
    files = sorted(
        str(p.relative_to(REPO))
        for folder in ("runtime", "tests")
        for p in (REPO / folder).rglob("*")
        if p.suffix in (".cpp", ".hpp")
    )
    assert files
    exe = shutil.which("clang-format")
    assert exe, "clang-format is installed by the bootstrap"
    result = subprocess.run(
        [exe, "--dry-run", "-Werror", *files], cwd=REPO, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr[:3000]
