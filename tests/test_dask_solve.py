"""Batch solving: JSONL files, partitions on a local Dask cluster, and a worker killed mid-way."""

from __future__ import annotations

import dataclasses
import json
import os
import signal

import pytest

from conftest import jsonl, planted, without_timing
from specpoly import runtime
from specpoly.cli import main
from specpoly.distributed.solve_farm import (
    default_partition_size,
    partitions,
    solve_partition,
    solve_queries,
)
from specpoly.query import QueryError, load_jsonl
from specpoly.solve import solve


@pytest.fixture(scope="module")
def available():
    return runtime.load().generated_chains()


def test_partitions_cover_the_queries_in_order():
    assert partitions(7, 3) == [range(0, 3), range(3, 6), range(6, 7)]
    assert partitions(0, 3) == []
    assert default_partition_size(1000, 2) == 125 and default_partition_size(3, 8) == 1


def test_jsonl_lines_are_labelled_and_bad_lines_named(available):
    good = planted("R", 2, 1)
    queries, labels = load_jsonl(jsonl(good) + "\n", "q.jsonl", available)
    assert len(queries) == 2 and labels == ["q.jsonl:1", "q.jsonl:2"]
    cases = {
        json.dumps(good[0]) + "\n{oops\n": "q.jsonl:2: malformed JSON at column 2",
        "\n" + json.dumps({**good[0], "start": None}): "q.jsonl:2: query.start: expected a list",
        json.dumps({**good[0], "colour": 1}): "q.jsonl:1: query.colour: unknown field",
        "[1, 2]\n": "q.jsonl:1: query: expected a JSON object",
        "\n \n": "q.jsonl: no queries",
    }
    for text, message in cases.items():
        with pytest.raises(QueryError) as error:
            load_jsonl(text, "q.jsonl", available)
        assert str(error.value).startswith(message), str(error.value)


def test_a_query_a_worker_s_runtime_rejects_is_named_by_its_line(available):
    # As on a worker built without a chain the client has: the partition fails as one batch,
    # and the message names the query's FILE:LINE.
    queries, labels = load_jsonl(jsonl(planted("R", 3, 1)), "q.jsonl", available)
    queries[1] = dataclasses.replace(queries[1], chain="RRRR")
    with pytest.raises(QueryError) as error:
        solve_partition(queries, labels)
    assert str(error.value).startswith("q.jsonl:2: chain: 'RRRR' has no generated kernel")


def test_the_cluster_answers_in_input_order_as_one_process_does(client, available):
    data = planted("R", 9, 2) + planted("TT", 6, 3) + planted("RR", 9, 4) + planted("T", 6, 5)
    queries, labels = load_jsonl(jsonl(data), "mixed.jsonl", available)
    answers = list(solve_queries(client, queries, labels, partition_size=4))
    assert [a["chain"] for a in answers] == [q["chain"] for q in data]
    assert [without_timing(a) for a in answers] == [without_timing(solve(q)) for q in queries]
    assert all(a["paths"] for a in answers)


def test_a_killed_worker_s_partitions_are_solved_again_elsewhere(client, available):
    queries, labels = load_jsonl(jsonl(planted("TT", 240, 6)), "tt.jsonl", available)
    killed = []

    def kill_a_busy_worker(done, total):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(busy[0])

    answers = list(
        solve_queries(client, queries, labels, partition_size=15, on_progress=kill_a_busy_worker)
    )
    assert killed and len(answers) == 240
    assert [without_timing(a) for a in answers] == [without_timing(solve(q)) for q in queries]
    client.wait_for_workers(2, timeout=60)


def test_solve_writes_jsonl_answers_in_one_process(tmp_path, capsys, available):
    data = planted("R", 3, 7) + planted("T", 2, 8)
    source = tmp_path / "q.jsonl"
    source.write_text(jsonl(data))
    assert main(["solve", str(source), "-o", str(tmp_path / "a.jsonl")]) == 0
    lines = (tmp_path / "a.jsonl").read_text().splitlines()
    queries, _ = load_jsonl(source.read_text(), "q", available)
    assert [without_timing(json.loads(x)) for x in lines] == [
        without_timing(solve(q)) for q in queries
    ]
    assert not (tmp_path / "a.jsonl.part").exists()
    capsys.readouterr()
    (tmp_path / "bad.jsonl").write_text(jsonl(data[:2]) + '{"chain": "R"}\n')
    assert main(["solve", str(tmp_path / "bad.jsonl")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"specpoly: error: {tmp_path / 'bad.jsonl'}:3: query.start: missing"]
