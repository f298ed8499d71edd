"""bendmap.studies.capture: a robot's warnings are collected for its row, not printed."""

import io
import logging
import threading

from bendmap.studies.capture import collected

log = logging.getLogger("bendmap.statics.map")


def _last_resort(monkeypatch):
    """A process with no logging handlers, as a Dask worker: what the last resort prints.
    (Called in the test itself: pytest hands its capture handlers to the logger when the test
    starts.)"""
    out = io.StringIO()
    bendmap_log = logging.getLogger("bendmap")
    monkeypatch.setattr(bendmap_log, "propagate", False)  # no handler above
    monkeypatch.setattr(bendmap_log, "handlers", [])
    monkeypatch.setattr(logging, "lastResort", logging.StreamHandler(out))
    logging.lastResort.setLevel(logging.WARNING)
    return out


def test_warnings_in_the_block_are_collected_and_not_printed(monkeypatch):
    last_resort = _last_resort(monkeypatch)
    with collected() as got:
        log.warning("level %d fitted with fewer orders", 1000)
        log.info("not a warning")
    assert got == ["level 1000 fitted with fewer orders"]
    assert "fewer orders" not in last_resort.getvalue()  # no last-resort line
    log.warning("after the block")
    assert "after the block" in last_resort.getvalue()  # the last resort as before
    assert not logging.getLogger("bendmap").handlers  # nothing left behind


def test_collected_whatever_the_caller_s_level_which_is_put_back():
    logger = logging.getLogger("bendmap")
    logger.setLevel(logging.ERROR)
    try:
        with collected() as got:
            log.warning("still counted")
        assert got == ["still counted"] and logger.level == logging.ERROR
    finally:
        logger.setLevel(logging.NOTSET)


def test_only_the_calling_thread_is_collected_and_into_extends_a_list(monkeypatch):
    last_resort = _last_resort(monkeypatch)
    said = ["earlier"]
    other = threading.Thread(target=lambda: log.warning("from another thread"))
    with collected(said):
        other.start()
        other.join()
        with collected() as inner:
            log.warning("nested")
    assert inner == ["nested"] and said == ["earlier", "nested"]
    assert "from another thread" in last_resort.getvalue()  # printed as without the block


def test_a_caller_s_handlers_see_nothing_from_the_block_and_keep_their_level():
    seen = []

    class Keep(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())

    logger = logging.getLogger("bendmap")
    mine = Keep(logging.WARNING)
    logger.addHandler(mine)
    logger.setLevel(logging.ERROR)  # the caller wants errors only
    try:
        other = threading.Thread(target=lambda: (log.warning("other thread, below ERROR"),
                                                 log.error("other thread, an error")))
        with collected() as got:
            log.warning("in the block")
            other.start()
            other.join()
        log.warning("after the block, below ERROR")
        assert got == ["in the block"]
        assert seen == ["other thread, an error"]  # the caller's level and handler, as before
        assert logger.handlers == [mine] and logger.level == logging.ERROR and logger.propagate
    finally:
        logger.removeHandler(mine)
        logger.setLevel(logging.NOTSET)
