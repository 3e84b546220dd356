"""Command line: ``python -m handeye reproduce [--json PATH]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _reproduce(args: argparse.Namespace) -> int:
    from .paper import load_paper
    from .reproduce import build_report, format_report

    report = build_report(load_paper(args.paper))
    print(format_report(report))
    if args.json:
        Path(args.json).write_text(report.to_json() + "\n", encoding="utf-8")
        print(f"\nJSON report written to {args.json}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m handeye", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="recompute every number the paper prints and audit its errata")
    rep.add_argument("--json", metavar="PATH", help="also write the report as JSON to PATH")
    rep.add_argument("--paper", metavar="TOML", default=None, help="another paper_data file of the same form (default: the paper's)")
    rep.set_defaults(func=_reproduce)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
