"""The ``telecam`` command: thin subcommands over the library's parts.

Each module listed in :data:`COMMAND_MODULES` adds its subcommands with a
``register(subparsers)`` function and runs them with the parsed arguments.
Any :class:`~telecam.errors.TelecamError` ends the command with exit code 2 and
one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from telecam.errors import TelecamError

__all__ = ["COMMAND_MODULES", "build_parser", "main"]

COMMAND_MODULES = (
    "telecam.cli.model",
    "telecam.cli.bench",
    "telecam.cli.generate",
    "telecam.cli.sim",
    "telecam.cli.arms",
    "telecam.cli.camera",
    "telecam.cli.station",
    "telecam.cli.study",
    "telecam.cli.report",
    "telecam.cli.export",
    "telecam.cli.explain",
    "telecam.cli.plots",
)
"""Modules (imported lazily, in this order) that add subcommands."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="telecam", description="A camera that places itself: learned viewpoints for telemanipulation."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
    except TelecamError as e:
        print(f"telecam {args.command}: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `telecam predict ... | head`
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print(f"telecam {args.command}: interrupted", file=sys.stderr)
        return 130
    return int(code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
