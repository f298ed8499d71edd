"""The command line: ``bendmap SUBCOMMAND ...``.

The subcommands live in :mod:`bendmap._cli`, one module per feature; each defines
``register(subparsers)`` which adds its parsers and sets ``func`` (a callable taking the parsed
namespace and returning an exit code). They are discovered here in name order, so a new feature
adds a module and never edits this file.

Errors that bendmap raises on purpose (:class:`~bendmap.errors.BendmapError`) and argument
errors end the program with exit code 2 and one line on stderr, without a traceback (the usage
is one ``--help`` away). Ctrl-C exits 130; a reader that closes the pipe early (``| head``)
ends the output quietly with exit code 1.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
from collections.abc import Sequence

from bendmap import __version__
from bendmap._cli._common import OneLineParser
from bendmap._cli._progress import add_talk, check_talk, subparsers_of
from bendmap.errors import BendmapError

__all__ = ["OneLineParser", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand registered."""
    from bendmap import _cli

    parser = OneLineParser(
        prog="bendmap",
        description="Inverse statics, digital twin and path planning for tendon-driven "
        "discrete continuum robots.",
    )
    parser.add_argument("--version", action="version", version=f"bendmap {__version__}")
    add_talk(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(_cli.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"bendmap._cli.{info.name}")
        module.register(sub)
    for p in subparsers_of(parser):  # -q/-v after the subcommand too, the same behaviour
        add_talk(p, top=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (0 ok, 2 error)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    clash = check_talk(args)
    if clash:
        parser.error(clash)
    from bendmap._cli._progress import logging_for

    try:
        with logging_for(args):
            return int(args.func(args) or 0)
    except BendmapError as exc:
        print(f"bendmap {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"bendmap {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (``bendmap ... | head -1``): stop writing, without a traceback;
        # stdout goes to devnull so that the interpreter's final flush cannot fail again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
