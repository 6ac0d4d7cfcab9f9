"""The ``uvms`` command: ``uvms paper --out DIR`` reproduces the paper's case study (Sec. 4)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence


def _paper(args: argparse.Namespace) -> int:
    from .case_study import comparison_table, run_paper

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"uvms paper: {msg}", file=sys.stderr)

    metrics = run_paper(
        args.out,
        comparisons=not args.no_comparisons,
        figures=not args.no_figures,
        duration=args.duration,
        progress=say,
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
            print(comparison_table(metrics))
        print(f"wrote {args.out}/fig1.png ... fig8.png and {args.out}/metrics.json")
    return 0


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number (got {text!r})") from None
    if not value > 0 or value != value or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0 (got {text!r})")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uvms", description="Underwater vehicle-manipulator systems: simulation and control."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="reproduce the paper's case study (Figs. 1-8, metrics.json)")
    p.add_argument("--out", default="out/paper", help="output directory (default out/paper)")
    p.add_argument("--duration", type=_positive_float, default=None, help="run length [s]")
    p.add_argument("--no-comparisons", action="store_true", help="only the paper's controller")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=_paper)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``uvms`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except ValueError as exc:
        print(f"uvms: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
