"""The warnings of one robot's computation, collected for its row instead of printed.

A Dask worker has no handler on the ``bendmap`` logger, so a warning there (a releasing level
fitted with fewer orders, ``bendmap.statics.map``) went to Python's last-resort handler and
reached the terminal whatever the command's ``-q``. :func:`collected` gathers the messages
logged in the calling thread while it runs; the study puts their count in the robot's row
(``warnings``) and the messages in :attr:`~bendmap.studies.montecarlo.RobotRow.warnings`, and
the process that runs the study logs them at the command's level. They are collected whatever
the level the caller set on the logger (so a row does not depend on it): while a block runs,
the ``bendmap`` logger passes warnings to one collector that stands in for its handlers. A
collecting thread's records reach only its list; other threads' records (and this one's
outside the block) go where they went before: the caller's level, its handlers and the
propagation to the root's, else the last resort.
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


class _Saved:
    """The ``bendmap`` logger as the caller left it (while any block runs, the collector stands
    in for its handlers)."""

    level = logging.NOTSET
    effective = logging.WARNING
    handlers: list[logging.Handler] = []
    propagate = True


class _Collector(logging.Handler):
    """The ``bendmap`` logger's only handler while :func:`collected` runs anywhere: a record of
    a collecting thread goes to that thread's list, any other record goes where it would have
    gone without the block (the caller's level, handlers and propagation, else the last
    resort)."""

    def emit(self, record: logging.LogRecord) -> None:
        got = getattr(_local, "got", None)
        if got is not None:
            got.append(record.getMessage())
        elif record.levelno >= _Saved.effective:
            _deliver(record)


def _deliver(record: logging.LogRecord) -> None:
    """:meth:`logging.Logger.callHandlers` from the ``bendmap`` logger with the saved state."""
    found = 0
    handlers = list(_Saved.handlers)
    parent = logging.getLogger(_LOGGER).parent if _Saved.propagate else None
    while True:
        for h in handlers:
            found += 1
            if record.levelno >= h.level:
                h.handle(record)
        if parent is None:
            break
        handlers = list(parent.handlers)
        parent = parent.parent if parent.propagate else None
    last = logging.lastResort
    if not found and last is not None and record.levelno >= last.level:
        last.handle(record)


_handler = _Collector(logging.WARNING)


def _take_over() -> None:
    logger = logging.getLogger(_LOGGER)
    _Saved.level, _Saved.effective = logger.level, logger.getEffectiveLevel()
    _Saved.handlers, _Saved.propagate = list(logger.handlers), logger.propagate
    logger.handlers = [_handler]
    logger.propagate = False
    logger.setLevel(min(_Saved.effective, logging.WARNING))  # warnings collected whatever it


def _give_back() -> None:
    logger = logging.getLogger(_LOGGER)
    logger.handlers = [h for h in logger.handlers if h is not _handler] + _Saved.handlers
    logger.propagate = _Saved.propagate
    logger.setLevel(_Saved.level)


@contextmanager
def collected(into: list[str] | None = None) -> Iterator[list[str]]:
    """The messages (WARNING and above) the ``bendmap`` loggers log in this thread inside the
    block, in order, appended to ``into`` (a new list by default) as they come; the
    last-resort handler and the caller's handlers do not see them."""
    global _users
    with _lock:
        if _users == 0:  # warnings are collected whatever the caller's level (same rows)
            _take_over()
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
                _give_back()
