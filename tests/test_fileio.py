import pytest

from bendmap import fileio
from bendmap.errors import DataError
from bendmap.fileio import (
    atomic_write_json,
    atomic_write_text,
    folder_for_output,
    json_from_file,
    text_from_file,
)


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


# --- atomic writes that cannot happen: a clear error naming the user's path -------------------
@pytest.mark.parametrize("where, reason", [
    ("missing/out.csv", r"the folder \S*missing does not exist"),
    ("a_file/out.csv", r"\S*a_file is not a folder"),
])
def test_atomic_write_errors_name_the_path_and_the_reason(tmp_path, where, reason):
    (tmp_path / "a_file").write_text("x", encoding="utf-8")
    target = tmp_path / where
    with pytest.raises(DataError, match=rf"out\.csv: cannot write: {reason}") as info:
        atomic_write_text(target, "data")
    assert ".tmp" not in str(info.value)  # never the temporary file's name
    assert not target.exists()


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "keep.txt"
    target.write_text("old", encoding="utf-8")

    def full_disk(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("os.fsync", full_disk)
    with pytest.raises(DataError, match=r"keep\.txt: cannot write: No space left on device"):
        atomic_write_text(target, "new")
    assert target.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_folder_for_output_creates_parents_and_refuses_a_file(tmp_path):
    made = folder_for_output(tmp_path / "a" / "b")
    assert made.is_dir()
    (tmp_path / "f").write_text("x", encoding="utf-8")
    with pytest.raises(DataError, match=r"f/sub: cannot create the export folder: Not a directory"):
        folder_for_output(tmp_path / "f" / "sub", "export folder")


def test_atomic_write_many_writes_all_or_none(tmp_path):
    from bendmap.fileio import atomic_write_many

    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    atomic_write_many([(a, b"one"), (b, b"two")])
    assert a.read_bytes() == b"one" and b.read_bytes() == b"two"
    with pytest.raises(DataError, match=r"c\.txt: cannot write: the folder \S+missing does not "
                                        r"exist"):
        atomic_write_many([(a, b"new"), (tmp_path / "missing" / "c.txt", b"x")])
    assert a.read_bytes() == b"one"  # untouched: the second file could not be staged
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]  # no temp files


def test_text_table_aligns_text_and_writes_markdown():
    from bendmap.fileio import text_table

    lines = text_table(("a", "long"), [["1", "x"], ["22.5", "y|z"]], rule=True)
    assert lines == ["   a  long", "----  ----", "   1     x", "22.5   y|z"]
    md = text_table(("a", "b|c"), [["1", "y|z"]], markdown=True, align="r")
    assert md == ["| a | b\\|c |", "| ---: | --- |", "| 1 | y\\|z |"]
    with pytest.raises(DataError, match="text_table: row 0 has 1 cells, expected 2"):
        text_table(("a", "b"), [["1"]])


def test_csv_text_writes_floats_that_read_back_equal_and_non_finite_as_empty():
    import csv as _csv
    rows = [[1, 0.1 + 0.2, "a,b"], [2, float("nan"), "x"], [3, float("-inf"), ""]]
    text = fileio.csv_text(("i", "v", "s"), rows, comment='{"k": 1}')
    lines = text.splitlines()
    assert lines[0] == '# {"k": 1}'
    back = list(_csv.reader(lines[1:]))
    assert back[0] == ["i", "v", "s"]
    assert float(back[1][1]) == 0.1 + 0.2 and back[1][2] == "a,b"
    assert back[2][1] == "" and back[3][1] == ""
    assert "#" not in fileio.csv_text(("i",), [[1]])


def test_atomic_write_json_writes_the_json_text_and_refuses_nan_where_asked(tmp_path):
    import json
    import math

    import pytest

    from bendmap.errors import DataError

    p = tmp_path / "doc.json"
    doc = {"ts_g": [1.5, 2.0], "name": "unit"}
    atomic_write_json(p, doc)
    assert p.read_text() == json.dumps(doc, indent=1) + "\n"
    atomic_write_json(p, doc, indent=2)
    assert p.read_text() == json.dumps(doc, indent=2) + "\n"
    with pytest.raises(ValueError, match="Out of range float values are not JSON compliant"):
        atomic_write_json(p, {"x": math.nan}, allow_nan=False)
    assert p.read_text() == json.dumps(doc, indent=2) + "\n"  # the old file is intact
    with pytest.raises(DataError, match="cannot write"):
        atomic_write_json(tmp_path / "missing" / "doc.json", doc)
