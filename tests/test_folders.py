"""ndo_pin.folders.output_folder on its own (the CLI tests check its messages end to end)."""

from __future__ import annotations

import pytest

from ndo_pin.errors import InvalidInputError
from ndo_pin.folders import output_folder


def test_a_missing_nested_folder_is_created_and_returned(tmp_path):
    target = tmp_path / "a" / "b"
    assert output_folder(str(target)) == target and target.is_dir()
    assert output_folder(target) == target  # an existing folder is fine, as a Path too
    assert list(target.iterdir()) == []  # the write probe leaves nothing behind


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ("", "expected results as a folder path, got ''"),
        ("   ", "expected results as a folder path, got '   '"),
        (3, "expected results as a folder path, got 3"),
        (None, "expected results as a folder path, got None"),
    ],
)
def test_what_is_not_a_folder_path_is_refused(value, match):
    with pytest.raises(InvalidInputError, match=match):
        output_folder(value, "results")


def test_a_file_or_a_path_under_a_file_is_refused_and_nothing_is_created(tmp_path):
    file = tmp_path / "f.txt"
    file.write_text("x")
    with pytest.raises(InvalidInputError, match=f"expected out to be a folder, but {file} is"):
        output_folder(file, "out")
    with pytest.raises(InvalidInputError, match=f"lies under the file {file}"):
        output_folder(file / "a" / "b", "out")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.txt"]
