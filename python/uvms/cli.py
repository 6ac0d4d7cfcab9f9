"""The ``uvms`` command: ``uvms paper --out DIR`` reproduces the paper's case study (Sec. 4);
``uvms run SCENARIO --out DIR`` runs a scenario file's closed loop (with its faults) and writes
its log; ``uvms faults --out DIR`` writes the fault table of the README (``--scenario FILE``: the
thruster rows on that scenario, e.g. scenarios/bluerov2_alpha5_thrusters.yaml);
``uvms animate LOG --out FILE`` animates a log (GIF, MP4 or an interactive HTML page);
``uvms plant-server --port PORT --scenario FILE`` serves the simulator to ``uvms-rt`` over UDP;
``uvms campaign run|report|replay`` runs many cases on Dask, reports on them, replays one.

Exit status: 0 done, 1 a file that cannot be read or written, 2 bad arguments or a bad scenario,
130 interrupted (Ctrl-C). Errors of the user's input are one line ``uvms: error: ...``; any other
exception is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import errno
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any

#: Exit status after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130

#: Exit status of ``uvms run`` for a run that diverged (as uvms-rt's for a non-finite value).
EXIT_DIVERGED = 3


class CliError(Exception):
    """An error of the user's input reported in one line (exit status 1)."""


def _out_dir(path: str | os.PathLike[str]) -> Path:
    """The output directory, made if missing; CliError naming it when it cannot be written."""
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise CliError(f"cannot write {os.fspath(path)}: not a directory") from None
    except OSError as exc:
        raise CliError(f"cannot write {os.fspath(path)}: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise CliError(f"cannot write {os.fspath(path)}: permission denied")
    return out


def _clock(seconds: float) -> str:
    """A duration as m:ss or h:mm:ss ('?' when not finite)."""
    if not math.isfinite(seconds):
        return "?"
    m, s = divmod(round(seconds), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class ProgressLine:
    """Progress of a long run on a stream (stderr): percent done, simulated time, how many
    times real time, time left. On a terminal one line rewritten in place every ``every`` s
    (default 0.5 s); otherwise a line every ``every`` s (default 10 s; 0: after each chunk)."""

    def __init__(self, prefix: str, stream: IO[str], every: float | None = None) -> None:
        self.prefix = prefix
        self.stream = stream
        self.tty = stream.isatty()
        self.every = every if every is not None else (0.5 if self.tty else 10.0)
        self.last = 0.0
        self.open = False  # a terminal line without its newline yet

    def __call__(self, p: Any) -> None:
        """Report a :class:`uvms.cycle_log.Progress`."""
        final = p.done >= p.total
        if (p.wall_time_s - self.last < self.every and not final) or (final and not self.open):
            return  # off a terminal, the summary follows the last chunk
        self.last = p.wall_time_s
        line = (
            f"{self.prefix}: {100.0 * p.fraction:3.0f}%  t = {p.t:.1f} / {p.duration:.1f} s, "
            f"{p.rate:.0f}x real time, ETA {_clock(p.eta_s)}"
        )
        if self.tty:
            self.stream.write(f"\r{line}\x1b[K")
            self.open = True
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the terminal line (call once the run stopped)."""
        if self.open:
            self.stream.write("\n")
            self.stream.flush()
            self.open = False


def _paper(args: argparse.Namespace) -> int:
    from .case_study import comparison_table, run_paper

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"uvms paper: {msg}", file=sys.stderr)

    base = _load(args.scenario, None, None)[0] if args.scenario is not None else None
    _out_dir(args.out)
    metrics = run_paper(
        args.out,
        comparisons=not args.no_comparisons,
        figures=not args.no_figures,
        duration=args.duration,
        progress=say,
        base=base,
        scenario_file=None if args.scenario is None else scenario_path(args.scenario),
    )
    if args.json:
        print(json.dumps(metrics))
    else:
        keys = [
            "ee_position_error_max_m",
            "ee_position_error_rms_m",
            "ee_position_error_final_m",
            "ee_orientation_error_max",
            "ee_orientation_error_final",
            "n_adapted_parameters",
            "wall_time_s",
        ]
        for k in keys:
            print(f"{k:32s} {metrics[k]}")
        if not args.no_comparisons:
            print()
            first = (
                "paper (adaptive, Eq. (20))" if base is None else "adaptive (the scenario's gains)"
            )
            print(comparison_table(metrics, first))
        print(f"wrote {args.out}/fig1.png ... fig8.png and {args.out}/metrics.json")
    if args.animate:
        return _paper_animate(args, base)
    return 0


def scenario_path(path: str | os.PathLike[str]) -> Path:
    """A scenario file: the path itself if it exists, else the scenario of that name shipped
    with uvms (``paper`` is the case study); FileNotFoundError naming it otherwise."""
    text = os.fspath(path)
    p = Path(text)
    if p.exists():
        return p
    for base in (Path(__file__).parent / "scenarios", Path(__file__).parents[2] / "scenarios"):
        candidate = base / (text if text.endswith(".yaml") else f"{text}.yaml")
        if candidate.exists():
            return candidate
    raise FileNotFoundError(errno.ENOENT, "no such file, nor a scenario shipped with uvms", text)


def _load(name: str, rate_hz: float | None, duration: float | None) -> tuple[Any, str]:
    from . import _core

    try:
        path = scenario_path(name)
    except FileNotFoundError as exc:
        raise CliError(f"cannot read scenario {name}: {exc.strerror}") from None
    sc = _core.load_scenario_file(path)
    cs = sc.cs
    if rate_hz is not None:
        cs.dt = 1.0 / rate_hz
    if duration is not None:
        cs.duration = duration
    return cs, sc.name


def _run(args: argparse.Namespace) -> int:
    from ._core import DivergenceError
    from .cycle_log import RunInterrupted, run_closed_loop, write_log

    cs, name = _load(args.scenario, args.rate_hz, args.duration)
    out = _out_dir(args.out)
    progress = None if args.quiet else ProgressLine("uvms run", sys.stderr, args.progress_every)
    interrupted = False
    diverged: DivergenceError | None = None
    try:
        log, wall = run_closed_loop(cs, name, progress=progress)
    except RunInterrupted as stop:  # Ctrl-C: keep the periods run so far
        log, wall, interrupted = stop.log, stop.wall_time_s, True
    except DivergenceError as e:  # keep the periods before it
        log, wall, diverged = e.log, e.wall_time_s, e
    finally:
        if progress is not None:
            progress.close()
    log.meta["scenario_file"] = str(scenario_path(args.scenario).resolve())
    write_log(out / "log.npz", log)
    summary = {
        "scenario": name,
        "status": "diverged" if diverged else "interrupted" if interrupted else "completed",
        "cycles": log.rows,
        "rate_hz": log.meta["rate_hz"],
        "duration_s": log.rows * log.meta["dt"],
        "wall_time_s": wall,
        "ee_position_error_final_m": log.meta["ee_position_error_final_m"],
        "ee_orientation_error_final": log.meta["ee_orientation_error_final"],
        "interrupted": interrupted,
        "log": str(out / "log.npz"),
    }
    if diverged is not None:
        summary["diverged"] = log.meta["diverged"]
    if args.figures and diverged is None and not interrupted:
        from .case_study import run_case, write_figures

        # the figures of `uvms paper`, from the same loop logged every 10th period
        summary["figures"] = [str(f) for f in write_figures(run_case(cs, name), out)]
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if args.json:
        print(json.dumps(summary))
    else:
        for k, v in summary.items():
            if k == "figures":
                print(f"{'figures':28s} {out}/fig1.png ... fig{len(v)}.png")
            elif k != "diverged":
                print(f"{k:28s} {v}")
    if diverged is not None:
        print(
            f"uvms run: diverged at t = {diverged.time:g} s ({diverged.quantity} = "
            f"{diverged.value}, control period {diverged.step}); the {log.rows} "
            f"{'cycle before it is' if log.rows == 1 else 'cycles before it are'} in "
            f"{out / 'log.npz'}",
            file=sys.stderr,
        )
        return EXIT_DIVERGED
    if interrupted:
        print(
            f"uvms run: interrupted at t = {summary['duration_s']:.3f} s; "
            f"wrote the {log.rows} periods run so far to {out}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    return 0


def _faults(args: argparse.Namespace) -> int:
    from .faults import (
        FAULT_NAMES,
        fault_table,
        run_faults,
        scenario_faults,
        write_fault_scenarios,
        write_scenario_fault_files,
    )

    scenario = None
    names: tuple[str, ...] = FAULT_NAMES
    if args.scenario is not None:  # the thruster rows on this scenario file
        scenario = scenario_path(args.scenario)
        names = tuple(f.name for f in scenario_faults(_load(args.scenario, None, None)[0]))
    for name in args.only or ():
        if name not in names:
            raise ValueError(f"--only: unknown fault (got {name!r}); known: {', '.join(names)}")
    if args.scenarios:
        _out_dir(args.scenarios)
        paths = (
            write_fault_scenarios(args.scenarios)
            if scenario is None
            else write_scenario_fault_files(scenario, args.scenarios)
        )
        for path in paths:
            print(f"wrote {path}")
        return 0

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"uvms faults: {msg}", file=sys.stderr, flush=True)

    on_run = _faults_animator(args, say) if args.animate else None
    _out_dir(args.out)
    rows = run_faults(args.out, args.only, args.duration, say, on_run, scenario)
    if args.json:
        print(json.dumps(rows))
    else:
        print(fault_table(rows))
        print(f"wrote {args.out}/faults.md and {args.out}/faults.json")
    return 0


# --- animations (uvms animate, paper --animate, faults --animate) ---------------------------


def _formats(text: str) -> list[str]:
    kinds = [k.strip().lower() for k in text.split(",") if k.strip()]
    bad = [k for k in kinds if k not in ("gif", "mp4", "html")]
    if not kinds or bad:
        raise argparse.ArgumentTypeError(
            f"must be a comma-separated list of gif, mp4, html (got {text!r})"
        )
    return kinds


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be WxH in pixels, e.g. 640x480 (got {text!r})"
        ) from None
    if not (64 <= w <= 4096 and 64 <= h <= 4096):
        raise argparse.ArgumentTypeError(f"W and H must be in [64, 4096] (got {text!r})")
    return w, h


def _frame_progress(quiet: bool, who: str) -> Callable[[int, int], None]:
    def progress(k: int, n: int) -> None:
        if not quiet and (k == n or k % 100 == 0):
            print(f"{who}: frame {k}/{n}", file=sys.stderr, flush=True)

    return progress


def _wrote(info: dict[str, Any]) -> str:
    size = int(info["bytes"]) / 1e6
    return (
        f"wrote {info['file']}: {info['frames']} frames at {info['fps']:g} fps, {size:.2f} MB, "
        f"{info['render_s']:.1f} s"
    )


def _animate(args: argparse.Namespace) -> int:
    from .animate import animate

    try:
        info = animate(
            args.log,
            args.out,
            scenario=args.scenario,
            fps=args.fps,
            speed=args.speed,
            size=args.size,
            start=args.start,
            end=args.end,
            progress=_frame_progress(args.quiet, "uvms animate"),
        )
    except RuntimeError as exc:  # no ffmpeg for an MP4
        print(f"uvms: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(info) if args.json else _wrote(info))
    return 0


def _paper_animate(args: argparse.Namespace, base: Any = None) -> int:
    import numpy as np

    from .animate import animate_run
    from .case_study import configure

    cs = configure("paper", base=base)
    if args.duration is not None:
        cs.duration = float(args.duration)
    with np.load(Path(args.out) / "paper_log.npz") as z:
        raw = {k: z[k] for k in z.files}
    for kind in args.animate:
        out = Path(args.out) / f"animation.{kind}"
        try:
            info = animate_run(
                cs,
                raw,
                out,
                title="paper" if base is None else str(args.scenario),
                progress=_frame_progress(args.quiet, f"uvms paper: {out.name}"),
            )
        except RuntimeError as exc:
            print(f"uvms: error: {exc}", file=sys.stderr)
            return 2
        print(_wrote(info), file=sys.stderr if args.json else sys.stdout)
    return 0


def _faults_animator(args: argparse.Namespace, say: Callable[[str], None]) -> Callable[[Any], None]:
    from .animate import animate_run

    def on_run(run: Any) -> None:
        for kind in args.animate:
            out = Path(args.out) / f"{run.fault.name}.{kind}"
            say(_wrote(animate_run(run.case, run.log, out, title=run.fault.name)))

    return on_run


def _plant_server(args: argparse.Namespace) -> int:
    from .plant_server import ServerInterrupted, announce, serve

    cs, _ = _load(args.scenario, args.rate_hz, None)
    interrupted = False
    try:
        stats = serve(
            cs,
            args.port,
            idle_timeout=args.idle_timeout,
            max_runs=args.max_runs or 0,
            drop=args.drop,
            delay_us=args.delay_us or 0.0,
            delay_prob=args.delay_prob,
            seed=args.seed,
            ready=announce,
        )
    except ServerInterrupted as stop:  # Ctrl-C: the socket is closed
        stats, interrupted = stop.stats, True
    print(
        f"uvms plant-server: {'interrupted' if interrupted else 'done'}: {stats.commands} "
        f"commands, {stats.hellos} hellos, {stats.dropped} dropped, {stats.delayed} delayed, "
        f"{stats.bad_packets} bad packets",
        file=sys.stderr,
    )
    return EXIT_INTERRUPTED if interrupted else 0


def _campaign_run(args: argparse.Namespace) -> int:
    from .campaign import load_campaign, run_campaign

    spec = load_campaign(args.file)  # every key checked before any work
    try:
        r = run_campaign(
            spec,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            batch_size=args.batch_size,
            progress=None if args.quiet else sys.stderr,
        )
    except KeyboardInterrupt:
        print(
            f"uvms campaign: interrupted; the finished cases are in {args.out}; "
            "rerun the same command to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    done = {
        "out": str(r.out),
        "cases": r.total,
        "skipped_already_done": r.skipped,
        "ran": r.ran,
        "failed": r.failed,
        "stopped_by_rule": r.stopped_by_rule,
        "workers": r.n_workers,
        "batch_size": r.batch_size,
        "wall_time_s": r.wall_time_s,
    }
    if args.json:
        print(json.dumps(done))
    else:
        for k, v in done.items():
            print(f"{k:22s} {v}")
    return 0


def _campaign_report(args: argparse.Namespace) -> int:
    from .campaign import write_report

    data = write_report(args.dir, args.report_dir, confidence=args.confidence)
    if args.json:
        print(json.dumps({k: data[k] for k in ("rates", "figures", "summary_md")}))
    else:
        print(Path(data["summary_md"]).read_text().split("\n## ")[0])
        print(f"wrote {data['summary_md']}, summary.json and " + ", ".join(data["figures"]))
    return 0


def _campaign_replay(args: argparse.Namespace) -> int:
    from .campaign import replay

    row = replay(args.file, args.case_id, args.out)
    if args.json:
        print(json.dumps(row, default=str))
    else:
        for k, v in row.items():
            print(f"{k:28s} {v}")
        print(f"wrote {args.out}/scenario.yaml, row.json, log.npz, fig1.png ... fig8.png")
    return 0


def _add_campaign_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    c = sub.add_parser("campaign", help="many closed-loop cases on Dask: run, report, replay")
    csub = c.add_subparsers(dest="campaign_command", required=True)
    r = csub.add_parser("run", help="run (or resume) a campaign file's cases on Dask")
    r.add_argument("file", help="campaign YAML file (see campaigns/paper_robustness.yaml)")
    r.add_argument("--out", required=True, help="results directory (rerun to resume)")
    r.add_argument(
        "--workers", type=_positive_int, default=None, help="local worker processes (default: CPUs)"
    )
    r.add_argument(
        "--scheduler", default=None, metavar="ADDRESS", help="a running scheduler, tcp://HOST:PORT"
    )
    r.add_argument("--batch-size", type=_positive_int, default=None, help="cases per Dask task")
    r.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_campaign_run)
    p = csub.add_parser("report", help="summary table and figures of a campaign's results")
    p.add_argument("dir", help="results directory of `uvms campaign run`")
    p.add_argument("--report-dir", default=None, help="where to write (default DIR/report)")
    p.add_argument("--confidence", type=_fraction, default=0.95, help="of the intervals")
    p.add_argument("--json", action="store_true", help="print the rates as JSON on stdout")
    p.set_defaults(func=_campaign_report)
    y = csub.add_parser("replay", help="re-run one case: full log, figures, its scenario file")
    y.add_argument("file", help="the campaign YAML file")
    y.add_argument("case_id", help="the case's case_id (a column of the results)")
    y.add_argument("--out", required=True, help="output directory")
    y.add_argument("--json", action="store_true", help="print the case's row as JSON on stdout")
    y.set_defaults(func=_campaign_replay)


def _bounded(
    kind: type, low: float, high: float = math.inf, *, open_low: bool = False, what: str
) -> Callable[[str], Any]:
    """An argparse type: a finite int or float in [low, high] (or (low, high] with open_low),
    rejected with ``must be <what> (got '<text>')``."""

    def parse(text: str) -> Any:
        try:
            value = kind(text)
        except ValueError:
            noun = "an integer" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"must be {noun} (got {text!r})") from None
        above = value > low if open_low else value >= low
        if not (math.isfinite(value) and above and value <= high):
            raise argparse.ArgumentTypeError(f"must be {what} (got {text!r})")
        return value

    return parse


_fraction = _bounded(float, 0.0, 1.0, what="in [0, 1]")
_port = _bounded(int, 0, 65535, what="in [0, 65535]")
_positive_int = _bounded(int, 1, what="an integer >= 1")
_seconds = _bounded(float, 0.0, what="a finite number >= 0")
_positive_float = _bounded(float, 0.0, open_low=True, what="a finite number > 0")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="uvms", description="Underwater vehicle-manipulator systems: simulation and control."
    )
    parser.add_argument("--version", action="version", version=f"uvms {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="reproduce the paper's case study (Figs. 1-8, metrics.json)")
    p.add_argument("--out", default="out/paper", help="output directory (default out/paper)")
    p.add_argument("--duration", type=_positive_float, default=None, help="run length [s]")
    p.add_argument("--no-comparisons", action="store_true", help="only the paper's controller")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    p.add_argument(
        "--scenario",
        default=None,
        help="run the same study (the adaptive run and the comparison runs) on this scenario "
        "file's system and gains instead of the paper's (e.g. bluerov2_alpha5)",
    )
    p.add_argument(
        "--animate",
        nargs="?",
        const=["html"],
        default=None,
        type=_formats,
        metavar="FORMATS",
        help="also write animation.html (or the formats listed: gif,mp4,html) of the paper's run",
    )
    p.set_defaults(func=_paper)

    r = sub.add_parser("run", help="run a scenario file's closed loop and write its log")
    r.add_argument("scenario", help="scenario YAML file, or 'paper' (the case study)")
    r.add_argument("--out", default="out/run", help="output directory (default out/run)")
    r.add_argument("--duration", type=_positive_float, default=None, help="run length [s]")
    r.add_argument("--rate-hz", type=_positive_float, default=None, help="control rate [Hz]")
    r.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    r.add_argument("--quiet", action="store_true", help="no progress messages")
    r.add_argument(
        "--figures",
        action="store_true",
        help="also write fig1.png ... fig8.png, the figures of `uvms paper` (a second run of the "
        "same loop, logged every 10th period)",
    )
    r.add_argument(
        "--progress-every",
        type=_seconds,
        default=None,
        metavar="S",
        help="wall-clock seconds between progress lines on stderr (default 0.5 on a terminal, "
        "10 otherwise; 0: after every 1000 control periods)",
    )
    r.set_defaults(func=_run)

    f = sub.add_parser("faults", help="run the case study with each fault; write the fault table")
    f.add_argument("--out", default="out/faults", help="output directory (default out/faults)")
    f.add_argument("--duration", type=_positive_float, default=None, help="run length [s]")
    f.add_argument("--only", nargs="+", default=None, metavar="FAULT", help="run these faults")
    f.add_argument("--scenarios", default=None, metavar="DIR", help="write the scenario files only")
    f.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="the thruster rows (ideal, thrusters, saturated, a failed thruster told or not told "
        "to the allocator) on this scenario file, which needs a thruster layout (default: the "
        "paper's fault table)",
    )
    f.add_argument("--json", action="store_true", help="print the rows as JSON on stdout")
    f.add_argument("--quiet", action="store_true", help="no progress messages")
    f.add_argument(
        "--animate",
        nargs="?",
        const=["html"],
        default=None,
        type=_formats,
        metavar="FORMATS",
        help="also write FAULT.html (or the formats listed: gif,mp4,html) of each run",
    )
    f.set_defaults(func=_faults)

    a = sub.add_parser(
        "animate", help="animate a run's log: FILE.gif, FILE.mp4 or a self-contained FILE.html"
    )
    a.add_argument("log", help="a log of uvms run, uvms-rt --log or a replay (.npz)")
    a.add_argument("--out", required=True, help="output file; its suffix: .gif, .mp4 or .html")
    a.add_argument("--scenario", default=None, help="the run's scenario (default: from the log)")
    a.add_argument("--fps", type=_positive_float, default=25.0, help="frames per second (25)")
    a.add_argument("--speed", type=_positive_float, default=1.0, help="log s per playback s (1)")
    a.add_argument("--size", type=_size, default=(640, 480), help="WxH pixels (640x480)")
    a.add_argument("--start", type=float, default=None, help="first log time [s]")
    a.add_argument("--end", type=float, default=None, help="last log time [s]")
    a.add_argument("--json", action="store_true", help="print what was written as JSON")
    a.add_argument("--quiet", action="store_true", help="no progress messages")
    a.set_defaults(func=_animate)

    s = sub.add_parser("plant-server", help="serve the simulator to uvms-rt over UDP on 127.0.0.1")
    s.add_argument("--port", type=_port, required=True, help="UDP port (0: any free port)")
    s.add_argument("--scenario", default="paper", help="scenario YAML file (default: paper)")
    s.add_argument("--rate-hz", type=_positive_float, default=None, help="control rate [Hz]")
    s.add_argument(
        "--idle-timeout", type=_positive_float, default=10.0, help="stop after S s without packets"
    )
    s.add_argument("--max-runs", type=_positive_int, default=None, help="stop after N runs (BYE)")
    s.add_argument("--drop", type=_fraction, default=0.0, help="fraction of replies dropped")
    s.add_argument("--delay-us", type=_positive_float, default=None, help="delay of replies [us]")
    s.add_argument("--delay-prob", type=_fraction, default=1.0, help="fraction of replies delayed")
    s.add_argument("--seed", type=int, default=1, help="seed of the injected loss and delay")
    s.set_defaults(func=_plant_server)

    _add_campaign_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``uvms`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except KeyboardInterrupt:  # Ctrl-C outside the long loops, which handle it themselves
        print("uvms: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except CliError as exc:
        print(f"uvms: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # stdout closed early (uvms ... | head): quiet, as cat and grep
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as exc:  # a file the command reads or writes
        where = f"{exc.filename}: " if exc.filename is not None else ""
        print(f"uvms: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except ValueError as exc:  # a bad value, named by the library (C++ std::invalid_argument)
        print(f"uvms: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
