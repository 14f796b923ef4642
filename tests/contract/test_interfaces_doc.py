"""docs/interfaces.md shows the topic table of `walkman_msgs_py.topics` and every message type."""

from __future__ import annotations

import pathlib

from walkman_msgs_py.topics import TOPICS, markdown_table

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_doc_is_generated_from_the_table() -> None:
    from walkman_msgs_py.interfaces_doc import render

    assert (ROOT / "docs" / "interfaces.md").read_text() == render(), (
        "run python -m walkman_msgs_py.interfaces_doc"
    )


def test_doc_holds_the_generated_table() -> None:
    assert markdown_table() in (ROOT / "docs" / "interfaces.md").read_text()


def test_doc_holds_every_message_definition() -> None:
    doc = (ROOT / "docs" / "interfaces.md").read_text()
    for path in (ROOT / "walkman_msgs_py" / "walkman_msgs" / "msg").glob("*.msg"):
        assert path.read_text().rstrip() in doc, path.name


def test_walkman_msgs_types_exist_as_files() -> None:
    msg_dir = ROOT / "walkman_msgs_py" / "walkman_msgs" / "msg"
    for topic in TOPICS.values():
        pkg, _, name = topic.type.split("/")
        if pkg == "walkman_msgs":
            assert (msg_dir / f"{name}.msg").exists(), topic.type
