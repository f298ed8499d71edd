"""The warnings of one robot's computation, collected for its row instead of printed.

A Dask worker has no handler on the ``bendmap`` logger, so a warning there (a releasing level
fitted with fewer orders, ``bendmap.statics.map``) went to Python's last-resort handler and
reached the terminal whatever the command's ``-q``. :func:`collected` gathers the messages
logged in the calling thread while it runs; the study puts their count in the robot's row
(``warnings``) and the messages in :attr:`~bendmap.studies.montecarlo.RobotRow.warnings`, and
the process that runs the study logs them at the command's level. They are collected whatever
the level the caller set on the logger (so a row does not depend on it): while a block runs,
the ``bendmap`` logger passes warnings; other threads, and this one outside the block, log as
before (to the handlers there are, each at its own level, else to the last resort).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["collected"]

_LOGGER = "bendmap"
_local = threading.local()
_lock = threading.Lock()
_users = 0
_saved_level = [logging.NOTSET, logging.WARNING]  # the logger's own level, its effective level


class _Collector(logging.Handler):
    """Appends a record's message to the calling thread's list while :func:`collected` runs
    there; otherwise hands the record to the last resort if no other handler would see it."""

    def emit(self, record: logging.LogRecord) -> None:
        got = getattr(_local, "got", None)
        if got is not None:
            got.append(record.getMessage())
        elif record.levelno >= _saved_level[1] and not _other_handlers(self) and \
                logging.lastResort is not None and record.levelno >= logging.lastResort.level:
            logging.lastResort.handle(record)


def _other_handlers(mine: logging.Handler) -> bool:
    logger: logging.Logger | None = logging.getLogger(_LOGGER)
    while logger is not None:
        if any(h is not mine for h in logger.handlers):
            return True
        logger = logger.parent if logger.propagate else None
    return False


_handler = _Collector(logging.WARNING)


@contextmanager
def collected(into: list[str] | None = None) -> Iterator[list[str]]:
    """The messages (WARNING and above) the ``bendmap`` loggers log in this thread inside the
    block, in order, appended to ``into`` (a new list by default) as they come; the
    last-resort handler does not print them."""
    global _users
    with _lock:
        if _users == 0:  # warnings are collected whatever the caller's level (same rows)
            logger = logging.getLogger(_LOGGER)
            _saved_level[:] = [logger.level, logger.getEffectiveLevel()]
            logger.setLevel(min(_saved_level[1], logging.WARNING))
            logger.addHandler(_handler)
        _users += 1
    outer = getattr(_local, "got", None)
    got: list[str] = [] if into is None else into
    start = len(got)
    _local.got = got
    try:
        yield got
    finally:
        _local.got = outer
        if outer is not None:
            outer.extend(got[start:])
        with _lock:
            _users -= 1
            if _users == 0:
                logging.getLogger(_LOGGER).removeHandler(_handler)
                logging.getLogger(_LOGGER).setLevel(_saved_level[0])
