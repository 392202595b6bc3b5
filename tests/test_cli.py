"""`specpoly solve`: the answer contract, and one clear line for every kind of bad input."""

import copy
import json

import pytest

from conftest import run_cli

GOOD = {
    "chain": "R",
    "start": [-0.3, 1.0, 0.0],
    "end": [0.4, 0.5, 0.1],
    "triangles": [{"p": [[-1, 0, -1], [1, 0, -1], [0, 0, 1]], "n": [[0, 1, 0]] * 3}],
    "eta": [1.0],
}
GLASS = {
    "chain": "T",
    "start": [0.2, 1.0, 0.3],
    "end": [-0.5, -1.0, -0.2],
    "eta": [1.5],
    "triangles": [{"p": [[-1, 0, -1], [0, 0, 1], [1, 0, -1]], "n": [[0, -1, 0]] * 3}],
}


def _solve(query, tmp_path, raw: str | None = None):
    path = tmp_path / "q.json"
    path.write_text(raw if raw is not None else json.dumps(query))
    return run_cli("solve", str(path))


def test_solve_file_answers_the_contract(tmp_path):
    result = _solve(GOOD, tmp_path)
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert answer["chain"] == "R"
    (path,) = answer["paths"]
    (vertex,) = path["vertices"]
    # The mirror image of the start, (-0.3, -1, 0), seen from the end: y = 0 at t = 2/3.
    assert vertex["position"] == pytest.approx([1 / 6, 0.0, 1 / 15], abs=1e-12)
    assert path["residual"] < 1e-12
    assert set(answer["stats"]) >= {"solver", "precision", "det_degree", "seconds"}


def test_solve_stdin_and_lists(tmp_path):
    single = run_cli("solve", "-", stdin=json.dumps(GLASS))
    assert single.returncode == 0, single.stderr
    assert len(json.loads(single.stdout)["paths"]) == 1
    both = run_cli("solve", "-", stdin=json.dumps([GOOD, dict(GLASS, precision="float")]))
    assert both.returncode == 0, both.stderr
    answers = json.loads(both.stdout)
    assert [a["chain"] for a in answers] == ["R", "T"]
    assert answers[1]["stats"]["precision"] == "float"
    assert all(len(a["paths"]) == 1 for a in answers)


def _bad(**changes):
    q = copy.deepcopy(GOOD)
    for key, value in changes.items():
        if value is KeyError:
            q.pop(key)
        else:
            q[key] = value
    return q


def _tri(p=None, n=None):
    t = copy.deepcopy(GOOD["triangles"][0])
    if p is not None:
        t["p"] = p
    if n is not None:
        t["n"] = n
    return [t]


BAD = {
    "malformed JSON": (None, '{"chain": "R", ', "malformed JSON"),
    "not an object": (None, "[1, 2]", "query[0]: expected a JSON object"),
    "empty list": (None, "[]", "empty list"),
    "missing start": (_bad(start=KeyError), None, "query.start: missing"),
    "short vector": (_bad(start=[0, 1]), None, "query.start: expected a list of 3"),
    "string coordinate": (_bad(end=[0, "a", 1]), None, "query.end[1]: expected a number"),
    "NaN": (None, json.dumps(GOOD).replace("-0.3", "NaN"), "query.start[0]: must be finite"),
    "huge": (_bad(start=[0, 1e200, 0]), None, "query.start[1]: magnitude 1e+200 is above 1e+100"),
    "Inf": (None, json.dumps(GOOD).replace("0.4", "Infinity"), "query.end[0]: must be finite"),
    "wrong triangle shape": (
        _bad(triangles=_tri(p=[[0, 0, 0], [1, 0, 0]])),
        None,
        "query.triangles[0].p: expected 3 vectors",
    ),
    "zero-area triangle": (
        _bad(triangles=_tri(p=[[0, 0, 0], [1, 0, 0], [2, 0, 0]])),
        None,
        "query.triangles[0].p: zero-area",
    ),
    "zero normal": (
        _bad(triangles=_tri(n=[[0, 1, 0], [0, 0, 0], [0, 1, 0]])),
        None,
        "query.triangles[0].n[1]: zero normal",
    ),
    "empty chain": (_bad(chain=""), None, "query.chain: must be a non-empty"),
    "unknown letter": (_bad(chain="X"), None, "unknown letter 'X'"),
    "triangle count": (
        _bad(chain="R", triangles=_tri() * 2),
        None,
        "query.triangles: chain R needs 1 triangle(s), got 2",
    ),
    "not generated": (
        _bad(chain="RRRRRRR", triangles=_tri() * 7, eta=[1.0] * 7),
        None,
        "'RRRRRRR' has no generated kernel; generate it with: specpoly generate",
    ),
    "eta zero": (_bad(eta=[0.0]), None, "query.eta[0]: must be > 0"),
    "eta negative": (dict(GLASS, eta=[-1.5]), None, "query.eta[0]: must be > 0"),
    "eta missing for T": (
        {k: v for k, v in GLASS.items() if k != "eta"},
        None,
        "query.eta: missing",
    ),
    "eta count": (_bad(eta=[1.0, 1.0]), None, "query.eta: expected a list of 1"),
    "unknown solver": (_bad(solver="newton"), None, "query.solver: unknown solver 'newton'"),
    "pieces negative": (
        _bad(solver="bisection", pieces=-1),
        None,
        "query.pieces: expected an integer",
    ),
    "dent steps": (
        _bad(solver="bisection", dent_steps=-2),
        None,
        "query.dent_steps: expected an integer",
    ),
    "truncation": (_bad(truncation=2.0), None, "query.truncation: expected a value in [0, 1)"),
    "sqrt bins": (_bad(sqrt_bins=7), None, "query.sqrt_bins: expected one of (3, 6, 12)"),
    "expand on RR": (
        _bad(chain="RR", triangles=_tri() * 2, eta=[1.0, 1.0], solver="expand"),
        None,
        "solver: expand needs an unrolled determinant, and chain RR has a 15x15 Bezout matrix",
    ),
    "unknown precision": (_bad(precision="half"), None, "query.precision: unknown precision"),
    "start equals end": (_bad(end=[-0.3, 1.0, 0.0]), None, "query.end: equals start"),
    "unknown field": (_bad(colour="red"), None, "query.colour: unknown field"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_gives_one_clear_line(case, tmp_path):
    query, raw, message = BAD[case]
    result = _solve(query, tmp_path, raw)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("specpoly: error: ")
    assert message in lines[0]


def test_missing_file_is_named(tmp_path):
    result = run_cli("solve", str(tmp_path / "nope.json"))
    assert result.returncode == 2
    assert "nope.json: cannot read" in result.stderr


def test_generate_rejects_unknown_letters():
    result = run_cli("generate", "--chains", "RX", "--out", "/tmp/never-written")
    assert result.returncode == 2
    assert "unknown letter 'X'" in result.stderr


def test_generate_names_an_unsupported_chain():
    result = run_cli("generate", "--chains", "RTR", "--out", "/tmp/never-written")
    assert result.returncode == 2
    assert "refraction at middle vertex 1 is not supported" in result.stderr


def test_demo_prints_paths():
    result = run_cli("demo")
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("path(s)") == 5
    assert "3 path(s)" in result.stdout
    assert "solver bisection" in result.stdout


def test_bench_json_contract():
    result = run_cli(
        "bench",
        "--chain",
        "R",
        "--tuples",
        "200",
        "--repeats",
        "3",
        "--sympy-tuples",
        "1",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["chain"] == "R"
    assert report["us_per_tuple"] > 0
    assert list(report["phases"]) == [
        "pack",
        "coefficients",
        "bezout",
        "determinant",
        "roots",
        "validation",
    ]
    assert report["recall"] == 1.0
