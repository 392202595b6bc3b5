"""`specpoly bench --tradeoff`: every knob that costs or buys accuracy, timed and scored.

Each setting varies one knob from the defaults (solver, precision, partition, refinement and dent
steps, truncation, Newton polish), on the same forward-traced tuples. A setting is scored by
recall (planted paths found), precision (returned paths that pass the independent physics
check) and the position error of the found planted paths. For single-vertex chains a subset
also has its complete path set from exact SymPy resultants (``complete.py``), so recall there
counts every path, not only the planted one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import runtime
from .bench import COMPARE_SECONDS, QZ_TUPLES, _planted, machine, markdown_table, take_turns
from .chain import Chain
from .complete import complete_paths, matches
from .forward import PlantedCase, as_batch
from .scoring import MATCH, score_answers
from .sqrt_approximant import runtime_table

# Planted tuples per chain: enough to resolve recall to a few tenths of a percent in a few
# minutes for the whole sweep.
TRADEOFF_TUPLES = {"R": 2000, "T": 2000, "RR": 2000, "RT": 300, "TR": 300, "TT": 300}
TRADEOFF_DEFAULT_TUPLES = 40
# Tuples whose complete path sets come from exact SymPy resultants (single-vertex chains).
COMPLETE_TUPLES = 12

# The most accurate (and slowest) bisection settings: their path sets are the reference of the
# multi-vertex chains, cross-checked against forward tracing and the physics check.
REFERENCE_OPTIONS = {"pieces": 512, "iterations": 8, "dent_steps": 8, "truncation": 0.0}
REFERENCE_TUPLES = 100


@dataclass
class Setting:
    """One point of the sweep: a knob's value, the rest at the defaults."""

    knob: str
    value: str
    precision: str = "double"
    options: dict[str, Any] = field(default_factory=dict)

    def label(self) -> str:
        """Short name for tables and plots."""
        name = self.knob if self.knob == "default" else f"{self.knob}={self.value}"
        return name + ("" if self.precision == "double" else " (float)")


def settings_for(chain: Chain, defaults: dict[str, Any]) -> list[Setting]:
    """The star of settings around the defaults for one chain."""
    out = [Setting("default", "-"), Setting("default", "-", "float")]
    if len(chain) == 1:
        # The runtime's default polish is 2 steps in double and 4 in float (newton_steps < 0).
        for steps in (0, 1, 4):
            out.append(Setting("newton steps", str(steps), options={"newton_steps": steps}))
        out.append(Setting("newton steps", "1", "float", {"newton_steps": 1}))
        out.append(Setting("newton steps", "8", "float", {"newton_steps": 8}))
        for pieces in (16, 32, 64, 128):
            out.append(
                Setting("solver", f"bisection m={pieces}", options=_bisection(pieces=pieces))
            )
        for iterations in (1, 8):
            out.append(
                Setting(
                    "solver",
                    f"bisection m=64 I={iterations}",
                    options=_bisection(pieces=64, iterations=iterations),
                )
            )
        out.append(Setting("solver", "qz", options={"solver": "qz"}))
        return out
    for pieces in (16, 32, 64, 256):
        out.append(Setting("pieces", str(pieces), options={"pieces": pieces}))
    out.append(Setting("pieces", "32", "float", {"pieces": 32}))
    for iterations in (1, 2, 6):
        if iterations != defaults["iterations"]:
            out.append(Setting("iterations", str(iterations), options={"iterations": iterations}))
    for dents in (0, 2, 4, 8):
        if dents != defaults["dent_steps"]:
            out.append(Setting("dent steps", str(dents), options={"dent_steps": dents}))
    for truncation in (1e-6, 1e-12, 0.0):
        out.append(Setting("truncation", f"{truncation:g}", options={"truncation": truncation}))
    out.append(Setting("newton steps", "24", options={"newton_steps": 24}))
    if str(chain)[0] == "T":
        for bins in (3, 6):
            options = {"sqrt_table": runtime_table(bins)}
            out.append(Setting("sqrt bins", str(bins), options=options))
    if str(chain) in QZ_TUPLES:
        out.append(Setting("solver", "qz", options={"solver": "qz"}))
    return out


def _bisection(**options: Any) -> dict[str, Any]:
    return {"solver": "bisection", **options}


def _setting_cases(chain: Chain, cases: list[PlantedCase], setting: Setting) -> list[PlantedCase]:
    """The cases a setting runs on: QZ on the first few only."""
    if setting.options.get("solver") == "qz":
        return cases[: QZ_TUPLES[str(chain)]]
    return cases


def time_settings(
    chain: Chain,
    cases: list[PlantedCase],
    settings: list[Setting],
    repeats: int,
    min_seconds: float = COMPARE_SECONDS,
) -> tuple[list[float], int]:
    """Median µs per tuple of every setting, the settings taking turns round by round.

    One timed repeat of each setting per round, as the benchmark's side-by-side rows do, so that
    all settings share the host's fast and slow spells: timed back to back, a setting could land
    in a slow spell and its neighbour in a fast one, and the frontier followed the host. Rounds
    run until min_seconds have passed and at least `repeats` ran (multi-vertex chains: exactly
    `repeats`, their rounds being long already).

    Returns:
        The medians, in the order of `settings`, and the number of rounds.
    """
    rt = runtime.load()
    calls = [
        (as_batch(_setting_cases(chain, cases, s)), {**s.options, "precision": s.precision})
        for s in settings
    ]
    times: list[list[float]] = [[] for _ in settings]

    def one_round() -> None:
        for k, (batch, options) in enumerate(calls):
            times[k].append(rt.bench(str(chain), *batch, repeats=1, **options)["us_per_tuple"])

    rounds = take_turns(one_round, repeats, len(chain) == 1, min_seconds)
    return [float(np.median(t)) for t in times], rounds


def measure(
    chain: Chain,
    cases: list[PlantedCase],
    setting: Setting,
    us_per_tuple: float,
    complete: list[list[np.ndarray]] | None = None,
) -> dict[str, Any]:
    """Scores one setting on the planted cases (QZ on the first few only), with its time."""
    rt = runtime.load()
    cases = _setting_cases(chain, cases, setting)
    batch = as_batch(cases)
    options = {**setting.options, "precision": setting.precision}
    answers = rt.solve_batch(str(chain), *batch, **options)
    row: dict[str, Any] = {
        "knob": setting.knob,
        "value": setting.value,
        # "precision" is the accuracy figure below (the name); float or double is "scalar".
        "scalar": setting.precision,
        "label": setting.label(),
        "tuples": len(cases),
        "us_per_tuple": us_per_tuple,
        **score_answers(cases, answers, setting.precision),
    }
    if complete is not None:
        # The answers above cover the first tuples too (QZ runs on fewer than complete has).
        pairs = list(zip(complete, answers))
        wanted = sum(len(paths) for paths, _ in pairs)
        hits = 0
        for paths, answer in pairs:
            got = [[np.array(v["position"]) for v in p["vertices"]] for p in answer["paths"]]
            hits += sum(any(matches(g, e, MATCH[setting.precision]) for g in got) for e in paths)
        row["complete_recall"] = hits / wanted if wanted else 1.0
        row["complete_paths"] = wanted
    return row


def pareto(rows: list[dict[str, Any]]) -> list[int]:
    """Indices of the rows that no other row beats, sorted by time.

    A row is beaten by one at least as fast, as complete (recall) and as precise, and better in
    one of the three.
    """
    front = []
    for i, r in enumerate(rows):
        dominated = False
        for j, s in enumerate(rows):
            if i == j:
                continue
            no_worse = (
                s["us_per_tuple"] <= r["us_per_tuple"]
                and s["recall"] >= r["recall"]
                and s["precision"] >= r["precision"]
            )
            better = (
                s["us_per_tuple"] < r["us_per_tuple"]
                or s["recall"] > r["recall"]
                or s["precision"] > r["precision"]
            )
            if no_worse and better:
                dominated = True
                break
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: rows[i]["us_per_tuple"])


def tradeoff_chain(
    chain: Chain,
    tuples: int | None = None,
    repeats: int = 3,
    seed: int = 3,
    complete_tuples: int = COMPLETE_TUPLES,
    progress: Any = None,
    reference_tuples: int = REFERENCE_TUPLES,
) -> dict[str, Any]:
    """The whole sweep for one chain.

    Args:
        chain: The chain.
        tuples: Planted tuples (default: TRADEOFF_TUPLES for the chain).
        repeats: Rounds of timed repeats, one per setting each (the median is reported); see
            :func:`time_settings`.
        seed: Seed of the planted geometry.
        complete_tuples: Tuples with exact complete path sets (single-vertex chains only).
        progress: Called with a label before each setting, for a progress bar.
        reference_tuples: Tuples with reference path sets from REFERENCE_OPTIONS (multi-vertex
            chains); each setting's "complete recall" there counts the reference paths it finds.

    Returns:
        chain, machine, tuples, rounds, settings (rows as in :func:`measure`), the Pareto frontier
        (indices into settings) and, for multi-vertex chains, the reference's cross-check.
    """
    rt = runtime.load()
    defaults = rt.default_options()
    count = tuples or TRADEOFF_TUPLES.get(str(chain), TRADEOFF_DEFAULT_TUPLES)
    cases = _planted(chain, count, seed)
    complete = None
    reference: dict[str, Any] | None = None
    if len(chain) == 1 and complete_tuples:
        if progress:
            progress(f"{chain}: exact complete path sets")
        complete = [complete_paths(case) for case in cases[:complete_tuples]]
    elif len(chain) > 1 and reference_tuples:
        if progress:
            progress(f"{chain}: highest-accuracy reference")
        complete, reference = _reference_paths(chain, cases[:reference_tuples])
    settings = settings_for(chain, defaults)
    if progress:
        progress(f"{chain}: timing {len(settings)} settings in turns")
    times, rounds = time_settings(chain, cases, settings, repeats)
    rows = []
    for setting, us in zip(settings, times):
        if progress:
            progress(f"{chain}: scoring {setting.label()}")
        rows.append(measure(chain, cases, setting, us, complete))
    out = {
        "chain": str(chain),
        "machine": machine(),
        "tuples": count,
        "rounds": rounds,
        "settings": rows,
        "frontier": pareto(rows),
    }
    if reference is not None:
        out["reference"] = reference
    return out


def _reference_paths(
    chain: Chain, cases: list[PlantedCase]
) -> tuple[list[list[list[np.ndarray]]], dict[str, Any]]:
    """Path sets of the reference settings, and how they check out.

    The check is the share of planted paths they contain and how many of their paths fail the
    physics check (1 and 0 when the reference is sound).
    """
    rt = runtime.load()
    answers = rt.solve_batch(str(chain), *as_batch(cases), **REFERENCE_OPTIONS)
    score = score_answers(cases, answers, "double")
    paths = [
        [[np.array(v["position"]) for v in p["vertices"]] for p in answer["paths"]]
        for answer in answers
    ]
    check = {
        "options": REFERENCE_OPTIONS,
        "tuples": len(cases),
        "paths": sum(len(p) for p in paths),
        "planted_recall": score["recall"],
        "invalid_paths": score["invalid_paths"],
    }
    return paths, check


def tradeoff_rows(result: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """One chain's sweep as header and string rows; frontier rows are starred."""
    complete = any("complete_recall" in r for r in result["settings"])
    header = ["setting", "tuples", "µs", "recall", "precision", "max error", "median error"]
    if complete:
        header.append("complete recall")
    header.append("frontier")
    rows = []
    for i, r in enumerate(result["settings"]):
        row = [
            r["label"],
            str(r["tuples"]),
            f"{r['us_per_tuple']:.3f}",
            f"{r['recall']:.4f}",
            f"{r['precision']:.4f}",
            f"{r['max_error']:.1e}" if r["max_error"] is not None else "-",
            f"{r['median_error']:.1e}" if r["median_error"] is not None else "-",
        ]
        if complete:
            row.append(f"{r['complete_recall']:.4f} of {r['complete_paths']}")
        row.append("*" if i in result["frontier"] else "")
        rows.append(row)
    return header, rows


def tradeoff_markdown(results: list[dict[str, Any]], command: str, plot: str | None) -> str:
    """docs/tradeoff.md: the sweep tables exactly as the command printed them."""
    lines = [
        "# Speed against accuracy",
        "",
        f"Written by `specpoly {command}` (run by `make tradeoff`); do not edit by hand.",
        "",
        f"Machine: {results[0]['machine']}. One thread. Each setting changes one knob from the "
        "defaults; `µs` is the median over rounds in which the chain's settings take turns, "
        "one timed repeat each (so that all of them share the host's fast and slow spells; "
        "one-vertex chains take rounds for at least "
        f"{COMPARE_SECONDS:g} s), `recall` the fraction of forward-traced "
        "planted paths found, `precision` the fraction of returned paths that pass the "
        "independent physics check, and the errors are the largest vertex distance of each "
        "found planted path to the planted one. `complete recall` counts every path of the "
        "exact SymPy path set on a subset. `*` marks the Pareto frontier (time against recall "
        "and precision).",
        "",
    ]
    if plot:
        lines += [f"![time against recall]({plot})", ""]
    for result in results:
        header, rows = tradeoff_rows(result)
        lines += [
            f"## {result['chain']} ({result['tuples']} planted tuples, {result['rounds']} rounds)",
            "",
        ]
        if "reference" in result:
            ref = result["reference"]
            lines += [
                f"Complete recall counts the {ref['paths']} paths that the reference settings "
                f"({', '.join(f'{k} {v:g}' for k, v in ref['options'].items())}) find on the "
                f"first {ref['tuples']} tuples; they contain {ref['planted_recall']:.4f} of the "
                f"planted paths, and {ref['invalid_paths']} of them fail the physics check.",
                "",
            ]
        lines += [*markdown_table(header, rows), ""]
    return "\n".join(lines)


def plot_tradeoff(results: list[dict[str, Any]], path: str) -> None:
    """A Pareto plot per chain: µs per tuple (log) against recall, frontier joined."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = min(2, len(results))
    rows_count = (len(results) + columns - 1) // columns
    fig, axes = plt.subplots(
        rows_count, columns, figsize=(6.4 * columns, 4.4 * rows_count), squeeze=False
    )
    for ax, result in zip(axes.flat, results):
        settings = result["settings"]
        ax.set_xscale("log")
        for precision, marker in (("double", "o"), ("float", "s")):
            points = [r for r in settings if r["scalar"] == precision]
            ax.plot(
                [r["us_per_tuple"] for r in points],
                [r["recall"] for r in points],
                linestyle="none",
                marker=marker,
                label=precision,
                alpha=0.75,
            )
        front = [settings[i] for i in result["frontier"]]
        ax.plot(
            [r["us_per_tuple"] for r in front],
            [r["recall"] for r in front],
            color="black",
            linewidth=1,
            label="frontier",
        )
        for r in front + [s for s in settings if s["knob"] == "default"]:
            ax.annotate(r["label"], (r["us_per_tuple"], r["recall"]), fontsize=7)
        times = [r["us_per_tuple"] for r in settings]
        recalls = [r["recall"] for r in settings]
        ax.set_xlim(min(times) / 1.5, max(times) * 1.5)
        low = min(recalls)
        ax.set_ylim(low - 0.1 * (1 - low) - 0.001, 1 + 0.05 * (1 - low) + 0.001)
        ax.set_xlabel("µs per tuple (one thread)")
        ax.set_ylabel("recall")
        ax.set_title(f"{result['chain']}: {result['tuples']} planted tuples")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    for ax in list(axes.flat)[len(results) :]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
