"""bendmap.sweeps.table and the string columns of bendmap.sweeps.columns: the vectorised
paths (string arrays stripped in one call, ``keys`` from integer codes) give what the
row-by-row forms give."""

import numpy as np

from bendmap.sweeps.columns import sweeps_from_columns
from bendmap.sweeps.table import SweepKey


def _columns(as_arrays):
    rows = []
    for n, units in ((1, ["unit"]), (2, ["distal", "proximal"])):
        for sid, tl in enumerate((300.0, 100.0, 1000.0)):
            for d, sign in (("bend", 1), ("release", -1)):
                for i in range(12):
                    for u in units:
                        rows.append((n, f" {u} ", d + " ", tl, tl + 200.0 + sign * 5.0 * i,
                                     0.5 * i, 10 * n + sid + (d == "release") * 100, i))
    names = ["n_units", "unit", "direction", "tl_g", "ts_g", "theta_deg", "sweep_id", "sample"]
    cols = {k: [r[j] for r in rows] for j, k in enumerate(names)}
    return {k: np.asarray(v) for k, v in cols.items()} if as_arrays else cols


def test_string_arrays_are_stripped_as_lists_are():
    a, b = sweeps_from_columns(_columns(True)), sweeps_from_columns(_columns(False))
    for col in ("unit", "direction"):
        x, y = getattr(a, col), getattr(b, col)
        assert x.dtype == y.dtype == np.dtype("<U8" if col == "unit" else "<U7")
        assert x.tolist() == y.tolist()
    assert set(a.unit.tolist()) == {"unit", "distal", "proximal"}


def test_keys_are_every_group_sorted():
    s = sweeps_from_columns(_columns(True))
    want = sorted({(int(n), str(u), str(d), float(t)) for n, u, d, t in zip(
        s.n_units, s.unit, s.direction, s.tl_g, strict=True)},
        key=lambda k: (k[0], ("distal", "middle", "proximal", "unit").index(k[1]),
                       ("bend", "release").index(k[2]), k[3]))
    got = s.keys()
    assert [(k.n_units, k.unit, k.direction, k.tl_g) for k in got] == want
    assert got[0] == SweepKey(1, "unit", "bend", 100.0) and len(got) == 18
    assert all(isinstance(k.tl_g, float) and isinstance(k.n_units, int) for k in got)
    assert s.take(s.n_units == 2).keys() == [k for k in got if k.n_units == 2]


def test_keys_of_an_empty_table():
    s = sweeps_from_columns(_columns(True))
    assert s.take(np.zeros(len(s), dtype=bool)).keys() == []


def test_a_taken_table_with_its_parent_s_codes_masks_and_groups_as_a_fresh_one():
    from bendmap.sweeps.table import Sweeps

    parent = sweeps_from_columns(_columns(True))
    parent.mask(unit="distal", direction="bend")  # the string codes computed on the parent
    pick = (parent.n_units == 2) & (parent.direction == "release")
    for sel in (pick, np.flatnonzero(pick)[::-1]):
        taken = parent.take(sel)
        assert "_code_cache" in taken.__dict__  # carried over, not recomputed
        fresh = Sweeps(**{k: v[sel] for k, v in parent.columns().items()})
        assert taken.keys() == fresh.keys() and len(taken.keys()) == 6
        for where in ({"unit": "distal"}, {"unit": "unit"}, {"direction": "bend"},
                      {"unit": "proximal", "direction": "release"}, {"unit": "nowhere"}):
            assert np.array_equal(taken.mask(**where), fresh.mask(**where)), where
        assert np.array_equal(taken.levels(2, "release"), [100.0, 300.0, 1000.0])
        assert taken.levels(2, "bend").size == 0 and taken.levels(1, "release").size == 0
