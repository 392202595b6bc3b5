"""The `specpoly` command line: generate, solve, verify, bench and demo."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, TextIO

from rich.console import Console
from rich.table import Table

from . import runtime
from .chain import Chain, ChainError
from .derivation import UnsupportedChain
from .distributed import DEFAULT_TIMEOUT
from .generate import DEFAULT_CHAINS, generate
from .query import QueryError, load_jsonl, load_queries
from .scene import BUILTIN_SCENES, load_scene
from .scene.chains import required_chains as scene_chains
from .scene.errors import SceneError
from .scene.model import MAX_FRAME, Scene
from .solve import solve_many

REPO = Path(__file__).resolve().parents[2]


def _console(stderr: bool = False) -> Console:
    """Terminal output; wide enough for the tables when piped into a file or a test."""
    stream = sys.stderr if stderr else sys.stdout
    return Console(width=None if stream.isatty() else 160, stderr=stderr)


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def _chains(text: str) -> list[Chain]:
    try:
        return [Chain.parse(c.strip()) for c in text.split(",") if c.strip()] or [Chain.parse("")]
    except ChainError as error:
        raise CliError(f"--chains: {error}") from None


def cmd_generate(args: argparse.Namespace) -> int:
    """Writes the kernels of the requested chains."""
    console = Console(stderr=True)
    chains = _chains(args.chains)
    if args.scene:
        chains = _chains(",".join(scene_chains(_load_scene(args.scene))))
        console.print(f"{args.scene}: generating chain types {', '.join(map(str, chains))}")
    try:
        reports = generate(chains, Path(args.out), console)
    except UnsupportedChain as error:
        raise CliError(str(error)) from None
    table = Table(title=f"generated into {args.out}")
    for column in ("chain", "seconds", "flops/tuple", "bytes"):
        table.add_column(column, justify="right")
    for r in reports:
        table.add_row(r.chain, f"{r.seconds:.2f}", str(r.flops), str(r.bytes))
    console.print(table)
    if args.scene and not args.no_build:
        _build(console)
    return 0


def _build(console: Console) -> None:
    """Rebuilds the runtime so that it holds exactly the kernels just generated."""
    import subprocess

    console.print("building the runtime (make build)")
    done = subprocess.run(["make", "-C", str(REPO), "build"], check=False)
    if done.returncode != 0:
        raise CliError("make build failed after generating the scene's kernels")


def cmd_solve(args: argparse.Namespace) -> int:
    """Solves one query, a list, or a JSONL file (one query per line) and writes the answers."""
    source = "stdin" if args.file == "-" else args.file
    jsonl = args.jsonl or source.endswith(".jsonl")
    if jsonl and args.pretty:
        raise CliError("--pretty: JSONL answers are one line each")
    if args.partition_size is not None and args.partition_size <= 0:
        raise CliError("--partition-size: must be positive")
    try:
        text = sys.stdin.read() if args.file == "-" else Path(args.file).read_text()
    except OSError as error:
        raise CliError(f"{source}: cannot read ({error.strerror})") from None
    rt = runtime.load()
    try:
        if jsonl:
            queries, labels = load_jsonl(text, source, rt.generated_chains())
            many = True
        else:
            queries, many = load_queries(text, source, rt.generated_chains())
            labels = [
                f"{source}: query[{i}]" if many else f"{source}: query" for i in range(len(queries))
            ]
        with contextlib.ExitStack() as stack:
            answers: Iterable[dict[str, Any]]
            if args.dask:
                from .distributed.solve_farm import solve_queries

                client = stack.enter_context(_cluster(args))
                console = _console(stderr=True)
                answers = solve_queries(client, queries, labels, args.partition_size, console)
            else:
                answers = solve_many(queries)
            out = stack.enter_context(_output(args.output))
            if jsonl:
                for answer in answers:
                    out.write(json.dumps(answer) + "\n")
            else:
                listed = list(answers)
                json.dump(listed if many else listed[0], out, indent=2 if args.pretty else None)
                out.write("\n")
    except (QueryError, rt.QueryError) as error:
        raise CliError(str(error)) from None
    return 0


@contextlib.contextmanager
def _output(path: str | None) -> Iterator[TextIO]:
    """Stdout, or a file that appears under its name only once it is complete."""
    if path is None:
        yield sys.stdout
        return
    target = Path(path)
    partial = target.with_name(target.name + ".part")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with partial.open("w") as out:
            yield out
        partial.replace(target)
    except OSError as error:
        partial.unlink(missing_ok=True)
        raise CliError(f"{path}: cannot write ({error.strerror})") from None
    except BaseException:
        partial.unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def _cluster(args: argparse.Namespace) -> Iterator[Any]:
    """The Dask client that ``--dask`` names, for the length of a command.

    Dask is imported here, so that commands without ``--dask`` do not pay for it.
    """
    from .distributed.cluster import ClusterAddress, ClusterError, WorkersLost, connect

    if args.dask_timeout <= 0:
        raise CliError("--dask-timeout: must be positive")
    try:
        address = ClusterAddress.parse(args.dask)
    except ClusterError as error:
        raise CliError(f"--dask {error}") from None
    threads = getattr(args, "threads", None)
    if threads is not None and not address.is_local:
        raise CliError(
            "--threads: only with --dask local:N (a scheduler's workers have their own threads)"
        )
    try:
        with connect(address, args.dask_timeout, threads or 1) as client:
            yield client
    except WorkersLost as error:
        raise CliError(f"--dask {address.text}: {error}") from None
    except ClusterError as error:
        raise CliError(f"--dask {error}") from None


def cmd_verify(args: argparse.Namespace) -> int:
    """Checks kernels against exact SymPy evaluation and prints a table."""
    from .verify import THRESHOLDS, verify_chain

    console = _console()
    chains = _chains(args.chain)
    available = runtime.load().generated_chains()
    table = Table(title="generated kernels vs exact SymPy (max relative coefficient error)")
    for column in (
        "chain",
        "precision",
        "samples",
        "a",
        "b",
        "bezout",
        "det",
        "roots",
        "recall",
        "precision ",
        "pass",
    ):
        table.add_column(column, justify="right")
    ok = True
    for chain in chains:
        if str(chain) not in available:
            raise CliError(f"--chain: '{chain}' has no generated kernel")
        for precision in args.precision.split(","):
            if precision not in THRESHOLDS:
                raise CliError(f"--precision: unknown precision {precision!r}")
            r = verify_chain(chain, args.samples, precision, args.seed)
            ok &= r.passed()
            table.add_row(
                str(chain),
                precision,
                str(r.samples),
                # Chains solved by bisection have no unrolled det to compare; their R(v) is
                # checked at rational v.
                *(
                    f"{r.errors[k]:.1e}" if k in r.errors else "-"
                    for k in ("a", "b", "bezout", "det")
                ),
                *(
                    (str(r.exact_roots), f"{r.recall:.4f}", f"{r.root_precision:.4f}")
                    if "det" in r.errors
                    else ("-", "-", "-")
                ),
                "yes" if r.passed() else "NO",
            )
            for problem in r.degree_mismatches[:5]:
                console.print(f"[red]degree mismatch[/red] {chain}: {problem}")
    console.print(table)
    return 0 if ok else 1


def _right_table(title: str, header: list[str], rows: list[list[str]]) -> Table:
    table = Table(title=title)
    for column in header:
        table.add_column(column, justify="right")
    for row in rows:
        table.add_row(*row)
    return table


def _print_json(results: list[dict]) -> int:
    """One result as an object, several as a list; exit status 0."""
    json.dump(results if len(results) > 1 else results[0], sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


def cmd_tradeoff(args: argparse.Namespace) -> int:
    """Sweeps the knobs that trade speed for accuracy and writes tables and a Pareto plot."""
    from rich.progress import Progress

    from .tradeoff import plot_tradeoff, tradeoff_chain, tradeoff_markdown, tradeoff_rows

    chains = _chains(args.chain)
    results = []
    with Progress(console=_console(stderr=True), transient=True) as bar:
        task = bar.add_task("tradeoff", total=len(chains))
        for chain in chains:
            results.append(
                tradeoff_chain(
                    chain,
                    tuples=args.tuples,
                    repeats=min(args.repeats, 5),
                    progress=lambda label: bar.update(task, description=label),
                )
            )
            bar.advance(task)
    if args.plot:
        plot_tradeoff(results, args.plot)
    if args.markdown:
        plot = os.path.relpath(args.plot, Path(args.markdown).parent) if args.plot else None
        Path(args.markdown).write_text(tradeoff_markdown(results, " ".join(sys.argv[1:]), plot))
    if args.json:
        return _print_json(results)
    console = _console()
    console.print(f"machine: {results[0]['machine']}")
    for result in results:
        title = f"{result['chain']}: speed against accuracy ({result['tuples']} tuples)"
        console.print(_right_table(title, *tradeoff_rows(result)))
        if "reference" in result:
            ref = result["reference"]
            console.print(
                f"reference ({ref['options']}): {ref['paths']} paths on {ref['tuples']} tuples, "
                f"planted recall {ref['planted_recall']:.4f}, {ref['invalid_paths']} invalid"
            )
    for written in (args.plot, args.markdown):
        if written:
            console.print(f"wrote {written}")
    return 0


def cmd_stability(args: argparse.Namespace) -> int:
    """Scores the default solver on every class of the stability suite."""
    from rich.progress import Progress

    from .stability import CLASSES, overall_recall, run_suite, stability_markdown, stability_rows

    total = sum(2 * len(chains) for chains, _ in CLASSES.values())
    with Progress(console=_console(stderr=True), transient=True) as bar:
        task = bar.add_task("stability", total=total)

        def step(label: str) -> None:
            bar.update(task, description=label)
            bar.advance(task)

        rows = run_suite(args.tuples or 100, progress=step)
    if args.markdown:
        Path(args.markdown).write_text(stability_markdown(rows, " ".join(sys.argv[1:])))
    if args.json:
        return _print_json(rows)
    console = _console()
    console.print(_right_table("stability suite, default settings", *stability_rows(rows)))
    console.print(
        f"overall recall: double {overall_recall(rows, 'double'):.4f}, "
        f"float {overall_recall(rows, 'float'):.4f}"
    )
    if args.markdown:
        console.print(f"wrote {args.markdown}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """Times the solver per phase on one thread."""
    if args.tradeoff:
        return cmd_tradeoff(args)
    if args.stability:
        return cmd_stability(args)
    from .bench import bench_chain

    if args.threads is not None and args.threads < 0:
        raise CliError("--threads: must be >= 0 (0: all cores)")
    if args.batch is not None and args.batch <= 0:
        raise CliError("--batch: must be positive")
    if args.lanes not in ("auto", "avx512", "avx2", "scalar", "none"):
        raise CliError(f"--lanes: unknown value '{args.lanes}'")
    results = []
    for chain in _chains(args.chain):
        for precision in args.precision.split(","):
            results.append(
                bench_chain(
                    chain,
                    precision,
                    args.tuples or 4000,
                    args.repeats,
                    args.sympy_tuples,
                    sweep=args.settings and precision == "double",
                    threads=args.threads,
                    batch=args.batch,
                    lanes=args.lanes,
                )
            )
    compare = None
    if args.batched:
        from .bench import compare_paths

        compare = {str(c): compare_paths(c, args.repeats) for c in _chains(args.chain)}
    if args.json:
        return _print_json(results)
    from .bench import bench_rows, compare_rows, markdown_report, settings_rows

    console = _console()
    console.print(f"machine: {results[0]['machine']}")
    title = "median µs per tuple, one thread"
    if results[0]["lanes"] != "none":
        title = f"median wall µs per tuple, batch API ({results[0]['threads']} thread(s))"
    console.print(_right_table(title, *bench_rows(results)))
    s_header, s_rows = settings_rows(results)
    if s_rows:
        console.print(_right_table("settings (double)", s_header, s_rows))
    for chain, rows in (compare or {}).items():
        console.print(_right_table(f"{chain}: scalar and batched", *compare_rows(rows)))
    if args.markdown:
        Path(args.markdown).write_text(markdown_report(results, " ".join(sys.argv[1:]), compare))
        console.print(f"wrote {args.markdown}")
    return 0


def _load_scene(name: str) -> Scene:
    try:
        return load_scene(name)
    except SceneError as error:
        raise CliError(str(error)) from None


def _resized(scene: Scene, width: int | None, height: int | None) -> Scene:
    if width is None and height is None:
        return scene
    if (width is not None and width <= 0) or (height is not None and height <= 0):
        raise CliError("--width/--height: must be positive")
    return scene.with_resolution(width or scene.camera.width, height or scene.camera.height)


def _frames(text: str | None, scene: Scene) -> list[int] | None:
    """The frames that ``--frames A:B`` (inclusive) or ``--frames A`` names; None for a still.

    Without ``--frames``, an animated scene renders every frame of its camera path.
    """
    if text is None:
        return list(scene.frames()) if scene.camera_path is not None else None
    first, colon, last = text.partition(":")
    if not first.isdigit() or (colon and not last.isdigit()):
        raise CliError(f"--frames: expected A:B or A (frame numbers >= 0), got {text!r}")
    a, b = int(first), int(last) if colon else int(first)
    if a > b:
        raise CliError(f"--frames: the range {text} is empty (A:B includes both ends)")
    if b > MAX_FRAME:
        raise CliError(f"--frames: frame numbers go up to {MAX_FRAME}, got {b}")
    return list(range(a, b + 1))


def _rendered_here(
    scene: Scene, source: str, frames: list[int], threads: int, console: Console | None
) -> Iterator[tuple[int, Any]]:
    """Frames rendered one after the other on this machine; stops at an interrupted one."""
    from .render import render

    for frame in frames:
        result = render(scene.at_frame(frame), source, threads, console)
        yield frame, result
        if result.interrupted:
            return


def cmd_render(args: argparse.Namespace) -> int:
    """Renders a scene into PREFIX.exr, PREFIX.png and PREFIX.json (PREFIX_0000... per frame)."""
    from .render import RenderError, write_outputs

    scene = _load_scene(args.scene)
    scene = _resized(scene, args.width, args.height)
    console = _console(stderr=True)
    for warning in scene.warnings:
        console.print(f"[yellow]warning:[/] {warning}")
    if args.threads is not None and args.threads <= 0:
        raise CliError("--threads: must be positive")
    if args.tile_size is not None and (args.tile_size <= 0 or not args.dask):
        raise CliError("--tile-size: must be positive, and is only for --dask")
    frames = _frames(args.frames, scene)
    console.print(f"{scene.name}: chain types {', '.join(scene_chains(scene))}")
    bar = None if args.quiet else console
    prefix = Path(args.output)
    status = 0
    with contextlib.ExitStack() as stack:
        try:
            if args.dask:
                from .distributed.render_farm import DEFAULT_TILE_SIZE, render_frames

                client = stack.enter_context(_cluster(args))
                results = render_frames(
                    client, scene, args.scene, frames, args.tile_size or DEFAULT_TILE_SIZE, bar
                )
            else:
                results = _rendered_here(scene, args.scene, frames or [0], args.threads or 0, bar)
            for frame, result in results:
                if frames is not None:
                    result.stats["frame"] = frame
                name = prefix.with_name(f"{prefix.name}_{frame:04d}") if frames else prefix
                paths = write_outputs(name, result, args.exposure)
                s = result.stats
                where = ""
                if "distributed" in s:
                    d = s["distributed"]
                    where = f" on {d['workers']} workers ({d['tiles']} tiles)"
                console.print(
                    f"{f'frame {frame}: ' if frames else ''}{s['seconds']:.1f} s{where}, "
                    f"tuples {s['tuples_all']} -> tested {s['tuples_tested']} -> "
                    f"solved {s['tuples_solved']} (ratio {s['pruning_ratio']:.2e}), "
                    f"valid paths {s['paths_valid']}; wrote {', '.join(str(p) for p in paths)}"
                )
                if result.interrupted:
                    console.print("[yellow]interrupted:[/] wrote the rows finished so far")
                    status = 130
        except RenderError as error:
            raise CliError(str(error)) from None
        except KeyboardInterrupt:
            # On a cluster, a frame is written only once all of its tiles are back.
            console.print("[yellow]interrupted:[/] wrote the frames finished so far")
            status = 130
    return status


def cmd_reference(args: argparse.Namespace) -> int:
    """Compares the deterministic image with the brute-force references, region by region."""
    from .reference import ReferenceSettings, compare, write_comparison
    from .render import RenderError

    scene = _load_scene(args.scene)
    scene = _resized(scene, args.width, args.height)
    if args.photons <= 0 or args.samples <= 0 or args.block <= 0:
        raise CliError("--photons, --samples and --block: must be positive")
    settings = ReferenceSettings(
        photons=args.photons,
        radius=args.radius,
        light_radius=args.light_radius,
        samples=args.samples,
        block=args.block,
    )
    console = _console(stderr=True)
    try:
        result = compare(scene, args.scene, settings, args.threads or 0, console)
    except RenderError as error:
        raise CliError(str(error)) from None
    paths = write_comparison(Path(args.output), result)
    s = result["summary"]
    console.print(
        f"{s['regions']} regions: median error {100 * s['median_region_error']:.2f}%, "
        f"max {100 * s['max_region_error']:.2f}%, total ratio {s['total_ratio']:.4f}; "
        f"wrote {', '.join(str(p) for p in paths)}"
    )
    return 0


def cmd_gallery(args: argparse.Namespace) -> int:
    """Renders every built-in scene and records the figures."""
    from .gallery import run_gallery

    run_gallery(Path(args.out), Path(args.markdown) if args.markdown else None, _console(True))
    return 0


def cmd_demo(_: argparse.Namespace) -> int:
    """Solves the built-in example queries and prints their paths."""
    from .demo import run_demo

    run_demo(_console())
    return 0


def _dask_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on a Dask cluster: a scheduler (tcp://host:8786) or local:N worker processes",
    )
    p.add_argument(
        "--dask-timeout",
        type=float,
        default=DEFAULT_TIMEOUT,
        metavar="S",
        help=f"seconds to reach the scheduler and its first worker ({DEFAULT_TIMEOUT:g})",
    )


def parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    p = argparse.ArgumentParser(prog="specpoly", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="derive chains and write C++ kernels")
    g.add_argument("--chains", default=",".join(DEFAULT_CHAINS))
    g.add_argument("--out", default=str(REPO / "generated"))
    g.add_argument("--scene", help="generate only the chain types this scene needs, then build")
    g.add_argument("--no-build", action="store_true", help="with --scene: do not run make build")
    g.set_defaults(func=cmd_generate)

    s = sub.add_parser(
        "solve", help="solve a JSON query file, a .jsonl file of one query per line, or - (stdin)"
    )
    s.add_argument("file")
    s.add_argument("-o", "--output", help="write the answers here (default: stdout)")
    s.add_argument("--pretty", action="store_true")
    s.add_argument("--jsonl", action="store_true", help="the input is JSONL whatever its name")
    _dask_arguments(s)
    s.add_argument(
        "--partition-size",
        type=int,
        help="with --dask: queries per task (default: four tasks per worker thread)",
    )
    s.set_defaults(func=cmd_solve)

    v = sub.add_parser("verify", help="check kernels against exact SymPy evaluation")
    v.add_argument("--chain", default="R,T")
    v.add_argument("--samples", type=int, default=20)
    v.add_argument("--precision", default="double,float")
    v.add_argument("--seed", type=int, default=7)
    v.set_defaults(func=cmd_verify)

    b = sub.add_parser("bench", help="median µs per tuple by phase")
    b.add_argument("--chain", default=",".join(DEFAULT_CHAINS))
    b.add_argument("--precision", default="double")
    b.add_argument("--tuples", type=int, help="planted tuples (single-vertex bench default: 4000)")
    b.add_argument("--repeats", type=int, default=7)
    b.add_argument("--sympy-tuples", type=int, default=3)
    b.add_argument("--json", action="store_true")
    b.add_argument(
        "--settings", action="store_true", help="also sweep solvers and partitions (double)"
    )
    b.add_argument("--markdown", help="also write the table to this markdown file")
    b.add_argument(
        "--threads", type=int, help="time the batch API on this many threads (0: all cores)"
    )
    b.add_argument("--batch", type=int, help="time the batch API with this many tuples per task")
    b.add_argument(
        "--lanes",
        default="auto",
        help="batch API lanes: auto, avx512, avx2, scalar (one lane) or none (scalar solver)",
    )
    b.add_argument(
        "--batched",
        action="store_true",
        help="also compare scalar and batched, float and double, 1 and 2 threads per chain",
    )
    b.add_argument(
        "--tradeoff",
        action="store_true",
        help="sweep every knob that trades speed for accuracy (recall, precision, errors)",
    )
    b.add_argument("--plot", help="with --tradeoff: write the Pareto plot (PNG) here")
    b.add_argument(
        "--stability",
        action="store_true",
        help="score the default solver on the extreme-geometry classes (--tuples per class)",
    )
    b.set_defaults(func=cmd_bench)

    r = sub.add_parser("render", help="render a scene (built-in name, .json or .xml)")
    r.add_argument("scene", help=f"one of {', '.join(BUILTIN_SCENES)}, or a .json / .xml file")
    r.add_argument("-o", "--output", required=True, help="PREFIX of PREFIX.exr/.png/.json")
    r.add_argument("--width", type=int)
    r.add_argument("--height", type=int)
    r.add_argument(
        "--threads", type=int, help="default: all cores; with --dask local:N, per worker (1)"
    )
    r.add_argument("--exposure", type=float, help="PNG exposure (default: automatic)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument(
        "--frames",
        help="A:B (both included) or A: frames of the camera path, into PREFIX_0000.* ...",
    )
    _dask_arguments(r)
    r.add_argument("--tile-size", type=int, help="with --dask: tile edge in pixels (256)")
    r.set_defaults(func=cmd_render)

    f = sub.add_parser("reference", help="check a render against brute-force references")
    f.add_argument("scene")
    f.add_argument("-o", "--output", required=True, help="PREFIX of the comparison files")
    f.add_argument("--width", type=int)
    f.add_argument("--height", type=int)
    f.add_argument("--threads", type=int)
    f.add_argument("--photons", type=int, default=4_000_000, help="per light")
    f.add_argument("--radius", type=float, default=0.0, help="photon radius (0: automatic)")
    f.add_argument("--light-radius", type=float, default=0.0, help="glints: sphere lights")
    f.add_argument("--samples", type=int, default=1, help="per pixel and axis, both images")
    f.add_argument("--block", type=int, default=16, help="region size in pixels")
    f.set_defaults(func=cmd_reference)

    y = sub.add_parser("gallery", help="render every built-in scene, record times per phase")
    y.add_argument("--out", default="docs/gallery")
    y.add_argument("--markdown", help="update the gallery section of this markdown file")
    y.set_defaults(func=cmd_gallery)

    d = sub.add_parser("demo", help="solve the built-in example queries")
    d.set_defaults(func=cmd_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point; user errors become one line on stderr and exit status 2."""
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except (CliError, runtime.RuntimeMissing) as error:
        print(f"specpoly: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
