"""Logging and progress on stderr for the command line (``-q``, ``-v``, ``--progress``).

The library logs through the standard :mod:`logging` module under the ``bendmap`` logger:
stages at INFO, steps of long work at DEBUG with ``extra={"progress": (done, total)}``. The
command line shows warnings by default, INFO with ``-v``, DEBUG with ``-vv``, errors only with
``-q``; for long commands it adds a progress line (rewritten in place on a terminal, one line
per step with ``--progress`` elsewhere) built from the same records.
"""

from __future__ import annotations

import argparse
import logging
import shutil
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TextIO

LOGGER = "bendmap"


class ProgressHandler(logging.Handler):
    """Stages and steps of the ``bendmap`` logger as a progress line on ``stream``."""

    def __init__(self, stream: TextIO, *, in_place: bool) -> None:
        super().__init__(logging.DEBUG)
        self.stream, self.in_place, self.open_line = stream, in_place, False

    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno < logging.WARNING and (
            record.levelno >= logging.INFO or hasattr(record, "progress"))

    def emit(self, record: logging.LogRecord) -> None:
        done_total = getattr(record, "progress", None)
        text = record.getMessage()
        if done_total is not None:
            done, total = done_total
            text = f"[{done}/{total}] {text}"
        if self.in_place:
            width = max(20, shutil.get_terminal_size((80, 20)).columns - 1)
            self.stream.write("\r\x1b[K" + text[:width])
            self.open_line = True
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def end_line(self) -> None:
        """End the line rewritten in place (e.g. before a prompt on stdout)."""
        if self.open_line:
            self.stream.write("\n")
            self.stream.flush()
            self.open_line = False

    def close(self) -> None:
        if self.open_line:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self.open_line = False
        super().close()


def end_progress_line() -> None:
    """End the in-place progress line of the ``bendmap`` logger, if one is open."""
    for h in logging.getLogger(LOGGER).handlers:
        if isinstance(h, ProgressHandler):
            h.end_line()


def add_progress(p: Any) -> None:
    """``--progress``: progress on stderr even when it is not a terminal."""
    p.add_argument("--progress", action="store_true",
                   help="progress on stderr even when it is not a terminal (default: only on "
                   "a terminal)")


def add_talk(p: Any, *, top: bool = True) -> None:
    """``-q/--quiet`` and ``-v/--verbose`` (mutually exclusive). The top-level parser
    (``top``) takes them with real defaults; every subcommand's parser takes them too with
    ``default=argparse.SUPPRESS`` so that ``bendmap COMMAND -v`` equals ``bendmap -v COMMAND``
    (a subparser only copies what was given)."""
    talk = p.add_mutually_exclusive_group()
    talk.add_argument("-q", "--quiet", action="store_true",
                      default=False if top else argparse.SUPPRESS,
                      help="errors only: no warnings, no progress")
    talk.add_argument("-v", "--verbose", action="count", default=0 if top else argparse.SUPPRESS,
                      help="say what is being done (-vv: every step)")


def subparsers_of(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """Every parser below ``parser``: subcommands, theirs, and ``plan evaluate``."""
    out: list[argparse.ArgumentParser] = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in dict.fromkeys(action.choices.values()):  # aliases once
                out.append(sub)
                out.extend(subparsers_of(sub))
    evaluate = getattr(parser, "evaluate", None)
    if isinstance(evaluate, argparse.ArgumentParser):
        out.append(evaluate)
        out.extend(subparsers_of(evaluate))
    return out


def check_talk(args: argparse.Namespace) -> str | None:
    """The error when ``-q`` and ``-v`` were both given (before and after the subcommand)."""
    if getattr(args, "quiet", False) and getattr(args, "verbose", 0):
        return "argument -q/--quiet: not allowed with argument -v/--verbose"
    return None


def _level(args: argparse.Namespace) -> int:
    if getattr(args, "quiet", False):
        return logging.ERROR
    verbose = getattr(args, "verbose", 0) or 0
    return logging.DEBUG if verbose >= 2 else logging.INFO if verbose == 1 else logging.WARNING


@contextmanager
def logging_for(args: argparse.Namespace, stream: TextIO | None = None) -> Iterator[None]:
    """Route the ``bendmap`` logger to stderr for one command, as ``args`` asks."""
    err = sys.stderr if stream is None else stream
    logger = logging.getLogger(LOGGER)
    level = _level(args)
    lines = logging.StreamHandler(err)
    lines.setLevel(level)
    lines.setFormatter(logging.Formatter(f"bendmap {getattr(args, 'command', '')}: "
                                         "%(message)s"))
    handlers: list[logging.Handler] = [lines]
    wants = getattr(args, "progress", None) is True or (
        getattr(args, "progress", None) is False and err.isatty())
    if wants and level == logging.WARNING:
        handlers.append(ProgressHandler(err, in_place=err.isatty()))
    saved = logger.level, logger.propagate
    logger.setLevel(logging.DEBUG if len(handlers) > 1 else level)
    logger.propagate = False
    for h in handlers:
        logger.addHandler(h)
    try:
        yield
    finally:
        for h in handlers:
            logger.removeHandler(h)
            h.close()
        logger.setLevel(saved[0])
        logger.propagate = saved[1]
