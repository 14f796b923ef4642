"""`walkman replay` takes a .mcap file or a rosbag2 bag directory (what `ros2 bag play` takes)."""

from __future__ import annotations

from pathlib import Path

import pytest

from walkman_locomotion.tools.replay import recording_file


def test_a_file_is_itself(tmp_path: Path) -> None:
    f = tmp_path / "run.mcap"
    f.write_bytes(b"")
    assert recording_file(f) == f


def test_a_bag_directory_gives_its_one_mcap(tmp_path: Path) -> None:
    bag = tmp_path / "my_bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    (bag / "my_bag_0.mcap").write_bytes(b"")
    assert recording_file(bag) == bag / "my_bag_0.mcap"


def test_missing_or_ambiguous_inputs_are_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no such file"):
        recording_file(tmp_path / "nope.mcap")
    (tmp_path / "a.mcap").write_bytes(b"")
    (tmp_path / "b.mcap").write_bytes(b"")
    with pytest.raises(ValueError, match="found 2"):
        recording_file(tmp_path)
