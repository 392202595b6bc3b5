"""`specpoly bench --tradeoff`: the sweep's scoring, its frontier, the exact complete path sets,
and the command's JSON and plot."""

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import physical
from specpoly.complete import complete_paths, matches
from specpoly.forward import plant_chain, plant_many
from specpoly.scoring import score_answers
from specpoly.tradeoff import pareto


def _row(us, recall, precision=1.0):
    return {"us_per_tuple": us, "recall": recall, "precision": precision}


def test_pareto_keeps_only_undominated_settings():
    rows = [
        _row(1.0, 0.99),  # fastest
        _row(2.0, 0.98),  # slower and less complete than 0: dominated
        _row(3.0, 1.0),  # more complete
        _row(3.0, 1.0, 0.9),  # as fast and complete as 2 but less precise: dominated
        _row(5.0, 1.0),  # slower than 2, no better: dominated
    ]
    assert pareto(rows) == [0, 2]


def _answer(positions):
    return {"paths": [{"vertices": [{"position": list(map(float, p))} for p in positions]}]}


def test_score_counts_recall_precision_and_errors():
    rng = np.random.default_rng(5)
    cases = [plant_chain(rng, "RR") for _ in range(3)]
    moved = [p + 1e-9 for p in cases[0].positions]  # found, with a 1.7e-9 error
    wrong = [p + 0.1 for p in cases[1].positions]  # fails the physics check, not found
    answers = [_answer(moved), _answer(wrong), {"paths": []}]
    score = score_answers(cases, answers, "double")
    assert score["recall"] == pytest.approx(1 / 3)
    assert score["returned"] == 2 and score["invalid_paths"] == 1
    assert score["precision"] == pytest.approx(0.5)
    assert score["max_error"] == pytest.approx(np.sqrt(3) * 1e-9, rel=1e-3)


@pytest.mark.parametrize("letter", ["R", "T"])
def test_complete_path_sets_contain_the_planted_path_and_pass_physics(letter):
    for case in plant_many(13, letter, 4):
        paths = complete_paths(case)
        assert any(matches(p, list(case.positions), 1e-9) for p in paths)
        for p in paths:
            ok, why = physical(case, p, 1e-9, 1e-12, 1e-9)
            assert ok, why


def test_tradeoff_command_writes_json_and_plot(tmp_path):
    plot = tmp_path / "tradeoff.png"
    run = subprocess.run(
        [sys.executable, "-m", "specpoly.cli", "bench", "--tradeoff", "--chain", "R,RR"]
        + ["--tuples", "40", "--json", "--plot", str(plot)],
        capture_output=True,
        text=True,
        check=True,
    )
    results = json.loads(run.stdout)
    assert [r["chain"] for r in results] == ["R", "RR"]
    for result in results:
        # The settings take turns: R (one vertex) for its seconds, RR for the repeats.
        assert result["rounds"] >= 3 if result["chain"] == "R" else result["rounds"] == 5
        knobs = {s["knob"] for s in result["settings"]}
        assert {"default", "solver" if result["chain"] == "R" else "pieces"} <= knobs
        assert {s["scalar"] for s in result["settings"]} == {"double", "float"}
        for s in result["settings"]:
            assert s["us_per_tuple"] > 0 and 0 <= s["recall"] <= 1 and 0 <= s["precision"] <= 1
            assert s["max_error"] is None or s["max_error"] < (
                1e-6 if s["scalar"] == "double" else 1e-3
            )
        default = next(s for s in result["settings"] if s["label"] == "default")
        assert default["recall"] == 1.0 and default["precision"] == 1.0
        assert result["frontier"], "the frontier is never empty"
    assert "complete_recall" in results[0]["settings"][0]
    # RR's complete path sets come from the most accurate settings, which must contain every
    # planted path and return nothing unphysical.
    reference = results[1]["reference"]
    assert reference["planted_recall"] == 1.0 and reference["invalid_paths"] == 0
    assert reference["paths"] >= reference["tuples"]
    assert "complete_recall" in results[1]["settings"][0]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
