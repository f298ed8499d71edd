"""bendmap.sweeps.columns: the table built from the twin's own columns without the row checks
is the table the validating path builds, and what the robot decides is still checked."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.sweeps.columns import sweeps_from_columns, sweeps_from_generated_columns


@pytest.fixture(scope="module")
def twin_columns():
    import bendmap.twin.generate as generate

    got = {}

    def spy(columns, **kw):
        got.update(columns)
        return sweeps_from_generated_columns(columns, **kw)

    mp = pytest.MonkeyPatch()
    mp.setattr(generate, "sweeps_from_generated_columns", spy)
    try:
        sweeps = generate.sweeps_from_twin(sizes=(1, 2), tl_levels_g=(100.0, 1000.0), seed=3)
    finally:
        mp.undo()
    return got, sweeps


def test_the_twin_s_columns_give_the_validated_table_array_for_array(twin_columns):
    cols, generated = twin_columns
    checked = sweeps_from_columns(cols, source="twin")
    assert generated.source == checked.source == "twin" and len(generated) > 1000
    for name, want in checked.columns().items():
        got = generated.columns()[name]
        assert got.dtype == want.dtype and np.array_equal(got, want), name
        assert not got.flags.writeable
    assert set(generated.columns()) == set(checked.columns())


def _short(cols, keep):
    return {k: v[keep] for k, v in cols.items()}


def test_too_few_samples_per_level_gives_the_validating_path_s_message(twin_columns):
    cols, _ = twin_columns
    group = (cols["n_units"] == 2) & (cols["unit"] == "distal") & (cols["direction"] == "release") \
        & (cols["tl_g"] == 1000.0)
    keep = ~group | (np.cumsum(group) <= 3)  # three samples left on that level
    with pytest.raises(DataError) as checked:
        sweeps_from_columns(_short(cols, keep), source="twin")
    with pytest.raises(DataError, match="has 3 samples; at least 8") as generated:
        sweeps_from_generated_columns(_short(cols, keep), source="twin")
    assert str(generated.value) == str(checked.value)


def test_a_bend_sample_bent_below_t_l_is_still_refused(twin_columns):
    cols, _ = twin_columns
    bad = {k: v.copy() for k, v in cols.items()}
    i = int(np.flatnonzero((bad["direction"] == "bend") & (bad["theta_deg"] > 5.0))[0])
    bad["ts_g"][i] = bad["tl_g"][i] - 10.0
    with pytest.raises(DataError) as checked:
        sweeps_from_columns(bad, source="twin")
    with pytest.raises(DataError, match="bending needs T_s > T_l") as generated:
        sweeps_from_generated_columns(bad, source="twin")
    assert str(generated.value) == str(checked.value)


@pytest.mark.parametrize(("col", "value", "match"), [
    ("tl_g", -50.0, r"row 5, column 'tl_g': value -50.0 is negative; tensions must be in 0..20000 g"),
    ("theta_deg", 40.3, r"row 5, column 'theta_deg': value 40.3 is outside -5..25 deg"),
])
def test_values_out_of_range_are_refused_as_on_the_validating_path(twin_columns, col, value,
                                                                    match):
    # a user's --tl level or a twin's max_bend_deg can put such values in the twin's columns
    cols, _ = twin_columns
    bad = {k: v.copy() for k, v in cols.items()}
    bad[col][5] = value
    with pytest.raises(DataError, match=match) as generated:
        sweeps_from_generated_columns(bad, source="twin")
    with pytest.raises(DataError) as checked:
        sweeps_from_columns(bad, source="twin")
    assert str(generated.value) == str(checked.value)
