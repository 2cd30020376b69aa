"""The ``sampex-att`` command.

Each subcommand lives in ``sampex_att_ros.commands.<name>`` and exposes
``add_parser(subparsers)`` and ``run(args) -> int``.  Errors that the project
raises on bad input end the command with a one-line message and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ..core.errors import SampexAttError

__all__ = ["main"]

SUBCOMMANDS = ("simulate", "process", "replay", "report", "export_psset", "time_offset")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sampex-att",
        description="Simulate, replay and process SAMPEX attitude telemetry.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:  # a missing command module is an error, never skipped
        importlib.import_module(f"sampex_att_ros.commands.{name}").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except (SampexAttError, ValueError, OSError) as exc:
        print(f"sampex-att {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sampex-att {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
