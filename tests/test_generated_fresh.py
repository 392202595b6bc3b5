"""generated/ must be exactly what the generator produces now, independent of hash seeds."""

import difflib
import os
import subprocess
import sys

from conftest import REPO
from specpoly.chain import Chain
from specpoly.generate import DEFAULT_CHAINS, generate


def test_generated_is_not_stale(tmp_path):
    generate([Chain.parse(c) for c in DEFAULT_CHAINS], tmp_path)
    committed = sorted(p.name for p in (REPO / "generated").iterdir())
    fresh = sorted(p.name for p in tmp_path.iterdir())
    assert committed == fresh, f"generated/ holds {committed}, the generator writes {fresh}"
    for name in fresh:
        old = (REPO / "generated" / name).read_text().splitlines()
        new = (tmp_path / name).read_text().splitlines()
        diff = list(
            difflib.unified_diff(old, new, f"generated/{name}", f"fresh/{name}", lineterm="")
        )
        assert not diff, "generated/ is stale; run `make generate`:\n" + "\n".join(diff[:60])


def test_generation_is_deterministic_across_hash_seeds(tmp_path):
    outputs = []
    for seed in ("1", "12345"):
        out = tmp_path / seed
        code = (
            "from pathlib import Path; from specpoly.chain import Chain; "
            "from specpoly.generate import generate; "
            f"generate([Chain.parse('R'), Chain.parse('T')], Path({str(out)!r}))"
        )
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-c", code], check=True, env=env, cwd=REPO)
        outputs.append({p.name: p.read_text() for p in out.iterdir()})
    assert outputs[0] == outputs[1]


def test_headers_state_operation_counts_and_regeneration():
    for name in ("chain_R.hpp", "chain_T.hpp"):
        text = (REPO / "generated" / name).read_text()
        head = "\n".join(text.splitlines()[:14])
        assert "make generate" in head
        for kernel in ("coefficients", "bezout", "determinant"):
            assert f"//   {kernel}" in head
        assert "flops per system" in head
        assert "std::" not in text, "math calls must stay unqualified for SIMD types"
