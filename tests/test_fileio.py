import pytest

from bendmap.errors import DataError
from bendmap.fileio import json_from_file, text_from_file


def test_text_and_json_round_trip(tmp_path):
    p = tmp_path / "a.json"
    p.write_text('{"x": [1, 2.5]}', encoding="utf-8")
    assert text_from_file(p, "thing") == '{"x": [1, 2.5]}'
    assert json_from_file(p, "thing") == {"x": [1, 2.5]}


def test_errors_name_the_file_the_kind_and_the_place(tmp_path):
    with pytest.raises(DataError, match=r"nope\.json: cannot read widget file: No such file"):
        json_from_file(tmp_path / "nope.json", "widget file")
    bad = tmp_path / "bad.json"
    bad.write_text('{\n  "a": 1,\n  oops\n}', encoding="utf-8")
    with pytest.raises(DataError, match=r"bad\.json, line 3, column 3: not valid JSON \(Expecting"):
        json_from_file(bad, "widget file")
    binary = tmp_path / "b.csv"
    binary.write_bytes(b"\xff\xfe\x00a")
    with pytest.raises(DataError, match=r"b\.csv: not a UTF-8 text file"):
        text_from_file(binary, "sweep file")
